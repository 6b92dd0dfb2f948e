"""The inverse dynamics in C (runtime/c/gantrytau_dynamics.inc: gt_inverse_dynamics,
gt_inverse_dynamics_at, gt_inverse_dynamics_regressor_at) against the Python twin
(gantrytau/dynamics/inverse.py's twin_forces over the generated Python kernels), the statuses,
InverseDynamics(backend="c") against backend="python", and the C under ASan and UBSan.

The inertial parameters, tube lengths and gravity are passed explicitly (the issue's assumed
defaults), so nothing here needs the mass model of the geometry file."""
from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess
import types

import numpy as np
import pytest

from gantrytau.core import abi
from gantrytau.dynamics.accelerations import X_COLUMNS, motion
from gantrytau.dynamics.inverse import MAX_ACCEL, MAX_RATE, InverseDynamics, twin_forces
from gantrytau.kinematics import c_backend
from gantrytau.kinematics.python_twin import trig_pose
from gantrytau.machine.machine import GENERATED_C, default_machine

ROOT = GENERATED_C.parent.parent
PI = (11, 10, 14, 1.2, 1.0, 1.2, 1.2, 0.8, 0.5, 0.8, 0.5, 4.5, 0, 0, -0.18, 0.0372, 0.0372, 0.02, 0, 0, 0)
TUBES = (0.7, 0.6, 0.7, 0.6)
GRAVITY = (0.0, 0.0, -9.81)
OK, STATUS = abi.STATUS["ok"], abi.STATUS
HOME = [0.6542, 0.7964, 1.0886, 0.0, 0.0]
TOLERANCE = 1e-12


@pytest.fixture(scope="module")
def c():
    return c_backend.default()


@pytest.fixture(scope="module")
def machine():
    return default_machine()


def _motions(seed, count, rate=0.5, accel=3.0):
    """Poses around the home pose (the bench's box), rates and accelerations."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        pose = [rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10), rng.uniform(-0.25, 0.25),
                rng.uniform(-0.25, 0.25)]
        yield pose, rng.uniform(-rate, rate, 5).tolist(), rng.uniform(-accel, accel, 5).tolist()


def _relative(a, b) -> float:
    """Largest difference relative to the vector's size (at least 1)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def test_c_equals_the_python_twin(c, machine):
    """gt_inverse_dynamics (IK in C) against the twin at the C IK's own solution: forces, q', q'',
    beta', beta'' to 1e-12 relative, on 400 random motions, fast and slow ones."""
    worst, solved = {"force": 0.0, "q_dot": 0.0, "q_ddot": 0.0, "beta": 0.0}, 0
    motions = [*_motions(1, 300), *_motions(2, 100, rate=5.0, accel=200.0)]
    for pose, rates, accels in motions:
        status, link, result = c.inverse_dynamics(pose, rates, accels, 0, PI, TUBES, GRAVITY)
        ik_status, ik_link, solution = c.ik(pose, 0)
        assert status == ik_status or ik_status == OK
        if ik_status != OK:
            assert link == ik_link
            continue
        if status != OK:  # only where gt_jacobians refuses too
            assert status == c.jacobians(pose, *solution[:2])[0] == STATUS["singular"]
            continue
        solved += 1
        beta, q = solution[0], list(solution[1])
        assert result.beta == beta and list(result.q) == q
        force, z_dot, z_ddot = twin_forces(machine.kernels, machine.dynamics_kernels, pose, beta, q, rates, accels,
                                           PI, TUBES, GRAVITY)
        worst["force"] = max(worst["force"], _relative(result.force, force))
        worst["q_dot"] = max(worst["q_dot"], _relative(result.q_dot, z_dot[6:]))
        worst["q_ddot"] = max(worst["q_ddot"], _relative(result.q_ddot, z_ddot[6:]))
        worst["beta"] = max(worst["beta"], _relative([result.beta_dot, result.beta_ddot], [z_dot[4], z_ddot[4]]))
    assert solved >= 300, solved
    assert max(worst.values()) < TOLERANCE, worst


def test_at_a_solution_equals_with_the_ik(c):
    """gt_inverse_dynamics_at at gt_ik's solution gives gt_inverse_dynamics' answer bit for bit."""
    for pose, rates, accels in _motions(3, 50):
        status, _, result = c.inverse_dynamics(pose, rates, accels, 0, PI, TUBES, GRAVITY)
        ik_status, _, solution = c.ik(pose, 0)
        if ik_status != OK:
            continue
        at_status, at = c.inverse_dynamics_at(pose, solution[0], solution[1], rates, accels, PI, TUBES, GRAVITY)
        assert at_status == status
        assert bytes(at) == bytes(result)


