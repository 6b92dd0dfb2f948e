"""The real-root finder and the beta roots: nothing missing, nothing spurious (IKFast's
round-trip count), on the kinematic polynomials and on hard ones made for the purpose."""
import math

import numpy as np
import pytest
import sympy as sp

from gantrytau.derive import w_polynomial
from gantrytau.derive.kernel_expressions import TRIG_POSE
from gantrytau.kinematics import python_twin as solver


def _poly_from_roots(real_roots, complex_pairs=(), scale=1.0):
    """Ascending coefficients of scale * prod (x - r) * prod ((x - a)^2 + b^2)."""
    poly = np.poly1d([scale])
    for r in real_roots:
        poly *= np.poly1d([1.0, -r])
    for a, b in complex_pairs:
        poly *= np.poly1d([1.0, -2 * a, a * a + b * b])
    return list(poly.coeffs[::-1])


@pytest.mark.parametrize("real_roots,pairs", [
    ([-0.9, -0.2, 0.4, 0.95], [(0.1, 0.5)]),
    ([-1.0, 1.0], [(0.0, 1.0), (0.5, 0.3)]),          # roots on the interval's ends
    ([0.3, 0.3 + 1e-4], [(0.0, 2.0), (-0.4, 0.1)]),   # a tight pair
    ([-0.5, 0.1, 0.2, 0.3, 0.4, 0.5], []),            # six real roots
    ([0.25], [(0.25, 1e-4), (-0.7, 0.05)]),           # a complex pair hugging a real root
    ([], [(0.0, 0.5), (0.6, 0.2), (-0.6, 1e-3)]),     # no real root at all
    ([2.0, -3.0, 0.7], [(0.0, 1.0)]),                 # roots outside [-1, 1] are not reported
])
def test_unit_interval_roots_on_known_polynomials(real_roots, pairs):
    p = _poly_from_roots(real_roots, pairs)
    found = solver.unit_interval_roots(p + [0.0] * (9 - len(p)), len(p) - 1)
    expected = sorted(r for r in real_roots if -1.0 <= r <= 1.0)
    assert len(found) == len(expected), (found, expected)
    for f, e in zip(found, expected):
        assert f == pytest.approx(e, abs=1e-12)  # 1.6e-13 at worst, the tight pair's
    assert found == sorted(found)


def test_cluster_is_found_without_strays():
    """Roots 1e-7 apart are within rounding of each other's value: both must be found, and any
    extra candidate must lie in the cluster (the D, E polish merges them)."""
    p = _poly_from_roots([0.3, 0.3 + 1e-7, -0.5], [(0.0, 2.0)])
    found = solver.unit_interval_roots(p + [0.0] * (9 - len(p)), len(p) - 1)
    assert any(abs(f - 0.3) < 1e-6 for f in found) and any(abs(f + 0.5) < 1e-12 for f in found)
    assert all(abs(f - 0.3) < 1e-6 or abs(f + 0.5) < 1e-12 for f in found)


def test_double_root_is_found_once():
    p = _poly_from_roots([0.3, 0.3, -0.6], [(0.0, 1.0)])
    found = solver.unit_interval_roots(p + [0.0] * (9 - len(p)), len(p) - 1)
    assert any(abs(f - 0.3) < 1e-6 for f in found) and any(abs(f + 0.6) < 1e-9 for f in found)


def test_degree_drop():
    p = _poly_from_roots([0.5, -0.25]) + [0.0] * 4  # leading coefficients exactly zero
    assert solver.unit_interval_roots(p + [0.0] * (9 - len(p)), 6) == pytest.approx([-0.25, 0.5], abs=1e-15)


def test_beta_roots_match_numpy_roots(geometry, c_kinematics):
    """Over a box wider than the workspace, the polished roots are exactly the real roots of
    the W polynomial that numpy.roots (companion eigenvalues) finds, none missing or spurious.
    Poses where numpy cannot tell real from complex (|imag| between 1e-9 and 1e-4) are
    left out."""
    coefficients = sp.lambdify(TRIG_POSE, w_polynomial.w_poly_coefficients(geometry), "numpy")
    rng = np.random.default_rng(99)
    compared = missing = spurious = 0
    for _ in range(2000):
        pose = (rng.uniform(-0.5, 2.5), rng.uniform(-0.2, 1.6), rng.uniform(0.0, 2.0),
                rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6))
        x, y, z, a, g = pose
        c = np.array(coefficients(x, y, z, math.cos(a), math.sin(a), math.cos(g), math.sin(g)), dtype=float)
        roots = np.roots(c[::-1] / np.max(np.abs(c)))
        if any(1e-9 < abs(r.imag) < 1e-4 * (1 + abs(r)) for r in roots):
            continue
        expected = sorted(2 * math.atan(r.real) for r in roots if abs(r.imag) <= 1e-9)
        status, found = c_kinematics.beta_roots(pose)
        found = [b for b, _ in found]
        compared += 1
        missing += sum(1 for e in expected if not any(abs(math.remainder(e - f, 2 * math.pi)) < 1e-6 for f in found))
        spurious += sum(1 for f in found if not any(abs(math.remainder(e - f, 2 * math.pi)) < 1e-6 for e in expected))
    assert compared > 1500
    assert (missing, spurious) == (0, 0)


@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("shift", [-60.0, 45.0, 90.0])
def test_the_beta_roots_move_with_x_alone(c_kinematics, py_kinematics, random_poses, backend, shift):
    """On the default (ideal) machine, whose tracks run along X, X moves the platform and every
    cart alike: the roots keep their beta, and q3 moves by the shift; so does tracking's solution.
    The polish sees X only through s' = q3 + o3 - TCP.d3, here q3 - X, so far from the workspace
    (where Phi(q3 = 0) ~ X^2 would cancel) it is as accurate as near it. The tilted machine's
    shift is along d3 (tests/test_tilted_shift.py)."""
    kinematics = c_kinematics if backend == "c" else py_kinematics
    worst_beta = worst_q3 = 0.0
    for pose in random_poses[:300 if backend == "c" else 60]:
        moved = (pose[0] + shift, *pose[1:])
        status, roots = kinematics.beta_roots(pose)
        moved_status, moved_roots = kinematics.beta_roots(moved)
        assert (moved_status, len(moved_roots)) == (status, len(roots)), (pose, shift)
        pairs = list(zip(roots, moved_roots))
        near = kinematics.ik(pose, near_beta=roots[0][0] + 1e-3).solutions if roots else []
        moved_near = kinematics.ik(moved, near_beta=roots[0][0] + 1e-3).solutions if roots else []
        assert len(near) == len(moved_near)
        pairs += [((a.beta, a.q[2]), (b.beta, b.q[2])) for a, b in zip(near, moved_near)]
        for (beta, q3), (moved_beta, moved_q3) in pairs:
            worst_beta = max(worst_beta, abs(moved_beta - beta))
            worst_q3 = max(worst_q3, abs(moved_q3 - shift - q3))
    assert worst_beta <= 1e-13 and worst_q3 <= 1e-13, (worst_beta, worst_q3)
