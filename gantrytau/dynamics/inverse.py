"""Inverse dynamics at a pose: the actuator forces and motor torques a motion needs (issue 28;
docs/model.md#dynamics), assembled from the generated kernels (gantrytau/derive/dynamics_expressions.py).

1. The IK solution (beta, q) of the pose on its branch, and the Jacobians' status (a singular
   J5x5 is `singular`).
2. The dependent rates and accelerations of z = (X, Y, Z, alpha, beta, gamma, q1..q5): with the
   constraints' derivatives split into the independent x = (X, Y, Z, alpha, gamma) and the
   dependent (beta, q), Phi_dep z_dep' = -Phi_x x' and Phi_dep z_dep'' = -Phi_x x'' - gamma.
3. The bodies' generalized forces Q_z (the tree_forces kernel) and
   f = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta), with [dbeta/dx; J5x5] = -Phi_dep^-1 Phi_x.
4. The motor torque adds the drive: torque = (f + J_rotor n^2 q'' + b q' + c sign(q')) / n,
   n = 2 pi belt_ratio / lead (rad/m); sign(q') is 0 for |q'| <= COULOMB_REST (at rest).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gantrytau.core.abi import STATUS_NAMES, SETTING
from gantrytau.core.errors import UserError
from gantrytau.dynamics.accelerations import X_COLUMNS, motion
from gantrytau.kinematics.api import Kinematics, mode_to_int
from gantrytau.kinematics.backends import dynamics_backend
from gantrytau.kinematics.python_twin import trig_pose

# |rate| and |acceleration| bounds of an input (m/s, rad/s; m/s^2, rad/s^2): beyond them a value is
# not a motion of this machine but a unit error (invalid_input); the C's GT_MAX_RATE, GT_MAX_ACCEL
MAX_RATE = SETTING["MAX_RATE"]
MAX_ACCEL = SETTING["MAX_ACCEL"]
# m/s: an actuator slower than this is at rest for Coulomb friction (sign 0), so that a rate that is
# zero but for rounding (1e-15 along a move of the other axes) does not switch on the full friction
COULOMB_REST = 1e-9


class MassModelMissing(UserError):
    """The machine has no mass model (its geometry file has no [dynamics] table) or no drive dynamics."""


@dataclass(frozen=True)
class DynamicsResult:
    pose: tuple[float, ...]
    rates: tuple[float, ...]
    accels: tuple[float, ...]
    status: str
    beta: float | None
    q: list[float]
    q_dot: list[float]
    q_ddot: list[float]
    beta_dot: float
    beta_ddot: float
    force: list[float]          # N at each actuator: what the mechanism needs
    torque: list[float]         # N m at each motor: the force plus the drive
    motor_speed: list[float]    # rad/s
    power: list[float]          # W at each motor

    def as_dict(self) -> dict:
        return {"pose": list(self.pose), "rates": list(self.rates), "accels": list(self.accels),
                "status": self.status, "beta": self.beta, "q": self.q, "q_dot": self.q_dot, "q_ddot": self.q_ddot,
                "beta_dot": self.beta_dot, "beta_ddot": self.beta_ddot, "force": self.force, "torque": self.torque,
                "motor_speed": self.motor_speed, "power": self.power}


@dataclass(frozen=True)
class Payload:
    """A payload on the platform: its mass (kg), centre of mass (m, platform frame, from the TCP)
    and inertia about its centre of mass (kg m^2, platform frame): added to the platform's."""
    mass: float
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)
    inertia: tuple[tuple[float, ...], ...] = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def parameters(self) -> np.ndarray:
        """Its share of the 21 inertial parameters (the platform's 10; the rest 0)."""
        c = np.asarray(self.com, dtype=float)
        inertia = np.asarray(self.inertia, dtype=float) + self.mass * (c @ c * np.eye(3) - np.outer(c, c))
        out = np.zeros(21)
        out[11] = self.mass
        out[12:15] = self.mass * c
        out[15:21] = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        return out


def _zeros(pose, rates, accels, status) -> DynamicsResult:
    z = [0.0] * 5
    return DynamicsResult(tuple(pose), tuple(rates), tuple(accels), status, None, list(z), list(z), list(z), 0.0, 0.0,
                          list(z), list(z), list(z), list(z))


def twin_forces(kernels, dynamics_kernels, pose5, beta, q, rates, accels, inertial, tubes, gravity):
    """The Python twin: (force, z_dot, z_ddot) at an IK solution (pose5, beta, q) from the generated
    Python kernels, with the inertial parameters, tube lengths and gravity given (as the C's
    gt_inverse_dynamics_at takes them)."""
    trig = trig_pose(list(pose5), beta)
    q = list(q)
    m = motion(kernels, dynamics_kernels, trig, q, rates, accels)
    tree = np.array(dynamics_kernels.tree_forces(trig, q, list(m.z_dot), list(m.z_ddot), list(inertial),
                                                 list(tubes), list(gravity)).forces)
    admissible = m.admissible                          # rows beta, q1..q5; columns x
    dbeta_dx, j5x5 = admissible[0], admissible[1:]
    force = tree[6:] + np.linalg.solve(j5x5.T, tree[list(X_COLUMNS)] + dbeta_dx * tree[4])
    return force, m.z_dot, m.z_ddot


