/*
 * Gantry-Tau 5-DoF kinematics (see gantrytau.h): the root finder, the IK, Jacobian and FK
 * solvers. Hand-written source; what is derived from the model (the expression kernels, the
 * geometry constants, the numerical settings) comes from the generated gantrytau_kernels.h.
 * gantrytau/solver.py is the same algorithm in Python, step for step.
 */
#include "gantrytau.h"
#include "gantrytau_kernels.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#define GT_PI 3.14159265358979323846

/* ---------------------------------------------------------------- helpers */

/* The larger of a and b, b ignored where it is NaN (as fmax; a, an accumulator or a checked value,
 * never is): one maxsd instruction. gcc calls the C library's fmax instead (no instruction has its
 * rule for a NaN a), and FK's ~100 calls took a seventh of it. */
static double gt_max(double a, double b) { return b > a ? b : a; }

/* Before each loop of the limit checks (ranges, links, cones, pairs, hub): unrolled, the
 * compiler folds the machine's tables (ranges, radii, exempt pairs, cone axes and cosines) into
 * each check, and the verdict takes 45% less time (168 -> 93 ns per solution on the bench's
 * poses, with the extents' pre-test). A compiler without the pragma runs the same loops rolled,
 * to the same results. */
#if defined(__clang__)
#define GT_UNROLLED _Pragma("clang loop unroll(full)")
#elif defined(__GNUC__) && __GNUC__ >= 8
#define GT_UNROLLED _Pragma("GCC unroll 16")
#else
#define GT_UNROLLED
#endif

/* The exact distances the limit checks fall back on, kept out of line: a pre-test decides every
 * pair at the bench's poses, and inlined into each unrolled check they made it 45 KB of code
 * rather than 32 (the principal IK 2.5% slower). */
#if defined(__GNUC__)
#define GT_NOINLINE __attribute__((noinline))
#elif defined(_MSC_VER)
#define GT_NOINLINE __declspec(noinline)
#else
#define GT_NOINLINE
#endif

/* max |x_i| of six values in two independent chains (one chain of six maxsd is its latency). */
static double gt_max6_abs(const double x[6])
{
    const double even = gt_max(gt_max(fabs(x[0]), fabs(x[2])), fabs(x[4]));
    const double odd = gt_max(gt_max(fabs(x[1]), fabs(x[3])), fabs(x[5]));
    return gt_max(even, odd);
}

static int gt_all_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) return 0;
    }
    return 1;
}

/* The one range check of every input: |x_i| <= limit, false for NaN and inf as well. Within
 * GT_MAX_LENGTH and GT_MAX_ANGLE no kernel can overflow and the IK keeps its accuracy. */
static int gt_in_range(const double *x, int n, double limit)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!(fabs(x[i]) <= limit)) return 0;
    }
    return 1;
}

/* X, Y, Z within GT_MAX_LENGTH, alpha, gamma within GT_MAX_ANGLE (NULL: invalid). */
static int gt_valid_pose5(const double pose5[5])
{
    return pose5 != NULL && gt_in_range(pose5, 3, GT_MAX_LENGTH) && gt_in_range(pose5 + 3, 2, GT_MAX_ANGLE);
}

/* X, Y, Z within GT_MAX_LENGTH, alpha, beta, gamma within GT_MAX_ANGLE (NULL: invalid). */
static int gt_valid_pose6(const double pose6[6])
{
    return pose6 != NULL && gt_in_range(pose6, 3, GT_MAX_LENGTH) && gt_in_range(pose6 + 3, 3, GT_MAX_ANGLE);
}

/* q1..q5 within GT_MAX_LENGTH (NULL: invalid). */
static int gt_valid_q(const double q[5]) { return q != NULL && gt_in_range(q, 5, GT_MAX_LENGTH); }

static void gt_zero(double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) x[i] = 0.0;
}

/* beta into (-pi, pi]. */
static double gt_wrap_angle(double angle)
{
    double wrapped = angle;
    /* one turn off at most is the common case: no fmod needed */
    if (wrapped > GT_PI) wrapped -= 2.0 * GT_PI;
    else if (wrapped <= -GT_PI) wrapped += 2.0 * GT_PI;
    if (wrapped > -GT_PI && wrapped <= GT_PI) return wrapped;
    wrapped = fmod(angle, 2.0 * GT_PI);
    if (wrapped > GT_PI) wrapped -= 2.0 * GT_PI;
    if (wrapped <= -GT_PI) wrapped += 2.0 * GT_PI;
    return wrapped;
}

/* X, Y, Z, ca, sa, cg, sg, cb, sb: what every kernel takes. */
/* trig from the pose's X, Y, Z and cs = (ca, sa, cg, sg, cb, sb), the order gt_solution keeps. */
static void gt_put_trig(const double pose5[5], const double cs[6], double trig[9])
{
    trig[GT_POSE_X] = pose5[0];
    trig[GT_POSE_Y] = pose5[1];
    trig[GT_POSE_Z] = pose5[2];
    trig[GT_POSE_CA] = cs[0];
    trig[GT_POSE_SA] = cs[1];
    trig[GT_POSE_CG] = cs[2];
    trig[GT_POSE_SG] = cs[3];
    trig[GT_POSE_CB] = cs[4];
    trig[GT_POSE_SB] = cs[5];
}

/* cos and sin of x. Within |x| <= pi/4 (every workspace angle) by the polynomials of FreeBSD's
 * msun k_sin.c and k_cos.c (their coefficients: GT_SIN_*, GT_COS_*, from gantrytau/abi.py),
 * inline: the three angles' polynomials run side by side, where the C library's six calls ran
 * one after another (33 -> 17 ns per pose, a tenth of tracking). Their error is below 1 ulp
 * (0.76 at most over millions of points; 4% of results 1 ulp from glibc's). Elsewhere, and for
 * NaN, the C library's. solver._cos_sin is the same, operation for operation.
 *
 * The polynomials' notice: Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
 * Developed at SunSoft, a Sun Microsystems, Inc. business. Permission to use, copy, modify, and
 * distribute this software is freely granted, provided that this notice is preserved. */
static inline void gt_cos_sin(double x, double *cosine, double *sine)
{
    const double z = x * x, w = z * z;
    if (!(fabs(x) <= 0.25 * GT_PI)) {
        *cosine = cos(x);
        *sine = sin(x);
    } else if (fabs(x) < 0x1p-27) { /* x^2 / 2 below half an ulp of 1 - 2^-53 (msun's bound); sin(-0) = -0 */
        *cosine = 1.0;
        *sine = x;
    } else {
        const double rs = GT_SIN_2 + z * (GT_SIN_3 + z * GT_SIN_4) + z * w * (GT_SIN_5 + z * GT_SIN_6);
        const double rc = z * (GT_COS_1 + z * (GT_COS_2 + z * GT_COS_3)) + w * w * (GT_COS_4 + z * (GT_COS_5 + z * GT_COS_6));
        const double half_z = 0.5 * z, one_less = 1.0 - half_z;
        *sine = x + z * x * (GT_SIN_1 + z * rs);
        *cosine = one_less + (((1.0 - one_less) - half_z) + z * rc); /* 1 - z/2's rounding added back */
    }
}

static void gt_trig_pose(const double pose5[5], double beta, double trig[9])
{
    trig[GT_POSE_X] = pose5[0];
    trig[GT_POSE_Y] = pose5[1];
    trig[GT_POSE_Z] = pose5[2];
    gt_cos_sin(pose5[3], &trig[GT_POSE_CA], &trig[GT_POSE_SA]);
    gt_cos_sin(pose5[4], &trig[GT_POSE_CG], &trig[GT_POSE_SG]);
    gt_cos_sin(beta, &trig[GT_POSE_CB], &trig[GT_POSE_SB]);
}

/* The pose's part of trig (all but beta's cosine and sine) with beta's from (cb, sb). */
static void gt_trig_with_beta(const double pose_trig[9], double cb, double sb, double trig[9])
{
    int k;
    for (k = 0; k < GT_POSE_CB; ++k) trig[k] = pose_trig[k];
    trig[GT_POSE_CB] = cb;
    trig[GT_POSE_SB] = sb;
}

/* ---------------------------------------------------------------- real roots of P(W) */

/* p at x by Horner (Halley's steps take gt_poly_eval2, with the derivatives). */
static double gt_poly_eval(const double *p, int degree, double x)
{
    double v = p[degree];
    int k;
    for (k = degree - 1; k >= 0; --k) v = v * x + p[k];
    return v;
}

/* p, p' and p''/2 at x: three Horner chains side by side, so no longer than one. */
static void gt_poly_eval2(const double *p, int degree, double x, double *value, double *slope, double *half_curvature)
{
    double v = p[degree], d = 0.0, h = 0.0;
    int k;
    for (k = degree - 1; k >= 0; --k) {
        h = h * x + d;
        d = d * x + v;
        v = v * x + p[k];
    }
    *value = v;
    *slope = d;
    *half_curvature = h;
}

/* The one root of p on [a, b], where p(a), p(b) have opposite signs: Halley's method from
 * x_start (or the secant point), kept inside the bracket by bisection, so it converges in a
 * bounded number of steps. Halley converges cubically: once a step is below 1e-7 the next would
 * be about 1e-21 (times a ratio of p's derivatives), so that step is taken, clamped to the
 * bracket, and ends it. Its step costs one Horner chain more beside the others, not more time
 * per step, and takes fewer: 12 evaluations per gt_ik_all instead of Newton's 20 (principal IK
 * 493 -> 440 ns on the bench's poses, without limits). */
static double gt_bracketed_root(const double *p, int degree, double a, double b, double fa, double fb, double x_start)
{
    double x = (x_start > a && x_start < b) ? x_start : a - fa * (b - a) / (fb - fa);
    int it;
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    for (it = 0; it < GT_ROOT_MAX_ITERATIONS; ++it) {
        double f, df, h, next, denominator;
        gt_poly_eval2(p, degree, x, &f, &df, &h);
        if (f == 0.0) return x;
        if ((f < 0.0) == (fa < 0.0)) {
            a = x;
            fa = f;
        } else {
            b = x;
        }
        denominator = df * df - f * h; /* Halley: x - f f' / (f'^2 - f f'' / 2) */
        if (denominator != 0.0) {
            const double step = f * df / denominator;
            next = x - step;
            if (fabs(step) <= 1e-7) return next < a ? a : (next > b ? b : next);
            if (!(next > a && next < b)) next = 0.5 * (a + b);
        } else {
            next = 0.5 * (a + b);
        }
        if (b - a <= 4.0 * DBL_EPSILON * (fabs(next) + DBL_MIN)) return next;
        x = next;
    }
    return x;
}

