"""Forward dynamics in actuator space (groundwork of issue 29; gantrytau/dynamics/forward.py):
forward and inverse dynamics invert each other, the actuator-space mass matrix is symmetric
positive definite and is the Hessian of CasADi's kinetic energy in q_dot, the drive's law, the
integrator's error by step halving, the energy it keeps, and issue 29 item 3's consistency check
in Python: the inverse dynamics' torques of a rest-to-rest motion, held at mid-step, driven open
loop through the forward dynamics at 1 ms."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from dynamics_reference import Machine, constraints_function, energy_function
from gantrytau.dynamics.forward import V_BAND, ForwardDynamics
from gantrytau.machine.machine import default_machine

HOME = np.array([0.6542, 0.7964, 1.0886, 0.0, 0.0])
# 50 mm from home (30, -30, 26.458 mm) and 0.05 rad in alpha and gamma
STEP = np.array([0.03, -0.03, 0.026458, 0.05, -0.05])


@pytest.fixture(scope="module")
def plant():
    return ForwardDynamics()


def _states(seed, count):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        pose = np.array([rng.uniform(0.7, 1.5), rng.uniform(0.72, 0.88), rng.uniform(0.8, 1.05),
                         rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)])
        yield pose, rng.uniform(-0.5, 0.5, 5), rng.uniform(-3.0, 3.0, 5)


def _guess(pose5, beta):
    return [pose5[0], pose5[1], pose5[2], pose5[3], beta, pose5[4]]


@pytest.mark.parametrize("backend, count", [("c", 30), ("python", 4)])
def test_forward_and_inverse_dynamics_invert_each_other(backend, count):
    plant = ForwardDynamics(backend=backend)
    inverse = plant.inverse
    rng = np.random.default_rng(7)
    seen, worst_x, worst_f = 0, 0.0, 0.0
    for pose, rates, accels in _states(3, count):
        result = inverse.solve(pose, rates, accels)
        if result.status != "ok":
            continue
        seen += 1
        guess = _guess(pose, result.beta)
        # forward(inverse(x_ddot)) = x_ddot, from the state (q, q_dot) alone
        q_ddot, m = plant.accelerations(result.q, result.q_dot, result.force, guess)
        assert np.allclose(m.pose6, guess, rtol=0, atol=1e-12)
        assert np.allclose(m.x_dot, rates, rtol=0, atol=1e-12)
        worst_x = max(worst_x, float(np.max(np.abs(q_ddot - result.q_ddot))),
                      float(np.max(np.abs(m.x_ddot(q_ddot) - accels))))
        assert np.allclose(plant.pose_accelerations(result.q, result.q_dot, result.force, guess), accels,
                           rtol=0, atol=1e-10)
        # inverse(forward(f)) = f for forces that are not a motion's
        force = rng.uniform(-500.0, 500.0, 5)
        q_ddot, m = plant.accelerations(result.q, result.q_dot, force, guess)
        again, _, z_ddot = inverse.forces_at(m.pose5, m.pose6[4], result.q, m.x_dot, m.x_ddot(q_ddot))
        assert np.allclose(z_ddot[6:], q_ddot, rtol=0, atol=1e-10)
        worst_f = max(worst_f, float(np.max(np.abs(again - force) / np.maximum(1.0, np.abs(force)))))
    assert seen >= count * 2 // 3
    assert worst_x < 1e-10, worst_x
    assert worst_f < 1e-10, worst_f


def _casadi_mass_matrix(machine, z, j5x5):
    """The Hessian of CasADi's kinetic energy in q_dot: M_q = (S J^-1)^T M_z (S J^-1), M_z the
    Hessian of T(z, z_dot) in z_dot, S = dz/dx from CasADi's own constraint Jacobian."""
    zs, zd, kinetic, _ = energy_function(machine)
    m_z = np.array(ca.Function("m_z", [zs, zd], [ca.hessian(kinetic, zd)[0]])(z, np.zeros(11)))
    zc, phi = constraints_function(machine)
    jac = np.array(ca.Function("phi_z", [zc], [ca.jacobian(phi, zc)])(z))
    ind, dep = [0, 1, 2, 3, 5], [4, 6, 7, 8, 9, 10]
    s = np.zeros((11, 5))
    s[ind] = np.eye(5)
    s[dep] = -np.linalg.solve(jac[:, dep], jac[:, ind])
    assert np.allclose(s[6:], j5x5, rtol=0, atol=1e-10)
    t = s @ np.linalg.inv(s[6:])              # dz/dq_dot
    return t.T @ m_z @ t


