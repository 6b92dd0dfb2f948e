"""The inverse velocity kinematics of every link (the link_velocities kernel, gt_link_velocities,
PythonSolver.link_velocities, Kinematics.velocities, `gantrytau velocities`) against central
finite differences of the IK-solved joint positions, against J5x5, C against Python."""
from __future__ import annotations

import argparse
import contextlib
import ctypes
import io
import json
import math

import numpy as np
import pytest

from gantrytau.kinematics import c_backend
from gantrytau.kinematics import python_twin as solver
from gantrytau.model.geometry import LINK_NAMES

from conftest import HOME, rotation

H = 1e-6       # the finite-difference step along the rate (s)
FD_RELATIVE = 1e-8  # central differences at H give at most 3.4e-9 on these points (README)
MODES = ("000", "010", "100", "110")


def _rates(rng):
    return tuple(float(v) for v in (*rng.uniform(-0.5, 0.5, 3), *rng.uniform(-0.5, 0.5, 2)))


class _Positions:
    """Joint positions from the IK (pose, beta, q), written out again with nothing from derive/."""

    def __init__(self, geometry):
        self.platform = {n: np.array([float(v) for v in geometry.link(n).platform_offset]) for n in LINK_NAMES}
        self.base = {n: np.array([float(v) for v in geometry.link(n).base_offset]) for n in LINK_NAMES}
        self.cart = {n: geometry.link(n).cart for n in LINK_NAMES}

    def __call__(self, pose, beta, q):
        x, y, z, alpha, gamma = pose
        r = rotation(alpha, beta, gamma)
        kp = np.array([r @ self.platform[n] + np.array([x, y, z]) for n in LINK_NAMES])
        kb = np.array([self.base[n] + np.array([q[self.cart[n] - 1], 0.0, 0.0]) for n in LINK_NAMES])
        return kp, kb


@pytest.fixture(scope="module")
def positions(geometry):
    return _Positions(geometry)


def _finite_difference(kinematics, positions, pose, rates, mode, beta):
    """Central differences at pose +- H * rates, the IK tracking beta from the pose's own."""
    sides = []
    for sign in (1.0, -1.0):
        shifted = tuple(p + sign * H * r for p, r in zip(pose, rates))
        result = kinematics.ik(shifted, mode, near_beta=beta)
        assert result.status == "ok"
        s = result.solutions[0]
        kp, kb = positions(shifted, s.beta, s.q)
        u = kp - kb
        sides.append({"beta": s.beta, "q": np.array(s.q), "kp": kp, "kb": kb,
                      "length": np.linalg.norm(u, axis=1), "direction": u / np.linalg.norm(u, axis=1)[:, None]})
    plus, minus = sides
    return {key: (plus[key] - minus[key]) / (2.0 * H) for key in plus}


def _relative(ours, reference, floor=1e-3):
    """Largest deviation relative to the largest reference value (at least floor: the finite
    differences' rounding is absolute, ~1e-10, so a value near 0 is held to that scale)."""
    ours, reference = np.asarray(ours, dtype=float), np.asarray(reference, dtype=float)
    return float(np.max(np.abs(ours - reference)) / max(float(np.max(np.abs(reference))), floor))


def _trajectory(random_poses, rng, count):
    """Points of straight-line trajectories: a pose of random_poses and a random rate."""
    return [(random_poses[i], _rates(rng)) for i in rng.choice(len(random_poses), count, replace=False)]


@pytest.mark.parametrize("backend", ["c", "python"])
def test_velocities_equal_finite_differences(backend, random_poses, positions, c_kinematics, py_kinematics):
    kinematics = c_kinematics if backend == "c" else py_kinematics
    rng = np.random.default_rng(11)
    worst = {key: 0.0 for key in ("beta_dot", "q_dot", "platform", "base", "length_rate", "angular")}
    checked = 0
    for pose, rates in _trajectory(random_poses, rng, 60 if backend == "c" else 15):
        for mode in MODES:
            result = kinematics.velocities(pose, rates, mode)
            if result.status != "ok":
                continue
            checked += 1
            # the scale of the motion: a velocity far below it (beta_dot near 0, say) is held to it
            scale = float(np.max(np.abs(rates)))
            fd = _finite_difference(kinematics, positions, pose, rates, mode, result.beta)
            kp, kb = positions(pose, result.beta, result.q)
            u = kp - kb
            direction = u / np.linalg.norm(u, axis=1)[:, None]
            omega = np.array(result.angular_velocity)
            worst["beta_dot"] = max(worst["beta_dot"], _relative([result.beta_dot], [fd["beta"]], scale))
            worst["q_dot"] = max(worst["q_dot"], _relative(result.q_dot, fd["q"], scale))
            worst["platform"] = max(worst["platform"], _relative(result.platform_joint_velocity, fd["kp"], scale))
            worst["base"] = max(worst["base"], _relative(result.base_joint_velocity, fd["kb"], scale))
            worst["length_rate"] = max(worst["length_rate"], _relative(result.length_rate, fd["length"], scale))
            # the unit vector e = u / |u| turns as de/dt = omega x e; omega has no part along u
            worst["angular"] = max(worst["angular"], _relative(np.cross(omega, direction), fd["direction"], scale))
            assert np.max(np.abs(np.sum(omega * u, axis=1))) <= 1e-12
    assert checked >= (60 if backend == "c" else 15)
    print(f"\n{backend}: largest relative deviation from finite differences over {checked} points: {worst}")
    assert max(worst.values()) <= FD_RELATIVE, worst