/* Real roots on [-1, 1] of p (ascending, degree <= 8), sorted, by Bernstein subdivision: on
 * an interval where the Bernstein coefficients change sign once there is exactly one root
 * (Descartes' rule), found by bracketed Halley; otherwise the interval is halved (de
 * Casteljau). A root on a split point or an end, and a double root or tight cluster (where
 * rounding hides the sign changes), leave a coefficient within rounding of zero: there p is
 * evaluated, and a point where it vanishes within rounding is reported too. Candidates may
 * come twice or be spurious; the D, E polish and the merge after it sort them out. */
typedef struct {
    double x0, x1;
    double b[9];
} gt_bernstein_piece;

static int gt_sign_changes(const double *b, int degree)
{
    int k, changes = 0;
    double last = 0.0;
    for (k = 0; k <= degree; ++k) {
        if (b[k] == 0.0) continue;
        if (last != 0.0 && (b[k] < 0.0) != (last < 0.0)) ++changes;
        last = b[k];
    }
    return changes;
}

/* Where the Bernstein control polygon crosses zero: a start for Halley close to the root. The
 * piece's width over the degree does not wait for the crossing's division (1% of the IK). */
static double gt_control_polygon_zero(const gt_bernstein_piece *piece, int degree)
{
    int k;
    for (k = 0; k < degree; ++k) {
        const double u = piece->b[k], v = piece->b[k + 1];
        if (u != 0.0 && v != 0.0 && (u < 0.0) != (v < 0.0)) {
            return piece->x0 + (piece->x1 - piece->x0) / (double)degree * ((double)k + u / (u - v));
        }
    }
    return 0.5 * (piece->x0 + piece->x1);
}

/* One root of p on [-1, 1] as the subdivision isolates it: a bracket (x0, x1) whose ends'
 * values fa, fb differ in sign, with a start for Halley in it, or the root itself (exact). */
typedef struct {
    double x0, x1, fa, fb, start, x;
    int exact;
} gt_root_item;

/* The root of an item: Halley in its bracket, or the exact one. */
static double gt_item_root(const double p[9], int degree, const gt_root_item *item)
{
    if (item->exact) return item->x;
    return gt_bracketed_root(p, degree, item->x0, item->x1, item->fa, item->fb, item->start);
}

/* roots[0..n-1] sorted ascending (the order kept among equals), each once: a root within 1e-12
 * above the last one kept is the same root. Returns how many are kept. */
static int gt_sorted_unique(double roots[8], int n)
{
    int i, j;
    for (i = 1; i < n; ++i) {
        const double r = roots[i];
        for (j = i - 1; j >= 0 && roots[j] > r; --j) roots[j + 1] = roots[j];
        roots[j + 1] = r;
    }
    for (i = 0, j = 0; i < n; ++i) {
        if (j == 0 || roots[i] - roots[j - 1] > 1e-12) roots[j++] = roots[i];
    }
    return j;
}

/* The subdivision: the items of p's roots on [-1, 1] (at most 8), none refined yet, and the
 * degree left when p's vanishing leading coefficients are dropped (*effective_degree). */
static int gt_isolate_roots(const double p[9], int degree, gt_root_item items[8], int *effective_degree)
{
    static const double binomial[9][9] = {
        { 1 }, { 1, 1 }, { 1, 2, 1 }, { 1, 3, 3, 1 }, { 1, 4, 6, 4, 1 }, { 1, 5, 10, 10, 5, 1 },
        { 1, 6, 15, 20, 15, 6, 1 }, { 1, 7, 21, 35, 35, 21, 7, 1 }, { 1, 8, 28, 56, 70, 56, 28, 8, 1 }
    };
    gt_bernstein_piece stack[GT_SUBDIVISION_STACK];
    double t[9], bound = 0.0;
    int n_stack = 0, n_roots = 0, steps, i, j, k;

    while (degree > 0 && p[degree] == 0.0) --degree;
    *effective_degree = degree;
    if (degree <= 0) return 0;
    for (k = 0; k <= degree; ++k) bound += fabs(p[k]);
    /* p(2 s - 1) in powers of s in [0, 1]: the Taylor shift by -1, t_k = sum_j (-1)^(j - k)
     * C(j, k) p_j, as sums side by side (in place, one subtraction after another, it was a
     * chain through memory: the principal IK 4% slower); then 2^k / C(n, k) for the Bernstein
     * coefficients b_i = sum_j C(i, j) t_j below */
    {
        double scale = 1.0;
        for (k = 0; k <= degree; ++k) {
            double sum = 0.0, sign = 1.0;
            for (j = k; j <= degree; ++j) {
                sum += sign * binomial[j][k] * p[j];
                sign = -sign;
            }
            t[k] = sum * (scale / binomial[degree][k]);
            scale *= 2.0;
        }
    }
    stack[0].x0 = -1.0;
    stack[0].x1 = 1.0;
    for (i = 0; i <= degree; ++i) {
        double sum = 0.0;
        for (j = 0; j <= i; ++j) sum += binomial[i][j] * t[j];
        stack[0].b[i] = sum;
    }
    n_stack = 1;
    for (steps = 0; steps < GT_SUBDIVISION_MAX_STEPS && n_stack > 0; ++steps) {
        const gt_bernstein_piece piece = stack[--n_stack];
        const int changes = gt_sign_changes(piece.b, degree);
        double touch_x = 0.0;
        int touch = 0;
        if (changes == 1) {
            const double fa = gt_poly_eval(p, degree, piece.x0), fb = gt_poly_eval(p, degree, piece.x1);
            if ((fa < 0.0) != (fb < 0.0) && fa != 0.0 && fb != 0.0) {
                if (n_roots < 8) {
                    gt_root_item *item = &items[n_roots++];
                    item->x0 = piece.x0;
                    item->x1 = piece.x1;
                    item->fa = fa;
                    item->fb = fb;
                    item->start = gt_control_polygon_zero(&piece, degree);
                    item->x = 0.0;
                    item->exact = 0;
                }
            } else {
                /* the one root sits on an end, within rounding */
                touch = 1;
                touch_x = fabs(fa) <= fabs(fb) ? piece.x0 : piece.x1;
            }
        } else if (changes == 0) {
            /* no root, unless rounding hides one where a coefficient is about zero */
            int smallest = 0;
            for (k = 1; k <= degree; ++k) {
                if (fabs(piece.b[k]) < fabs(piece.b[smallest])) smallest = k;
            }
            touch = fabs(piece.b[smallest]) <= GT_ROOT_TOUCH * bound;
            touch_x = piece.x0 + (piece.x1 - piece.x0) * (double)smallest / (double)degree;
        } else if (piece.x1 - piece.x0 < GT_ROOT_CLUSTER || n_stack + 2 > GT_SUBDIVISION_STACK) {
            touch = 1;
            touch_x = 0.5 * (piece.x0 + piece.x1);
        }
        if (touch) {
            const double f = gt_poly_eval(p, degree, touch_x);
            if (fabs(f) <= GT_ROOT_TOUCH * bound && n_roots < 8) {
                gt_root_item *item = &items[n_roots++];
                item->x0 = item->x1 = item->x = touch_x;
                item->fa = item->fb = item->start = 0.0;
                item->exact = 1;
            }
            continue;
        }
        if (changes < 2) continue;
        {
            /* de Casteljau at the midpoint; the right half is pushed first so the left one is
             * taken next */
            gt_bernstein_piece *right = &stack[n_stack++];
            gt_bernstein_piece *left = &stack[n_stack++];
            double work[9];
            const double mid = 0.5 * (piece.x0 + piece.x1);
            for (k = 0; k <= degree; ++k) work[k] = piece.b[k];
            left->b[0] = work[0];
            right->b[degree] = work[degree];
            for (i = 1; i <= degree; ++i) {
                for (k = 0; k <= degree - i; ++k) work[k] = 0.5 * (work[k] + work[k + 1]);
                left->b[i] = work[0];
                right->b[degree - i] = work[degree - i];
            }
            left->x0 = piece.x0;
            left->x1 = mid;
            right->x0 = mid;
            right->x1 = piece.x1;
        }
    }
    return n_roots;
}

/* Real roots on [-1, 1] of p (ascending, degree <= 8): every item refined; sorted, each once.
 * The items are refined after the subdivision, one after the other, not as each is found:
 * their Halley chains are independent and then overlap (the principal IK 2-3% faster; refining
 * the nearest first and the others only when needed was 9% slower, for the same reason). */
static int gt_unit_interval_roots(const double p[9], int degree, double roots[8])
{
    gt_root_item items[8];
    int n, i;
    n = gt_isolate_roots(p, degree, items, &degree);
    for (i = 0; i < n; ++i) roots[i] = gt_item_root(p, degree, &items[i]);
    return gt_sorted_unique(roots, n);
}

/* ---------------------------------------------------------------- arm 3: beta and q3 */

/* A polished root: beta with its cosine and sine, q3, and x of Dp - Db without q3 (q3 above
 * it is the left-hand arm-3 solution). */
typedef struct {
    double beta, cb, sb, q3, x_d;
} gt_arm3_root;

/* (cos, sin) of an angle + delta from those of the angle, in place. Newton steps near a root are
 * tiny, and a Taylor series is then exact to rounding and far cheaper than cos and sin: below
 * 1e-4 the first omitted terms are delta^4 / 24 < 5e-18 and delta^5 / 120 < 1e-22, below 1e-2
 * (to delta^7) delta^8 / 40320 < 3e-21. The series multiply by their coefficients' reciprocals:
 * gcc keeps a division by 6.0 a division, and these lie on Newton's chain (tracking -4%). */
static void gt_rotate_pair(double *cosine, double *sine, double delta)
{
    double c, s;
    const double c0 = *cosine, d2 = delta * delta;
    if (fabs(delta) < 1e-4) {
        c = 1.0 - 0.5 * d2;
        s = delta * (1.0 - d2 * (1.0 / 6.0));
    } else if (fabs(delta) < 1e-2) {
        c = 1.0 - 0.5 * d2 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
        s = delta * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
    } else {
        c = cos(delta);
        s = sin(delta);
    }
    *cosine = c0 * c - *sine * s;
    *sine = *sine * c + c0 * s;
}

