"""Inverse kinematics against the seed, an independent model, FK, finite differences."""
import math

import numpy as np
import pytest
import sympy as sp

from gantrytau.derive import symbolic_model as model
from gantrytau.derive import w_polynomial
from gantrytau.derive.kernel_expressions import TRIG_POSE

from conftest import HOME


def test_home_pose_matches_seed(c_kinematics):
    result = c_kinematics.ik(HOME, "000")
    assert result.status == "ok"
    solution = result.solutions[0]
    assert solution.beta == pytest.approx(0.62850, abs=5e-6)
    assert solution.q[2] == pytest.approx(-0.0004, abs=5e-5)
    assert solution.q[3] == pytest.approx(1.09, abs=1e-12)
    assert solution.q[4] == pytest.approx(1.25, abs=1e-12)


def test_home_pose_has_four_real_roots(c_kinematics):
    status, roots = c_kinematics.beta_roots(HOME)
    assert status == "ok"
    assert len(roots) == 4


@pytest.mark.parametrize("backend", ["c", "python"])
def test_every_root_satisfies_links_d_and_e(backend, random_poses, reference, c_kinematics, py_kinematics):
    kinematics = c_kinematics if backend == "c" else py_kinematics
    worst = 0.0
    for pose in random_poses:
        status, roots = kinematics.beta_roots(pose)
        assert status == "ok"
        for beta, q3 in roots:
            errors = reference.length_errors((*pose[:4], beta, pose[4]), (0.0, 0.0, q3, 1.0, 1.0))
            worst = max(worst, abs(errors["D"]), abs(errors["E"]))
    assert worst <= 1e-12


def test_solutions_satisfy_all_six_links(random_poses, reference, c_kinematics):
    worst = 0.0
    for pose in random_poses[:300]:
        for s in c_kinematics.ik(pose, all_solutions=True).solutions:
            errors = reference.length_errors((*pose[:4], s.beta, pose[4]), s.q)
            worst = max(worst, max(abs(e) for e in errors.values()))
    assert worst <= 1e-12


def test_c_equals_python(random_poses, c_kinematics, py_kinematics):
    worst = 0.0
    for pose in random_poses:
        a = c_kinematics.ik(pose, all_solutions=True)
        b = py_kinematics.ik(pose, all_solutions=True)
        assert a.status == b.status
        assert [s.mode for s in a.solutions] == [s.mode for s in b.solutions]
        for sa, sb in zip(a.solutions, b.solutions):
            worst = max(worst, abs(sa.beta - sb.beta), max(abs(x - y) for x, y in zip(sa.q, sb.q)))
        ja, jb = c_kinematics.jacobian(pose), py_kinematics.jacobian(pose)
        worst = max(worst, float(np.max(np.abs(np.array(ja.j5x5) - np.array(jb.j5x5)))))
    assert worst <= 1e-12


def _sympy_reference_ik(geometry):
    """IK written straight from the SymPy model: lambdified W coefficients, numpy roots, and the
    seed's explicit square-root formulas (eq. 2.41, 2.47-2.51)."""
    coefficients = sp.lambdify(TRIG_POSE, w_polynomial.w_poly_coefficients(geometry), "numpy")
    joints = {n: sp.lambdify(model.POSE6, model.platform_joint(geometry, n), "numpy") for n in "ABCDEF"}
    base = {n: np.array([float(v) for v in geometry.link(n).base_offset]) for n in "ABCDEF"}
    lengths = {n: float(geometry.link(n).length) for n in "ABDE"}

    def cart(n, p6, sign):
        p = np.ravel(joints[n](*p6)) - base[n]
        return p[0] + sign * math.sqrt(lengths[n] ** 2 - p[1] ** 2 - p[2] ** 2)

    def roots(pose):
        x, y, z, a, g = pose
        c = coefficients(x, y, z, math.cos(a), math.sin(a), math.cos(g), math.sin(g))
        return [2 * math.atan(r.real) for r in np.roots(np.array(c, dtype=float)[::-1]) if abs(r.imag) < 1e-6]

    def actuators(pose, beta, mode):
        x, y, z, a, g = pose
        p6 = (x, y, z, a, beta, g)
        s = [1.0 if mode & bit else -1.0 for bit in (4, 2, 1)]
        q1, q2, q3 = cart("A", p6, s[0]), cart("B", p6, s[1]), cart("D", p6, s[2])
        q4 = np.linalg.norm(np.ravel(joints["C"](*p6)) - base["C"] - [q2, 0, 0])
        q5 = np.linalg.norm(np.ravel(joints["F"](*p6)) - base["F"] - [q3, 0, 0])
        return (q1, q2, q3, q4, q5)

    return roots, actuators