def test_q_dot_is_j5x5_times_the_rate_and_length_rates(random_poses, c_kinematics):
    rng = np.random.default_rng(12)
    worst_j, worst_fixed, worst_telescopic = 0.0, 0.0, 0.0
    for pose, rates in _trajectory(random_poses, rng, 200):
        result = c_kinematics.velocities(pose, rates)
        assert result.status == "ok"
        jacobian = c_kinematics.jacobian(pose)
        expected = np.array(jacobian.j5x5) @ np.array(rates)
        worst_j = max(worst_j, _relative(result.q_dot, expected))
        lengths = dict(zip(LINK_NAMES, result.length_rate))
        worst_fixed = max(worst_fixed, *(abs(lengths[n]) for n in "ABDE"))
        worst_telescopic = max(worst_telescopic, abs(lengths["C"] - result.q_dot[3]),
                               abs(lengths["F"] - result.q_dot[4]))
        # the base joints move with their carts along X only
        base = np.array(result.base_joint_velocity)
        assert np.all(base[:, 1:] == 0.0)
        assert list(base[:, 0]) == [result.q_dot[c - 1] for c in (1, 2, 2, 3, 3, 3)]
    assert worst_j <= 1e-12, worst_j
    assert worst_fixed <= 1e-12, worst_fixed
    assert worst_telescopic <= 1e-12, worst_telescopic


def test_c_equals_python(random_poses, c_kinematics, py_kinematics):
    rng = np.random.default_rng(13)
    worst = 0.0
    for pose, rates in _trajectory(random_poses, rng, 100):
        for mode in MODES:
            c, p = c_kinematics.velocities(pose, rates, mode), py_kinematics.velocities(pose, rates, mode)
            assert c.status == p.status
            for field in ("beta_dot", "q_dot", "platform_joint_velocity", "base_joint_velocity",
                          "angular_velocity", "length_rate"):
                a, b = np.ravel(getattr(c, field)), np.ravel(getattr(p, field))
                worst = max(worst, float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b))))))
    assert worst <= 1e-12, worst


def _all_zero(raw):
    status, beta_dot, q_dot, *rest = raw
    return beta_dot == 0.0 and not any(q_dot) and all(not any(np.ravel(v)) for v in rest)


@pytest.mark.parametrize("module", [c_backend, solver])
@pytest.mark.parametrize("bad", [(math.nan, 0, 0, 0, 0), (0, 0, 0, 0, math.inf), (0, 0, 1e3, 0, 0),
                                 (0, 0, 0, 1e3, 0)])
def test_invalid_rates_are_invalid_input_and_zeros(module, bad, c_kinematics):
    s = c_kinematics.ik(HOME).solutions[0]
    raw = module.link_velocities(HOME, s.beta, s.q, bad)
    assert raw[0] == solver.INVALID_INPUT
    assert _all_zero(raw)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_invalid_input_through_the_api(backend, c_kinematics, py_kinematics):
    kinematics = c_kinematics if backend == "c" else py_kinematics
    result = kinematics.velocities(HOME, (0.1, math.nan, 0.0, 0.0, 0.0))
    assert result.status == "invalid_input"
    assert result.beta_dot == 0.0 and not any(result.q_dot) and not any(result.length_rate)
    assert not np.any(result.angular_velocity) and not np.any(result.platform_joint_velocity)
    from gantrytau.cli.common import dump as _dump
    assert json.loads(_dump(result.as_dict()))["rates"][1] is None   # the NaN given, echoed as null


