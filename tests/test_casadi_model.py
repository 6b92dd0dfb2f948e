"""Checks of the CasADi derivation against the seed's facts, finite differences and the seed's
formulas evaluated directly in numpy (nothing here uses the SymPy derivation)."""
import numpy as np
import pytest

from gantrytau.derive.casadi_model import casadi_functions
from gantrytau.model.geometry import LINK_NAMES, load_geometry

HOME = np.array([0.6542, 0.7964, 1.0886, 0.0, 0.0])
RIGHT_HAND = np.array([-1.0, -1.0, -1.0])
GEOMETRY = load_geometry()


@pytest.fixture(scope="module")
def f():
    return casadi_functions(GEOMETRY)


def vec(dm):
    return np.array(dm, dtype=float).ravel()


def pose6(p5, beta):
    return np.array([p5[0], p5[1], p5[2], p5[3], beta, p5[4]])


def near_home_poses(n, seed):
    rng = np.random.default_rng(seed)
    return [HOME + rng.uniform(-1, 1, 5) * [0.15, 0.15, 0.1, 0.25, 0.25] for _ in range(n)]


# --- the seed's formulas evaluated directly (numpy, complex-capable) -----------------------

def rotation(ca, sa, cb, sb, cg, sg):
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    rz = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    return rx @ rz @ ry


def offsets(name):
    link = GEOMETRY.link(name)
    return (np.array([float(v) for v in link.platform_offset]),
            np.array([float(v) for v in link.base_offset]), link)


def n_direct(p5, w):
    """N(W) = (1+W^2)^4 4 (xE-xD)^2 [(xD - q3)^2 + U - L_D^2], q3 from eq. 2.41."""
    x, y, z, a, g = p5
    rot = rotation(np.cos(a), np.sin(a), (1 - w**2) / (1 + w**2), 2 * w / (1 + w**2), np.cos(g), np.sin(g))
    terms = {}
    for name in "DE":
        p, b, link = offsets(name)
        kp = rot @ p + np.array([x, y, z])
        terms[name] = (kp[0] - b[0], (kp[1] - b[1]) ** 2 + (kp[2] - b[2]) ** 2, float(link.length))
    (xd, u, ld), (xe, v, le) = terms["D"], terms["E"]
    q3 = (ld**2 - le**2 - xd**2 + xe**2 - u + v) / (2 * (xe - xd))
    return (1 + w**2) ** 4 * 4 * (xe - xd) ** 2 * ((xd - q3) ** 2 + u - ld**2)


def phi_direct(p6, q):
    x, y, z, a, b, g = p6
    rot = rotation(np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g))
    out = []
    for name in LINK_NAMES:
        p, base, link = offsets(name)
        kb = base + np.array([q[link.cart - 1], 0, 0])
        length = {"C": q[3], "F": q[4]}.get(name, float(link.length or 0))
        out.append(np.sum((rot @ p + np.array([x, y, z]) - kb) ** 2) - length**2)
    return np.array(out)


# --- solving for beta (tests only) ----------------------------------------------------------

def real_betas(f, p5):
    c = vec(f["w_poly_coefficients"](p5))
    roots = np.roots(c[::-1])
    real = roots[np.abs(roots.imag) < 1e-6 * (1 + np.abs(roots))].real
    polished = []
    for w in real:  # Newton on the polynomial removes numpy.roots' error
        for _ in range(5):
            w -= np.polyval(c[::-1], w) / np.polyval(np.polyder(c[::-1]), w)
        polished.append(2 * np.arctan(w))
    return np.sort(np.array(polished))


def beta_on_branch(f, p5, signs, near):
    """The real root nearest `near` whose arm-3 branch matches signs[2] (Phi_D = Phi_E = 0)."""
    candidates = []
    for beta in real_betas(f, p5):
        q = vec(f["actuators"](p5, beta, signs))
        if np.max(np.abs(vec(f["phi"](pose6(p5, beta), q)))) < 1e-9:
            candidates.append(beta)
    return min(candidates, key=lambda b: abs(b - near))


# --- the seed's home pose --------------------------------------------------------------------