def test_generated_equals_lambdified_sympy(geometry, random_poses, c_kinematics):
    """beta against numpy.roots of the lambdified coefficients (to numpy.roots' accuracy); q
    against the lambdified explicit formulas at the generated beta, to 1e-12."""
    roots, actuators = _sympy_reference_ik(geometry)
    worst_beta, worst_q = 0.0, 0.0
    for pose in random_poses:
        s = c_kinematics.ik(pose).solutions[0]
        worst_beta = max(worst_beta, min(abs(b - s.beta) for b in roots(pose)))
        q = actuators(pose, s.beta, int(s.mode, 2))
        worst_q = max(worst_q, max(abs(a - b) for a, b in zip(q, s.q)))
    assert worst_beta <= 1e-7
    assert worst_q <= 1e-12


def test_ik_fk_round_trip(random_poses, c_kinematics, py_kinematics):
    worst = 0.0
    rng = np.random.default_rng(7)
    for i, pose in enumerate(random_poses):
        s = c_kinematics.ik(pose).solutions[0]
        truth = np.array((*pose[:4], s.beta, pose[4]))
        guess = truth + rng.uniform(-0.02, 0.02, 6)
        kinematics = py_kinematics if i % 10 == 0 else c_kinematics
        fk = kinematics.fk(s.q, guess)
        assert fk.status == "ok", (pose, fk)
        worst = max(worst, float(np.max(np.abs(np.array(fk.pose) - truth))))
    assert worst <= 1e-10


def test_fk_default_guess_is_home(c_kinematics):
    s = c_kinematics.ik(HOME).solutions[0]
    fk = c_kinematics.fk(s.q)
    assert fk.status == "ok" and fk.iterations == 0


def _central_difference(f, x, col, h=1e-5):
    """Fourth-order central difference of f at x along col: poses near a singularity have
    large third derivatives, and the plain h^2 formula would measure those, not the Jacobian."""
    def at(step):
        p = np.array(x, dtype=float)
        p[col] += step
        return np.array(f(p))
    return (8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h)


def test_jacobian_5x5_against_finite_differences(random_poses, c_kinematics):
    worst = 0.0
    for pose in random_poses:
        jac = c_kinematics.jacobian(pose)
        assert jac.status == "ok"
        numeric = np.zeros((5, 5))
        for col in range(5):
            numeric[:, col] = _central_difference(
                lambda p: c_kinematics.ik(p, "000", near_beta=jac.beta).solutions[0].q, pose, col)
        analytic = np.array(jac.j5x5)
        worst = max(worst, float(np.max(np.abs(analytic - numeric)) / np.max(np.abs(analytic))))
    assert worst <= 1e-7


def test_jacobian_5x6_against_finite_differences(random_poses, c_kinematics):
    """The seed's 5x6 matrix: beta an independent input, q3 from link D alone (eq. 2.49).

    Where link D is nearly perpendicular to its track, q3 = x - sqrt(r) has r -> 0 and the 5x6
    entries grow without bound (not so the 5x5: there D and E fix q3 together); finite
    differences cannot follow, so those poses are left out."""
    worst, checked = 0.0, 0
    for pose in random_poses[:300]:
        jac = c_kinematics.jacobian(pose)
        if np.max(np.abs(jac.j5x6)) > 20.0:
            continue
        checked += 1
        p6 = np.array((*pose[:4], jac.beta, pose[4]))
        numeric = np.zeros((5, 6))
        for col in range(6):
            numeric[:, col] = _central_difference(lambda p: _actuators_at(c_kinematics, p, jac.q), p6, col)
        analytic = np.array(jac.j5x6)
        worst = max(worst, float(np.max(np.abs(analytic - numeric)) / np.max(np.abs(analytic))))
    assert checked >= 250
    assert worst <= 1e-7


