/*
 * Real roots on [-1, 1] of a polynomial (the deflated W polynomial of arm 3, and its reverse):
 * Bernstein subdivision isolates them, bracketed Halley refines them.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h.
 */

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
 * per step, and it takes fewer steps: about 12 evaluations per gt_ik_all where Newton needs
 * about 20. */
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
 * piece's width over the degree is computed beside the crossing's division, not after it, so
 * the two do not wait on each other. */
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

/* The Bernstein coefficients of p (degree >= 1) on [-1, 1]: the first piece. */
static void gt_first_piece(const double p[9], int degree, gt_bernstein_piece *piece)
{
    static const double binomial[9][9] = {
        { 1 }, { 1, 1 }, { 1, 2, 1 }, { 1, 3, 3, 1 }, { 1, 4, 6, 4, 1 }, { 1, 5, 10, 10, 5, 1 },
        { 1, 6, 15, 20, 15, 6, 1 }, { 1, 7, 21, 35, 35, 21, 7, 1 }, { 1, 8, 28, 56, 70, 56, 28, 8, 1 }
    };
    double t[9], scale = 1.0;
    int i, j, k;
    /* p(2 s - 1) in powers of s in [0, 1]: the Taylor shift by -1, t_k = sum_j (-1)^(j - k)
     * C(j, k) p_j, as sums side by side (in place, one subtraction after another, it would be a
     * chain through memory, each step waiting for the last); then 2^k / C(n, k) for the Bernstein
     * coefficients b_i = sum_j C(i, j) t_j below */
    for (k = 0; k <= degree; ++k) {
        double sum = 0.0, sign = 1.0;
        for (j = k; j <= degree; ++j) {
            sum += sign * binomial[j][k] * p[j];
            sign = -sign;
        }
        t[k] = sum * (scale / binomial[degree][k]);
        scale *= 2.0;
    }
    piece->x0 = -1.0;
    piece->x1 = 1.0;
    for (i = 0; i <= degree; ++i) {
        double sum = 0.0;
        for (j = 0; j <= i; ++j) sum += binomial[i][j] * t[j];
        piece->b[i] = sum;
    }
}

/* A piece whose coefficients change sign once: its root's bracket as an item (when fewer than 8
 * are kept), or 1 with *touch_x where the root sits on an end of it, within rounding. */
static int gt_bracket_item(const double p[9], int degree, const gt_bernstein_piece *piece, gt_root_item items[8],
                           int *n_roots, double *touch_x)
{
    const double fa = gt_poly_eval(p, degree, piece->x0), fb = gt_poly_eval(p, degree, piece->x1);
    if ((fa < 0.0) != (fb < 0.0) && fa != 0.0 && fb != 0.0) {
        if (*n_roots < 8) {
            gt_root_item *item = &items[(*n_roots)++];
            item->x0 = piece->x0;
            item->x1 = piece->x1;
            item->fa = fa;
            item->fb = fb;
            item->start = gt_control_polygon_zero(piece, degree);
            item->x = 0.0;
            item->exact = 0;
        }
        return 0;
    }
    *touch_x = fabs(fa) <= fabs(fb) ? piece->x0 : piece->x1;
    return 1;
}

/* A piece whose coefficients keep their sign has no root, unless rounding hides one where a
 * coefficient is about zero: 1 with *touch_x there. */
static int gt_hidden_touch(const gt_bernstein_piece *piece, int degree, double bound, double *touch_x)
{
    int k, smallest = 0;
    for (k = 1; k <= degree; ++k) {
        if (fabs(piece->b[k]) < fabs(piece->b[smallest])) smallest = k;
    }
    *touch_x = piece->x0 + (piece->x1 - piece->x0) * (double)smallest / (double)degree;
    return fabs(piece->b[smallest]) <= GT_ROOT_TOUCH * bound;
}