def test_home_pose_has_four_real_roots_and_the_seed_solution(f):
    betas = real_betas(f, HOME)
    assert len(betas) == 4
    beta = beta_on_branch(f, HOME, RIGHT_HAND, near=0.6)
    assert beta == pytest.approx(0.62850, abs=1e-4)
    q = vec(f["actuators"](HOME, beta, RIGHT_HAND))
    assert q[2] == pytest.approx(-0.0004, abs=1e-4)
    assert q[3] == pytest.approx(1.09, abs=1e-9)
    assert q[4] == pytest.approx(1.25, abs=1e-9)
    assert np.max(np.abs(vec(f["phi"](pose6(HOME, beta), q)))) < 1e-12


def test_home_pose_roots_are_symmetric_with_one_branch_each(f):
    # alpha = gamma = 0: the machine is mirror-symmetric in beta, so roots come in +- pairs,
    # and each real root satisfies D and E on exactly one arm-3 branch.
    betas = real_betas(f, HOME)
    np.testing.assert_allclose(betas, -betas[::-1], atol=1e-12)
    for beta in betas:
        closes = []
        for sol3 in (-1.0, 1.0):
            q = vec(f["actuators"](HOME, beta, [-1.0, -1.0, sol3]))
            closes.append(np.max(np.abs(vec(f["phi"](pose6(HOME, beta), q)))) < 1e-12)
        assert sum(closes) == 1


# --- W polynomial ------------------------------------------------------------------------------

def test_coefficients_match_direct_formula_at_real_w(f):
    rng = np.random.default_rng(0)
    for p5 in near_home_poses(6, seed=1):
        c = vec(f["w_poly_coefficients"](p5))
        assert c.shape == (9,)
        scale = np.max(np.abs(c))
        for w in rng.uniform(-3, 3, 5):
            assert np.polyval(c[::-1], w) == pytest.approx(n_direct(p5, w), abs=1e-13 * scale * (1 + abs(w)) ** 8)


def test_coefficients_match_fourier_interpolation_to_1e_14(f):
    # Sampling N on a circle of complex W and taking the FFT recovers the coefficients with
    # error ~ 1e-15 (well-conditioned), independently of CasADi's AD; indices 9..15 must vanish.
    m = 16
    points = np.exp(1j * (2 * np.pi * np.arange(m) / m + np.pi / m))  # avoids W = +-i
    simulation_2 = np.array([1.2, 0.8, 1.0, 0.2, 0.6])  # the seed's Simulation 2 pose
    rng = np.random.default_rng(2)
    wide = [np.array([0.65, 0.8, 1.0, 0, 0]) + rng.uniform(-1, 1, 5) * [0.6, 0.3, 0.3, 0.6, 0.6] for _ in range(10)]
    for p5 in [HOME, simulation_2] + wide:
        samples = np.array([n_direct(p5, w) for w in points])
        ck = np.fft.fft(samples) / m / np.exp(1j * np.pi / m) ** np.arange(m)
        c = vec(f["w_poly_coefficients"](p5))
        scale = np.max(np.abs(c))
        np.testing.assert_allclose(ck[:9].real, c, rtol=0, atol=1e-14 * scale)
        assert np.max(np.abs(ck[9:])) < 1e-13 * scale
        assert np.max(np.abs(ck.imag)) < 1e-13 * scale


def test_w_polynomial_always_has_the_spurious_factor_one_plus_w_squared(f):
    # The quartic terms of eq. 2.42 cancel, so clearing (1+W^2)^4 over-multiplies: W = +-i is
    # always a root (and a double one when alpha = gamma = 0). Real roots are at most six.
    for p5 in near_home_poses(5, seed=3):
        c = vec(f["w_poly_coefficients"](p5))
        assert abs(np.polyval(c[::-1], 1j)) < 1e-13 * np.max(np.abs(c))
    c = vec(f["w_poly_coefficients"](HOME))
    deflated, remainder = np.polydiv(c[::-1], [1, 0, 1])
    assert np.max(np.abs(remainder)) < 1e-14
    assert abs(np.polyval(deflated, 1j)) < 1e-13


# --- constraints and their derivatives ------------------------------------------------------------

def random_pose_and_q(rng):
    p6 = np.array([0.65, 0.8, 1.1, 0.0, 0.6, 0.0]) + rng.uniform(-0.3, 0.3, 6)
    q = np.array([-0.15, -0.35, 0.0, 1.09, 1.25]) + rng.uniform(-0.2, 0.2, 5)
    return p6, q


