"""The forward dynamics in C (runtime/c/gantrytau_forward_dynamics.inc: gt_forward_dynamics)
against the Python route of gantrytau/dynamics/forward.py (ForwardDynamics(forward="python"):
the same steps assembled in numpy over the C inverse dynamics, and over the Python twin), the
consistency with the inverse dynamics, the statuses, the C under ASan and UBSan, and its time
per call (measured and printed, not asserted)."""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import time

import numpy as np
import pytest

from gantrytau.core import abi
from gantrytau.dynamics.forward import ForwardDynamics, PlantStopped
from gantrytau.kinematics import c_backend
from gantrytau.machine.machine import GENERATED_C

ROOT = GENERATED_C.parent.parent
OK = abi.STATUS["ok"]
HOME = np.array([0.6542, 0.7964, 1.0886, 0.0, 0.0])
TOLERANCE = 1e-10


@pytest.fixture(scope="module")
def plant():
    return ForwardDynamics()                       # backend and forward "c"


@pytest.fixture(scope="module")
def assembled():
    return ForwardDynamics(forward="python")       # forward.py's steps over the C inverse dynamics


def _states(seed, count):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        pose = np.array([rng.uniform(0.7, 1.5), rng.uniform(0.72, 0.88), rng.uniform(0.8, 1.05),
                         rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)])
        yield pose, rng.uniform(-0.5, 0.5, 5), rng.uniform(-3.0, 3.0, 5), rng.uniform(-3.0, 3.0, 5)


def _guess(pose5, beta):
    return [pose5[0], pose5[1], pose5[2], pose5[3], beta, pose5[4]]