/* x as an exact root's item when p vanishes there within rounding (and fewer than 8 are kept). */
static void gt_touch_item(const double p[9], int degree, double x, double bound, gt_root_item items[8], int *n_roots)
{
    const double f = gt_poly_eval(p, degree, x);
    if (fabs(f) <= GT_ROOT_TOUCH * bound && *n_roots < 8) {
        gt_root_item *item = &items[(*n_roots)++];
        item->x0 = item->x1 = item->x = x;
        item->fa = item->fb = item->start = 0.0;
        item->exact = 1;
    }
}

/* The halves of a piece at its midpoint, by de Casteljau. */
static void gt_split_piece(const gt_bernstein_piece *piece, int degree, gt_bernstein_piece *left,
                           gt_bernstein_piece *right)
{
    double work[9];
    const double mid = 0.5 * (piece->x0 + piece->x1);
    int i, k;
    for (k = 0; k <= degree; ++k) work[k] = piece->b[k];
    left->b[0] = work[0];
    right->b[degree] = work[degree];
    for (i = 1; i <= degree; ++i) {
        for (k = 0; k <= degree - i; ++k) work[k] = 0.5 * (work[k] + work[k + 1]);
        left->b[i] = work[0];
        right->b[degree - i] = work[degree - i];
    }
    left->x0 = piece->x0;
    left->x1 = mid;
    right->x0 = mid;
    right->x1 = piece->x1;
}

/* The subdivision: the items of p's roots on [-1, 1] (at most 8), none refined yet, and the
 * degree left when p's vanishing leading coefficients are dropped (*effective_degree). */
static int gt_isolate_roots(const double p[9], int degree, gt_root_item items[8], int *effective_degree)
{
    gt_bernstein_piece stack[GT_SUBDIVISION_STACK];
    double bound = 0.0;
    int n_stack, n_roots = 0, steps, k;

    while (degree > 0 && p[degree] == 0.0) --degree;
    *effective_degree = degree;
    if (degree <= 0) return 0;
    for (k = 0; k <= degree; ++k) bound += fabs(p[k]);
    gt_first_piece(p, degree, &stack[0]);
    n_stack = 1;
    for (steps = 0; steps < GT_SUBDIVISION_MAX_STEPS && n_stack > 0; ++steps) {
        const gt_bernstein_piece piece = stack[--n_stack];
        const int changes = gt_sign_changes(piece.b, degree);
        double touch_x = 0.0;
        int touch = 0;
        if (changes == 1) {
            touch = gt_bracket_item(p, degree, &piece, items, &n_roots, &touch_x);
        } else if (changes == 0) {
            touch = gt_hidden_touch(&piece, degree, bound, &touch_x);
        } else if (piece.x1 - piece.x0 < GT_ROOT_CLUSTER || n_stack + 2 > GT_SUBDIVISION_STACK) {
            touch = 1; /* a double root or a tight cluster, or no room to split */
            touch_x = 0.5 * (piece.x0 + piece.x1);
        }
        if (touch) {
            gt_touch_item(p, degree, touch_x, bound, items, &n_roots);
        } else if (changes >= 2) {
            /* the right half pushed first, so the left one is taken next */
            gt_split_piece(&piece, degree, &stack[n_stack + 1], &stack[n_stack]);
            n_stack += 2;
        }
    }
    return n_roots;
}

/* Real roots on [-1, 1] of p (ascending, degree <= 8): every item refined; sorted, each once.
 * The items are refined after the subdivision, one after the other, not as each is found:
 * their Halley chains are independent and then overlap in the processor. Refining the nearest
 * first and the others only when needed would save work but serialise the chains again. */
static int gt_unit_interval_roots(const double p[9], int degree, double roots[8])
{
    gt_root_item items[8];
    int n, i;
    n = gt_isolate_roots(p, degree, items, &degree);
    for (i = 0; i < n; ++i) roots[i] = gt_item_root(p, degree, &items[i]);
    return gt_sorted_unique(roots, n);
}