/* beta's cosine and sine in trig turned by delta. */
static void gt_rotate(double trig[9], double delta) { gt_rotate_pair(&trig[GT_POSE_CB], &trig[GT_POSE_SB], delta); }

/* Links D and E at some q3: Phi_D, Phi_E and their derivatives in beta and in q3. The arm-3
 * kernels see X and q3 only as s = q3 - X (arm3_coefficients), so the polish runs on s: far from
 * the workspace nothing of size X^2 cancels there. */
typedef struct {
    double phi_d, phi_e, dphi_d_dbeta, dphi_e_dbeta, dphi_d_dq3, dphi_e_dq3;
} gt_arm3_residual;

/* The residuals at s = q3 - X from the arm-3 kernel's values at s = 0 (k), in closed form. */
static inline gt_arm3_residual gt_arm3_residuals(const double k[GT_ARM3_EQUATIONS_SIZE], double s)
{
    gt_arm3_residual r;
    r.phi_d = k[GT_ARM3_EQUATIONS_PHI_D] + s * (s - 2.0 * k[GT_ARM3_EQUATIONS_X_D]);
    r.phi_e = k[GT_ARM3_EQUATIONS_PHI_E] + s * (s - 2.0 * k[GT_ARM3_EQUATIONS_X_E]);
    r.dphi_d_dbeta = k[GT_ARM3_EQUATIONS_DPHI_D_DBETA] - 2.0 * s * k[GT_ARM3_EQUATIONS_DX_D_DBETA];
    r.dphi_e_dbeta = k[GT_ARM3_EQUATIONS_DPHI_E_DBETA] - 2.0 * s * k[GT_ARM3_EQUATIONS_DX_E_DBETA];
    r.dphi_d_dq3 = 2.0 * (s - k[GT_ARM3_EQUATIONS_X_D]);
    r.dphi_e_dq3 = 2.0 * (s - k[GT_ARM3_EQUATIONS_X_E]);
    return r;
}

/* Newton on the length equations of D and E in (beta, q3), from root->beta (its cosine and
 * sine in trig; k the arm-3 kernel there) and root->q3, given as s = q3 - X (gt_q3_estimate's)
 * and left as q3. Returns 1 when the result satisfies both to GT_LENGTH_TOLERANCE with q3 within
 * GT_MAX_LENGTH; trig then holds the result's cosine and sine.
 *
 * It stops at the fewest steps the precision allows. Newton converges quadratically: a step h
 * after a step h0 leaves an error about h^3 / h0^2 and residuals shrunk by (h / h0)^2 (the
 * convergence-rate test of SUNDIALS' Newton solvers). Once that error is below rounding the
 * result is final, without evaluating the kernel there again: tracking from the pose 1 ms
 * before takes two kernel evaluations instead of three. */
static int gt_polish_arm3(const double arm3[GT_ARM3_COEFFICIENTS_SIZE], double trig[9],
                          const double k_start[GT_ARM3_EQUATIONS_SIZE], gt_arm3_root *root)
{
    double k[GT_ARM3_EQUATIONS_SIZE];
    gt_arm3_residual r;
    double previous_step = 0.0, shrink = 1.0;
    int it, i, converged = 0;
    for (i = 0; i < GT_ARM3_EQUATIONS_SIZE; ++i) k[i] = k_start[i];
    for (it = 0; it < GT_POLISH_MAX_ITERATIONS; ++it) {
        double det, inverse, step_beta, step_q3, step;
        r = gt_arm3_residuals(k, root->q3);
        det = r.dphi_d_dbeta * r.dphi_e_dq3 - r.dphi_d_dq3 * r.dphi_e_dbeta;
        if (fabs(det) <= GT_INVERSE_FLOOR) break;
        inverse = 1.0 / det;
        step_beta = (-r.phi_d * r.dphi_e_dq3 + r.phi_e * r.dphi_d_dq3) * inverse;
        step_q3 = (-r.dphi_d_dbeta * r.phi_e + r.dphi_e_dbeta * r.phi_d) * inverse;
        if (fabs(step_beta) > 0.5) break; /* not near a root: leave it to the caller */
        root->beta += step_beta;
        root->q3 += step_q3;
        gt_rotate(trig, step_beta);
        step = gt_max(fabs(step_beta), fabs(step_q3));
        /* after a step this small the error left is ~1e-24, and the residuals just evaluated
         * (before the step) already bound the result's */
        if (step <= 1e-12) {
            converged = 1;
            break;
        }
        if (it > 0 && step <= GT_POLISH_FINAL_STEP) {
            const double rate = step / previous_step;
            if (step * rate * rate <= GT_POLISH_ROUNDING) {
                shrink = rate * rate; /* the residuals this step leaves, from those before it */
                converged = 1;
                break;
            }
        }
        previous_step = step;
        gt_kernel_arm3_equations(arm3, &trig[GT_POSE_CB], k);
    }
    if (!converged) r = gt_arm3_residuals(k, root->q3);
    root->q3 += trig[GT_POSE_X]; /* s = q3 - X back to the cart's position, and x_D with it */
    root->x_d = k[GT_ARM3_EQUATIONS_X_D] + trig[GT_POSE_X];
    root->beta = gt_wrap_angle(root->beta);
    root->cb = trig[GT_POSE_CB];
    root->sb = trig[GT_POSE_SB];
    /* a cart beyond GT_MAX_LENGTH is outside the model's range: no root */
    return shrink * fabs(r.phi_d) <= 2.0 * GT_LINK_LENGTH_D * GT_LENGTH_TOLERANCE
        && shrink * fabs(r.phi_e) <= 2.0 * GT_LINK_LENGTH_E * GT_LENGTH_TOLERANCE && fabs(root->q3) <= GT_MAX_LENGTH;
}

/* q3 for a beta estimate, as s = q3 - X, from the arm-3 kernel there (k): eq. 2.41 (Phi_D =
 * Phi_E, linear in q3), or where its denominator vanishes the D solution (eq. 2.49) with the
 * smaller E residual. side < 0: right-hand, > 0: left-hand, 0: either. */
static int gt_q3_estimate(const double k[GT_ARM3_EQUATIONS_SIZE], int side, double *q3)
{
    const double x_d = k[GT_ARM3_EQUATIONS_X_D], x_e = k[GT_ARM3_EQUATIONS_X_E];
    double radicand, candidates[2], residual[2];
    int i;
    if (side == 0 && fabs(2.0 * (x_d - x_e)) > 1e-9) {
        *q3 = (k[GT_ARM3_EQUATIONS_PHI_D] - k[GT_ARM3_EQUATIONS_PHI_E]) / (2.0 * (x_d - x_e));
        return 1;
    }
    radicand = x_d * x_d - k[GT_ARM3_EQUATIONS_PHI_D]; /* Phi_D(s = 0) = x_D^2 + U - L^2 */
    if (radicand < 0.0) return 0;
    candidates[0] = x_d - sqrt(radicand);
    candidates[1] = x_d + sqrt(radicand);
    if (side != 0) {
        *q3 = candidates[side > 0 ? 1 : 0];
        return 1;
    }
    for (i = 0; i < 2; ++i) residual[i] = fabs(gt_arm3_residuals(k, candidates[i]).phi_e);
    *q3 = residual[0] <= residual[1] ? candidates[0] : candidates[1];
    return 1;
}

static void gt_sort_roots(gt_arm3_root roots[], int n)
{
    int i, j;
    for (i = 1; i < n; ++i) {
        const gt_arm3_root r = roots[i];
        for (j = i - 1; j >= 0 && roots[j].beta > r.beta; --j) roots[j + 1] = roots[j];
        roots[j + 1] = r;
    }
}

/* All real beta roots of the W polynomial, polished, deduplicated, sorted. trig holds the
 * pose's part (X, Y, Z and the cosines and sines of alpha, gamma). |W| <= 1 from P itself
 * (deflated); |W| > 1 from the reversed polynomial in V = 1/W, so beta near pi (leading
 * coefficient vanishing, NOTES erratum 10) is an ordinary root V near 0. */
/* The W polynomial of the pose, scaled and divided by (1 + W^2): the quartic terms of eq. 2.42
 * cancel identically, so (1 + W^2) divides P, and the real roots are those of the sextic quotient
 * (synthetic division; the remainder is rounding). 0 when P vanishes identically. */
static int gt_deflated_w_poly(const double pose_trig[9], double deflated[9])
{
    double c[GT_W_POLY_COEFFICIENTS_SIZE], scale = 0.0;
    int k;
    gt_kernel_w_poly_coefficients(pose_trig, c); /* the one output: c0..c8, ascending */
    for (k = 0; k < 9; ++k) scale = gt_max(scale, fabs(c[k]));
    if (!(scale > 0.0)) return 0;
    {
        const double inverse = 1.0 / scale; /* nine divisions cost the principal IK 1.6% */
        for (k = 0; k < 9; ++k) c[k] *= inverse;
    }
    deflated[6] = c[8];
    deflated[5] = c[7];
    for (k = 4; k >= 0; --k) deflated[k] = c[k + 2] - deflated[k + 2];
    deflated[7] = deflated[8] = 0.0;
    return 1;
}

/* A root w in [-1, 1] of the deflated polynomial (half 0: W = w) or of its reverse (half 1:
 * W = 1/w), polished on D and E into root; 1 when that succeeds. beta = 2 atan(W), and its
 * cosine and sine are rational in w. */
static int gt_polish_w_root(const double pose_trig[9], const double arm3[GT_ARM3_COEFFICIENTS_SIZE], double w, int half,
                            gt_arm3_root *root)
{
    const double w2 = w * w;
    double trig[9], k3[GT_ARM3_EQUATIONS_SIZE];
    gt_trig_with_beta(pose_trig, (half == 0 ? 1.0 - w2 : w2 - 1.0) / (1.0 + w2), 2.0 * w / (1.0 + w2), trig);
    root->beta = half == 0 ? 2.0 * atan(w) : (w >= 0.0 ? GT_PI : -GT_PI) - 2.0 * atan(w);
    gt_kernel_arm3_equations(arm3, &trig[GT_POSE_CB], k3);
    return gt_q3_estimate(k3, 0, &root->q3) && gt_polish_arm3(arm3, trig, k3, root);
}

