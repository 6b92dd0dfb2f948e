/*
 * Arm 3: the beta roots of a pose with their q3, the W polynomial's roots polished by Newton on
 * the length equations of links D and E.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h and
 * the root finder (gantrytau_roots.inc).
 */

/* (cos, sin) of an angle + delta from those of the angle, in place. Newton steps near a root are
 * tiny, and a Taylor series is then exact to rounding and far cheaper than cos and sin: below
 * 1e-4 the first omitted terms are delta^4 / 24 < 5e-18 and delta^5 / 120 < 1e-22, below 1e-2
 * (to delta^7) delta^8 / 40320 < 3e-21. The series multiply by their coefficients' reciprocals:
 * gcc keeps a division by 6.0 a division (far slower than a product), and these lie on Newton's
 * dependency chain, which tracking waits on. */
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
 * kernels see the TCP's part along track 3 and q3 only as s' = q3 + o3 - TCP.d3 (q3 - X on the
 * ideal machine; arm3_coefficients, docs/model.md#q3-elimination), so the polish runs on s': far
 * from the workspace nothing of size X^2 cancels there. */
typedef struct {
    double phi_d, phi_e, dphi_d_dbeta, dphi_e_dbeta, dphi_d_dq3, dphi_e_dq3;
} gt_arm3_residual;

/* The residuals at s' = q3 + o3 - TCP.d3 from the arm-3 kernel's values at s' = 0 (k), in closed
 * form. */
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
 * sine in trig; k the arm-3 kernel there) and root->q3, given as s' = q3 + o3 - TCP.d3
 * (gt_q3_estimate's) and left as the cart-3 reading q3. Returns 1 when the result satisfies
 * both to GT_LENGTH_TOLERANCE with q3 within GT_MAX_LENGTH; trig then holds the result's cosine
 * and sine.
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
    {
        /* s' = q3 + o3 - TCP.d3 back to the cart's reading, and x_D with it: the shift is the q3
         * at s' = 0, TCP.d3 - o3, which the kernels of a machine with tilted tracks or encoder
         * offsets give (issue 27); on the ideal machine it is X */
#ifdef GT_ARM3_COEFFICIENTS_Q3_AT_S0
        const double shift = arm3[GT_ARM3_COEFFICIENTS_Q3_AT_S0];
#else
        const double shift = trig[GT_POSE_X];
#endif
        root->q3 += shift;
        root->x_d = k[GT_ARM3_EQUATIONS_X_D] + shift;
    }
    root->beta = gt_wrap_angle(root->beta);
    root->cb = trig[GT_POSE_CB];
    root->sb = trig[GT_POSE_SB];
    /* a cart beyond GT_MAX_LENGTH is outside the model's range: no root */
    return shrink * fabs(r.phi_d) <= 2.0 * GT_LINK_LENGTH_D * GT_LENGTH_TOLERANCE
        && shrink * fabs(r.phi_e) <= 2.0 * GT_LINK_LENGTH_E * GT_LENGTH_TOLERANCE && fabs(root->q3) <= GT_MAX_LENGTH;
}

/* q3 for a beta estimate, as s' = q3 + o3 - TCP.d3, from the arm-3 kernel there (k): eq. 2.41
 * (Phi_D = Phi_E, linear in q3), or where its denominator vanishes the D solution (eq. 2.49)
 * with the smaller E residual. side < 0: right-hand, > 0: left-hand, 0: either. */
static int gt_q3_estimate(const double k[GT_ARM3_EQUATIONS_SIZE], int side, double *q3)
{
    const double x_d = k[GT_ARM3_EQUATIONS_X_D], x_e = k[GT_ARM3_EQUATIONS_X_E];
    double radicand, candidates[2], residual[2];
    int i;
    if (side == 0 && fabs(2.0 * (x_d - x_e)) > 1e-9) {
        *q3 = (k[GT_ARM3_EQUATIONS_PHI_D] - k[GT_ARM3_EQUATIONS_PHI_E]) / (2.0 * (x_d - x_e));
        return 1;
    }
    radicand = x_d * x_d - k[GT_ARM3_EQUATIONS_PHI_D]; /* Phi_D(s' = 0) = x_D^2 + U - L^2 */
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
 * coefficient vanishing, docs/model.md#erratum-10) is an ordinary root V near 0. */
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
        const double inverse = 1.0 / scale; /* one division and nine products: not nine divisions */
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