def test_the_mass_matrix_is_symmetric_positive_definite_and_the_energy_hessian(plant):
    machine = Machine(default_machine().geometry)
    seen, worst_symmetry, worst_casadi, smallest = 0, 0.0, 0.0, np.inf
    for pose, _, _ in _states(5, 12):
        result = plant.inverse.solve(pose, np.zeros(5), np.zeros(5))
        if result.status != "ok":
            continue
        seen += 1
        m = plant.mechanism(result.q, np.zeros(5), _guess(pose, result.beta))
        m_q = m.m_q
        scale = np.max(np.abs(m_q))
        worst_symmetry = max(worst_symmetry, float(np.max(np.abs(m_q - m_q.T)) / scale))
        eigenvalues = np.linalg.eigvalsh(0.5 * (m_q + m_q.T))
        smallest = min(smallest, float(eigenvalues[0]))
        reference = _casadi_mass_matrix(machine, m.pose6.tolist() + list(result.q), m.j5x5)
        worst_casadi = max(worst_casadi, float(np.max(np.abs(reference - m_q)) / scale))
        # and the energy the plant reports is the bodies' (no rotors: mechanism=M_q alone)
        q_dot = np.linspace(-0.2, 0.3, 5)
        assert plant.kinetic_energy(result.q, q_dot, m.pose6) == pytest.approx(
            0.5 * q_dot @ (reference + np.diag(plant.rotor)) @ q_dot, rel=1e-10)
    assert seen >= 8
    assert worst_symmetry < 1e-13, worst_symmetry
    assert smallest > 1.0, smallest          # kg: well away from singular over the sampled box
    assert worst_casadi < 1e-10, worst_casadi


def test_the_drive_law(plant):
    """(M_q + J_r n^2) q_ddot = n tau - b q_dot - c tanh(q_dot / v_band) - b_q, and motor_torque is its inverse."""
    result = plant.inverse.solve([1.0, 0.8, 1.0, 0.1, -0.1], [0.1, 0, -0.05, 0, 0.2], np.zeros(5))
    guess = _guess(result.pose, result.beta)
    tau = np.array([0.5, -1.0, 0.8, 0.3, -0.2])
    q_ddot = plant.q_ddot(result.q, result.q_dot, tau, guess)
    m = plant.mechanism(result.q, result.q_dot, guess)
    assert np.allclose(m.m_q @ q_ddot + m.b_q, plant.drive_force(tau, result.q_dot, q_ddot), rtol=0, atol=1e-9)
    assert np.allclose(plant.motor_torque(m.m_q @ q_ddot + m.b_q, result.q_dot, q_ddot), tau, rtol=0, atol=1e-12)
    # away from zero speed the plant's friction is the inverse dynamics' (sign) law
    away = np.array([0.05, -0.02, 0.01, -0.004, 0.0037])
    torque, _, _ = plant.inverse.torques(np.zeros(5), away, np.zeros(5))
    assert np.allclose(plant.motor_torque(np.zeros(5), away, np.zeros(5)), torque, rtol=1e-6, atol=0)
    # the band: within 1 % of sign beyond 2.65 v_band, 1e-6 beyond 7.3 v_band
    assert 1 - np.tanh(2.65) < 0.01 and 1 - np.tanh(7.3) < 1e-6 and V_BAND == 5e-4


def test_the_friction_band_is_resolved_at_1_ms(plant):
    """The band's rate, the largest eigenvalue of (M_q + J_r n^2)^-1 diag(c / v_band), over the
    workspace box: RK4 is stable for h lambda < 2.78."""
    worst = 0.0
    for pose, _, _ in _states(11, 10):
        result = plant.inverse.solve(pose, np.zeros(5), np.zeros(5))
        if result.status == "ok":
            worst = max(worst, plant.friction_stiffness(result.q, _guess(pose, result.beta)))
    assert 1e-3 * worst < 1.1, worst           # measured 765 1/s; stable with margin at one substep of 1 ms