static int gt_arm3_roots(const double pose_trig[9], gt_arm3_root roots[GT_MAX_BETA_ROOTS])
{
    double deflated[9], reversed[9], unit_roots[8], arm3[GT_ARM3_COEFFICIENTS_SIZE];
    int n = 0, i, k, half;
    if (!gt_deflated_w_poly(pose_trig, deflated)) return 0;
    gt_kernel_arm3_coefficients(pose_trig, arm3);
    for (k = 0; k <= 6; ++k) reversed[6 - k] = deflated[k];
    reversed[7] = reversed[8] = 0.0;
    for (half = 0; half < 2; ++half) {
        const int count = gt_unit_interval_roots(half == 0 ? deflated : reversed, 6, unit_roots);
        for (i = 0; i < count; ++i) {
            gt_arm3_root root;
            int j, duplicate = 0;
            if (!gt_polish_w_root(pose_trig, arm3, unit_roots[i], half, &root)) continue;
            for (j = 0; j < n; ++j) {
                if (fabs(gt_wrap_angle(root.beta - roots[j].beta)) < GT_ROOT_MERGE) duplicate = 1;
            }
            if (duplicate || n == GT_MAX_BETA_ROOTS) continue;
            roots[n++] = root;
        }
    }
    gt_sort_roots(roots, n);
    return n;
}

/* ---------------------------------------------------------------- limits */

static double gt_dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static double gt_clamp01(double x) { return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x); }

/* The squared distance between the segments p1-e1 and p2-e2: the closest points by Ericson's
 * ClosestPtSegmentSegment (Real-Time Collision Detection, 5.1.9), which takes s = 0 for
 * parallel segments (links B, C and D, F are parallel by design). */
GT_NOINLINE static double gt_segment_distance_squared(const double p1[3], const double e1[3], const double p2[3], const double e2[3])
{
    double d1[3], d2[3], r[3], gap[3], a, e, f, s, t;
    int k;
    for (k = 0; k < 3; ++k) {
        d1[k] = e1[k] - p1[k];
        d2[k] = e2[k] - p2[k];
        r[k] = p1[k] - p2[k];
    }
    a = gt_dot3(d1, d1);
    e = gt_dot3(d2, d2);
    f = gt_dot3(d2, r);
    if (a <= DBL_MIN && e <= DBL_MIN) {
        s = t = 0.0;
    } else if (a <= DBL_MIN) {
        s = 0.0;
        t = gt_clamp01(f / e);
    } else {
        const double c = gt_dot3(d1, r);
        if (e <= DBL_MIN) {
            t = 0.0;
            s = gt_clamp01(-c / a);
        } else {
            const double b = gt_dot3(d1, d2), denominator = a * e - b * b;
            s = denominator > 1e-12 * a * e ? gt_clamp01((b * f - c * e) / denominator) : 0.0;
            t = (b * s + f) / e;
            if (t < 0.0) {
                t = 0.0;
                s = gt_clamp01(-c / a);
            } else if (t > 1.0) {
                t = 1.0;
                s = gt_clamp01((b - c) / a);
            }
        }
    }
    for (k = 0; k < 3; ++k) gap[k] = r[k] + s * d1[k] - t * d2[k];
    return gt_dot3(gap, gap);
}

/* Whether two segments' extents along a world axis (low, high: per axis the smaller and larger
 * coordinate of its ends) are farther apart than reach on some axis: then so are the segments,
 * since a projection is never longer. The cheapest pre-test (no product), so the first; z first
 * of the axes, as on the default machine it parts 8 of the 14 checked pairs at every bench pose
 * (arm 3's links from the others), x and y none. The factor on reach allows for rounding. */
static int gt_extents_apart(const double low1[3], const double high1[3], const double low2[3], const double high2[3],
                            double reach)
{
    const double gap = (1.0 + 1e-8) * reach;
    return low1[2] - high2[2] > gap || low2[2] - high1[2] > gap || low1[0] - high2[0] > gap
        || low2[0] - high1[0] > gap || low1[1] - high2[1] > gap || low2[1] - high1[1] > gap;
}

/* Whether the lines through p1 along d1 and p2 along d2 (dd1 = d1 . d1, dd2 = d2 . d2) are farther
 * apart than reach: then so are the segments. No division (|r . n|^2 against reach^2 |n|^2 for
 * n = d1 x d2). False for (near-)parallel lines, sin^2 of their angle below 1e-12: there n is
 * mostly rounding and the test would be noise (exactly parallel links were called apart at any
 * distance). Above it the distance is good to ~1e-9 relative, hence the factor on reach. */
static int gt_lines_apart(const double p1[3], const double d1[3], double dd1, const double p2[3], const double d2[3],
                          double dd2, double reach)
{
    const double n[3] = { d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0] };
    const double along = n[0] * (p1[0] - p2[0]) + n[1] * (p1[1] - p2[1]) + n[2] * (p1[2] - p2[2]);
    const double nn = gt_dot3(n, n);
    return nn > 1e-12 * dd1 * dd2 && along * along > (1.0 + 1e-8) * reach * reach * nn;
}

/* Whether the segment p2 + t d2 (t in [0, 1]) is farther than reach from the line through p1
 * along d1 (dd1 = d1 . d1): then from the segment p1-e1 too. Decides the (near-)parallel pairs
 * the lines' test cannot. Squared distances scaled by dd1, no division, no branch. */
static int gt_segment_line_apart(const double p1[3], const double d1[3], double dd1, const double p2[3],
                                 const double d2[3], double reach)
{
    const double r[3] = { p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2] };
    const double a[3] = { r[1] * d1[2] - r[2] * d1[1], r[2] * d1[0] - r[0] * d1[2], r[0] * d1[1] - r[1] * d1[0] };
    const double b[3] = { d2[1] * d1[2] - d2[2] * d1[1], d2[2] * d1[0] - d2[0] * d1[2], d2[0] * d1[1] - d2[1] * d1[0] };
    const double aa = gt_dot3(a, a), ab = gt_dot3(a, b), bb = gt_dot3(b, b), bound = reach * reach * dd1;
    const double at_end = aa + 2.0 * ab + bb, nearer_end = aa < at_end ? aa : at_end;
    const int inside = (ab < 0.0) & (ab + bb > 0.0); /* the nearest point is inside the segment */
    return (nearer_end > bound) & (!inside | (aa * bb - ab * ab > bound * bb));
}

/* Whether the point c is farther than reach from the line through p along d (dd = d . d): then
 * from the segment too. |w|^2 dd - (w . d)^2 against reach^2 dd, no division. */
static int gt_point_apart(const double c[3], const double p[3], const double d[3], double dd, double reach)
{
    const double w[3] = { c[0] - p[0], c[1] - p[1], c[2] - p[2] };
    const double wd = gt_dot3(w, d);
    return gt_dot3(w, w) * dd - wd * wd > reach * reach * dd;
}

/* The squared distance from the point c to the segment p-e. */
GT_NOINLINE static double gt_point_segment_distance_squared(const double c[3], const double p[3], const double e[3])
{
    double d[3], w[3], gap[3], dd, t;
    int k;
    for (k = 0; k < 3; ++k) {
        d[k] = e[k] - p[k];
        w[k] = c[k] - p[k];
    }
    dd = gt_dot3(d, d);
    t = dd > DBL_MIN ? gt_clamp01(gt_dot3(w, d) / dd) : 0.0;
    for (k = 0; k < 3; ++k) gap[k] = w[k] - t * d[k];
    return gt_dot3(gap, gap);
}

/* Whether a link of direction u (u . u = uu) whose component along a cone's unit axis is `along`
 * deflects from it by more than the angle whose cosine is min_cosine: along < min_cosine |u|,
 * compared in squares (no root). */
static int gt_outside_cone(double along, double uu, double min_cosine)
{
    const double bound = min_cosine * min_cosine * uu;
    if (min_cosine >= 0.0) return along < 0.0 || along * along < bound;
    return along < 0.0 && along * along > bound;
}

/* The limits of a solution (trig: the pose's, with the solution's beta), in gt_limit order.
 * Returns the first broken (GT_LIMIT_NONE when none) and its excess in *excess. With margins
 * NULL it stops there and compares squares (no root, no arc cosine until a limit is broken);
 * else it fills every margin (positive inside). */
