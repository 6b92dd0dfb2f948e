"""The pose's cosines and sines (C's gt_cos_sin, the Python twin's solver._cos_sin): msun's
polynomials on |x| <= pi/4 within 1 ulp of the exact values, the C library's beyond. C and Python
are held to each other bit for bit by test_fk_step's FK comparison."""
import math

import mpmath
import numpy as np

from gantrytau.kinematics.python_twin import _cos_sin

QUARTER_TURN = 0.25 * math.pi


def _ulps(value, exact):
    return float(abs(mpmath.mpf(value) - exact) / math.ulp(float(exact)))


def test_within_one_ulp_of_the_exact_values_on_the_quarter_turn():
    rng = np.random.default_rng(20261215)
    xs = np.concatenate([rng.uniform(-QUARTER_TURN, QUARTER_TURN, 12000),
                         rng.uniform(-1.0, 1.0, 4000) * 10.0 ** rng.uniform(-9, 0, 4000),  # small angles
                         QUARTER_TURN * (1.0 - rng.uniform(0, 1e-6, 2000)) * rng.choice([-1.0, 1.0], 2000)])
    worst_cos = worst_sin = 0.0
    with mpmath.workprec(120):
        for x in xs.tolist():
            c, s = _cos_sin(x)
            worst_cos = max(worst_cos, _ulps(c, mpmath.cos(x)))
            worst_sin = max(worst_sin, _ulps(s, mpmath.sin(x)))
    assert worst_cos < 1.0 and worst_sin < 1.0, (worst_cos, worst_sin)


def test_correctly_rounded_at_small_angles():
    """Below 2^-25 the polynomials round as the exact values do: the shortcut cos = 1 starts only
    where x^2 / 2 is below half an ulp of 1 - 2^-53 (2^-27, msun's; at 2^-26 it was 1 ulp off)."""
    rng = np.random.default_rng(5)
    xs = np.concatenate([rng.uniform(2.0 ** -28, 2.0 ** -25, 3000), [math.nextafter(2.0 ** -26, 0.0), 2.0 ** -27]])
    with mpmath.workprec(120):
        for x in (xs * rng.choice([-1.0, 1.0], len(xs))).tolist():
            c, s = _cos_sin(x)
            assert _ulps(c, mpmath.cos(x)) <= 0.5 and _ulps(s, mpmath.sin(x)) <= 0.5, x


def test_the_ends_of_the_range_and_beyond():
    assert _cos_sin(0.0) == (1.0, 0.0)
    assert math.copysign(1.0, _cos_sin(-0.0)[1]) == -1.0          # sin(-0) = -0, as the C library's
    assert _cos_sin(1e-9) == (1.0, 1e-9)
    for x in (math.nextafter(QUARTER_TURN, 1.0), 1.0, -2.5, 3.0, 1e6):
        assert _cos_sin(x) == (math.cos(x), math.sin(x))
    assert all(math.isnan(v) for v in _cos_sin(math.nan))
    c, s = _cos_sin(QUARTER_TURN)                                   # the last point of the polynomials
    assert abs(c - math.cos(QUARTER_TURN)) <= math.ulp(c) and abs(s - math.sin(QUARTER_TURN)) <= math.ulp(s)