def test_other_modes_and_gravity_and_payload_change_at_run_time(c, machine):
    """Every mode, another gravity and a heavier platform: the same library, new arguments."""
    heavier = list(PI)
    heavier[11] += 2.0          # 2 kg more on the platform, 5 cm below the TCP
    heavier[14] += 2.0 * -0.05
    heavier[15] += 2.0 * 0.0025
    heavier[16] += 2.0 * 0.0025
    checked = 0
    for mode in range(8):
        for pose, rates, accels in _motions(10 + mode, 30):
            ik_status, _, solution = c.ik(pose, mode)
            if ik_status != OK:
                continue
            for inertial, gravity in ((PI, GRAVITY), (heavier, (0.5, -0.2, -9.7))):
                status, result = c.inverse_dynamics_at(pose, solution[0], solution[1], rates, accels, inertial,
                                                       TUBES, gravity)
                if status != OK:
                    continue
                force, _, _ = twin_forces(machine.kernels, machine.dynamics_kernels, pose, solution[0], solution[1],
                                          rates, accels, inertial, TUBES, gravity)
                assert _relative(result.force, force) < TOLERANCE
                checked += 1
    assert checked >= 40, checked


def test_the_regressor_in_c(c, machine):
    """Y pi = force, and Y against the twin's regressor (dQ_z/dpi projected as the forces are)."""
    for pose, rates, accels in _motions(4, 40):
        ik_status, _, solution = c.ik(pose, 0)
        if ik_status != OK:
            continue
        beta, q = solution[0], list(solution[1])
        status, y = c.inverse_dynamics_regressor_at(pose, beta, q, rates, accels, TUBES, GRAVITY)
        _, result = c.inverse_dynamics_at(pose, beta, q, rates, accels, PI, TUBES, GRAVITY)
        assert status == OK
        assert _relative(y @ np.array(PI, float), result.force) < TOLERANCE
        trig = trig_pose(list(pose), beta)
        m = motion(machine.kernels, machine.dynamics_kernels, trig, q, rates, accels)
        y_z = np.array(machine.dynamics_kernels.tree_regressor(trig, q, list(m.z_dot), list(m.z_ddot), list(TUBES),
                                                               list(GRAVITY)).regressor).reshape(11, 21)
        admissible = m.admissible
        twin = y_z[6:] + np.linalg.solve(admissible[1:].T, y_z[list(X_COLUMNS)] + np.outer(admissible[0], y_z[4]))
        assert _relative(y, twin) < TOLERANCE


@pytest.mark.parametrize("where, value", [
    ("rates", math.nan), ("rates", math.inf), ("rates", -MAX_RATE * 1.000001), ("accels", math.nan),
    ("accels", 2.0 * MAX_ACCEL), ("accels", -math.inf), ("inertial", math.nan), ("inertial", 1e7),
    ("tubes", math.nan), ("gravity", math.inf), ("gravity", 1e4), ("pose", math.nan), ("pose", 1e3),
])
def test_bad_input_is_invalid_input(c, where, value):
    arguments = {"pose": list(HOME), "rates": [0.1] * 5, "accels": [1.0] * 5, "inertial": list(PI),
                 "tubes": list(TUBES), "gravity": list(GRAVITY)}
    arguments[where][1] = value
    status, _, result = c.inverse_dynamics(arguments["pose"], arguments["rates"], arguments["accels"], 0,
                                           arguments["inertial"], arguments["tubes"], arguments["gravity"])
    assert status == STATUS["invalid_input"]
    assert not any(bytes(result))  # zeroed
    if where != "pose":
        ik_status, _, solution = c.ik(HOME, 0)
        status, result = c.inverse_dynamics_at(HOME, solution[0], solution[1], arguments["rates"],
                                               arguments["accels"], arguments["inertial"], arguments["tubes"],
                                               arguments["gravity"])
        assert status == STATUS["invalid_input"] and not any(bytes(result))


def test_the_bounds_are_inclusive_and_shared(c):
    """|rate| = GT_MAX_RATE and |accel| = GT_MAX_ACCEL are taken; the Python twin's bounds are
    the same settings."""
    assert (MAX_RATE, MAX_ACCEL) == (abi.SETTING["MAX_RATE"], abi.SETTING["MAX_ACCEL"]) == (100.0, 1e4)
    header = (GENERATED_C / "gantrytau_kernels.h").read_text()
    assert "#define GT_MAX_RATE 100.0" in header and "#define GT_MAX_ACCEL 10000.0" in header
    status, _, _ = c.inverse_dynamics(HOME, [MAX_RATE, 0, 0, 0, 0], [0, 0, -MAX_ACCEL, 0, 0], 0, PI, TUBES, GRAVITY)
    assert status == OK


