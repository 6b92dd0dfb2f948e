"""The laser tracker's frame: p_tracker = R p_machine + t, with R = Rot(r) R0 and t = t0 + dt
near a reference frame (R0, t0) found by a rigid fit, so the estimated r and dt stay small."""
from __future__ import annotations

import numpy as np


def skew(v) -> np.ndarray:
    """[v]x, rows for each of (..., 3) vectors."""
    v = np.asarray(v, dtype=float)
    zero = np.zeros(v.shape[:-1])
    return np.stack([np.stack([zero, -v[..., 2], v[..., 1]], -1),
                     np.stack([v[..., 2], zero, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], zero], -1)], -2)


def rotation(r) -> np.ndarray:
    """exp([r]x) (Rodrigues), exact at r = 0."""
    r = np.asarray(r, dtype=float)
    angle = float(np.linalg.norm(r))
    k = skew(r)
    if angle < 1e-8:
        return np.eye(3) + k + k @ k / 2.0
    return np.eye(3) + np.sin(angle) / angle * k + (1.0 - np.cos(angle)) / angle ** 2 * k @ k


def left_jacobian(r) -> np.ndarray:
    """J_l(r), so that d(exp([r]x) v)/dr = -[exp([r]x) v]x J_l(r)."""
    r = np.asarray(r, dtype=float)
    angle = float(np.linalg.norm(r))
    k = skew(r)
    if angle < 1e-6:
        return np.eye(3) + k / 2.0 + k @ k / 6.0
    return (np.eye(3) + (1.0 - np.cos(angle)) / angle ** 2 * k
            + (angle - np.sin(angle)) / angle ** 3 * k @ k)


def rigid_fit(machine_points, tracker_points) -> tuple[np.ndarray, np.ndarray]:
    """R, t minimising sum |R m + t - p|^2 (Kabsch, a proper rotation)."""
    m = np.asarray(machine_points, dtype=float)
    p = np.asarray(tracker_points, dtype=float)
    mc, pc = m.mean(axis=0), p.mean(axis=0)
    u, _, vt = np.linalg.svd((m - mc).T @ (p - pc))
    flip = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    r = vt.T @ np.diag([1.0, 1.0, flip]) @ u.T
    return r, pc - r @ mc


def homogeneous(r, t) -> np.ndarray:
    """The 4x4 matrix T with p_tracker = T p_machine."""
    out = np.eye(4)
    out[:3, :3] = r
    out[:3, 3] = t
    return out
