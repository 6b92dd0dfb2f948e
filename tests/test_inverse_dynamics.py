"""Inverse dynamics (issue 28 items 2, 3, 4, 6, 7): the generated kernels' forces against an
independent derivation (Lagrange's equations of the bodies' energies by CasADi's AD), power
balance along trajectories, a static check by virtual displacements, the regressor, a payload,
the statuses, generated C against generated Python, and the command line's JSON."""
from __future__ import annotations

import ctypes
import json
import subprocess
import sys

import numpy as np
import pytest

from dynamics_reference import CasadiDynamics, Machine, energy_function
from gantrytau.core import resources
from gantrytau.core.compiler import c_compiler
from gantrytau.dynamics.inverse import InverseDynamics, Payload
from gantrytau.machine.machine import default_machine


@pytest.fixture(scope="module")
def solver():
    return InverseDynamics()


@pytest.fixture(scope="module")
def reference():
    return CasadiDynamics(Machine(default_machine().geometry))


def _motions(seed, count):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        pose = np.array([rng.uniform(0.7, 1.5), rng.uniform(0.72, 0.88), rng.uniform(0.8, 1.05),
                         rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)])
        yield pose, rng.uniform(-0.5, 0.5, 5), rng.uniform(-3.0, 3.0, 5)


def _z(result):
    pose = result.pose
    return np.array([pose[0], pose[1], pose[2], pose[3], result.beta, pose[4], *result.q])


def test_the_forces_agree_with_lagrange_by_casadi(solver, reference):
    worst, count = 0.0, 0
    for pose, rates, accels in _motions(1, 40):
        result = solver.solve(pose, rates, accels)
        if result.status != "ok":
            continue
        count += 1
        force, zd, zdd = reference.forces(_z(result), rates, accels)
        assert np.allclose(zd[6:], result.q_dot, rtol=0, atol=1e-12)
        assert np.allclose(zdd[6:], result.q_ddot, rtol=0, atol=1e-10)
        worst = max(worst, float(np.max(np.abs(force - result.force) / np.maximum(1.0, np.abs(force)))))
    assert count >= 30
    assert worst < 1e-10, worst


def _energy(reference_energy, solver, x, xd):
    result = solver.solve(x, xd, np.zeros(5))
    assert result.status == "ok"
    z = _z(result)
    zd = np.array([xd[0], xd[1], xd[2], xd[3], result.beta_dot, xd[4], *result.q_dot])
    kinetic, potential = reference_energy(z, zd)
    return float(kinetic) + float(potential)


def test_power_balance_along_trajectories(solver):
    """force . q_dot = d(T + V)/dt, the energies taken from the bodies directly (CasADi's E(z, z_dot)
    evaluated, differentiated in time by central differences)."""
    z, zd, kinetic, potential = energy_function(Machine(default_machine().geometry))
    import casadi as ca
    energy = ca.Function("energy", [z, zd], [kinetic, potential])
    x0, amplitude = np.array([0.9, 0.8, 0.95, 0.1, -0.05]), np.array([0.1, 0.05, 0.06, 0.15, 0.1])
    omega = np.array([2.0, 3.0, 2.5, 1.5, 2.2])
    worst, scale = 0.0, 0.0
    for t in np.linspace(0.0, 2.0, 9):
        x = x0 + amplitude * np.sin(omega * t)
        xd = amplitude * omega * np.cos(omega * t)
        xdd = -amplitude * omega ** 2 * np.sin(omega * t)
        result = solver.solve(x, xd, xdd)
        power = float(np.dot(result.force, result.q_dot))
        h = 1e-4
        ahead = _energy(energy, solver, x0 + amplitude * np.sin(omega * (t + h)), amplitude * omega * np.cos(omega * (t + h)))
        behind = _energy(energy, solver, x0 + amplitude * np.sin(omega * (t - h)), amplitude * omega * np.cos(omega * (t - h)))
        worst = max(worst, abs(power - (ahead - behind) / (2 * h)))
        scale = max(scale, abs(power))
    assert scale > 1.0 and worst < 1e-6 * scale + 1e-7, (worst, scale)


def test_a_static_pose_by_virtual_displacements(solver, reference):
    """At rest the forces hold gravity: f . dq = dV for every admissible displacement."""
    z, zd, _, potential = energy_function(Machine(default_machine().geometry))
    import casadi as ca
    v = ca.Function("v", [z], [potential])
    rng = np.random.default_rng(4)
    for pose, _, _ in _motions(2, 5):
        result = solver.solve(pose, np.zeros(5), np.zeros(5))
        if result.status != "ok":
            continue
        for _ in range(3):
            direction = rng.normal(size=5)
            h = 1e-6
            ends = []
            for sign in (1, -1):
                moved = solver.solve(pose + sign * h * direction, np.zeros(5), np.zeros(5))
                ends.append((float(v(_z(moved))), np.array(moved.q)))
            dv = (ends[0][0] - ends[1][0]) / (2 * h)
            dq = (ends[0][1] - ends[1][1]) / (2 * h)
            assert abs(float(np.dot(result.force, dq)) - dv) < 1e-6 * max(1.0, abs(dv))


def test_the_regressor_is_the_force(solver):
    for pose, rates, accels in _motions(3, 10):
        result = solver.solve(pose, rates, accels)
        if result.status != "ok":
            continue
        y = solver.regressor_at(pose, result.beta, result.q, rates, accels)
        assert np.allclose(y @ solver.inertial, result.force, rtol=1e-12, atol=1e-9)


