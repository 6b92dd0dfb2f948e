"""Forward dynamics in actuator space (groundwork of issue 29's dynamic plant; docs/model.md#dynamics).

The state is (q, q_dot): the encoder readings and their rates. Everything else follows from it.

1. **Pose by warm FK.** The machine's own Newton FK (Kinematics.fk) from a guess, the last pose
   reached, gives pose6 = (X, Y, Z, alpha, beta, gamma) to its residual tolerance (1e-13 m^2 on
   |Kp - Kb|^2 - L^2, about 1e-14 m). x = (X, Y, Z, alpha, gamma); x_dot = J5x5^-1 q_dot.
2. **The mechanism is affine in the accelerations.** The inverse dynamics (InverseDynamics,
   forces_at at the FK solution) gives the actuator forces f and z_ddot for pose accelerations
   x_ddot; both are affine in x_ddot:

       f      = A(x) x_ddot + c(x, x_dot)
       q_ddot = J5x5 x_ddot + a0(x, x_dot)

   c and a0 are one call with x_ddot = 0 (its force and the q part of its z_ddot: the
   constraints' curvature). A's columns are calls with x_dot = 0, gravity 0 and x_ddot = e_i,
   which give A e_i with nothing to subtract (at zero rates the velocity terms and the curvature
   vanish), so A is exact to rounding, not a difference. That is six evaluations of the
   generated tree_forces kernel through gt_inverse_dynamics_at (or its Python twin), each
   redoing the motion's 6x6 solves; the C plant should instead take the five columns of the
   mass matrix from one kernel (design/dynamic-plant.md).
3. **Actuator space.** With x_ddot = J^-1 (q_ddot - a0):

       f = M_q q_ddot + b_q,   M_q = A J^-1,   b_q = c - M_q a0

   M_q = J^-T (S^T M_z S) J^-1 with S = dz/dx the admissible motions and M_z the bodies' mass
   matrix in z: symmetric positive definite (tested, and against the Hessian of CasADi's kinetic
   energy in q_dot). b_q holds the velocity products and gravity.
4. **The drive.** At each motor the torque tau (N m) gives the actuator the force
   n tau - J_r n^2 q_ddot - b q_dot - c_C sign_reg(q_dot), n = 2 pi belt_ratio / lead (rad/m), so

       (M_q + diag(J_r n^2)) q_ddot = n tau - b q_dot - c_C sign_reg(q_dot) - b_q

   sign_reg(v) = tanh(v / V_BAND). Why V_BAND = 0.5 mm/s: tanh is within 1 % of sign(v) beyond
   2.65 V_BAND = 1.3 mm/s and within 1e-6 beyond 7.3 V_BAND = 3.6 mm/s, so along any motion of
   interest (the paths run at 50 to 500 mm/s) the friction is the true Coulomb law to rounding,
   and it differs only while an actuator passes through zero speed, where the true law is
   discontinuous and a fixed-step integrator could not resolve it anyway. Inside the band the
   friction acts as a viscous damper of c_C / V_BAND = 20,000 N s/m (carts) and 12,000 N s/m
   (telescopic links). Against the effective masses (reflected rotors 24 and 10 kg plus the
   mechanism) its rate, the largest eigenvalue of (M_q + J_r n^2)^-1 diag(c_C / V_BAND), is at
   most 765 1/s over the sampled workspace (friction_stiffness), h lambda = 0.77 at 1 ms: RK4 is
   stable (< 2.78) with one substep, which leaves 2.6e-9 m on the consistency motion with the band
   crossed at its start and stop. A tenth of the band would need about ten times the substeps.
   The impulse the band gives away at a start from rest with acceleration a is
   c_C V_BAND ln 2 / a (3.5e-3 N s for a cart at 1 m/s^2), which a velocity loop absorbs but an
   open-loop comparison does not: a torque computed with sign(q_dot) (the inverse dynamics'
   own drive law) drives this plant off a rest-to-rest motion by that impulse over the mass,
   integrated, so the consistency check uses this module's drive law (motor_torque).
5. **Integration.** Fixed-step classical RK4 in (q, q_dot) with `substeps` per step of `dt`; the
   torque is held over each step (zero-order hold at the value torque_function gives for the
   step, as an FMU's doStep holds its inputs), or evaluated at every stage (hold=False).
   Measured at h = 1 ms by substep halving (the global error is asserted in
   tests/test_forward_dynamics.py; the local one was measured step by step alike) on a move of 120 mm
   and 0.1 rad in 0.3 s with actuators to 0.67 m/s): local error of one step 1.1e-10 m in q,
   6e-8 m/s in q_dot; global error over the move 4.7e-8 m in q, 4.0e-7 m/s in q_dot (1.7e-9 m at
   0.5 ms: fourth order). With no forces the kinetic energy drifts 8.6e-9 (relative) over 0.5 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from gantrytau.dynamics.inverse import InverseDynamics, Payload, twin_forces
from gantrytau.core.abi import STATUS_NAMES

V_BAND = 5e-4          # m/s: the Coulomb friction's regularisation, tanh(q_dot / V_BAND) (see 4. above)
ZERO5 = np.zeros(5)
EYE5 = np.eye(5)
ZERO5.setflags(write=False)
EYE5.setflags(write=False)


class PlantStopped(RuntimeError):
    """FK or the Jacobian failed at a state (status: not_converged, singular, ...)."""

    def __init__(self, status: str, q):
        super().__init__(f"forward dynamics stopped: {status} at q = {list(map(float, q))}")
        self.status = status


@dataclass(frozen=True)
class Mechanism:
    """The mechanism's terms at a state (q, q_dot): f = M_q q_ddot + b_q (N at the actuators)."""
    pose6: np.ndarray      # X, Y, Z, alpha, beta, gamma
    x_dot: np.ndarray      # X, Y, Z, alpha, gamma rates
    j5x5: np.ndarray       # q_dot = J5x5 x_dot
    a_x: np.ndarray        # f = A x_ddot + c
    c_x: np.ndarray
    a0: np.ndarray         # q_ddot = J5x5 x_ddot + a0
    m_q: np.ndarray        # actuator-space mass matrix, kg
    b_q: np.ndarray        # bias: velocity products and gravity, N

    @property
    def pose5(self) -> np.ndarray:
        return self.pose6[[0, 1, 2, 3, 5]]

    def x_ddot(self, q_ddot) -> np.ndarray:
        return np.linalg.solve(self.j5x5, np.asarray(q_ddot, float) - self.a0)