def central_difference(fun, x, h):
    cols = []
    for j in range(len(x)):
        e = np.zeros(len(x))
        e[j] = h
        cols.append((fun(x + e) - fun(x - e)) / (2 * h))
    return np.column_stack(cols)


def test_phi_matches_direct_formula(f):
    rng = np.random.default_rng(4)
    for _ in range(5):
        p6, q = random_pose_and_q(rng)
        np.testing.assert_allclose(vec(f["phi"](p6, q)), phi_direct(p6, q), rtol=0, atol=1e-14)


def test_phi_jacobians_match_finite_differences(f):
    rng = np.random.default_rng(5)
    for _ in range(5):
        p6, q = random_pose_and_q(rng)
        dpose = np.array(f["dphi_dpose"](p6, q))
        dq = np.array(f["dphi_dq"](p6, q))
        assert dpose.shape == (6, 6) and dq.shape == (6, 5)
        np.testing.assert_allclose(dpose, central_difference(lambda x: vec(f["phi"](x, q)), p6, 1e-6), atol=1e-8)
        np.testing.assert_allclose(dq, central_difference(lambda x: vec(f["phi"](p6, x)), q, 1e-6), atol=1e-8)


# --- inverse Jacobians ----------------------------------------------------------------------------

def test_jacobian_5x6_matches_finite_differences_of_actuators(f):
    rng = np.random.default_rng(6)
    for p5 in near_home_poses(5, seed=7):
        beta = 0.63 + rng.uniform(-0.2, 0.2)
        for signs in (RIGHT_HAND, np.array([1.0, -1.0, 1.0])):
            jac = np.array(f["jacobian_5x6"](p5, beta, signs))
            assert jac.shape == (5, 6)

            def q_of(x):
                return vec(f["actuators"](x[[0, 1, 2, 3, 5]], x[4], signs))

            np.testing.assert_allclose(jac, central_difference(q_of, pose6(p5, beta), 1e-6), atol=1e-8)


def test_jacobian_5x5_matches_finite_differences_with_beta_resolved(f):
    for p5 in [HOME] + near_home_poses(4, seed=8):
        beta = beta_on_branch(f, p5, RIGHT_HAND, near=0.63)
        jac = np.array(f["jacobian_5x5"](p5, beta, RIGHT_HAND))
        assert jac.shape == (5, 5)

        def q_of(x):
            return vec(f["actuators"](x, beta_on_branch(f, x, RIGHT_HAND, near=beta), RIGHT_HAND))

        np.testing.assert_allclose(jac, central_difference(q_of, p5, 1e-6), atol=1e-7)
        # beta's dependence on the pose matters: the 5x5 is not the 5x6 with beta dropped.
        jac6 = np.array(f["jacobian_5x6"](p5, beta, RIGHT_HAND))
        assert np.max(np.abs(jac - jac6[:, [0, 1, 2, 3, 5]])) > 1e-2


def test_jacobian_5x5_keeps_every_constraint_satisfied(f):
    # Along q(p5), Phi(pose6(p5, beta(p5)), q(p5)) = 0, so its total derivative vanishes:
    # dPhi/dpose6 [I; dbeta/dp5] + dPhi/dq J5 = 0, with dbeta/dp5 from row 3 of the 5x5 and 5x6.
    for p5 in near_home_poses(3, seed=9):
        beta = beta_on_branch(f, p5, RIGHT_HAND, near=0.63)
        q = vec(f["actuators"](p5, beta, RIGHT_HAND))
        j5 = np.array(f["jacobian_5x5"](p5, beta, RIGHT_HAND))
        j6 = np.array(f["jacobian_5x6"](p5, beta, RIGHT_HAND))
        dbeta = (j5[2] - j6[2, [0, 1, 2, 3, 5]]) / j6[2, 4]
        dpose6_dp5 = np.insert(np.eye(5), 4, dbeta, axis=0)
        total = np.array(f["dphi_dpose"](pose6(p5, beta), q)) @ dpose6_dp5 + np.array(f["dphi_dq"](pose6(p5, beta), q)) @ j5
        assert np.max(np.abs(total)) < 1e-12