def test_a_payload_adds_its_share(solver):
    payload = Payload(2.0, (0.01, -0.02, -0.1), ((0.01, 0.0, 0.0), (0.0, 0.012, 0.0), (0.0, 0.0, 0.005)))
    loaded = InverseDynamics(payload=payload)
    pose, rates, accels = next(_motions(5, 1))
    empty, full = solver.solve(pose, rates, accels), loaded.solve(pose, rates, accels)
    y = solver.regressor_at(pose, empty.beta, empty.q, rates, accels)
    assert np.allclose(np.array(full.force) - empty.force, y @ payload.parameters(), rtol=1e-12, atol=1e-9)
    assert np.max(np.abs(np.array(full.force) - empty.force)) > 1.0


@pytest.mark.parametrize("rates, accels", [([np.nan, 0, 0, 0, 0], [0] * 5), ([0] * 5, [0, 0, 1e9, 0, 0]),
                                           ([1e3, 0, 0, 0, 0], [0] * 5)])
def test_absurd_rates_and_accelerations_are_invalid_input(solver, rates, accels):
    assert solver.solve([1.0, 0.8, 1.0, 0.0, 0.0], rates, accels).status == "invalid_input"


def test_an_unreachable_pose_says_so(solver):
    result = solver.solve([50.0, 0.8, 1.0, 0.0, 0.0], [0] * 5, [0] * 5)
    assert result.status != "ok" and result.force == [0.0] * 5


def test_the_motor_torque_adds_the_drive(solver):
    pose, rates, accels = next(_motions(6, 1))
    result = solver.solve(pose, rates, accels)
    d = default_machine().drive_train
    n = np.array(d.motor_speed_per_actuator_speed())
    dyn = d.dynamics
    expected = (np.array(result.force) + np.array(dyn.rotor_inertia) * n ** 2 * np.array(result.q_ddot)
                + np.array(dyn.viscous) * np.array(result.q_dot) + np.array(dyn.coulomb) * np.sign(result.q_dot)) / n
    assert np.allclose(result.torque, expected, rtol=1e-14, atol=0)


def test_generated_c_kernels_agree_with_python(tmp_path, solver):
    header = resources.folder("generated") / "c" / "gantrytau_dynamics_kernels.h"
    source = tmp_path / "dynamics.c"
    source.write_text(f'#include "{header}"\n'
                      "void curvature(const double *pose, const double *q, const double *zd, double *out)\n"
                      "{ gt_kernel_constraint_curvature(pose, q, zd, out); }\n"
                      "void tree(const double *pose, const double *q, const double *zd, const double *zdd,\n"
                      "          const double *pi, const double *tubes, const double *g, double *out)\n"
                      "{ gt_kernel_tree_forces(pose, q, zd, zdd, pi, tubes, g, out); }\n"
                      "void regressor(const double *pose, const double *q, const double *zd, const double *zdd,\n"
                      "               const double *tubes, const double *g, double *out)\n"
                      "{ gt_kernel_tree_regressor(pose, q, zd, zdd, tubes, g, out); }\n", encoding="utf-8")
    library = tmp_path / "libdynamics.so"
    subprocess.run([c_compiler(), "-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror",
                    "-Wno-unused-function", "-shared", "-fPIC", str(source), "-o", str(library), "-lm"], check=True)
    lib = ctypes.CDLL(str(library))
    k = solver.dynamics
    rng = np.random.default_rng(9)
    worst = 0.0
    for _ in range(10):
        angles = rng.uniform(-0.4, 0.4, 3)
        pose = [*rng.uniform(0.5, 1.2, 3), np.cos(angles[0]), np.sin(angles[0]), np.cos(angles[1]),
                np.sin(angles[1]), np.cos(angles[2]), np.sin(angles[2])]
        q, zd, zdd = rng.uniform(0.0, 1.2, 5), rng.uniform(-1, 1, 11), rng.uniform(-5, 5, 11)
        pi, tubes, g = rng.uniform(0.1, 5.0, 21), [0.7, 0.6, 0.7, 0.6], [0.0, 0.0, -9.81]

        def arr(values):
            values = [float(v) for v in values]
            return (ctypes.c_double * len(values))(*values)
        for name, args, python in (("curvature", (pose, q, zd), k.constraint_curvature(pose, list(q), list(zd)).gamma),
                                   ("tree", (pose, q, zd, zdd, pi, tubes, g),
                                    k.tree_forces(pose, list(q), list(zd), list(zdd), list(pi), tubes, g).forces),
                                   ("regressor", (pose, q, zd, zdd, tubes, g),
                                    k.tree_regressor(pose, list(q), list(zd), list(zdd), tubes, g).regressor)):
            out = (ctypes.c_double * len(python))()
            getattr(lib, name)(*(arr(a) for a in args), out)
            python = np.array(python)
            worst = max(worst, float(np.max(np.abs(np.array(out[:]) - python) / np.maximum(1.0, np.abs(python)))))
    assert worst < 1e-12, worst


def test_the_command_lines_json():
    run = subprocess.run([sys.executable, "-m", "gantrytau.cli", "dynamics", "1.0", "0.8", "1.0", "0.1", "-0.1",
                          "--rates", "0.1", "0", "-0.05", "0", "0.2", "--accels", "1", "0", "0.5", "0", "0", "--json"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["status"] == "ok"
    for key in ("q", "q_dot", "q_ddot", "force", "torque"):
        assert len(out[key]) == 5 and all(np.isfinite(out[key]))
    direct = InverseDynamics().solve([1.0, 0.8, 1.0, 0.1, -0.1], [0.1, 0, -0.05, 0, 0.2], [1, 0, 0.5, 0, 0])
    assert np.allclose(out["force"], direct.force, rtol=1e-15, atol=0)