def _z_from_c(result, rates, accels):
    """z_dot and z_ddot (11: X, Y, Z, alpha, beta, gamma, q1..q5) of a gt_dynamics and the x rates
    and accelerations it was given."""
    r, a = list(map(float, rates)), list(map(float, accels))
    return (np.array([*r[:4], result.beta_dot, r[4], *result.q_dot]),
            np.array([*a[:4], result.beta_ddot, a[4], *result.q_ddot]))


class InverseDynamics:
    """The inverse dynamics of one machine (its kernels, mass model and drive train)."""

    def __init__(self, machine=None, backend: str = "c", payload: Payload | None = None):
        self.kinematics = Kinematics(backend, machine=machine)
        self.machine = self.kinematics.machine
        geometry, drive = self.machine.geometry, self.machine.drive_train
        if getattr(geometry, "mass_model", None) is None:
            raise MassModelMissing(f"{geometry.source_file}: no [dynamics] table: the inverse dynamics needs the "
                                   "masses (docs/model.md#mass-model)")
        if getattr(drive, "dynamics", None) is None:
            raise MassModelMissing(f"{self.machine.drive_train_file}: no [dynamics] table: the motor torques need "
                                   "the rotor inertias, friction and torque ratings (docs/model.md#mass-model)")
        masses = geometry.mass_model
        self.inertial = np.array(masses.inertial_parameters(), dtype=float)
        if payload is not None:
            self.inertial = self.inertial + payload.parameters()
        self.tubes = [float(v) for v in masses.tube_lengths()]
        self.gravity = [float(v) for v in masses.gravity]
        self.drive = drive.dynamics
        self.gain = np.array(drive.motor_speed_per_actuator_speed())   # n, rad/m
        self.dynamics = self.machine.dynamics_kernels
        self.kernels = self.machine.kernels
        # backend "c": the machine's gt_inverse_dynamics(_at); "python": twin_forces
        self.backend = backend
        self.c = dynamics_backend(self.machine, backend)

    def forces_at(self, pose5, beta, q, rates, accels, inertial=None):
        """(force, z_dot, z_ddot) at an IK solution: the actuator forces (N) of the mechanism. With
        either backend z_dot and z_ddot are those of z = (X, Y, Z, alpha, beta, gamma, q1..q5); a pose
        C refuses raises ValueError with its status."""
        inertial = self.inertial if inertial is None else inertial
        if self.c is None:
            return twin_forces(self.kernels, self.dynamics, pose5, beta, q, rates, accels, inertial, self.tubes,
                               self.gravity)
        status, result = self.c.inverse_dynamics_at(pose5, beta, q, rates, accels, inertial, self.tubes, self.gravity)
        if status != 0:
            raise ValueError(f"gt_inverse_dynamics_at: {STATUS_NAMES[status]}")
        z_dot, z_ddot = _z_from_c(result, rates, accels)
        return np.array(result.force[:]), z_dot, z_ddot

    def regressor_at(self, pose5, beta, q, rates, accels) -> np.ndarray:
        """Y (5 x 21) with force = Y pi at an IK solution, pi the inertial parameters."""
        if self.c is not None:
            status, y = self.c.inverse_dynamics_regressor_at(pose5, beta, q, rates, accels, self.tubes, self.gravity)
            if status != 0:
                raise ValueError(f"gt_inverse_dynamics_regressor_at: {STATUS_NAMES[status]}")
            return y
        trig = trig_pose(list(pose5), beta)
        q = list(q)
        m = motion(self.kernels, self.dynamics, trig, q, rates, accels)
        y_z = np.array(self.dynamics.tree_regressor(trig, q, list(m.z_dot), list(m.z_ddot), self.tubes,
                                                    self.gravity).regressor).reshape(11, 21)
        admissible = m.admissible
        dbeta_dx, j5x5 = admissible[0], admissible[1:]
        return y_z[6:] + np.linalg.solve(j5x5.T, y_z[list(X_COLUMNS)] + np.outer(dbeta_dx, y_z[4]))

    def torques(self, force, q_dot, q_ddot):
        """Motor torques (N m), motor speeds (rad/s) and powers (W) for actuator forces."""
        d = self.drive
        n = self.gain
        q_dot, q_ddot = np.asarray(q_dot, float), np.asarray(q_ddot, float)
        moving = np.where(np.abs(q_dot) > COULOMB_REST, np.sign(q_dot), 0.0)
        friction = np.asarray(d.viscous) * q_dot + np.asarray(d.coulomb) * moving
        torque = (np.asarray(force) + np.asarray(d.rotor_inertia) * n ** 2 * q_ddot + friction) / n
        speed = n * q_dot
        return torque, speed, torque * speed

    def solve(self, pose5, rates, accels, mode: str = "000", near_beta: float | None = None) -> DynamicsResult:
        pose5, rates, accels = list(pose5), list(rates), list(accels)
        if (len(rates) != 5 or len(accels) != 5 or not all(math.isfinite(v) and abs(v) <= MAX_RATE for v in rates)
                or not all(math.isfinite(v) and abs(v) <= MAX_ACCEL for v in accels)):
            return _zeros(pose5, rates, accels, "invalid_input")
        if self.c is not None:
            return self._solve_c(pose5, rates, accels, mode, near_beta)
        jacobian = self.kinematics.jacobian(pose5, mode, near_beta)
        if jacobian.status != "ok":
            return _zeros(pose5, rates, accels, jacobian.status)
        beta, q = jacobian.beta, list(jacobian.q)
        force, z_dot, z_ddot = self.forces_at(pose5, beta, q, rates, accels)
        return self._result(pose5, rates, accels, beta, q, force, z_dot[6:], z_ddot[6:], z_dot[4], z_ddot[4])

    def _solve_c(self, pose5, rates, accels, mode, near_beta) -> DynamicsResult:
        """gt_inverse_dynamics (the principal IK in C); tracking from near_beta: the kinematics' IK,
        then gt_inverse_dynamics_at."""
        if near_beta is None:
            status, _, result = self.c.inverse_dynamics(pose5, rates, accels, mode_to_int(mode), self.inertial,
                                                        self.tubes, self.gravity)
        else:
            ik = self.kinematics.ik(pose5, mode, near_beta)
            if ik.status != "ok":
                return _zeros(pose5, rates, accels, ik.status)
            status, result = self.c.inverse_dynamics_at(ik.pose, ik.solutions[0].beta, ik.solutions[0].q, rates,
                                                        accels, self.inertial, self.tubes, self.gravity)
        if status != 0:
            return _zeros(pose5, rates, accels, STATUS_NAMES[status])
        return self._result(pose5, rates, accels, result.beta, list(result.q), np.array(result.force[:]),
                            np.array(result.q_dot[:]), np.array(result.q_ddot[:]), result.beta_dot, result.beta_ddot)

    def _result(self, pose5, rates, accels, beta, q, force, q_dot, q_ddot, beta_dot, beta_ddot) -> DynamicsResult:
        torque, speed, power = self.torques(force, q_dot, q_ddot)
        if not (np.isfinite(force).all() and np.isfinite(torque).all()):
            return _zeros(pose5, rates, accels, "singular")
        return DynamicsResult(tuple(pose5), tuple(rates), tuple(accels), "ok", beta, q, q_dot.tolist(),
                              q_ddot.tolist(), float(beta_dot), float(beta_ddot), force.tolist(), torque.tolist(),
                              speed.tolist(), power.tolist())