def _relative(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def test_c_equals_the_python_forward_dynamics(plant, assembled):
    """q_ddot, M_q, b_q and the pose of gt_forward_dynamics equal forward.py's route to 1e-10
    (relative to each vector's size, at least 1), over 30 random states and torques."""
    seen, worst = 0, {"q_ddot": 0.0, "m_q": 0.0, "b_q": 0.0, "pose6": 0.0}
    for pose, rates, _, tau in _states(3, 30):
        result = plant.inverse.solve(pose, rates, np.zeros(5))
        if result.status != "ok":
            continue
        seen += 1
        guess = _guess(pose, result.beta)
        pose6, q_ddot, m_q, b_q = plant.terms_c(result.q, result.q_dot, tau, guess)
        m = assembled.mechanism(result.q, result.q_dot, guess)
        expected = assembled.q_ddot(result.q, result.q_dot, tau, guess)
        for name, a, b in (("q_ddot", q_ddot, expected), ("m_q", m_q, m.m_q), ("b_q", b_q, m.b_q),
                           ("pose6", pose6, m.pose6)):
            worst[name] = max(worst[name], _relative(a, b))
        # the public route: ForwardDynamics.q_ddot with backend "c"
        assert np.array_equal(plant.q_ddot(result.q, result.q_dot, tau, guess), q_ddot)
    assert seen >= 20
    assert max(worst.values()) < TOLERANCE, worst


def test_c_equals_the_python_twin():
    """And forward.py over the Python twin of the kernels (backend "python", a few states: slow)."""
    c, twin = ForwardDynamics(), ForwardDynamics(backend="python")
    seen = 0
    for pose, rates, _, tau in _states(8, 4):
        result = c.inverse.solve(pose, rates, np.zeros(5))
        if result.status != "ok":
            continue
        seen += 1
        guess = _guess(pose, result.beta)
        assert _relative(c.q_ddot(result.q, result.q_dot, tau, guess),
                         twin.q_ddot(result.q, result.q_dot, tau, guess)) < TOLERANCE
    assert seen >= 2


def test_forward_of_inverse_in_c(plant):
    """The inverse dynamics' motion, its forces turned into torques by the plant's own drive law
    (motor_torque), through gt_forward_dynamics gives back the motion's q_ddot, and its x_ddot."""
    seen, worst = 0, 0.0
    for pose, rates, accels, _ in _states(5, 30):
        result = plant.inverse.solve(pose, rates, accels)
        if result.status != "ok":
            continue
        seen += 1
        tau = plant.motor_torque(result.force, result.q_dot, result.q_ddot)
        _, q_ddot, _, _ = plant.terms_c(result.q, result.q_dot, tau, _guess(pose, result.beta))
        worst = max(worst, _relative(q_ddot, result.q_ddot))
    assert seen >= 20
    assert worst < TOLERANCE, worst


def test_the_mechanism_alone_in_c(plant):
    """With a unit gain and no rotor or friction, tau is the actuator force: q_ddot = M_q^-1 (f - b_q),
    which inverted by the inverse dynamics gives f back."""
    lib, inverse = plant.inverse.c, plant.inverse
    rng = np.random.default_rng(11)
    result = inverse.solve([1.0, 0.8, 1.0, 0.1, -0.1], [0.1, 0.0, -0.05, 0.0, 0.2], np.zeros(5))
    force = rng.uniform(-300.0, 300.0, 5)
    status, pose6, q_ddot, m_q, b_q = lib.forward_dynamics(
        _guess(result.pose, result.beta), result.q, result.q_dot, force, inverse.inertial, inverse.tubes,
        plant.gravity, [0.0] * 5, [0.0] * 5, [0.0] * 5, 1e-3, [1.0] * 5)
    assert status == OK
    assert np.allclose(m_q @ np.array(q_ddot) + b_q, force, rtol=0, atol=1e-9)
    assert np.allclose(m_q, m_q.T, rtol=1e-13, atol=0) and np.all(np.linalg.eigvalsh(0.5 * (m_q + m_q.T)) > 1.0)


def test_simulate_in_c_equals_python(plant, assembled):
    """A short open-loop run (50 ms from a moving start, constant torques) through the C right-hand
    side and the Python one: the same trajectory to 1e-10."""
    start = plant.inverse.solve(HOME, [0.1, -0.05, 0.05, 0.2, -0.1], np.zeros(5))
    tau = np.array([0.4, -0.3, 0.6, 0.1, -0.1])
    runs = [p.simulate(start.q, start.q_dot, lambda t, q, qd: tau, 0.05, 1e-3) for p in (plant, assembled)]
    assert all(r.status == "ok" for r in runs)
    assert np.max(np.abs(runs[0].q - runs[1].q)) < 1e-12
    assert np.max(np.abs(runs[0].q_dot - runs[1].q_dot)) < TOLERANCE
    assert np.max(np.abs(runs[0].pose6 - runs[1].pose6)) < 1e-12
    print(f"\nsimulate 50 ms at 1 ms: C right-hand side {runs[0].seconds * 1e3:.1f} ms, "
          f"Python's {runs[1].seconds * 1e3:.1f} ms")


# ---------------------------------------------------------------- statuses


def _arguments(plant, q, q_dot=None, tau=None, guess=None, **change):
    inv = plant.inverse
    values = dict(guess6=guess, q=list(q), q_dot=[0.0] * 5 if q_dot is None else list(q_dot),
                  tau=[0.0] * 5 if tau is None else list(tau), inertial=list(inv.inertial), tubes=list(inv.tubes),
                  gravity=list(plant.gravity), rotor_inertia=plant.rotor_inertia.tolist(),
                  viscous=plant.viscous.tolist(), coulomb=plant.coulomb.tolist(), v_band=plant.v_band,
                  gain=plant.n.tolist())
    values.update(change)
    return values


def test_fk_failure_is_fks_status_and_zeroed(plant):
    lib = plant.inverse.c
    q = [0.0, 0.0, 0.0, 0.1, 0.1]
    fk_status = lib.fk(q)[0]
    status, pose6, q_ddot, m_q, b_q = lib.forward_dynamics(**_arguments(plant, q))
    assert fk_status != OK and status == fk_status == abi.STATUS["not_converged"]
    assert not any(pose6) and not any(q_ddot) and not m_q.any() and not any(b_q)
    with pytest.raises(PlantStopped) as stopped:
        plant.q_ddot(q, np.zeros(5), np.zeros(5), guess6=None)
    assert stopped.value.status == "not_converged"


@pytest.mark.parametrize("change", [dict(v_band=0.0), dict(v_band=float("nan")), dict(coulomb=[-1.0] * 5),
                                    dict(gain=[0.0] * 5), dict(rotor_inertia=[float("inf")] * 5),
                                    dict(tau=[2e6] * 5), dict(q_dot=[0.0, float("nan"), 0, 0, 0]),
                                    dict(q_dot=[200.0] * 5), dict(gravity=[0.0, 0.0, 1e9]),
                                    dict(guess=[0, 0, 0, 0, 0, float("nan")])])
def test_bad_input_is_invalid_input(plant, change):
    lib = plant.inverse.c
    _, _, (beta, q, _) = lib.ik(HOME.tolist(), 0)
    arguments = _arguments(plant, q, guess=_guess(HOME, beta))
    if "guess" in change:
        arguments["guess6"] = change.pop("guess")
    arguments.update(change)
    status, pose6, q_ddot, _, _ = lib.forward_dynamics(**arguments)
    assert status == abi.STATUS["invalid_input"]
    assert not any(pose6) and not any(q_ddot)


def test_null_outputs_and_optional_ones(plant):
    """pose6 and q_ddot may not be NULL; M_q and b_q may."""
    lib = plant.inverse.c.library
    _, _, (beta, q, _) = plant.inverse.c.ik(HOME.tolist(), 0)
    d = lambda values: (ctypes.c_double * len(values))(*values)
    a = _arguments(plant, q, guess=_guess(HOME, beta))
    common = [d(a["guess6"]), d(a["q"]), d(a["q_dot"]), d(a["tau"]), d(a["inertial"]), d(a["tubes"]),
              d(a["gravity"]), d(a["rotor_inertia"]), d(a["viscous"]), d(a["coulomb"]), a["v_band"], d(a["gain"])]
    pose6, q_ddot = (ctypes.c_double * 6)(), (ctypes.c_double * 5)()
    assert lib.gt_forward_dynamics(*common, pose6, q_ddot, None, None) == OK
    assert lib.gt_forward_dynamics(*common, None, q_ddot, None, None) == abi.STATUS["invalid_input"]
    assert lib.gt_forward_dynamics(*common, pose6, None, None, None) == abi.STATUS["invalid_input"]


def test_statuses_agree_with_fk_and_the_jacobians(plant):
    """Over random actuator positions (the IK's of random poses, moved up to 0.2 m, and some far off):
    gt_forward_dynamics is GT_OK exactly where gt_fk and gt_jacobians at its pose are, else the
    first of their statuses."""
    lib = plant.inverse.c
    rng = np.random.default_rng(2)
    counts = {}
    for pose, _, _, _ in _states(4, 300):
        ik_status, _, solution = lib.ik(pose.tolist(), 0)
        q0 = np.array(solution[1]) if ik_status == OK else np.array([0.0, 0.0, 0.0, 1.1, 1.2])
        q = (q0 + rng.uniform(-0.2, 0.2, 5)).tolist()
        fk_status, pose, _ = lib.fk(q)
        expected = fk_status
        if fk_status == OK:
            expected = lib.jacobians([*pose[:4], pose[5]], pose[4], q)[0]
        status = lib.forward_dynamics(**_arguments(plant, q, q_dot=rng.uniform(-0.1, 0.1, 5)))[0]
        assert status == expected, (q, status, expected)
        counts[status] = counts.get(status, 0) + 1
    assert counts.get(OK, 0) >= 50, counts
    print(f"\nstatuses over 300 random q: { {abi.STATUS_NAMES[k]: v for k, v in counts.items()} }")


# ---------------------------------------------------------------- the C alone: sanitizers and time


def _driver(tmp_path, flags, name):
    binary = tmp_path / name
    subprocess.run(["gcc", *flags, "-I", str(GENERATED_C), str(ROOT / "tests" / "c" / "forward_dynamics_driver.c"),
                    *map(str, c_backend.C_SOURCES), "-lm", "-pthread", "-o", str(binary)], check=True)
    return binary


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_clean_under_asan_and_ubsan(tmp_path):
    binary = _driver(tmp_path, ["-std=c99", "-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                                "-fno-omit-frame-pointer"], "forward_dynamics_sanitized")
    result = subprocess.run([str(binary)], capture_output=True, text=True,
                            env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="print_stacktrace=1"))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "all outputs finite" in result.stdout
    assert "runtime error" not in result.stderr


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_time_per_call(tmp_path, plant):
    """Measured, not asserted: the C call timed in C (the library's flags), and through ctypes."""
    flags = [line for line in (ROOT / "runtime" / "c" / "cflags.txt").read_text().splitlines() if line.startswith("-")]
    result = subprocess.run([str(_driver(tmp_path, flags, "forward_dynamics_timed"))], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    timing = [line for line in result.stdout.splitlines() if line.startswith("gt_forward_dynamics:")]
    assert timing
    lib = plant.inverse.c
    _, _, (beta, q, _) = lib.ik(HOME.tolist(), 0)
    arguments = _arguments(plant, q, q_dot=[0.1, 0.2, 0.3, 0.4, 0.5], tau=[0.0, 0.3, 0.6, 0.9, 1.2],
                           guess=_guess(HOME, beta))
    n = 2000
    start = time.perf_counter()
    for _ in range(n):
        lib.forward_dynamics(**arguments)
    through_ctypes = (time.perf_counter() - start) / n
    print(f"\n{timing[0]}\nthrough ctypes (CLibrary.forward_dynamics): {through_ctypes * 1e6:.1f} us per call")
