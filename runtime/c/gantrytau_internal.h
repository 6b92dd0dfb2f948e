/*
 * What every part of gantrytau.c shares: the headers, the macros, the small helpers every
 * solver calls (input checks, angle wrapping, the cosines and sines a kernel takes) and the
 * polished arm-3 root. Static, for gantrytau.c alone (see there): not a public header.
 */
#ifndef GANTRYTAU_INTERNAL_H
#define GANTRYTAU_INTERNAL_H

#include "gantrytau.h"
#include "gantrytau_kernels.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

#define GT_PI 3.14159265358979323846

/* The larger of a and b, b ignored where it is NaN (as fmax; a, an accumulator or a checked value,
 * never is): one maxsd instruction. gcc calls the C library's fmax instead (no instruction has its
 * rule for a NaN a), a function call where FK makes about a hundred of them per solve. */
static double gt_max(double a, double b) { return b > a ? b : a; }

/* Before each loop of the limit checks (ranges, links, cones, pairs, hub): unrolled, the
 * compiler folds the machine's tables (ranges, radii, exempt pairs, cone axes and cosines) into
 * each check as constants, so the verdict is a straight run of comparisons with no loads of the
 * tables and no loop control. A compiler without the pragma runs the same loops rolled, to the
 * same results. */
#if defined(__clang__)
#define GT_UNROLLED _Pragma("clang loop unroll(full)")
#elif defined(__GNUC__) && __GNUC__ >= 8
#define GT_UNROLLED _Pragma("GCC unroll 16")
#else
#define GT_UNROLLED
#endif

/* The exact distances the limit checks fall back on, kept out of line: a pre-test decides almost
 * every pair in the workspace, so they are rarely run, and inlined into each unrolled check they
 * would multiply the code that the common path has to keep in the instruction cache. */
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
 * inline: the three angles' polynomials are independent and run side by side, where the C
 * library's six calls would run one after another (on tracking's path, once per pose). Their
 * error is below 1 ulp (0.76 at most over millions of points; 4% of results 1 ulp from
 * glibc's). Elsewhere, and for NaN, the C library's. solver._cos_sin is the same, operation for operation.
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

/* A polished root: beta with its cosine and sine, q3, and x_d, the cart-3 reading at which link
 * D is square to its track, (Dp - b_D).d3 - o3 (x of Dp - Db without q3 on the ideal machine);
 * q3 above it is the left-hand arm-3 solution. */
typedef struct {
    double beta, cb, sb, q3, x_d;
} gt_arm3_root;

#endif