def _quintic(step, duration):
    def plan(t):
        s = min(max(t / duration, 0.0), 1.0)
        p = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
        v = (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / duration
        a = (60 * s - 180 * s ** 2 + 120 * s ** 3) / duration ** 2
        return HOME + p * step, v * step, a * step
    return plan


def _drive(plant, plan, duration, dt, substeps=1, hold=True, law="plant"):
    """Open loop: the inverse dynamics' torques of the plan, at each step's mid-time (hold) or at
    every stage's time (no hold); (TCP error (m), angle error (rad), trajectory)."""
    inverse = plant.inverse
    start = inverse.solve(HOME, np.zeros(5), np.zeros(5))
    beta = [start.beta]

    def torque(t, q, q_dot):
        x, x_dot, x_ddot = plan(t + dt / 2 if hold else t)
        result = inverse.solve(x, x_dot, x_ddot, near_beta=beta[0])
        assert result.status == "ok"
        beta[0] = result.beta
        if law == "sign":        # the inverse dynamics' own drive law, sign(q_dot)
            return np.array(result.torque)
        return plant.motor_torque(result.force, result.q_dot, result.q_ddot)

    trajectory = plant.simulate(start.q, np.zeros(5), torque, duration, dt, substeps, hold)
    assert trajectory.status == "ok"
    planned = np.array([plan(t)[0] for t in trajectory.t])
    tcp = float(np.max(np.linalg.norm(trajectory.pose6[:, :3] - planned[:, :3], axis=1)))
    angles = float(np.max(np.abs(trajectory.pose6[:, [3, 5]] - planned[:, 3:])))
    return tcp, angles, trajectory


def test_rest_to_rest_open_loop_follows_the_plan(plant):
    """Issue 29 item 3 in Python: 50 mm and 0.05 rad from home over 0.5 s, torques held at mid-step,
    1 ms steps. Measured: TCP 3.9e-7 m (angles 3.9e-6 rad); at 0.5 ms a quarter: the hold's error, O(dt^2)."""
    plan = _quintic(STEP, 0.5)
    tcp, angles, trajectory = _drive(plant, plan, 0.5, 1e-3)
    assert tcp < 1e-6, tcp
    assert angles < 1e-5, angles
    assert np.max(np.abs(trajectory.q_dot[-1])) < 1e-5          # at rest at the end, to the hold's error
    half, _, _ = _drive(plant, plan, 0.5, 5e-4)
    assert 3.5 < tcp / half < 4.5, (tcp, half)                  # second order in dt
    # the integrator's own share: torques at every stage's time, 1 ms, one substep (measured 2.6e-9 m,
    # 1.0e-8 rad)
    exact, exact_angles, _ = _drive(plant, plan, 0.5, 1e-3, hold=False)
    assert exact < 1e-8 and exact_angles < 5e-8, (exact, exact_angles)


def test_the_inverse_dynamics_sign_law_drifts_open_loop(plant):
    """With the inverse dynamics' own torques (Coulomb as sign(q_dot)) the plant's regularised
    friction gives away c v_band ln 2 / a of impulse at each start and stop, which open loop
    nothing takes back: 0.85 mm at the end of the motion (measured). So the consistency check
    uses the plant's friction law, and an outside check must too (design/dynamic-plant.md)."""
    tcp, _, _ = _drive(plant, _quintic(STEP, 0.5), 0.5, 1e-3, law="sign")
    assert 1e-4 < tcp < 5e-3, tcp


def test_integrator_error_by_step_halving(plant):
    """RK4 with the torques of 1 ms steps held: substeps 1 against 2 against 4 on a fast motion
    (120 mm and 0.1 rad in 0.3 s, actuators up to 0.67 m/s). Measured global error at h = 1 ms:
    q 4.7e-8 m, q_dot 4.0e-7 m/s; at 0.5 ms 1.7e-9 m."""
    plan = _quintic(np.array([0.1, -0.05, 0.045, 0.1, -0.1]), 0.3)
    runs = [_drive(plant, plan, 0.3, 1e-3, substeps)[2] for substeps in (1, 2, 4)]
    coarse = np.max(np.abs(runs[0].q - runs[1].q)) * 16 / 15
    fine = np.max(np.abs(runs[1].q - runs[2].q)) * 16 / 15
    assert coarse < 1e-7, coarse
    assert coarse / fine > 10, (coarse, fine)                  # fourth order: 16 in theory


def test_kinetic_energy_is_kept_without_forces():
    """No torque, friction or gravity, from a fast start (0.3, -0.15, 0.15 m/s, 1.0, -0.8 rad/s):
    over 0.5 s (the platform moves 0.15 m) RK4 at 1 ms keeps T to 8.6e-9 relative (measured; 5.3e-10
    at 0.5 ms)."""
    plant = ForwardDynamics(gravity=(0.0, 0.0, 0.0), friction=False)
    start = plant.inverse.solve(HOME, [0.3, -0.15, 0.15, 1.0, -0.8], np.zeros(5))
    trajectory = plant.simulate(start.q, start.q_dot, lambda t, q, q_dot: np.zeros(5), 0.5, 1e-3)
    assert trajectory.status == "ok"
    energy = np.array([plant.kinetic_energy(q, q_dot, pose) for q, q_dot, pose in
                       zip(trajectory.q[::50], trajectory.q_dot[::50], trajectory.pose6[::50])])
    drift = float(np.max(np.abs(energy - energy[0])) / energy[0])
    assert drift < 2e-8, drift
    assert np.max(np.abs(trajectory.q[-1] - trajectory.q[0])) > 0.1


def test_simulate_stops_cleanly(plant):
    """A state FK cannot solve stops the run with its status and what was reached."""
    trajectory = plant.simulate([0.0, 0.0, 0.0, 0.1, 0.1], np.zeros(5), lambda t, q, q_dot: np.zeros(5), 0.01)
    assert trajectory.status == "not_converged" and len(trajectory.t) == 0
    start = plant.inverse.solve(HOME, np.zeros(5), np.zeros(5))
    trajectory = plant.simulate(start.q, np.zeros(5), lambda t, q, q_dot: np.array([0, 0, 0, 0, 1.9]), 1.0)
    assert trajectory.status != "ok" and 0 < len(trajectory.t) < 1001
    assert len(trajectory.tau) == len(trajectory.t) - 1