static int gt_limits(const double trig[9], const double q[5], double margins[GT_LIMIT_COUNT], double *excess)
{
    double out[GT_JOINTS_SIZE];
    const double *platform = out + GT_JOINTS_PLATFORM_JOINTS, *base = out + GT_JOINTS_BASE_JOINTS;
    const double *rotation = out + GT_JOINTS_ROTATION;
    const double tcp[3] = { trig[GT_POSE_X], trig[GT_POSE_Y], trig[GT_POSE_Z] };
    double link[6][3], length_squared[6], low[6][3], high[6][3];
    int first = GT_LIMIT_NONE, i, j, item;
    *excess = 0.0;
    if (!(GT_HAS_LIMITS > 0.0) && margins == NULL) return GT_LIMIT_NONE;
    GT_UNROLLED for (i = 0; i < 5; ++i) {
        const double below = gt_actuator_lower[i] - q[i], above = q[i] - gt_actuator_upper[i];
        if (margins != NULL) margins[i] = -gt_max(below, above);
        if (first < 0 && (below > 0.0 || above > 0.0)) {
            first = GT_LIMIT_RANGE_Q1 + i;
            *excess = gt_max(below, above);
            if (margins == NULL) return first;
        }
    }
    gt_kernel_joints(trig, q, out);
    /* each link's vector u = Kp - Kb (the direction of its segment), u . u and its extents, shared below */
    GT_UNROLLED for (i = 0; i < 6; ++i) {
        GT_UNROLLED for (j = 0; j < 3; ++j) {
            const double p = platform[3 * i + j], b = base[3 * i + j];
            link[i][j] = p - b;
            low[i][j] = p < b ? p : b;
            high[i][j] = p < b ? b : p;
        }
        length_squared[i] = gt_dot3(link[i], link[i]);
    }
    GT_UNROLLED for (i = 0; i < 12; ++i) {
        const double *axis = gt_cone_axes + 3 * i, *u = link[i % 6], uu = length_squared[i % 6];
        double along;
        int broken;
        if (i < 6) {
            along = gt_dot3(u, axis);
        } else { /* the platform's axis turned with it, and the link seen from the platform joint: -u */
            const double *r = rotation;
            const double turned[3] = { r[0] * axis[0] + r[1] * axis[1] + r[2] * axis[2],
                                       r[3] * axis[0] + r[4] * axis[1] + r[5] * axis[2],
                                       r[6] * axis[0] + r[7] * axis[1] + r[8] * axis[2] };
            along = -gt_dot3(u, turned);
        }
        broken = gt_outside_cone(along, uu, gt_cone_min_cosine[i]);
        if (margins != NULL || (first < 0 && broken)) {
            const double cosine = uu > DBL_MIN ? along / sqrt(uu) : 1.0;
            const double angle = acos(cosine > 1.0 ? 1.0 : (cosine < -1.0 ? -1.0 : cosine));
            if (margins != NULL) margins[GT_LIMIT_CONE_A_BASE + i] = gt_cone_max_angle[i] - angle;
            if (first < 0 && broken) {
                first = GT_LIMIT_CONE_A_BASE + i;
                *excess = gt_max(0.0, angle - gt_cone_max_angle[i]);
                if (margins == NULL) return first;
            }
        }
    }
    item = GT_FIRST_COLLISION_LIMIT;
    GT_UNROLLED for (i = 0; i < 6; ++i) {
        GT_UNROLLED for (j = i + 1; j < 6; ++j, ++item) {
            const double reach = gt_link_radius[i] + gt_link_radius[j];
            double d2;
            int broken;
            /* an exempt pair is only measured; most pairs are told apart by their extents or lines */
            if (margins == NULL && (!(gt_pair_checked[item - GT_FIRST_COLLISION_LIMIT] > 0.0)
                                    || gt_extents_apart(low[i], high[i], low[j], high[j], reach)
                                    || gt_lines_apart(base + 3 * i, link[i], length_squared[i], base + 3 * j, link[j],
                                                      length_squared[j], reach)
                                    || gt_segment_line_apart(base + 3 * i, link[i], length_squared[i], base + 3 * j,
                                                             link[j], reach)))
                continue;
            d2 = gt_segment_distance_squared(base + 3 * i, platform + 3 * i, base + 3 * j, platform + 3 * j);
            broken = d2 < reach * reach && gt_pair_checked[item - GT_FIRST_COLLISION_LIMIT] > 0.0;
            if (margins != NULL) margins[item] = sqrt(d2) - reach;
            if (first < 0 && broken) {
                first = item;
                *excess = reach - sqrt(d2);
                if (margins == NULL) return first;
            }
        }
    }
    GT_UNROLLED for (i = 0; i < 6; ++i, ++item) {
        const double reach = gt_link_radius[i] + GT_PLATFORM_RADIUS;
        double d2;
        int broken;
        if (margins == NULL && gt_point_apart(tcp, base + 3 * i, link[i], length_squared[i], reach)) continue;
        d2 = gt_point_segment_distance_squared(tcp, base + 3 * i, platform + 3 * i);
        broken = d2 < reach * reach;
        if (margins != NULL) margins[item] = sqrt(d2) - reach;
        if (first < 0 && broken) {
            first = item;
            *excess = reach - sqrt(d2);
            if (margins == NULL) return first;
        }
    }
    if (!(GT_HAS_LIMITS > 0.0)) { /* measured, not enforced */
        *excess = 0.0;
        return GT_LIMIT_NONE;
    }
    return first;
}

/* The status of a solution that breaks `limit` (GT_LIMIT_NONE: GT_OK). */
static gt_status gt_limit_status(int limit)
{
    if (limit < 0) return GT_OK;
    return limit < GT_FIRST_COLLISION_LIMIT ? GT_JOINT_LIMIT : GT_COLLISION;
}

/* Mark a filled solution with the first limit it breaks; its status. */
static gt_status gt_mark_limits(const double pose_trig[9], double cb, double sb, gt_solution *solution)
{
    double trig[9];
    gt_trig_with_beta(pose_trig, cb, sb, trig);
    solution->limit = gt_limits(trig, solution->q, NULL, &solution->excess);
    return gt_limit_status(solution->limit);
}

/* ---------------------------------------------------------------- actuators */

static int gt_arm3_side(const gt_arm3_root *root) { return root->q3 > root->x_d ? 1 : 0; }

/* The actuator kernel at a polished root for cart signs (sign1, sign2). Out of line, and the
 * kernel's one call site: called from three places, gcc left the kernel itself out of line,
 * and tracking was 5-8% slower. */
GT_NOINLINE static void gt_actuators_at(const double pose_trig[9], const gt_arm3_root *root, double sign1, double sign2,
                            double out[GT_ACTUATORS_SIZE])
{
    double trig[9], signs[2];
    gt_trig_with_beta(pose_trig, root->cb, root->sb, trig);
    signs[0] = sign1;
    signs[1] = sign2;
    gt_kernel_actuators(trig, signs, &root->q3, out);
}

/* q1..q5 for a polished root and cart choices (mode) from the actuator kernel's outputs: q1 from
 * out1 (computed with the mode's sign1), q2 and q4 from out2 (with its sign2; each output depends
 * on its own sign alone, and q5 and the radicands on neither); 0 or the unreachable link. */
static int gt_solution_from(const double pose_trig[9], const gt_arm3_root *root, int mode, const double *out1,
                            const double *out2, gt_solution *solution, int *link)
{
    const double q[5] = { out1[GT_ACTUATORS_Q1], out2[GT_ACTUATORS_Q2], root->q3, out2[GT_ACTUATORS_Q4],
                          out2[GT_ACTUATORS_Q5] };
    if (out2[GT_ACTUATORS_RADICAND_A] < 0.0) {
        *link = GT_LINK_A;
        return 0;
    }
    if (out2[GT_ACTUATORS_RADICAND_B] < 0.0) {
        *link = GT_LINK_B;
        return 0;
    }
    /* every output within the input range (GT_MAX_LENGTH), so it can be passed back in: a cart
     * or a telescopic length beyond it is that link's failure (this is the finiteness check
     * too; within the range of the pose none can overflow) */
    {
        static const int index[4] = { 0, 1, 3, 4 }; /* q1, q2, q4, q5 */
        static const int links[4] = { GT_LINK_A, GT_LINK_B, GT_LINK_C, GT_LINK_F };
        int i;
        for (i = 0; i < 4; ++i) {
            if (!(fabs(q[index[i]]) <= GT_MAX_LENGTH)) {
                *link = links[i];
                return 0;
            }
        }
    }
    solution->beta = root->beta;
    solution->q[0] = q[0];
    solution->q[1] = q[1];
    solution->q[2] = q[2];
    solution->q[3] = q[3];
    solution->q[4] = q[4];
    solution->mode = mode;
    solution->limit = GT_LIMIT_NONE;
    solution->excess = 0.0;
    solution->trig[0] = pose_trig[GT_POSE_CA];
    solution->trig[1] = pose_trig[GT_POSE_SA];
    solution->trig[2] = pose_trig[GT_POSE_CG];
    solution->trig[3] = pose_trig[GT_POSE_SG];
    solution->trig[4] = root->cb;
    solution->trig[5] = root->sb; /* the angles they belong to: gt_keep_angles, once solved */
    return 1;
}

/* q1..q5 for a polished root and cart choices; 0 or the unreachable link. */
static int gt_fill_solution(const double pose_trig[9], const gt_arm3_root *root, int mode, gt_solution *solution,
                            int *link)
{
    double out[GT_ACTUATORS_SIZE];
    gt_actuators_at(pose_trig, root, (mode & 4) ? 1.0 : -1.0, (mode & 2) ? 1.0 : -1.0, out);
    return gt_solution_from(pose_trig, root, mode, out, out, solution, link);
}

/* All zero but for the limit: none. Field by field: a copy of a cleared constant made the IK 4%
 * slower (measured old against new in one process). */
static void gt_clear_solution(gt_solution *solution)
{
    solution->beta = 0.0;
    gt_zero(solution->q, 5);
    solution->mode = 0;
    solution->limit = GT_LIMIT_NONE;
    solution->excess = 0.0;
    gt_zero(solution->trig, 6);
    gt_zero(solution->trig_angles, 3);
}

/* Clears solutions[n..GT_MAX_SOLUTIONS - 1], those gt_ik_all did not fill: one memset for them
 * all (one call per solution cost a tenth of gt_ik_all). */
static void gt_clear_solutions_from(gt_solution solutions[GT_MAX_SOLUTIONS], int n)
{
    int i;
    if (n >= GT_MAX_SOLUTIONS) return;
    memset(&solutions[n], 0, (size_t)(GT_MAX_SOLUTIONS - n) * sizeof solutions[0]);
    for (i = n; i < GT_MAX_SOLUTIONS; ++i) solutions[i].limit = GT_LIMIT_NONE;
}

/* The pose's alpha and gamma and the solution's beta, as the angles of a solved solution's trig. */
static void gt_keep_angles(const double pose5[5], gt_solution *solution)
{
    solution->trig_angles[0] = pose5[3];
    solution->trig_angles[1] = pose5[4];
    solution->trig_angles[2] = solution->beta;
}

/* trig for a pose and a solution: the cosines and sines the IK kept when they are those of
 * this pose's alpha and gamma and of this beta (the same values exactly, and unit pairs: a
 * zeroed solution's are not), else computed. Saves three sines and cosines, a third of
 * gt_jacobians. */
static void gt_solution_trig(const double pose5[5], const gt_solution *solution, double trig[9])
{
    const double *kept = solution->trig;
    const double unit_a = kept[0] * kept[0] + kept[1] * kept[1], unit_g = kept[2] * kept[2] + kept[3] * kept[3];
    const double unit_b = kept[4] * kept[4] + kept[5] * kept[5];
    if (solution->trig_angles[0] == pose5[3] && solution->trig_angles[1] == pose5[4]
        && solution->trig_angles[2] == solution->beta && fabs(unit_a - 1.0) <= 1e-12 && fabs(unit_g - 1.0) <= 1e-12
        && fabs(unit_b - 1.0) <= 1e-12) {
        gt_put_trig(pose5, kept, trig);
    } else {
        gt_trig_pose(pose5, solution->beta, trig);
    }
}

static void gt_set_link(int *link, int value)
{
    if (link != NULL) *link = value;
}

/* ---------------------------------------------------------------- public API */

