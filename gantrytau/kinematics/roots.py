"""Real roots of a polynomial on [-1, 1]: the product's one root finder, as C's
gt_unit_interval_roots (runtime/c/gantrytau.c: gt_isolate_roots, gt_bracketed_root and their
helpers), operation for operation.

Bernstein subdivision isolates the roots (Descartes' rule of signs on each piece's
coefficients, de Casteljau halving), bracketed Halley refines each; a root where rounding hides
the sign changes (a double root, a tight cluster, a root on a split point) is reported where p
vanishes within rounding. Roots beyond the unit interval are those of the reversed polynomial in
1/x: the W polynomial's users take both halves (kinematics/arm3.py).
"""
import math

from gantrytau.core.abi import SETTING

ROOT_MAX_ITERATIONS = SETTING["ROOT_MAX_ITERATIONS"]
ROOT_CLUSTER = SETTING["ROOT_CLUSTER"]
ROOT_TOUCH = SETTING["ROOT_TOUCH"]
SUBDIVISION_STACK = SETTING["SUBDIVISION_STACK"]
SUBDIVISION_MAX_STEPS = SETTING["SUBDIVISION_MAX_STEPS"]
EPSILON = 2.220446049250313e-16
DOUBLE_MIN = 2.2250738585072014e-308


def _poly_eval(p, degree, x):
    """p at x by Horner, as C's gt_poly_eval (Halley's steps take _poly_eval2)."""
    v = p[degree]
    for k in range(degree - 1, -1, -1):
        v = v * x + p[k]
    return v


def _poly_eval2(p, degree, x):
    """(p, p', p''/2) at x: C's gt_poly_eval2, three Horner chains side by side."""
    v, d, h = p[degree], 0.0, 0.0
    for k in range(degree - 1, -1, -1):
        h = h * x + d
        d = d * x + v
        v = v * x + p[k]
    return v, d, h


def _bracketed_root(p, degree, a, b, fa, fb, x_start):
    """The one root of p on [a, b] by Halley's method kept in the bracket, as C's gt_bracketed_root."""
    x = x_start if a < x_start < b else a - fa * (b - a) / (fb - fa)
    if not (a < x < b):
        x = 0.5 * (a + b)
    for _ in range(ROOT_MAX_ITERATIONS):
        f, df, h = _poly_eval2(p, degree, x)
        if f == 0.0:
            return x
        if (f < 0.0) == (fa < 0.0):
            a, fa = x, f
        else:
            b = x
        denominator = df * df - f * h
        if denominator != 0.0:
            step = f * df / denominator
            nxt = x - step
            if abs(step) <= 1e-7:
                return a if nxt < a else (b if nxt > b else nxt)
            if not (a < nxt < b):
                nxt = 0.5 * (a + b)
        else:
            nxt = 0.5 * (a + b)
        if b - a <= 4.0 * EPSILON * (abs(nxt) + DOUBLE_MIN):
            return nxt
        x = nxt
    return x


_BINOMIAL = [[math.comb(n, k) for k in range(n + 1)] for n in range(9)]


def _sign_changes(b):
    changes, last = 0, 0.0
    for v in b:
        if v == 0.0:
            continue
        if last != 0.0 and (v < 0.0) != (last < 0.0):
            changes += 1
        last = v
    return changes


def _control_polygon_zero(x0, x1, b, degree):
    for k in range(degree):
        u, v = b[k], b[k + 1]
        if u != 0.0 and v != 0.0 and (u < 0.0) != (v < 0.0):
            return x0 + (x1 - x0) / degree * (k + u / (u - v))
    return 0.5 * (x0 + x1)


def unit_interval_roots(p, degree=8):
    """Real roots of p (ascending) on [-1, 1], sorted: the Bernstein subdivision of the C."""
    while degree > 0 and p[degree] == 0.0:
        degree -= 1
    if degree <= 0:
        return []
    bound = sum(abs(c) for c in p[:degree + 1])
    t = [0.0] * (degree + 1)
    scale = 1.0
    for k in range(degree + 1):  # the Taylor shift by -1 as sums, then 2^k / C(n, k), as the C
        total, sign = 0.0, 1.0
        for j in range(k, degree + 1):
            total += sign * _BINOMIAL[j][k] * p[j]
            sign = -sign
        t[k] = total * (scale / _BINOMIAL[degree][k])
        scale *= 2.0
    b0 = []
    for i in range(degree + 1):
        total = 0.0
        for j in range(i + 1):
            total += _BINOMIAL[i][j] * t[j]
        b0.append(total)
    stack = [(-1.0, 1.0, b0)]
    roots = []
    touch_tolerance = ROOT_TOUCH * bound
    for _ in range(SUBDIVISION_MAX_STEPS):
        if not stack:
            break
        x0, x1, b = stack.pop()
        changes = _sign_changes(b)
        touch, touch_x = False, 0.0
        if changes == 1:
            fa, fb = _poly_eval(p, degree, x0), _poly_eval(p, degree, x1)
            if (fa < 0.0) != (fb < 0.0) and fa != 0.0 and fb != 0.0:
                if len(roots) < 8:
                    roots.append(_bracketed_root(p, degree, x0, x1, fa, fb, _control_polygon_zero(x0, x1, b, degree)))
            else:
                touch, touch_x = True, (x0 if abs(fa) <= abs(fb) else x1)
        elif changes == 0:
            smallest = 0
            for k in range(1, degree + 1):
                if abs(b[k]) < abs(b[smallest]):
                    smallest = k
            touch = abs(b[smallest]) <= touch_tolerance
            touch_x = x0 + (x1 - x0) * smallest / degree
        elif x1 - x0 < ROOT_CLUSTER or len(stack) + 2 > SUBDIVISION_STACK:
            touch, touch_x = True, 0.5 * (x0 + x1)
        if touch:
            f = _poly_eval(p, degree, touch_x)
            if abs(f) <= touch_tolerance and len(roots) < 8:
                roots.append(touch_x)
            continue
        if changes < 2:
            continue
        work = list(b)
        left, right = [0.0] * (degree + 1), [0.0] * (degree + 1)
        left[0], right[degree] = work[0], work[degree]
        for i in range(1, degree + 1):
            for k in range(degree - i + 1):
                work[k] = 0.5 * (work[k] + work[k + 1])
            left[i] = work[0]
            right[degree - i] = work[degree - i]
        mid = 0.5 * (x0 + x1)
        stack.append((mid, x1, right))
        stack.append((x0, mid, left))
    roots.sort()
    unique = []
    for r in roots:
        if not unique or r - unique[-1] > 1e-12:
            unique.append(r)
    return unique