@dataclass(frozen=True)
class DynamicsBatch:
    """inverse_dynamics_batch's results, one row per motion: status names (N,), and arrays q,
    q_dot, q_ddot, force, torque, motor_speed, power (N, 5), beta, beta_dot, beta_ddot (N,); zeros
    where the status is not "ok"."""
    status: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    q_dot: np.ndarray
    q_ddot: np.ndarray
    beta_dot: np.ndarray
    beta_ddot: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    motor_speed: np.ndarray
    power: np.ndarray


def inverse_dynamics(pose, rates, accels, mode: str = "000", near_beta: float | None = None, machine=None,
                     backend: str = "c", payload: Payload | None = None) -> DynamicsResult:
    """The actuator forces and motor torques of one motion (pose X, Y, Z, alpha, gamma, its rates
    and accelerations) on a machine (default: the package's), as `gantrytau dynamics` prints them."""
    return InverseDynamics(machine, backend, payload).solve(pose, rates, accels, mode, near_beta)


def inverse_dynamics_batch(poses, rates, accels, mode: str = "000", machine=None, backend: str = "c",
                           payload: Payload | None = None) -> DynamicsBatch:
    """inverse_dynamics of each row of poses, rates and accels ((N, 5) each), on the principal
    branch of `mode`: a DynamicsBatch."""
    poses, rates, accels = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (poses, rates, accels))
    if not (poses.shape == rates.shape == accels.shape) or poses.shape[1:] != (5,):
        raise ValueError(f"poses, rates and accels must be (N, 5) arrays of one N, got {poses.shape}, {rates.shape}, "
                         f"{accels.shape}")
    solver = InverseDynamics(machine, backend, payload)
    results = [solver.solve(p, r, a, mode) for p, r, a in zip(poses, rates, accels)]

    def rows(field):
        values = [getattr(r, field) for r in results]
        return np.array([0.0 if v is None else v for v in values] if field == "beta" else values,
                        dtype=float).reshape(len(results), -1)
    return DynamicsBatch(np.array([r.status for r in results]), rows("beta").ravel(),
                         rows("q"), rows("q_dot"), rows("q_ddot"), rows("beta_dot").ravel(), rows("beta_ddot").ravel(),
                         rows("force"), rows("torque"), rows("motor_speed"), rows("power"))