gt_status gt_beta_roots(const double pose5[5], double beta[GT_MAX_BETA_ROOTS], double q3[GT_MAX_BETA_ROOTS], int *count)
{
    double trig[9];
    gt_arm3_root roots[GT_MAX_BETA_ROOTS];
    int n, i;
    if (beta == NULL || q3 == NULL || count == NULL) return GT_INVALID_INPUT;
    *count = 0;
    gt_zero(beta, GT_MAX_BETA_ROOTS);
    gt_zero(q3, GT_MAX_BETA_ROOTS);
    if (!gt_valid_pose5(pose5)) return GT_INVALID_INPUT;
    gt_trig_pose(pose5, 0.0, trig);
    n = gt_arm3_roots(trig, roots);
    for (i = 0; i < n; ++i) {
        beta[i] = roots[i].beta;
        q3[i] = roots[i].q3;
    }
    *count = n;
    return n > 0 ? GT_OK : GT_UNREACHABLE;
}

gt_status gt_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count, int *link)
{
    double trig[9];
    gt_arm3_root roots[GT_MAX_BETA_ROOTS];
    int n_roots, i, k, cart1, cart2, n = 0, failed_link = GT_LINK_NONE;
    gt_set_link(link, GT_LINK_NONE);
    if (solutions == NULL || count == NULL) return GT_INVALID_INPUT;
    *count = 0;
    /* each filled solution is written whole; the rest are cleared once, at the end */
    if (!gt_valid_pose5(pose5)) {
        gt_clear_solutions_from(solutions, 0);
        return GT_INVALID_INPUT;
    }
    gt_trig_pose(pose5, 0.0, trig);
    n_roots = gt_arm3_roots(trig, roots);
    if (n_roots == 0) {
        gt_clear_solutions_from(solutions, 0);
        gt_set_link(link, GT_LINK_ARM3);
        return GT_UNREACHABLE;
    }
    for (i = 0; i < n_roots; ++i) {
        const int side = gt_arm3_side(&roots[i]);
        double out[2][GT_ACTUATORS_SIZE]; /* the kernel with both signs -1, and both +1: every mode's */
        const int first = n; /* this root's first solution (roots differ in beta by GT_ROOT_MERGE) */
        for (k = 0; k < 2; ++k) gt_actuators_at(trig, &roots[i], k ? 1.0 : -1.0, k ? 1.0 : -1.0, out[k]);
        for (cart1 = 0; cart1 < 2; ++cart1) {
            for (cart2 = 0; cart2 < 2; ++cart2) {
                const int mode = cart1 * 4 + cart2 * 2 + side;
                int bad_link = GT_LINK_NONE;
                if (gt_solution_from(trig, &roots[i], mode, out[cart1], out[cart2], &solutions[n], &bad_link)) {
                    /* a radicand of exactly zero gives one solution, not two */
                    int j, duplicate = 0;
                    for (j = first; j < n; ++j) {
                        if (solutions[j].beta == solutions[n].beta && solutions[j].q[0] == solutions[n].q[0]
                            && solutions[j].q[1] == solutions[n].q[1]) duplicate = 1;
                    }
                    if (duplicate) {
                        gt_clear_solution(&solutions[n]);
                    } else {
                        (void)gt_mark_limits(trig, roots[i].cb, roots[i].sb, &solutions[n]);
                        ++n;
                    }
                } else if (failed_link == GT_LINK_NONE) {
                    failed_link = bad_link;
                }
            }
        }
    }
    *count = n;
    gt_clear_solutions_from(solutions, n);
    if (n == 0) {
        gt_set_link(link, failed_link);
        return GT_UNREACHABLE;
    }
    for (i = 0; i < n; ++i) gt_keep_angles(pose5, &solutions[i]);
    /* GT_OK when a solution keeps every limit, else the first solution's verdict */
    for (i = 0; i < n; ++i) {
        if (solutions[i].limit < 0) return GT_OK;
    }
    return gt_limit_status(solutions[0].limit);
}

static gt_status gt_finish(const double trig[9], const gt_arm3_root *root, int mode, gt_solution *solution, int *link)
{
    int bad_link = GT_LINK_NONE;
    gt_status status;
    if (!gt_fill_solution(trig, root, mode, solution, &bad_link)) {
        gt_clear_solution(solution);
        gt_set_link(link, bad_link);
        return GT_UNREACHABLE;
    }
    status = gt_mark_limits(trig, root->cb, root->sb, solution);
    if (status != GT_OK) { /* refused as any failure is (zeroed), but saying which limit and by how much */
        const int limit = solution->limit;
        const double excess = solution->excess;
        gt_clear_solution(solution);
        solution->limit = limit;
        solution->excess = excess;
    }
    return status;
}

/* Branch selection among the polished roots: principal (smallest |beta| below pi/2) when
 * beta_previous is NaN, else the nearest to beta_previous. */
static gt_status gt_select(const double trig[9], int mode, double beta_previous, gt_solution *solution, int *link)
{
    gt_arm3_root roots[GT_MAX_BETA_ROOTS];
    int n_roots, i, best = -1;
    double best_distance = 0.0;
    const int tracking = !isnan(beta_previous);
    n_roots = gt_arm3_roots(trig, roots);
    if (n_roots == 0) {
        gt_set_link(link, GT_LINK_ARM3);
        return GT_UNREACHABLE;
    }
    for (i = 0; i < n_roots; ++i) {
        double distance;
        if (gt_arm3_side(&roots[i]) != (mode & 1)) continue;
        distance = tracking ? fabs(gt_wrap_angle(roots[i].beta - beta_previous)) : fabs(roots[i].beta);
        if (!tracking && distance >= 0.5 * GT_PI) continue;
        if (best < 0 || distance < best_distance) {
            best = i;
            best_distance = distance;
        }
    }
    if (best < 0) return GT_NO_SOLUTION_FOR_MODE;
    return gt_finish(trig, &roots[best], mode, solution, link);
}

/* The principal branch without the roots it cannot choose: |beta| < pi/2 is |W| < 1, the roots
 * of the deflated polynomial itself, polished nearest W = 0 first. The first on the requested
 * arm-3 side is the answer, unless a root within GT_PRINCIPAL_TIE of it in |W| polishes to a
 * smaller |beta| (so the choice is gt_select's). When there is none, the full search says why
 * (unreachable or no solution for the mode). */
static gt_status gt_principal(const double pose_trig[9], int mode, gt_solution *solution, int *link)
{
    double deflated[9], w[8], arm3[GT_ARM3_COEFFICIENTS_SIZE];
    gt_arm3_root best;
    int order[8], count, i, j, found = 0;
    double first_w = 0.0;
    count = gt_deflated_w_poly(pose_trig, deflated) ? gt_unit_interval_roots(deflated, 6, w) : 0;
    if (count > 0) gt_kernel_arm3_coefficients(pose_trig, arm3);
    for (i = 0; i < count; ++i) { /* by |w|, the ascending order kept among equals */
        for (j = i - 1; j >= 0 && fabs(w[order[j]]) > fabs(w[i]); --j) order[j + 1] = order[j];
        order[j + 1] = i;
    }
    for (i = 0; i < count; ++i) {
        gt_arm3_root root;
        const double w_i = w[order[i]];
        if (found && fabs(w_i) > first_w + GT_PRINCIPAL_TIE) break;
        if (!gt_polish_w_root(pose_trig, arm3, w_i, 0, &root) || gt_arm3_side(&root) != (mode & 1)
            || fabs(root.beta) >= 0.5 * GT_PI)
            continue;
        if (!found) first_w = fabs(w_i);
        if (!found || fabs(root.beta) < fabs(best.beta)) best = root;
        found = 1;
    }
    if (found) return gt_finish(pose_trig, &best, mode, solution, link);
    return gt_select(pose_trig, mode, NAN, solution, link);
}

gt_status gt_ik(const double pose5[5], int mode, gt_solution *solution, int *link)
{
    double trig[9];
    gt_status status;
    gt_set_link(link, GT_LINK_NONE);
    if (solution == NULL) return GT_INVALID_INPUT;
    gt_clear_solution(solution);
    if (!gt_valid_pose5(pose5) || mode < 0 || mode > 7) return GT_INVALID_INPUT;
    gt_trig_pose(pose5, 0.0, trig);
    status = gt_principal(trig, mode, solution, link);
    if (status == GT_OK) gt_keep_angles(pose5, solution);
    return status;
}

gt_status gt_ik_track(const double pose5[5], int mode, double beta_previous, gt_solution *solution, int *link)
{
    double trig[9], arm3[GT_ARM3_COEFFICIENTS_SIZE], k3[GT_ARM3_EQUATIONS_SIZE];
    gt_arm3_root root;
    gt_status status;
    const int side = (mode & 1) ? 1 : -1;
    gt_set_link(link, GT_LINK_NONE);
    if (solution == NULL) return GT_INVALID_INPUT;
    gt_clear_solution(solution);
    if (!gt_valid_pose5(pose5) || !isfinite(beta_previous) || mode < 0 || mode > 7) return GT_INVALID_INPUT;
    /* Newton starts from the angle itself, in (-pi, pi]: far from 0 (say 1e30) a few steps
     * would vanish in its rounding, and beta would no longer be the angle of the cosine and
     * sine the solution was computed with */
    beta_previous = gt_wrap_angle(beta_previous);
    gt_trig_pose(pose5, beta_previous, trig);
    root.beta = beta_previous;
    gt_kernel_arm3_coefficients(trig, arm3);
    gt_kernel_arm3_equations(arm3, &trig[GT_POSE_CB], k3);
    if (gt_q3_estimate(k3, side, &root.q3) && gt_polish_arm3(arm3, trig, k3, &root) && gt_arm3_side(&root) == (mode & 1)
        && fabs(gt_wrap_angle(root.beta - beta_previous)) <= GT_TRACK_MAX_JUMP) {
        status = gt_finish(trig, &root, mode, solution, link);
    } else {
        status = gt_select(trig, mode, beta_previous, solution, link);
    }
    if (status == GT_OK) gt_keep_angles(pose5, solution);
    return status;
}