@dataclass
class Trajectory:
    """simulate's result: samples at t = 0, dt, 2 dt, ... (up to where it stopped)."""
    t: np.ndarray
    q: np.ndarray          # (N, 5)
    q_dot: np.ndarray      # (N, 5)
    pose6: np.ndarray      # (N, 6) by FK
    tau: np.ndarray        # (N - 1, 5): the torque held over each step (hold) or at its start (no hold)
    status: str = "ok"
    evaluations: int = 0   # right-hand side evaluations (each one FK + 6 inverse dynamics calls)
    seconds: float = 0.0   # wall time


class ForwardDynamics:
    """The forward dynamics of one machine in actuator space, with its drive train.

    gravity overrides the mass model's (e.g. (0, 0, 0)); friction=False drops the drive's viscous and
    Coulomb terms, rotors=False its rotor inertias (the mechanism alone).

    backend "c": the plant's right-hand side (q_ddot, and simulate) is the C library's
    gt_forward_dynamics (runtime/c/gantrytau_forward_dynamics.inc: the same steps in one call), and
    the mechanism's terms (mechanism, accelerations, ...) are assembled here over its
    gt_inverse_dynamics_at; backend "python": all of it here over the Python twin. forward="python"
    with backend "c" assembles the right-hand side here too (over the C inverse dynamics), the
    route the C is tested against."""

    def __init__(self, machine=None, backend: str = "c", payload: Payload | None = None, *, gravity=None,
                 friction: bool = True, rotors: bool = True, v_band: float = V_BAND, forward: str | None = None):
        forward = backend if forward is None else forward
        if forward not in ("c", "python") or (forward == "c" and backend != "c"):
            raise ValueError(f"forward is 'c' (with backend 'c') or 'python', not {forward!r}")
        self.forward = forward
        self.inverse = InverseDynamics(machine, backend, payload)
        self.kinematics = self.inverse.kinematics
        self.gravity = list(self.inverse.gravity if gravity is None else map(float, gravity))
        drive = self.inverse.drive
        self.n = np.asarray(self.inverse.gain, float)
        self.rotor_inertia = np.asarray(drive.rotor_inertia, float) if rotors else np.zeros(5)          # kg m^2
        self.rotor = self.rotor_inertia * self.n ** 2                                                   # kg
        self.viscous = np.asarray(drive.viscous, float) if friction else np.zeros(5)                   # N s/m
        self.coulomb = np.asarray(drive.coulomb, float) if friction else np.zeros(5)                   # N
        self.peak_torque = np.asarray(drive.peak_torque, float)
        if not v_band > 0.0:
            raise ValueError("v_band must be > 0 m/s")
        self.v_band = float(v_band)
        self._guess = None

    # ------------------------------------------------------------------ the mechanism

    def _forces(self, pose5, beta, q, rates, accels, gravity):
        """(force, z_dot, z_ddot) with the gravity given."""
        inv = self.inverse
        if inv.c is None:
            return twin_forces(inv.kernels, inv.dynamics, pose5, beta, q, rates, accels, inv.inertial, inv.tubes,
                               gravity)
        status, result = inv.c.inverse_dynamics_at(pose5, beta, q, rates, accels, inv.inertial, inv.tubes, gravity)
        if status != 0:
            raise PlantStopped(STATUS_NAMES[status], q)
        r, a = list(map(float, rates)), list(map(float, accels))
        z_dot = np.array([*r[:4], result.beta_dot, r[4], *result.q_dot])
        z_ddot = np.array([*a[:4], result.beta_ddot, a[4], *result.q_ddot])
        return np.array(result.force[:]), z_dot, z_ddot

    def pose(self, q, guess6=None) -> np.ndarray:
        """pose6 by FK from guess6 (default: the last pose this object reached, else home)."""
        guess = self._guess if guess6 is None else guess6
        fk = self.kinematics.fk(list(map(float, q)), None if guess is None else list(map(float, guess)))
        if fk.status != "ok":
            raise PlantStopped(fk.status, q)
        pose6 = np.array(fk.pose)
        if guess is not None:   # FK wraps the angles to (-pi, pi]: keep them continuous with the guess
            pose6[3:] = np.asarray(guess, float)[3:] + np.remainder(pose6[3:] - np.asarray(guess, float)[3:] + math.pi,
                                                                     2 * math.pi) - math.pi
        self._guess = pose6
        return pose6

    def mechanism(self, q, q_dot, guess6=None) -> Mechanism:
        q, q_dot = np.asarray(q, float), np.asarray(q_dot, float)
        pose6 = self.pose(q, guess6)
        pose5, beta = pose6[[0, 1, 2, 3, 5]].tolist(), float(pose6[4])
        status, j5, _ = self.kinematics.jacobians_at(pose5, beta, q.tolist())
        if status != "ok":
            raise PlantStopped(status, q)
        j = np.array(j5)
        x_dot = np.linalg.solve(j, q_dot)
        c_x, _, z_ddot = self._forces(pose5, beta, q, x_dot, ZERO5, self.gravity)
        a0 = z_ddot[6:]
        zero_g = [0.0, 0.0, 0.0]
        a_x = np.column_stack([self._forces(pose5, beta, q, ZERO5, EYE5[i], zero_g)[0] for i in range(5)])
        m_q = a_x @ np.linalg.inv(j)
        return Mechanism(pose6, x_dot, j, a_x, c_x, a0, m_q, c_x - m_q @ a0)

    def mass_matrix(self, q, guess6=None) -> np.ndarray:
        """M_q (kg), the mechanism's, without the rotors."""
        return self.mechanism(q, ZERO5, guess6).m_q

    def accelerations(self, q, q_dot, force, guess6=None) -> tuple[np.ndarray, Mechanism]:
        """q_ddot of the mechanism alone under actuator forces (N): M_q q_ddot = f - b_q."""
        m = self.mechanism(q, q_dot, guess6)
        return np.linalg.solve(m.m_q, np.asarray(force, float) - m.b_q), m

    def pose_accelerations(self, q, q_dot, force, guess6=None) -> np.ndarray:
        """x_ddot under actuator forces: A x_ddot = f - c."""
        m = self.mechanism(q, q_dot, guess6)
        return np.linalg.solve(m.a_x, np.asarray(force, float) - m.c_x)

    # ------------------------------------------------------------------ the drive

    def friction(self, q_dot) -> np.ndarray:
        """N at the actuators: b q_dot + c tanh(q_dot / v_band)."""
        q_dot = np.asarray(q_dot, float)
        return self.viscous * q_dot + self.coulomb * np.tanh(q_dot / self.v_band)

    def drive_force(self, tau, q_dot, q_ddot) -> np.ndarray:
        """The force the drive gives the mechanism: n tau - J_r n^2 q_ddot - friction."""
        return self.n * np.asarray(tau, float) - self.rotor * np.asarray(q_ddot, float) - self.friction(q_dot)

    def motor_torque(self, force, q_dot, q_ddot) -> np.ndarray:
        """The torque this plant needs for a mechanism force: the inverse of drive_force (the inverse
        dynamics' own torques use sign(q_dot) instead of the regularised friction)."""
        return (np.asarray(force, float) + self.rotor * np.asarray(q_ddot, float) + self.friction(q_dot)) / self.n

    def q_ddot(self, q, q_dot, tau, guess6=None) -> np.ndarray:
        """The plant's right-hand side: (M_q + J_r n^2) q_ddot = n tau - friction - b_q (in C with
        forward "c": gt_forward_dynamics, the pose by FK from the same guess)."""
        if self.forward == "c":
            return self._q_ddot_c(q, q_dot, tau, guess6)
        m = self.mechanism(q, q_dot, guess6)
        rhs = self.n * np.asarray(tau, float) - self.friction(q_dot) - m.b_q
        return np.linalg.solve(m.m_q + np.diag(self.rotor), rhs)

    def _q_ddot_c(self, q, q_dot, tau, guess6=None) -> np.ndarray:
        pose6, q_ddot, _, _ = self.terms_c(q, q_dot, tau, self._guess if guess6 is None else guess6)
        self._guess = pose6
        return q_ddot

    def terms_c(self, q, q_dot, tau, guess6=None):
        """gt_forward_dynamics' outputs: (pose6, q_ddot, M_q, b_q) (numpy), PlantStopped on a status."""
        inv = self.inverse
        status, pose6, q_ddot, m_q, b_q = inv.c.forward_dynamics(
            None if guess6 is None else list(map(float, guess6)), list(map(float, q)), list(map(float, q_dot)),
            list(map(float, tau)), inv.inertial, inv.tubes, self.gravity, self.rotor_inertia.tolist(),
            self.viscous.tolist(), self.coulomb.tolist(), self.v_band, self.n.tolist())
        if status != 0:
            raise PlantStopped(STATUS_NAMES[status], q)
        return np.array(pose6), np.array(q_ddot), m_q, np.array(b_q)

    def kinetic_energy(self, q, q_dot, guess6=None) -> float:
        """J: 1/2 q_dot^T (M_q + J_r n^2) q_dot (the rotors' with rotors=True)."""
        q_dot = np.asarray(q_dot, float)
        m = self.mass_matrix(q, guess6) + np.diag(self.rotor)
        return 0.5 * float(q_dot @ m @ q_dot)

    def friction_stiffness(self, q, guess6=None) -> float:
        """1/s: the largest eigenvalue of (M_q + J_r n^2)^-1 diag(c / v_band), the friction band's
        rate, which the substep must resolve (RK4: h lambda < 2.78 for stability)."""
        m = self.mass_matrix(q, guess6) + np.diag(self.rotor)
        return float(np.max(np.real(np.linalg.eigvals(np.linalg.solve(m, np.diag(self.coulomb / self.v_band))))))

    # ------------------------------------------------------------------ integration

    def simulate(self, q0, q_dot0, torque_function: Callable, t_end: float, dt: float = 1e-3, substeps: int = 1,
                 hold: bool = True) -> Trajectory:
        """RK4 from (q0, q_dot0) to t_end in steps of dt, each of `substeps` RK4 steps.
        hold=True: tau = torque_function(t, q, q_dot) once per step at its start t (the plant's state
        then), held over the step; hold=False: evaluated at every RK4 stage (t, q, q_dot of the stage).
        Stops (status) where FK or the Jacobian fails."""
        import time
        start = time.perf_counter()
        steps = int(round(t_end / dt))
        h = dt / substeps
        q, qd = np.array(q0, float), np.array(q_dot0, float)
        self._guess = None
        ts, qs, qds, poses, taus = [], [], [], [], []
        count = 0
        status = "ok"

        def rhs(t, q, qd, tau):
            nonlocal count
            count += 1
            torque = tau if tau is not None else torque_function(t, q, qd)
            return qd, self.q_ddot(q, qd, torque)

        try:
            poses.append(self.pose(q))
            ts.append(0.0)
            qs.append(q.copy())
            qds.append(qd.copy())
            for k in range(steps):
                t0 = k * dt
                tau = np.asarray(torque_function(t0, q, qd), float) if hold else None
                taus.append(tau if hold else np.asarray(torque_function(t0, q, qd), float))
                for s in range(substeps):
                    t = t0 + s * h
                    k1q, k1v = rhs(t, q, qd, tau)
                    k2q, k2v = rhs(t + h / 2, q + h / 2 * k1q, qd + h / 2 * k1v, tau)
                    k3q, k3v = rhs(t + h / 2, q + h / 2 * k2q, qd + h / 2 * k2v, tau)
                    k4q, k4v = rhs(t + h, q + h * k3q, qd + h * k3v, tau)
                    q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
                    qd = qd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
                ts.append((k + 1) * dt)
                qs.append(q.copy())
                qds.append(qd.copy())
                poses.append(self.pose(q))
        except PlantStopped as stop:
            status = stop.status
        taus = taus[:max(len(ts) - 1, 0)]
        return Trajectory(np.array(ts), np.array(qs).reshape(-1, 5), np.array(qds).reshape(-1, 5),
                          np.array(poses).reshape(-1, 6), np.array(taus).reshape(-1, 5), status, count,
                          time.perf_counter() - start)


def simulate(q0, q_dot0, torque_function: Callable, t_end: float, dt: float = 1e-3, substeps: int = 1,
             hold: bool = True, plant: ForwardDynamics | None = None) -> Trajectory:
    """ForwardDynamics().simulate (the package's machine with its drive train) unless a plant is given."""
    return (plant or ForwardDynamics()).simulate(q0, q_dot0, torque_function, t_end, dt, substeps, hold)
