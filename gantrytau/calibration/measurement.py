"""The measurement model: the tracker sees the TCP of forward kinematics, in its own frame.

    p_tracker = Rot(r) R0 TCP(q; theta) + t0 + dt

with the tracker's six parameters (r, dt) after the machine's 51 (gantrytau/calibration/parameters.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.calibration import model, tracker
from gantrytau.calibration.parameters import MACHINE, ErrorModel


@dataclass(frozen=True)
class Reference:
    """The tracker frame the small parameters (r, dt) are taken from."""
    rotation: np.ndarray      # R0
    translation: np.ndarray   # t0

    def frame(self, r, dt) -> tuple[np.ndarray, np.ndarray]:
        return tracker.rotation(r) @ self.rotation, self.translation + np.asarray(dt, dtype=float)


def split(parameters) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """theta (51), r (3), dt (3) of a full parameter vector (57)."""
    parameters = np.asarray(parameters, dtype=float)
    n = len(MACHINE)
    return parameters[:n], parameters[n:n + 3], parameters[n + 3:n + 6]


def predict(reference: Reference, parameters, tcp) -> np.ndarray:
    """The tracker's view (N, 3) of machine TCPs (N, 3)."""
    _, r, dt = split(parameters)
    rotation, translation = reference.frame(r, dt)
    return np.asarray(tcp) @ rotation.T + translation


def jacobian(error_model: ErrorModel, reference: Reference, parameters, q, poses6) -> np.ndarray:
    """d(p_tracker)/d(parameters), stacked: (3N, 57), rows x, y, z of each pose in turn."""
    theta, r, dt = split(parameters)
    rotation, _ = reference.frame(r, dt)
    d_pose = model.pose_jacobian(error_model, theta, q, poses6)           # (N, 6, 51)
    d_machine = np.einsum("ij,njk->nik", rotation, d_pose[:, :3, :])      # (N, 3, 51)
    seen = np.asarray(poses6)[:, :3] @ rotation.T                         # Rot(r) R0 TCP
    d_rotation = -tracker.skew(seen) @ tracker.left_jacobian(r)           # (N, 3, 3)
    d_translation = np.broadcast_to(np.eye(3), (len(seen), 3, 3))
    return np.concatenate([d_machine, d_rotation, d_translation], axis=2).reshape(-1, len(MACHINE) + 6)
