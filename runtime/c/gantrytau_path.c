/* Gantry-Tau path planner (see the generated gantrytau_path.h; gantrytau/planner.py is the same
 * algorithm in Python and documents the model). Hand-written source. */
#include "gantrytau_path.h"

#include <math.h>
#include <stddef.h>

static int gt_path_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) return 0;
    }
    return 1;
}

/* A rate or size of the planner (vel, zone, an option): 0 when zero_allowed, else within
 * [1 / GT_PATH_MAX_RATE, GT_PATH_MAX_RATE]; false for NaN and inf. */
static int gt_path_rate(double x, int zero_allowed)
{
    if (x == 0.0) return zero_allowed;
    return x >= 1.0 / GT_PATH_MAX_RATE && x <= GT_PATH_MAX_RATE;
}

/* A move within the planner's range (gantrytau_path.h): X, Y, Z within GT_MAX_LENGTH, alpha,
 * gamma within GT_MAX_ANGLE, vel and zone 0 or within GT_PATH_MAX_RATE's range. Within it no
 * time or velocity of the plan can overflow; gt_path_check catches what rounding still can. */
static int gt_path_valid_move(const double move[7], int needs_speed)
{
    int c;
    for (c = 0; c < 3; ++c) {
        if (!(fabs(move[c]) <= GT_MAX_LENGTH)) return 0;
    }
    for (c = 3; c < 5; ++c) {
        if (!(fabs(move[c]) <= GT_MAX_ANGLE)) return 0;
    }
    return gt_path_rate(move[5], !needs_speed) && gt_path_rate(move[6], 1);
}

/* (b - a) * (1 / (2 h)) for each coordinate finite: the blend's acceleration, as evaluated. */
static int gt_path_blend_finite(const double a[5], const double b[5], double h)
{
    int i;
    for (i = 0; i < 5; ++i) {
        if (!isfinite((b[i] - a[i]) * (1.0 / (2.0 * h)))) return 0;
    }
    return 1;
}

/* Every number gt_path_evaluate computes from is finite, every piece lasts (the default
 * planner), and so is every velocity and acceleration (the seed's): a move a few ulps long, or
 * a turn of 1e-320 rad, passes the range checks and would still divide by (about) zero. */
static int gt_path_check(const gt_path *path)
{
    int j, k;
    if (!isfinite(path->total_time)) return 0;
    if (path->seed_compatible) {
        const double *tp = path->tpoint, *tz = path->tzone;
        const int n = path->n_points;
        for (k = 0; k + 1 < n; ++k) {
            const double span = tp[k + 1] - tp[k];
            int i;
            if (!(span > 0.0)) return 0;
            for (i = 0; i < 5; ++i) {
                if (!isfinite((path->tcp[k + 1][i] - path->tcp[k][i]) / span)) return 0;
            }
            if (k < n - 2 && tz[k + 1] > 0.0) {
                const double z = tz[k + 1], s0 = span, s1 = tp[k + 2] - tp[k + 1];
                for (i = 0; i < 3; ++i) {
                    const double d0 = path->tcp[k + 1][i] - path->tcp[k][i];
                    const double d1 = path->tcp[k + 2][i] - path->tcp[k + 1][i];
                    if (!isfinite(-d0 / (2 * z * s0) + d1 / (2 * z * s1))) return 0;
                }
            }
        }
        return 1;
    }
    for (j = 0; j < path->n_pieces; ++j) {
        if (!(path->duration[j] > 0.0) || !isfinite(path->duration[j]) || !gt_path_finite(path->velocity[j], 5)) {
            return 0;
        }
        if (j + 1 < path->n_pieces && path->blend[j] > 0.0
            && !gt_path_blend_finite(path->velocity[j], path->velocity[j + 1], path->blend[j])) {
            return 0;
        }
    }
    return 1;
}