def test_bad_mode_and_null_arguments(c):
    library = c.library
    rates, accels = (ctypes.c_double * 5)(*[0.1] * 5), (ctypes.c_double * 5)(*[1.0] * 5)
    pose = (ctypes.c_double * 5)(*HOME)
    inertial, tubes, gravity = (ctypes.c_double * 21)(*PI), (ctypes.c_double * 4)(*TUBES), (ctypes.c_double * 3)(*GRAVITY)
    result = c_backend.STRUCTURES["gt_dynamics"]()
    for mode in (-1, 8):
        assert library.gt_inverse_dynamics(pose, rates, accels, mode, inertial, tubes, gravity, ctypes.byref(result),
                                           None) == STATUS["invalid_input"]
    arguments = [pose, rates, accels, 0, inertial, tubes, gravity, ctypes.byref(result), None]
    for k in (0, 1, 2, 4, 5, 6, 7):
        missing = list(arguments)
        missing[k] = None
        assert library.gt_inverse_dynamics(*missing) == STATUS["invalid_input"], k
    assert library.gt_inverse_dynamics(*arguments) == OK  # link may be NULL
    assert library.gt_inverse_dynamics_at(pose, None, rates, accels, inertial, tubes, gravity,
                                          ctypes.byref(result)) == STATUS["invalid_input"]


@pytest.mark.parametrize("pose", [[0.65, 0.80, 5.0, 0.0, 0.0], [5.0, 0.8, 1.0, 0.0, 0.0], [0.65, 0.8, 1.09, 1.4, 0.0]])
def test_a_pose_the_ik_refuses_has_the_iks_status(c, pose):
    status, link, result = c.inverse_dynamics(pose, [0.1] * 5, [1.0] * 5, 0, PI, TUBES, GRAVITY)
    ik_status, ik_link, _ = c.ik(pose, 0)
    assert ik_status != OK
    assert (status, link) == (ik_status, ik_link)
    assert not any(bytes(result))


def test_singular_where_the_jacobians_are(c):
    """A solution made by hand with link C of zero length (q4 = 0: the default machine's encoder
    offsets are 0): gt_jacobians' pivot of C is 0, and the inverse dynamics is GT_SINGULAR too,
    zeroed. Along a line towards such a point, both keep the same verdict at every step."""
    _, _, (beta, q, _) = c.ik(HOME, 0)
    for q4 in np.linspace(q[3], 0.0, 41):
        made = [q[0], q[1], q[2], float(q4), q[4]]
        j_status = c.jacobians(HOME, beta, made)[0]
        status, result = c.inverse_dynamics_at(HOME, beta, made, [0.1] * 5, [1.0] * 5, PI, TUBES, GRAVITY)
        assert status == j_status
        if status != OK:
            assert not any(bytes(result))
    assert status == STATUS["singular"]


def test_statuses_agree_with_the_jacobians_over_the_workspace(c):
    """Wherever gt_jacobians refuses the IK's solution, the inverse dynamics does too (and a pose
    refused by the 6x6 or J5x5^T pivots alone would show here as a mismatch)."""
    counts = {}
    for pose, rates, accels in _motions(5, 400, rate=1.0, accel=10.0):
        ik_status, _, solution = c.ik(pose, 0)
        if ik_status != OK:
            continue
        j_status = c.jacobians(pose, solution[0], solution[1])[0]
        status, _ = c.inverse_dynamics_at(pose, solution[0], solution[1], rates, accels, PI, TUBES, GRAVITY)
        assert status == j_status
        counts[status] = counts.get(status, 0) + 1
    assert counts.get(OK, 0) >= 300


# ---------------------------------------------------------------- InverseDynamics, both backends

