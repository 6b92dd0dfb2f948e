/*
 * The FK, gt_fk: Newton on the six constraints, its step solved in 3x3 blocks.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h, the
 * turn of a cosine and sine (gantrytau_arm3.inc) and gt_ik for its start at the home pose.
 */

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
        inverse[col] = 1.0 / a[col * 6 + col]; /* one (slow) division per pivot, not one per row */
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
 * pivot search: a far shorter dependency chain than elimination, whose pivots and divisions
 * follow one another. When either block is ill conditioned, gt_solve6. */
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