gt_status gt_jacobians(const double pose5[5], const gt_solution *solution, double j5x5[25], double j5x6[30])
{
    /* the pivot of the constraint that fixes each actuator: q1 A, q2 B, q3 D, q4 C, q5 F */
    static const int pivots[5] = { GT_JACOBIANS_PIVOT_A, GT_JACOBIANS_PIVOT_B, GT_JACOBIANS_PIVOT_D,
                                   GT_JACOBIANS_PIVOT_C, GT_JACOBIANS_PIVOT_F };
    double trig[9], out[GT_JACOBIANS_SIZE];
    gt_status status = GT_OK;
    int i;
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q)) {
        status = GT_INVALID_INPUT;
    } else {
        gt_solution_trig(pose5, solution, trig);
        gt_kernel_jacobians(trig, solution->q, out);
        for (i = 0; i < 5; ++i) {
            if (fabs(out[pivots[i]]) <= 2.0 * GT_SINGULAR_PIVOT) status = GT_SINGULAR;
        }
        if (fabs(out[GT_JACOBIANS_ARM3_DETERMINANT]) <= GT_SINGULAR_DETERMINANT) status = GT_SINGULAR;
    }
    if (status != GT_OK) { /* zeroed only on failure: on success every entry is written below */
        if (j5x5 != NULL) gt_zero(j5x5, GT_JACOBIANS_J5X5_SIZE);
        if (j5x6 != NULL) gt_zero(j5x6, GT_JACOBIANS_J5X6_SIZE);
        return status;
    }
    /* Past these checks no entry can overflow: within the input range |Kp - Kb| < 400 m, so a
     * derivative of a constraint is below ~1e4, a 5x6 entry below 1e4 / 2e-6 and a 5x5 one
     * below ~1e30 (no check of the outputs needed; it would cost a fifth of this function) */
    for (i = 0; i < GT_JACOBIANS_J5X5_SIZE && j5x5 != NULL; ++i) j5x5[i] = out[GT_JACOBIANS_J5X5 + i];
    for (i = 0; i < GT_JACOBIANS_J5X6_SIZE && j5x6 != NULL; ++i) j5x6[i] = out[GT_JACOBIANS_J5X6 + i];
    return GT_OK;
}

gt_status gt_limit_margins(const double pose5[5], const gt_solution *solution, double margins[GT_LIMIT_COUNT],
                           int *limit)
{
    double trig[9], excess;
    int first;
    gt_set_link(limit, GT_LIMIT_NONE);
    if (margins == NULL) return GT_INVALID_INPUT;
    gt_zero(margins, GT_LIMIT_COUNT);
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q)) {
        return GT_INVALID_INPUT;
    }
    gt_solution_trig(pose5, solution, trig);
    first = gt_limits(trig, solution->q, margins, &excess);
    gt_set_link(limit, first);
    return gt_limit_status(first);
}

/* Copy n kernel outputs from out + offset into x (when x is not NULL). */
static void gt_copy_out(double *x, const double *out, int offset, int n)
{
    int i;
    for (i = 0; i < n && x != NULL; ++i) x[i] = out[offset + i];
}

gt_status gt_link_velocities(const double pose5[5], const gt_solution *solution, const double rates5[5],
                             double *beta_dot, double q_dot[5], double platform_joint_velocity[18],
                             double base_joint_velocity[18], double link_angular_velocity[18],
                             double link_length_rate[6])
{
    /* the pivots gt_jacobians checks: q1 A, q2 B, q3 D, q4 C, q5 F */
    static const int pivots[5] = { GT_LINK_VELOCITIES_PIVOT_A, GT_LINK_VELOCITIES_PIVOT_B, GT_LINK_VELOCITIES_PIVOT_D,
                                   GT_LINK_VELOCITIES_PIVOT_C, GT_LINK_VELOCITIES_PIVOT_F };
    double trig[9], out[GT_LINK_VELOCITIES_SIZE];
    int i;
    if (beta_dot != NULL) *beta_dot = 0.0;
    if (q_dot != NULL) gt_zero(q_dot, GT_LINK_VELOCITIES_Q_DOT_SIZE);
    if (platform_joint_velocity != NULL) gt_zero(platform_joint_velocity, GT_LINK_VELOCITIES_PLATFORM_JOINT_VELOCITY_SIZE);
    if (base_joint_velocity != NULL) gt_zero(base_joint_velocity, GT_LINK_VELOCITIES_BASE_JOINT_VELOCITY_SIZE);
    if (link_angular_velocity != NULL) gt_zero(link_angular_velocity, GT_LINK_VELOCITIES_LINK_ANGULAR_VELOCITY_SIZE);
    if (link_length_rate != NULL) gt_zero(link_length_rate, GT_LINK_VELOCITIES_LINK_LENGTH_RATE_SIZE);
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q) || !gt_valid_pose5(rates5)) {
        return GT_INVALID_INPUT;
    }
    gt_solution_trig(pose5, solution, trig);
    gt_kernel_link_velocities(trig, solution->q, rates5, out);
    for (i = 0; i < 5; ++i) {
        if (fabs(out[pivots[i]]) <= 2.0 * GT_SINGULAR_PIVOT) return GT_SINGULAR;
    }
    if (fabs(out[GT_LINK_VELOCITIES_ARM3_DETERMINANT]) <= GT_SINGULAR_DETERMINANT) return GT_SINGULAR;
    /* a link of (near) zero length has no direction: its angular velocity is undefined */
    for (i = 0; i < GT_LINK_VELOCITIES_LINK_LENGTH_SQUARED_SIZE; ++i) {
        if (!(out[GT_LINK_VELOCITIES_LINK_LENGTH_SQUARED + i] > GT_SINGULAR_PIVOT * GT_SINGULAR_PIVOT)) return GT_SINGULAR;
    }
    /* bounded past these checks within the input range (as gt_jacobians'); kept as the guarantee */
    if (!gt_all_finite(out, GT_LINK_VELOCITIES_SIZE)) return GT_SINGULAR;
    if (beta_dot != NULL) *beta_dot = out[GT_LINK_VELOCITIES_BETA_DOT];
    gt_copy_out(q_dot, out, GT_LINK_VELOCITIES_Q_DOT, GT_LINK_VELOCITIES_Q_DOT_SIZE);
    gt_copy_out(platform_joint_velocity, out, GT_LINK_VELOCITIES_PLATFORM_JOINT_VELOCITY,
                GT_LINK_VELOCITIES_PLATFORM_JOINT_VELOCITY_SIZE);
    gt_copy_out(base_joint_velocity, out, GT_LINK_VELOCITIES_BASE_JOINT_VELOCITY,
                GT_LINK_VELOCITIES_BASE_JOINT_VELOCITY_SIZE);
    gt_copy_out(link_angular_velocity, out, GT_LINK_VELOCITIES_LINK_ANGULAR_VELOCITY,
                GT_LINK_VELOCITIES_LINK_ANGULAR_VELOCITY_SIZE);
    gt_copy_out(link_length_rate, out, GT_LINK_VELOCITIES_LINK_LENGTH_RATE, GT_LINK_VELOCITIES_LINK_LENGTH_RATE_SIZE);
    return GT_OK;
}

gt_status gt_constraints(const double pose6[6], const double q[5], double phi[6], double dphi_dpose[36], double dphi_dq[30])
{
    double trig[9], out[GT_CONSTRAINTS_SIZE], out_q[GT_CONSTRAINTS_DQ_SIZE];
    double pose5[5];
    int i;
    if (phi != NULL) gt_zero(phi, GT_CONSTRAINTS_PHI_SIZE);
    if (dphi_dpose != NULL) gt_zero(dphi_dpose, GT_CONSTRAINTS_DPHI_DPOSE_SIZE);
    if (dphi_dq != NULL) gt_zero(dphi_dq, GT_CONSTRAINTS_DQ_DPHI_DQ_SIZE);
    if (!gt_valid_pose6(pose6) || !gt_valid_q(q)) return GT_INVALID_INPUT;
    pose5[0] = pose6[0];
    pose5[1] = pose6[1];
    pose5[2] = pose6[2];
    pose5[3] = pose6[3];
    pose5[4] = pose6[5];
    gt_trig_pose(pose5, pose6[4], trig);
    gt_kernel_constraints(trig, q, out);
    gt_kernel_constraints_dq(trig, q, out_q);
    /* bounded within the input range (|Kp - Kb| < 400 m); this is the guarantee */
    if (!gt_all_finite(out, GT_CONSTRAINTS_SIZE) || !gt_all_finite(out_q, GT_CONSTRAINTS_DQ_SIZE)) {
        return GT_INVALID_INPUT;
    }
    for (i = 0; i < GT_CONSTRAINTS_PHI_SIZE && phi != NULL; ++i) phi[i] = out[GT_CONSTRAINTS_PHI + i];
    for (i = 0; i < GT_CONSTRAINTS_DPHI_DPOSE_SIZE && dphi_dpose != NULL; ++i) {
        dphi_dpose[i] = out[GT_CONSTRAINTS_DPHI_DPOSE + i];
    }
    for (i = 0; i < GT_CONSTRAINTS_DQ_DPHI_DQ_SIZE && dphi_dq != NULL; ++i) dphi_dq[i] = out_q[GT_CONSTRAINTS_DQ_DPHI_DQ + i];
    return GT_OK;
}

/* Solve a x = b (6x6, row-major, overwritten) by Gaussian elimination with partial pivoting. */
static int gt_solve6(double a[36], double b[6], double x[6])
{
    int col, row, k;
    double scale = 0.0, inverse[6];
    double s1 = 0.0, s2 = 0.0, s3 = 0.0; /* four running maxima: one chain of 36 would be its latency */
    for (k = 0; k < 36; k += 4) {
        scale = gt_max(scale, fabs(a[k]));
        s1 = gt_max(s1, fabs(a[k + 1]));
        s2 = gt_max(s2, fabs(a[k + 2]));
        s3 = gt_max(s3, fabs(a[k + 3]));
    }
    scale = gt_max(gt_max(scale, s1), gt_max(s2, s3));
    for (col = 0; col < 6; ++col) {
        int pivot = col;
        for (row = col + 1; row < 6; ++row) {
            if (fabs(a[row * 6 + col]) > fabs(a[pivot * 6 + col])) pivot = row;
        }
        if (!(fabs(a[pivot * 6 + col]) > 1e-12 * scale)) return 0;
        if (pivot != col) {
            for (k = 0; k < 6; ++k) {
                const double swap = a[col * 6 + k];
                a[col * 6 + k] = a[pivot * 6 + k];
                a[pivot * 6 + k] = swap;
            }
            {
                const double swap = b[col];
                b[col] = b[pivot];
                b[pivot] = swap;
            }
        }
        inverse[col] = 1.0 / a[col * 6 + col]; /* one division per pivot, not one per row (FK -4%) */
        for (row = col + 1; row < 6; ++row) {
            const double factor = a[row * 6 + col] * inverse[col];
            for (k = col; k < 6; ++k) a[row * 6 + k] -= factor * a[col * 6 + k];
            b[row] -= factor * b[col];
        }
    }
    for (row = 5; row >= 0; --row) {
        double sum = b[row];
        for (k = row + 1; k < 6; ++k) sum -= a[row * 6 + k] * x[k];
        x[row] = sum * inverse[row];
    }
    return 1;
}