@pytest.fixture
def with_stub_masses(machine):
    """The default machine with the mass model's three methods and the drive's dynamics stubbed on
    (the geometry file's [dynamics] tables are another merge's): put back afterwards."""
    geometry, drive = machine.geometry, machine.drive_train
    masses = types.SimpleNamespace(inertial_parameters=lambda: list(PI), tube_lengths=lambda: list(TUBES),
                                   gravity=list(GRAVITY))
    dynamics = types.SimpleNamespace(rotor_inertia=[6e-5, 6e-5, 6e-5, 2.5e-5, 2.5e-5], viscous=[40.0, 40.0, 40.0, 20.0, 20.0],
                                     coulomb=[10.0, 10.0, 10.0, 6.0, 6.0])
    missing = object()
    saved = [(obj, name, obj.__dict__.get(name, missing)) for obj, name in ((geometry, "mass_model"), (drive, "dynamics"))]
    object.__setattr__(geometry, "mass_model", masses)
    object.__setattr__(drive, "dynamics", dynamics)
    yield machine
    for obj, name, value in saved:
        if value is missing:
            object.__delattr__(obj, name)
        else:
            object.__setattr__(obj, name, value)


def test_inverse_dynamics_backend_c_equals_python(with_stub_masses):
    machine = with_stub_masses
    c_solver, python_solver = InverseDynamics(machine, backend="c"), InverseDynamics(machine, backend="python")
    assert c_solver.c is not None and python_solver.c is None
    solved = 0
    for pose, rates, accels in _motions(6, 40):
        a, b = c_solver.solve(pose, rates, accels), python_solver.solve(pose, rates, accels)
        assert a.status == b.status
        if a.status != "ok":
            continue
        solved += 1
        assert a.beta == b.beta and a.q == b.q
        for name in ("force", "torque", "q_dot", "q_ddot", "motor_speed", "power"):
            assert _relative(getattr(a, name), getattr(b, name)) < TOLERANCE, name
        assert _relative([a.beta_dot, a.beta_ddot], [b.beta_dot, b.beta_ddot]) < TOLERANCE
        assert _relative(c_solver.regressor_at(pose, a.beta, a.q, rates, accels),
                         python_solver.regressor_at(pose, b.beta, b.q, rates, accels)) < TOLERANCE
    assert solved >= 30
    # tracking from near_beta, and the statuses
    near = c_solver.solve(HOME, [0.1] * 5, [1.0] * 5, near_beta=0.6)
    assert near.status == "ok" and _relative(near.force, python_solver.solve(HOME, [0.1] * 5, [1.0] * 5,
                                                                             near_beta=0.6).force) < TOLERANCE
    for solver in (c_solver, python_solver):
        assert solver.solve(HOME, [math.nan] + [0.0] * 4, [0.0] * 5).status == "invalid_input"
        assert solver.solve(HOME, [0.0] * 5, [2e4] + [0.0] * 4).status == "invalid_input"
        assert solver.solve([0.65, 0.8, 5.0, 0.0, 0.0], [0.0] * 5, [0.0] * 5).status == "unreachable"


# ---------------------------------------------------------------- the C under the sanitizers

@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_clean_under_asan_and_ubsan(tmp_path):
    binary = tmp_path / "inverse_dynamics_driver"
    subprocess.run(["gcc", "-std=c99", "-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                    "-fno-omit-frame-pointer", "-I", str(GENERATED_C),
                    str(ROOT / "tests" / "c" / "inverse_dynamics_driver.c"), *map(str, c_backend.C_SOURCES), "-lm",
                    "-pthread", "-o", str(binary)], check=True)
    result = subprocess.run([str(binary)], capture_output=True, text=True,
                            env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="print_stacktrace=1"))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "all outputs finite" in result.stdout
    assert "runtime error" not in result.stderr


def test_the_sparsity_the_c_solves_by(machine):
    """runtime/c/gantrytau_dynamics.inc solves Phi_dep by its sparsity: dPhi/dq has non-zeros only
    at (A, q1), (B, q2), (C, q2), (C, q4), (D, q3), (E, q3), (F, q3), (F, q5) (the topology: which
    cart and which length each link moves with). Every other entry is zero at any configuration."""
    allowed = {(0, 0), (1, 1), (2, 1), (2, 3), (3, 2), (4, 2), (5, 2), (5, 4)}
    rng = np.random.default_rng(29)
    for _ in range(20):
        pose = [rng.uniform(0.6, 1.7), rng.uniform(0.7, 0.9), rng.uniform(0.74, 1.1), rng.uniform(-0.5, 0.5),
                rng.uniform(-0.5, 0.5)]
        trig = trig_pose(pose, rng.uniform(-0.5, 0.5))
        q = rng.uniform(0.2, 2.0, 5).tolist()
        dphi_dq = np.array(machine.kernels.constraints_dq(trig, q).dphi_dq).reshape(6, 5)
        for i in range(6):
            for j in range(5):
                if (i, j) not in allowed:
                    assert dphi_dq[i, j] == 0.0, (i, j)
                else:
                    assert dphi_dq[i, j] != 0.0, (i, j)