def _actuators_at(kinematics, pose6, q_near):
    """q solving Phi_A, Phi_B, Phi_D (carts), Phi_C, Phi_F (telescopic) at a fixed pose6."""
    q = np.array(q_near, dtype=float)
    rows = {0: 0, 1: 1, 2: 3, 3: 2, 4: 5}  # q index -> constraint (A, B, D, C, F)
    for _ in range(20):
        _, phi, _, dq = kinematics.constraints(pose6, q)
        dq = np.array(dq)
        for qi in (0, 1, 2):
            q[qi] -= phi[rows[qi]] / dq[rows[qi], qi]
        _, phi, _, dq = kinematics.constraints(pose6, q)
        dq = np.array(dq)
        for qi in (3, 4):
            q[qi] -= phi[rows[qi]] / dq[rows[qi], qi]
    return q


def test_all_solutions_are_distinct_and_complete(random_poses, c_kinematics):
    for pose in random_poses[:200]:
        result = c_kinematics.ik(pose, all_solutions=True)
        keys = [(round(s.beta, 9), s.mode) for s in result.solutions]
        assert len(keys) == len(set(keys))
        status, roots = c_kinematics.beta_roots(pose)
        root_betas = [b for b, _ in roots]
        # every root appears, with 1, 2 or 4 cart choices, unless a cart cannot reach it
        for beta in root_betas:
            count = sum(1 for s in result.solutions if s.beta == beta)
            assert count in (0, 1, 2, 4)
            if count == 0:
                for m in ("000", "001", "010", "011", "100", "101", "110", "111"):
                    r = c_kinematics.ik(pose, m, near_beta=beta)
                    assert r.status == "unreachable" or abs(r.solutions[0].beta - beta) > 1e-9
        assert all(s.beta in root_betas for s in result.solutions)


def test_principal_branch_rule(random_poses, c_kinematics):
    for pose in random_poses[:200]:
        for mode in ("000", "001"):
            principal = c_kinematics.ik(pose, mode)
            candidates = [s for s in c_kinematics.ik(pose, all_solutions=True).solutions
                          if s.mode[2] == mode[2] and abs(s.beta) < math.pi / 2]
            if not candidates:
                assert principal.status in ("no_solution_for_mode", "unreachable")
                continue
            assert principal.status == "ok"
            best = min(candidates, key=lambda s: abs(s.beta))
            assert principal.solutions[0].beta == pytest.approx(best.beta, abs=1e-12)


def test_tracking_follows_a_path(c_kinematics):
    previous = c_kinematics.ik(HOME).solutions[0].beta
    for x in np.linspace(HOME[0], HOME[0] + 1.0, 200):
        pose = (x, HOME[1], HOME[2], 0.1, 0.05)
        tracked = c_kinematics.ik(pose, "000", near_beta=previous)
        full = c_kinematics.ik(pose, "000")
        assert tracked.status == "ok"
        assert tracked.solutions[0].beta == pytest.approx(full.solutions[0].beta, abs=1e-12)
        previous = tracked.solutions[0].beta


def test_tracking_far_from_any_root_falls_back_to_nearest(c_kinematics):
    result = c_kinematics.ik(HOME, "000", near_beta=3.0)
    roots = [s.beta for s in c_kinematics.ik(HOME, all_solutions=True).solutions if s.mode[2] == "0"]
    assert result.status == "ok"
    nearest = min(roots, key=lambda b: abs(math.remainder(b - 3.0, 2 * math.pi)))
    assert result.solutions[0].beta == pytest.approx(nearest, abs=1e-12)