static double gt_path_length(const double *a, const double *b)
{
    const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

static double gt_path_turn(const double *a, const double *b)
{
    return fmax(fabs(b[3] - a[3]), fabs(b[4] - a[4]));
}

/* The seed's point list: the moves `loops` times, then (loops >= 2) the first move again. */
static const double *gt_path_point(const double (*moves)[7], int n_moves, int index)
{
    return moves[index % n_moves];
}

static void gt_path_add(gt_path *path, double *t, double duration, const double start[5], const double velocity[5],
                        int move)
{
    const int j = path->n_pieces++;
    int i;
    path->start_time[j] = *t;
    path->duration[j] = duration;
    for (i = 0; i < 5; ++i) {
        path->start[j][i] = start[i];
        path->velocity[j][i] = velocity[i];
    }
    path->move[j] = move;
    *t += duration;
}

/* A plan refused after it was built: no piece or point of it can be evaluated. */
static gt_status gt_path_fail(gt_path *path)
{
    path->n_pieces = 0;
    path->n_points = 0;
    path->seed_compatible = 0;
    path->total_time = 0.0;
    return GT_INVALID_INPUT;
}

/* Nothing planned: every count and time of the path zero. */
static void gt_path_clear(gt_path *path)
{
    path->n_pieces = 0;
    path->total_time = 0.0;
    path->clipped_zones = path->slowed_moves = path->skipped_moves = 0;
    path->n_points = 0;
    path->n_moves = 0;
    path->seed_compatible = 0;
    path->seed_tstep = 0.0;
}

/* The seed's plan (Appendix C's Tpoint and Tzone) of n_points points. */
static gt_status gt_path_plan_seed(const double moves[][7], int n_moves, int n_points, double seed_tstep,
                                   gt_path *path)
{
    int k, c;
    if (!(seed_tstep >= 0.0 && seed_tstep <= GT_PATH_MAX_RATE)) return GT_INVALID_INPUT;
    path->seed_compatible = 1;
    path->seed_tstep = seed_tstep;
    path->n_points = n_points;
    for (k = 0; k < n_points; ++k) {
        const double *p = gt_path_point(moves, n_moves, k);
        for (c = 0; c < 5; ++c) path->tcp[k][c] = p[c];
        path->tpoint[k] = 0.0;
        path->tzone[k] = 0.0;
    }
    for (k = 0; k + 1 < n_points; ++k) {
        const double *p = gt_path_point(moves, n_moves, k + 1);
        /* Appendix C times a move by its length alone: one that only turns divides by zero */
        if (gt_path_length(path->tcp[k], path->tcp[k + 1]) == 0.0) return GT_INVALID_INPUT;
        path->tpoint[k + 1] = path->tpoint[k] + gt_path_length(path->tcp[k], path->tcp[k + 1]) / (p[5] * 0.001);
        path->tzone[k + 1] = (k + 1 < n_points - 1) ? p[6] / p[5] : 0.0;
    }
    path->total_time = path->tpoint[n_points - 1];
    return gt_path_check(path) ? GT_OK : gt_path_fail(path);
}

/* The points the default planner blends through: each point's pose, speed (m/s), zone (m), move
 * and whether the path stops there, and per segment k (point k to k + 1) its duration, velocity
 * and the half-width of a stop blend at its ends. */
typedef struct {
    double points[GT_PATH_MAX_POINTS][5], vel[GT_PATH_MAX_POINTS], zone[GT_PATH_MAX_POINTS];
    double duration[GT_PATH_MAX_POINTS], velocity[GT_PATH_MAX_POINTS][5], stop_blend[GT_PATH_MAX_POINTS];
    int move_of[GT_PATH_MAX_POINTS], stop[GT_PATH_MAX_POINTS];
    int n;
} gt_path_points;

/* The kept points of n_points (a repeat of the pose before is skipped, and counted), and where
 * the path stops: at its ends and at a zone of 0. */
static void gt_path_keep_points(const double moves[][7], int n_moves, int n_points, gt_path_points *kept,
                                gt_path *path)
{
    int n = 0, k, c;
    for (k = 0; k < n_points; ++k) {
        const double *p = gt_path_point(moves, n_moves, k);
        if (n > 0 && gt_path_length(kept->points[n - 1], p) == 0.0 && gt_path_turn(kept->points[n - 1], p) == 0.0) {
            ++path->skipped_moves;
            continue;
        }
        for (c = 0; c < 5; ++c) kept->points[n][c] = p[c];
        kept->vel[n] = p[5] * 0.001;   /* mm/s -> m/s */
        kept->zone[n] = p[6] * 0.001;  /* mm -> m */
        kept->move_of[n] = k % n_moves;
        ++n;
    }
    for (k = 0; k < n; ++k) kept->stop[k] = (k == 0 || k == n - 1 || kept->zone[k] == 0.0);
    kept->n = n;
}

/* Segment k runs from point k to k + 1 at the speed of point k + 1 (seed Appendix C), or slower
 * where a stop blend would not fit in it (counted). */
static void gt_path_time_segments(const gt_path_options *options, gt_path_points *kept, gt_path *path)
{
    int k, c;
    for (k = 0; k + 1 < kept->n; ++k) {
        const double length = gt_path_length(kept->points[k], kept->points[k + 1]);
        const double turn = gt_path_turn(kept->points[k], kept->points[k + 1]);
        const double reach = fmax(length / (2.0 * options->max_accel), turn / (2.0 * options->ori_accel));
        double time = fmax(length / kept->vel[k + 1], turn / options->ori_speed);
        /* a stop blend of half-width reach / time must fit in half the segment */
        if ((kept->stop[k] || kept->stop[k + 1]) && time * time < 2.0 * reach) {
            time = sqrt(2.0 * reach);
            ++path->slowed_moves;
        }
        kept->duration[k] = time;
        for (c = 0; c < 5; ++c) kept->velocity[k][c] = (kept->points[k + 1][c] - kept->points[k][c]) * (1.0 / time);
        kept->stop_blend[k] = reach / time;
    }
}

/* The pieces through the timed points: a rest at each stop and a move per segment, each piece's
 * blend into the next (a zone clipped to half the shorter segment, counted); the total time. */
static void gt_path_lay_pieces(const gt_path_points *kept, gt_path *path)
{
    static const double rest[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
    const int n = kept->n;
    double t = 0.0;
    int k;
    for (k = 0; k + 1 < n; ++k) {
        if (k == 0) {
            gt_path_add(path, &t, kept->stop_blend[0], kept->points[0], rest, kept->move_of[0]);
            path->blend[path->n_pieces - 1] = kept->stop_blend[0];
        } else if (kept->stop[k]) {
            path->blend[path->n_pieces - 1] = kept->stop_blend[k - 1];
            gt_path_add(path, &t, kept->stop_blend[k - 1] + kept->stop_blend[k], kept->points[k], rest,
                        kept->move_of[k]);
            path->blend[path->n_pieces - 1] = kept->stop_blend[k];
        } else {
            double h = kept->zone[k] / kept->vel[k]; /* the seed's t' = zone / vel of the point */
            const double limit = 0.5 * fmin(kept->duration[k - 1], kept->duration[k]);
            if (h > limit) {
                h = limit;
                ++path->clipped_zones;
            }
            path->blend[path->n_pieces - 1] = h;
        }
        gt_path_add(path, &t, kept->duration[k], kept->points[k], kept->velocity[k], kept->move_of[k + 1]);
    }
    path->blend[path->n_pieces - 1] = kept->stop_blend[n - 2];
    gt_path_add(path, &t, kept->stop_blend[n - 2], kept->points[n - 1], rest, kept->move_of[n - 1]);
    path->blend[path->n_pieces - 1] = 0.0;
    path->total_time = t;
}

gt_status gt_path_plan(const double moves[][7], int n_moves, int loops, const gt_path_options *options, gt_path *path)
{
    gt_path_points kept;
    int n_points, i;

    if (path == NULL) return GT_INVALID_INPUT;
    gt_path_clear(path);
    if (moves == NULL || options == NULL || n_moves < 2 || loops < 1) return GT_INVALID_INPUT;
    if (!gt_path_rate(options->ori_speed, 0) || !gt_path_rate(options->ori_accel, 0)
        || !gt_path_rate(options->max_accel, 0)) {
        return GT_INVALID_INPUT;
    }
    /* each factor first, so the product cannot overflow an int */
    if (n_moves > GT_PATH_MAX_POINTS || loops > GT_PATH_MAX_POINTS
        || n_moves * loops + (loops >= 2 ? 1 : 0) > GT_PATH_MAX_POINTS) {
        return GT_TOO_MANY_POINTS;
    }
    n_points = n_moves * loops + (loops >= 2 ? 1 : 0);
    for (i = 0; i < n_moves; ++i) {
        if (!gt_path_valid_move(moves[i], i > 0 || loops >= 2)) return GT_INVALID_INPUT;
    }
    path->n_moves = n_moves;
    if (options->seed_compatible) return gt_path_plan_seed(moves, n_moves, n_points, options->seed_tstep, path);
    gt_path_keep_points(moves, n_moves, n_points, &kept, path);
    if (kept.n < 2) return GT_INVALID_INPUT;
    gt_path_time_segments(options, &kept, path);
    gt_path_lay_pieces(&kept, path);
    return gt_path_check(path) ? GT_OK : gt_path_fail(path);
}

static void gt_path_store(double *out, const double *value, int n)
{
    int i;
    if (out == NULL) return;
    for (i = 0; i < n; ++i) out[i] = value[i];
}

/* Zero outputs with GT_INVALID_INPUT. */
static gt_status gt_path_refuse(double pose[5], double velocity[5], double acceleration[5], int *move)
{
    static const double zero[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
    gt_path_store(pose, zero, 5);
    gt_path_store(velocity, zero, 5);
    gt_path_store(acceleration, zero, 5);
    if (move != NULL) *move = 0;
    return GT_INVALID_INPUT;
}

/* Appendix C, line by line: a later match overwrites an earlier one, as in the seed. */
static void gt_path_evaluate_seed(const gt_path *path, double t, double pose[5], double velocity[5],
                                  double acceleration[5], int *move)
{
    const double *tp = path->tpoint, *tz = path->tzone;
    const int n = path->n_points;
    double p[5], v[5], a[5];
    int k, i, current = 1;
    for (i = 0; i < 5; ++i) {
        p[i] = path->tcp[0][i];
        v[i] = a[i] = 0.0;
    }
    if (t >= tp[n - 1]) {
        for (i = 0; i < 5; ++i) p[i] = path->tcp[n - 1][i];
        current = n - 1;
    } else {
        for (k = 0; k + 1 < n; ++k) {
            if (tp[k] + tz[k] < t && t <= tp[k + 1] - tz[k + 1] + path->seed_tstep) {
                const double span = tp[k + 1] - tp[k];
                for (i = 0; i < 3; ++i) {
                    v[i] = (path->tcp[k + 1][i] - path->tcp[k][i]) / span;
                    p[i] = path->tcp[k + 1][i] - v[i] * (tp[k + 1] - t);
                    a[i] = 0.0;
                }
            }
            if (tp[k + 1] - tz[k + 1] + path->seed_tstep < t && t <= tp[k + 1] + tz[k + 1] && k < n - 2) {
                const double z = tz[k + 1], s0 = tp[k + 1] - tp[k], s1 = tp[k + 2] - tp[k + 1];
                const double u0 = t - z - tp[k + 1], u1 = t + z - tp[k + 1];
                for (i = 0; i < 3; ++i) {
                    const double d0 = path->tcp[k + 1][i] - path->tcp[k][i];
                    const double d1 = path->tcp[k + 2][i] - path->tcp[k + 1][i];
                    p[i] = path->tcp[k + 1][i] - d0 * u0 * u0 / (4 * z * s0) + d1 * u1 * u1 / (4 * z * s1);
                    v[i] = -d0 * u0 / (2 * z * s0) + d1 * u1 / (2 * z * s1);
                    a[i] = -d0 / (2 * z * s0) + d1 / (2 * z * s1);
                }
            }
        }
        for (k = 0; k + 1 < n; ++k) {
            if (tp[k] < t && t <= tp[k + 1]) {
                const double span = tp[k + 1] - tp[k];
                for (i = 3; i < 5; ++i) {
                    v[i] = (path->tcp[k + 1][i] - path->tcp[k][i]) / span;
                    p[i] = (t - tp[k]) * v[i] + path->tcp[k][i];
                }
                current = k + 1;
            }
        }
    }
    gt_path_store(pose, p, 5);
    gt_path_store(velocity, v, 5);
    gt_path_store(acceleration, a, 5);
    if (move != NULL) *move = current % path->n_moves;
}

gt_status gt_path_evaluate(const gt_path *path, double t, double pose[5], double velocity[5], double acceleration[5],
                           int *move)
{
    double p[5], v[5], a[5];
    int lo, hi, j, knot = -1, i, current;
    /* a path gt_path_plan made has its counts in range; anything else is not read at all */
    if (path == NULL || !isfinite(t)
        || (path->seed_compatible ? (path->n_points < 2 || path->n_points > GT_PATH_MAX_POINTS || path->n_moves < 1)
                                  : (path->n_pieces < 1 || path->n_pieces > GT_PATH_MAX_PIECES))) {
        return gt_path_refuse(pose, velocity, acceleration, move);
    }
    if (path->seed_compatible) {
        gt_path_evaluate_seed(path, t, p, v, a, &current);
    } else if (t <= 0.0 || t >= path->total_time) {
        const int end = t <= 0.0 ? 0 : path->n_pieces - 1;
        for (i = 0; i < 5; ++i) {
            p[i] = path->start[end][i];
            v[i] = a[i] = 0.0;
        }
        current = path->move[end];
    } else {
        /* the last piece starting at or before t */
        lo = 0;
        hi = path->n_pieces - 1;
        while (lo < hi) {
            const int mid = (lo + hi + 1) / 2;
            if (path->start_time[mid] <= t) lo = mid;
            else hi = mid - 1;
        }
        j = lo;
        if (j > 0 && t < path->start_time[j] + path->blend[j - 1]) knot = j - 1;
        else if (j + 1 < path->n_pieces && t > path->start_time[j + 1] - path->blend[j]) knot = j;
        if (knot >= 0) {
            const int b = knot + 1;
            const double h = path->blend[knot], tau = path->start_time[b], u = t - tau + h;
            for (i = 0; i < 5; ++i) {
                const double change = path->velocity[b][i] - path->velocity[knot][i];
                p[i] = path->start[b][i] + path->velocity[knot][i] * (t - tau) + change * u * u / (4.0 * h);
                v[i] = path->velocity[knot][i] + change * u / (2.0 * h);
                a[i] = change * (1.0 / (2.0 * h));
            }
        } else {
            const double dt = t - path->start_time[j];
            for (i = 0; i < 5; ++i) {
                p[i] = path->start[j][i] + path->velocity[j][i] * dt;
                v[i] = path->velocity[j][i];
                a[i] = 0.0;
            }
        }
        current = path->move[j];
    }
    {
        /* always finite for a path gt_path_plan made (gt_path_check); for any other, refused:
         * (p + v + a) * 0 is 0 unless one of them is NaN or inf (or their sum overflows) */
        double zero = 0.0;
        for (i = 0; i < 5; ++i) zero += (p[i] + v[i] + a[i]) * 0.0;
        if (zero != 0.0) return gt_path_refuse(pose, velocity, acceleration, move);
    }
    gt_path_store(pose, p, 5);
    gt_path_store(velocity, v, 5);
    gt_path_store(acceleration, a, 5);
    if (move != NULL) *move = current;
    return GT_OK;
}
