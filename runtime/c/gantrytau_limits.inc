/*
 * The machine's limits at a solution: the actuators' ranges, the joints' cones, the links'
 * collisions with each other and with the platform's hub; cheap pre-tests first, the exact
 * distances where they cannot decide.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h.
 */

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

/* The links at a solution, from the joints kernel's output: the joints, the platform's rotation,
 * and each link's vector u = Kp - Kb (the direction of its segment), u . u and its extents. */
typedef struct {
    const double *platform, *base, *rotation;
    double link[6][3], length_squared[6], low[6][3], high[6][3];
} gt_links;

static void gt_links_from(const double out[GT_JOINTS_SIZE], gt_links *links)
{
    int i, j;
    links->platform = out + GT_JOINTS_PLATFORM_JOINTS;
    links->base = out + GT_JOINTS_BASE_JOINTS;
    links->rotation = out + GT_JOINTS_ROTATION;
    GT_UNROLLED for (i = 0; i < 6; ++i) {
        GT_UNROLLED for (j = 0; j < 3; ++j) {
            const double p = links->platform[3 * i + j], b = links->base[3 * i + j];
            links->link[i][j] = p - b;
            links->low[i][j] = p < b ? p : b;
            links->high[i][j] = p < b ? b : p;
        }
        links->length_squared[i] = gt_dot3(links->link[i], links->link[i]);
    }
}

/* Each group of checks below takes the first limit broken so far (GT_LIMIT_NONE: none) and
 * returns it, or the first it finds broken, with its excess in *excess; with margins NULL it
 * returns at the first broken, else it fills its margins. */

/* The actuators' ranges. */
static int gt_range_limits(const double q[5], double *margins, int first, double *excess)
{
    int i;
    GT_UNROLLED for (i = 0; i < 5; ++i) {
        const double below = gt_actuator_lower[i] - q[i], above = q[i] - gt_actuator_upper[i];
        if (margins != NULL) margins[i] = -gt_max(below, above);
        if (first < 0 && (below > 0.0 || above > 0.0)) {
            first = GT_LIMIT_RANGE_Q1 + i;
            *excess = gt_max(below, above);
            if (margins == NULL) return first;
        }
    }
    return first;
}

/* The joints' cones: each link's deflection from its base joint's axis and from its platform
 * joint's. */
static int gt_cone_limits(const gt_links *links, double *margins, int first, double *excess)
{
    int i;
    GT_UNROLLED for (i = 0; i < 12; ++i) {
        const double *axis = gt_cone_axes + 3 * i, *u = links->link[i % 6], uu = links->length_squared[i % 6];
        double along;
        int broken;
        if (i < 6) {
            along = gt_dot3(u, axis);
        } else { /* the platform's axis turned with it, and the link seen from the platform joint: -u */
            const double *r = links->rotation;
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
    return first;
}

/* The links' pairs: the distance of their segments against the sum of their radii. */
static int gt_pair_limits(const gt_links *links, double *margins, int first, double *excess)
{
    const double *platform = links->platform, *base = links->base, *length_squared = links->length_squared;
    const double (*link)[3] = links->link, (*low)[3] = links->low, (*high)[3] = links->high;
    int i, j, item = GT_LIMIT_COLLISION_A_B;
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
    return first;
}

/* Each link against the platform's hub, a sphere about the TCP. */
static int gt_hub_limits(const double tcp[3], const gt_links *links, double *margins, int first, double *excess)
{
    int i, item = GT_LIMIT_COLLISION_A_PLATFORM;
    GT_UNROLLED for (i = 0; i < 6; ++i, ++item) {
        const double reach = gt_link_radius[i] + GT_PLATFORM_RADIUS;
        double d2;
        int broken;
        if (margins == NULL
            && gt_point_apart(tcp, links->base + 3 * i, links->link[i], links->length_squared[i], reach))
            continue;
        d2 = gt_point_segment_distance_squared(tcp, links->base + 3 * i, links->platform + 3 * i);
        broken = d2 < reach * reach;
        if (margins != NULL) margins[item] = sqrt(d2) - reach;
        if (first < 0 && broken) {
            first = item;
            *excess = reach - sqrt(d2);
            if (margins == NULL) return first;
        }
    }
    return first;
}

/* The limits of a solution (trig: the pose's, with the solution's beta), in gt_limit order.
 * Returns the first broken (GT_LIMIT_NONE when none) and its excess in *excess. With margins
 * NULL it stops there and compares squares (no root, no arc cosine until a limit is broken);
 * else it fills every margin (positive inside). */
static int gt_limits(const double trig[9], const double q[5], double margins[GT_LIMIT_COUNT], double *excess)
{
    double out[GT_JOINTS_SIZE];
    const double tcp[3] = { trig[GT_POSE_X], trig[GT_POSE_Y], trig[GT_POSE_Z] };
    gt_links links;
    int first;
    *excess = 0.0;
    if (!(GT_HAS_LIMITS > 0.0) && margins == NULL) return GT_LIMIT_NONE;
    first = gt_range_limits(q, margins, GT_LIMIT_NONE, excess);
    if (first >= 0 && margins == NULL) return first;
    gt_kernel_joints(trig, q, out);
    gt_links_from(out, &links);
    first = gt_cone_limits(&links, margins, first, excess);
    if (first >= 0 && margins == NULL) return first;
    first = gt_pair_limits(&links, margins, first, excess);
    if (first >= 0 && margins == NULL) return first;
    first = gt_hub_limits(tcp, &links, margins, first, excess);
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