@pytest.mark.parametrize("backend", ["c", "python"])
def test_an_unreachable_pose_gives_the_ik_status(backend, c_kinematics, py_kinematics):
    kinematics = c_kinematics if backend == "c" else py_kinematics
    pose = (0.6542, 3.0, 1.0886, 0.0, 0.0)
    ik = kinematics.ik(pose)
    assert ik.status != "ok"
    result = kinematics.velocities(pose, (0.1, 0.0, 0.0, 0.0, 0.0))
    assert (result.status, result.link) == (ik.status, ik.link)
    assert result.beta is None and result.q is None and not any(result.q_dot)


def test_singular_solution_is_singular_and_zeros(c_kinematics, positions):
    """A q that puts link A's base joint right below its platform joint in x (the pivot
    dPhiA/dq1 = -2 (Kp - Kb)_x vanishes): GT_SINGULAR and zeros, as gt_jacobians."""
    s = c_kinematics.ik(HOME).solutions[0]
    kp, _ = positions(HOME, s.beta, s.q)
    q = list(s.q)
    q[0] = float(kp[0, 0] - positions.base["A"][0])
    assert c_kinematics.jacobians_at(HOME, s.beta, q)[0] == "singular"
    for module in (c_backend, solver):
        raw = module.link_velocities(HOME, s.beta, q, (0.1, 0.0, 0.0, 0.0, 0.0))
        assert raw[0] == solver.SINGULAR
        assert _all_zero(raw)


def test_c_outputs_may_be_null(c_kinematics):
    library = c_backend.default().library
    s = c_kinematics.ik(HOME).solutions[0]
    solution = c_backend.STRUCTURES["gt_solution"](s.beta, (ctypes.c_double * 5)(*s.q), 0)
    pose, rates = (ctypes.c_double * 5)(*HOME), (ctypes.c_double * 5)(0.1, 0.0, 0.0, 0.0, 0.0)
    assert library.gt_link_velocities(pose, ctypes.byref(solution), rates, None, None, None, None, None, None) == 0
    assert library.gt_link_velocities(None, ctypes.byref(solution), rates, None, None, None, None, None, None) == 4
    assert library.gt_link_velocities(pose, None, rates, None, None, None, None, None, None) == 4
    assert library.gt_link_velocities(pose, ctypes.byref(solution), None, None, None, None, None, None, None) == 4


def _run_cli(argv):
    from gantrytau.cli.studies import register_velocities as register

    parser = argparse.ArgumentParser(prog="gantrytau")
    register(parser.add_subparsers())
    args = parser.parse_args(argv)
    args.machine = None
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = args.run(args)
    return code, out.getvalue()


@pytest.mark.parametrize("backend", ["c", "python"])
def test_cli_json(backend, c_kinematics):
    code, text = _run_cli(["velocities", "0.6542", "0.7964", "1.0886", "-0.05", "0.1", "--rates", "0.1", "-0.2",
                           "0.05", "-0.3", "0.2", "--json", "--backend", backend])
    assert code == 0
    data = json.loads(text)
    assert set(data) >= {"pose", "rates", "status", "beta", "beta_dot", "q", "q_dot", "links"}
    assert data["status"] == "ok" and data["rates"] == [0.1, -0.2, 0.05, -0.3, 0.2]
    assert list(data["links"]) == list("ABCDEF")
    for link in data["links"].values():
        assert set(link) == {"angular_velocity", "length_rate", "platform_joint_velocity", "base_joint_velocity"}
        assert len(link["angular_velocity"]) == 3
    expected = c_kinematics.velocities((0.6542, 0.7964, 1.0886, -0.05, 0.1), (0.1, -0.2, 0.05, -0.3, 0.2))
    assert data["q_dot"] == pytest.approx(expected.q_dot, rel=1e-12, abs=1e-12)


def test_cli_text_and_failures():
    code, text = _run_cli(["velocities", "0.6542", "0.7964", "1.0886", "0", "0", "--rates", "0.1", "0", "0", "0", "0"])
    assert code == 0 and "link F" in text and "q_dot" in text
    code, text = _run_cli(["velocities", "0.6542", "3", "1.0886", "0", "0", "--rates", "0.1", "0", "0", "0", "0",
                           "--json"])
    assert code != 0 and json.loads(text)["status"] != "ok"
    from gantrytau.cli.common import UsageError
    with pytest.raises(UsageError):
        _run_cli(["velocities", "0.6542", "0.7964", "1.0886", "0", "0"])
    with pytest.raises(UsageError):
        _run_cli(["velocities", "0.6542", "0.7964", "--rates", "0.1", "0", "0", "0", "0"])
