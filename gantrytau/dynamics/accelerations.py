"""Accelerations of the whole mechanism at a pose (issue 28 item 2; docs/model.md#dynamics):
q_ddot and beta_ddot, the platform's angular velocity and acceleration, and every link's angular
acceleration and joint accelerations, from the pose, its rates and its accelerations (X, Y, Z,
alpha, gamma), beta eliminated.

The dependent rates and accelerations of z = (X, Y, Z, alpha, beta, gamma, q1..q5) come from the
constraints: Phi_dep z_dep' = -Phi_x x' and Phi_dep z_dep'' = -Phi_x x'' - gamma (gamma, the
velocity product terms of Phi'', is the generated constraint_curvature kernel).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.kinematics.python_twin import trig_pose
from gantrytau.model.rotation import rotation_matrix

X_COLUMNS = (0, 1, 2, 3, 5)     # X, Y, Z, alpha, gamma among the pose6 (X, Y, Z, alpha, beta, gamma)
LINKS = "ABCDEF"
CART_OF_LINK = {"A": 1, "B": 2, "C": 2, "D": 3, "E": 3, "F": 3}


@dataclass(frozen=True)
class Motion:
    """The rates and accelerations of z at an IK solution, and the constraint matrices."""
    z_dot: np.ndarray        # (11,) X, Y, Z, alpha, beta, gamma, q1..q5
    z_ddot: np.ndarray
    phi_dep: np.ndarray      # dPhi/d(beta, q1..q5), 6x6
    phi_x: np.ndarray        # dPhi/d(X, Y, Z, alpha, gamma), 6x5

    @property
    def admissible(self) -> np.ndarray:
        """d(beta, q1..q5)/dx (6x5): row 0 is dbeta/dx, rows 1..5 the Jacobian J5x5."""
        return -np.linalg.solve(self.phi_dep, self.phi_x)


def motion(kernels, dynamics_kernels, trig, q, rates, accels) -> Motion:
    dphi_dpose = np.array(kernels.constraints(trig, q).dphi_dpose).reshape(6, 6)
    dphi_dq = np.array(kernels.constraints_dq(trig, q).dphi_dq).reshape(6, 5)
    phi_x = dphi_dpose[:, X_COLUMNS]
    phi_dep = np.column_stack([dphi_dpose[:, 4], dphi_dq])
    rates, accels = np.asarray(rates, dtype=float), np.asarray(accels, dtype=float)
    dep_dot = -np.linalg.solve(phi_dep, phi_x @ rates)
    z_dot = np.array([*rates[:4], dep_dot[0], rates[4], *dep_dot[1:]])
    gamma = np.array(dynamics_kernels.constraint_curvature(trig, q, list(z_dot)).gamma)
    dep_ddot = -np.linalg.solve(phi_dep, phi_x @ accels + gamma)
    z_ddot = np.array([*accels[:4], dep_ddot[0], accels[4], *dep_ddot[1:]])
    return Motion(z_dot, z_ddot, phi_dep, phi_x)


@dataclass(frozen=True)
class Accelerations:
    beta_ddot: float
    q_ddot: list[float]
    platform_angular_velocity: list[float]       # rad/s, world frame
    platform_angular_acceleration: list[float]   # rad/s^2, world frame
    link_angular_acceleration: list[list[float]]  # A..F, rad/s^2 ((u x u'') / |u|^2 - 2 (u . u') / |u|^2 omega)
    platform_joint_acceleration: list[list[float]]
    base_joint_acceleration: list[list[float]]

    def as_dict(self) -> dict:
        return {"beta_ddot": self.beta_ddot, "q_ddot": self.q_ddot,
                "platform_angular_velocity": self.platform_angular_velocity,
                "platform_angular_acceleration": self.platform_angular_acceleration,
                "links": {name: {"angular_acceleration": self.link_angular_acceleration[i],
                                 "platform_joint_acceleration": self.platform_joint_acceleration[i],
                                 "base_joint_acceleration": self.base_joint_acceleration[i]}
                          for i, name in enumerate(LINKS)}}


def _rx(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def _rz(g):
    return np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])


def platform_rotation_rates(alpha, beta, gamma, rates3, accels3):
    """omega and omega' of R = Rx(alpha) Rz(gamma) Ry(beta): it turns about x, Rx z and Rx Rz y at
    alpha', gamma', beta' (rates3 and accels3 in that order: alpha, gamma, beta)."""
    a_alpha = np.array([1.0, 0.0, 0.0])
    a_gamma = _rx(alpha) @ np.array([0.0, 0.0, 1.0])
    a_beta = _rx(alpha) @ _rz(gamma) @ np.array([0.0, 1.0, 0.0])
    wa, wg, wb = rates3
    omega = a_alpha * wa + a_gamma * wg + a_beta * wb
    d_gamma = np.cross(a_alpha * wa, a_gamma)                # the axes turn with what precedes them
    d_beta = np.cross(a_alpha * wa + a_gamma * wg, a_beta)
    omega_dot = a_alpha * accels3[0] + a_gamma * accels3[1] + a_beta * accels3[2] + d_gamma * wg + d_beta * wb
    return omega, omega_dot


def accelerations(machine, pose5, beta, q, rates, accels) -> Accelerations:
    """At an IK solution (pose5, beta, q) with the pose's rates and accelerations."""
    trig = trig_pose(list(pose5), beta)
    m = motion(machine.kernels, machine.dynamics_kernels, trig, list(q), rates, accels)
    zd, zdd = m.z_dot, m.z_ddot
    omega, omega_dot = platform_rotation_rates(pose5[3], beta, pose5[4], (zd[3], zd[5], zd[4]), (zdd[3], zdd[5], zdd[4]))
    rotation = np.array(rotation_matrix(pose5[3], beta, pose5[4]))
    geometry = machine.geometry
    tcp, tcp_dot, tcp_ddot = np.asarray(pose5[:3], float), zd[:3], zdd[:3]
    angular, platform_joints, base_joints = [], [], []
    for name in LINKS:
        link = geometry.link(name)
        cart = CART_OF_LINK[name]
        d = np.array([float(v) for v in geometry.direction(cart)])
        r = rotation @ np.array([float(v) for v in link.platform_offset])
        kp = tcp + r
        kp_dot = tcp_dot + np.cross(omega, r)
        kp_ddot = tcp_ddot + np.cross(omega_dot, r) + np.cross(omega, np.cross(omega, r))
        kb = np.array([float(v) for v in link.base_offset]) + (q[cart - 1] + float(geometry.encoder_offset(cart))) * d
        kb_dot, kb_ddot = zd[5 + cart] * d, zdd[5 + cart] * d
        u, u_dot, u_ddot = kp - kb, kp_dot - kb_dot, kp_ddot - kb_ddot
        uu = float(u @ u)
        w = np.cross(u, u_dot) / uu
        angular.append((np.cross(u, u_ddot) / uu - 2.0 * float(u @ u_dot) / uu * w).tolist())
        platform_joints.append(kp_ddot.tolist())
        base_joints.append(kb_ddot.tolist())
    return Accelerations(float(zdd[4]), zdd[6:].tolist(), omega.tolist(), omega_dot.tolist(), angular,
                         platform_joints, base_joints)