/* The inverse of the 3x3 m (row-major) by its adjugate, when well conditioned: |det| above a
 * hundredth of Hadamard's bound, the product of the rows' norms (compared in squares). */
static int gt_inverse3(const double m[9], double inverse[9])
{
    const double c0 = m[4] * m[8] - m[5] * m[7], c1 = m[5] * m[6] - m[3] * m[8], c2 = m[3] * m[7] - m[4] * m[6];
    const double det = m[0] * c0 + m[1] * c1 + m[2] * c2;
    const double n0 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2], n1 = m[3] * m[3] + m[4] * m[4] + m[5] * m[5];
    const double n2 = m[6] * m[6] + m[7] * m[7] + m[8] * m[8];
    double f;
    if (!(det * det > 1e-4 * n0 * n1 * n2)) return 0;
    f = 1.0 / det;
    inverse[0] = c0 * f;
    inverse[3] = c1 * f;
    inverse[6] = c2 * f;
    inverse[1] = (m[2] * m[7] - m[1] * m[8]) * f;
    inverse[4] = (m[0] * m[8] - m[2] * m[6]) * f;
    inverse[7] = (m[1] * m[6] - m[0] * m[7]) * f;
    inverse[2] = (m[1] * m[5] - m[2] * m[4]) * f;
    inverse[5] = (m[2] * m[3] - m[0] * m[5]) * f;
    inverse[8] = (m[0] * m[4] - m[1] * m[3]) * f;
    return 1;
}

/* The Newton step of FK: j x = b for the constraints' Jacobian (6x6, row-major, overwritten;
 * rows links A..F, columns X, Y, Z, alpha, beta, gamma), in 3x3 blocks. The rows of one link of
 * each arm (A, C, D) in X, Y, Z are a tripod's, well conditioned, and the angles follow from the
 * Schur complement of that block: in 6000 reachable poses |det| is above 0.09 and 0.22 of
 * Hadamard's bound, the condition numbers below 22 and 30. Two adjugates, two divisions and no
 * pivot search: a far shorter chain than elimination (warm FK 362 -> 253 ns on the bench's
 * poses). When either block is ill conditioned, gt_solve6. */
static int gt_newton_step6(double j[36], double b[6], double x[6])
{
    static const int top[3] = { 0, 2, 3 }, bottom[3] = { 1, 4, 5 };
    double p[9], q[9], r[9], s[9], p_inverse[9], s_inverse[9], t[9], u[3], b2[3];
    int i, k;
    for (i = 0; i < 3; ++i) {
        for (k = 0; k < 3; ++k) {
            p[3 * i + k] = j[6 * top[i] + k];
            q[3 * i + k] = j[6 * top[i] + 3 + k];
            r[3 * i + k] = j[6 * bottom[i] + k];
            s[3 * i + k] = j[6 * bottom[i] + 3 + k];
        }
    }
    if (gt_inverse3(p, p_inverse)) {
        const double *pi = p_inverse;
        for (i = 0; i < 3; ++i) { /* t = P^-1 Q, u = P^-1 b_top */
            for (k = 0; k < 3; ++k) t[3 * i + k] = pi[3 * i] * q[k] + pi[3 * i + 1] * q[3 + k] + pi[3 * i + 2] * q[6 + k];
            u[i] = pi[3 * i] * b[top[0]] + pi[3 * i + 1] * b[top[1]] + pi[3 * i + 2] * b[top[2]];
        }
        for (i = 0; i < 3; ++i) { /* the Schur complement S - R t, and its right side */
            for (k = 0; k < 3; ++k) s[3 * i + k] -= r[3 * i] * t[k] + r[3 * i + 1] * t[3 + k] + r[3 * i + 2] * t[6 + k];
            b2[i] = b[bottom[i]] - (r[3 * i] * u[0] + r[3 * i + 1] * u[1] + r[3 * i + 2] * u[2]);
        }
        if (gt_inverse3(s, s_inverse)) {
            const double *si = s_inverse;
            for (i = 0; i < 3; ++i) x[3 + i] = si[3 * i] * b2[0] + si[3 * i + 1] * b2[1] + si[3 * i + 2] * b2[2];
            for (i = 0; i < 3; ++i) x[i] = u[i] - (t[3 * i] * x[3] + t[3 * i + 1] * x[4] + t[3 * i + 2] * x[5]);
            return 1;
        }
    }
    return gt_solve6(j, b, x);
}

/* FK's answer x after `steps` Newton steps: OK, or NOT_CONVERGED for a pose beyond GT_MAX_LENGTH
 * (outside the model's range). */
static gt_status gt_fk_answer(const double x[6], int steps, double pose6[6], int *iterations)
{
    int i;
    if (!gt_in_range(x, 3, GT_MAX_LENGTH)) {
        if (iterations != NULL) *iterations = GT_FK_MAX_ITERATIONS;
        return GT_NOT_CONVERGED;
    }
    for (i = 0; i < 6; ++i) pose6[i] = (i >= 3) ? gt_wrap_angle(x[i]) : x[i];
    if (iterations != NULL) *iterations = steps;
    return GT_OK;
}

/* Newton on the six constraints. It takes the fewest steps the tolerance allows: once the
 * residual falls by GT_FK_FINAL_RATE or more per step, Newton's quadratic rate predicts the next
 * residual (residual * rate^2), and when that is far below the tolerance the step just taken is
 * the last, without evaluating the constraints there (the convergence-rate test of SUNDIALS'
 * Newton solvers). Angle steps below 1e-2 turn the cosines and sines (gt_rotate_pair) instead
 * of computing them again. */
gt_status gt_fk(const double q[5], const double guess6[6], double pose6[6], int *iterations)
{
    double x[6], trig[9], out[GT_CONSTRAINTS_SIZE], step[6], previous_residual = 0.0;
    double *const phi = out + GT_CONSTRAINTS_PHI, *const jacobian = out + GT_CONSTRAINTS_DPHI_DPOSE;
    int it, i, fresh = 1;
    if (iterations != NULL) *iterations = 0;
    if (pose6 == NULL) return GT_INVALID_INPUT;
    gt_zero(pose6, 6);
    if (!gt_valid_q(q) || (guess6 != NULL && !gt_valid_pose6(guess6))) return GT_INVALID_INPUT;
    if (guess6 != NULL) {
        for (i = 0; i < 6; ++i) x[i] = guess6[i];
    } else {
        /* the home pose, with its principal right-hand beta */
        gt_solution home;
        const gt_status solved = gt_ik(gt_home_pose5, 0, &home, NULL);
        if (solved != GT_OK && solved != GT_JOINT_LIMIT && solved != GT_COLLISION) return GT_NOT_CONVERGED;
        x[0] = gt_home_pose5[0];
        x[1] = gt_home_pose5[1];
        x[2] = gt_home_pose5[2];
        x[3] = gt_home_pose5[3];
        x[4] = home.beta;
        x[5] = gt_home_pose5[4];
    }
    for (it = 0; it <= GT_FK_MAX_ITERATIONS; ++it) {
        double residual, largest, largest_angle = 0.0, shrink = 1.0;
        if (fresh) {
            const double pose5[5] = { x[0], x[1], x[2], x[3], x[5] };
            gt_trig_pose(pose5, x[4], trig);
        }
        gt_kernel_constraints(trig, q, out);
        residual = gt_max6_abs(phi);
        if (residual <= GT_FK_RESIDUAL_TOLERANCE) return gt_fk_answer(x, it, pose6, iterations);
        if (it == GT_FK_MAX_ITERATIONS) break;
        for (i = 0; i < 6; ++i) phi[i] = -phi[i];
        if (!gt_newton_step6(jacobian, phi, step)) {
            if (iterations != NULL) *iterations = it;
            return GT_SINGULAR;
        }
        /* a long step is cut back: far from the solution Newton overshoots */
        largest = gt_max6_abs(step);
        if (largest > GT_FK_MAX_STEP) shrink = GT_FK_MAX_STEP / largest;
        for (i = 0; i < 6; ++i) x[i] += shrink * step[i];
        if (!gt_all_finite(x, 6)) break;
        if (it > 0 && shrink == 1.0 && residual <= GT_FK_FINAL_RATE * previous_residual) {
            const double rate = residual / previous_residual;
            if (residual * rate * rate <= 1e-3 * GT_FK_RESIDUAL_TOLERANCE) return gt_fk_answer(x, it + 1, pose6, iterations);
        }
        previous_residual = residual;
        for (i = 3; i < 6; ++i) largest_angle = gt_max(largest_angle, fabs(shrink * step[i]));
        fresh = !(largest_angle < 1e-2);
        trig[GT_POSE_X] = x[0];
        trig[GT_POSE_Y] = x[1];
        trig[GT_POSE_Z] = x[2];
        if (!fresh) {
            gt_rotate_pair(&trig[GT_POSE_CA], &trig[GT_POSE_SA], shrink * step[3]);
            gt_rotate_pair(&trig[GT_POSE_CB], &trig[GT_POSE_SB], shrink * step[4]);
            gt_rotate_pair(&trig[GT_POSE_CG], &trig[GT_POSE_SG], shrink * step[5]);
        }
    }
    if (iterations != NULL) *iterations = GT_FK_MAX_ITERATIONS;
    return GT_NOT_CONVERGED;
}

const char *gt_geometry_hash(void) { return GT_GEOMETRY_HASH; }

const char *gt_status_name(gt_status status)
{
    const int count = (int)(sizeof gt_status_names / sizeof gt_status_names[0]);
    return ((int)status >= 0 && (int)status < count) ? gt_status_names[status] : "unknown";
}

const char *gt_link_name(int link)
{
    const int count = (int)(sizeof gt_link_labels / sizeof gt_link_labels[0]);
    return (link >= 0 && link < count) ? gt_link_labels[link] : "";
}

const char *gt_limit_name(int limit)
{
    const int count = (int)(sizeof gt_limit_labels / sizeof gt_limit_labels[0]);
    return (limit >= 0 && limit < count) ? gt_limit_labels[limit] : "";
}