@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("pose,status,link", [
    ((0.6, 3.0, 1.0, 0.0, 0.0), "unreachable", "D/E"),
    ((0.6, 0.8, 3.5, 0.0, 0.0), "unreachable", "D/E"),
    ((0.6, 0.3, 0.2, 0.0, 0.0), "unreachable", "A"),
    ((float("nan"), 0.8, 1.0, 0.0, 0.0), "invalid_input", None),
    ((0.6, 0.8, float("inf"), 0.0, 0.0), "invalid_input", None),
])
def test_bad_poses_give_their_status(backend, pose, status, link, c_kinematics, py_kinematics):
    kinematics = c_kinematics if backend == "c" else py_kinematics
    for result in (kinematics.ik(pose), kinematics.ik(pose, all_solutions=True)):
        assert result.status == status
        assert result.link == link
        assert result.solutions == []


def test_invalid_mode_is_rejected(c_kinematics):
    with pytest.raises(ValueError, match="mode must be three flags"):
        c_kinematics.ik(HOME, "2")


def test_fk_bad_input(c_kinematics):
    assert c_kinematics.fk((float("nan"), 0, 0, 1, 1)).status == "invalid_input"
    far = c_kinematics.fk((0.0, 0.0, 0.0, 9.0, 9.0))
    assert far.status in ("not_converged", "singular")
    assert all(v == 0.0 for v in far.pose)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_roots_near_pi_and_clustered(backend, reference, c_kinematics, py_kinematics):
    """Along Z at (0.6542, 1.0, Z, 0.1, 0.05) two roots near beta = pi (where the leading
    coefficient of P vanishes) approach each other and merge at Z* ~ 1.02068. Up to the merge,
    four roots must be found, each on links D and E."""
    kinematics = c_kinematics if backend == "c" else py_kinematics
    low, high = 1.0, 1.2
    for _ in range(60):
        mid = 0.5 * (low + high)
        if len(c_kinematics.beta_roots((0.6542, 1.0, mid, 0.1, 0.05))[1]) == 4:
            low = mid
        else:
            high = mid
    for dz in (1e-2, 1e-4, 1e-6, 1e-8):
        pose = (0.6542, 1.0, low - dz, 0.1, 0.05)
        status, roots = kinematics.beta_roots(pose)
        assert status == "ok" and len(roots) == 4, (dz, roots)
        assert max(abs(b) for b, _ in roots) > 2.9
        for beta, q3 in roots:
            errors = reference.length_errors((*pose[:4], beta, pose[4]), (0.0, 0.0, q3, 1.0, 1.0))
            assert abs(errors["D"]) <= 1e-12 and abs(errors["E"]) <= 1e-12, (dz, beta, errors)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_jacobian_is_singular_where_link_a_is_perpendicular_to_its_track(backend, c_kinematics, py_kinematics):
    """Lowering Z until link A (whose track is high) can no longer reach: at the edge q1's two
    solutions meet, dq1/dpose grows without bound, and the Jacobian reports singular (never inf
    or NaN)."""
    kinematics = c_kinematics if backend == "c" else py_kinematics
    low, high = 0.5, 0.4   # Z = 0.5 reachable, Z = 0.4 not (link A)
    pose = lambda z: (0.8, 0.5, z, 0.0, 0.0)
    assert kinematics.ik(pose(low)).status == "ok"
    assert kinematics.ik(pose(high)).link == "A"
    for _ in range(200):
        mid = 0.5 * (low + high)
        if mid in (low, high):
            break
        if kinematics.ik(pose(mid)).status == "ok":
            low = mid
        else:
            high = mid
    edge = kinematics.jacobian(pose(low))
    assert edge.status == "singular"
    assert all(v == 0.0 for row in edge.j5x5 for v in row)
    inside = kinematics.jacobian(pose(low + 1e-3))
    assert inside.status == "ok" and max(abs(v) for row in inside.j5x6 for v in row) > 3.0
