"""Forward kinematics and the identification Jacobian with the geometry as run-time inputs
(docs/guides/calibration.md#model).

The six link constraints Phi(pose, q, theta) = 0 tie the six pose coordinates (X, Y, Z, alpha,
gamma, beta) to the five readings; forward kinematics is Newton on them. By the implicit function
theorem d(pose)/d(theta) = -(dPhi/dpose)^-1 dPhi/dtheta, and the TCP's rows of it are the
identification Jacobian (checked against CasADi's AD and finite differences in the tests).

Forward kinematics stays on the machine's branch by continuation: from a known solution (the
home pose and its readings) the readings are walked to the target in steps, each solved from
the last, so Newton never jumps to another assembly mode as a cold start from home can.
"""
from __future__ import annotations

import numpy as np

from gantrytau.calibration import identification_kernel as kernel
from gantrytau.calibration.parameters import (BASE, FIXED_LINKS, LENGTHS, OFFSETS, PLATFORM, TILTS, MACHINE,
                                              ErrorModel)
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS

NEWTON_STEPS = 40
NEWTON_TOLERANCE = 1e-13          # m or rad: the step that ends Newton
CONTINUATION_STEPS = 8           # readings walked from the start to the target in this many steps
RESIDUAL_TOLERANCE = 1e-18        # m^2 per constraint, squared sum, that counts as solved


class ForwardKinematicsError(UserError):
    """Readings with no solution on the machine's branch near the continuation path."""


def trig_pose(poses6: np.ndarray) -> np.ndarray:
    """(N, 6) poses X, Y, Z, alpha, gamma, beta -> (N, 9) X, Y, Z, cos/sin alpha, gamma, beta."""
    p = np.asarray(poses6, dtype=float)
    return np.column_stack([p[:, 0], p[:, 1], p[:, 2], np.cos(p[:, 3]), np.sin(p[:, 3]),
                            np.cos(p[:, 4]), np.sin(p[:, 4]), np.cos(p[:, 5]), np.sin(p[:, 5])])


def _tile(values, rows):
    return np.broadcast_to(np.asarray(values, dtype=float), (rows, len(values)))


def evaluate(error_model: ErrorModel, theta, q, poses6):
    """The identification kernel at each row: residual (N, 6), d_pose (N, 6, 6) and the rest."""
    q = np.asarray(q, dtype=float)
    rows = q.shape[0]
    a = error_model.arrays(theta)
    return kernel.identification_batch(trig_pose(poses6), q, _tile(a.platform, rows), _tile(a.base, rows),
                                       _tile(a.lengths, rows), _tile(a.directions, rows), _tile(a.offsets, rows)), a


def constraint_jacobian(error_model: ErrorModel, theta, q, poses6):
    """Phi (N, 6), dPhi/dpose (N, 6, 6) and dPhi/dtheta (N, 6, 51) (the machine's parameters)."""
    out, a = evaluate(error_model, theta, q, poses6)
    rows = out.residual.shape[0]
    d_theta = np.zeros((rows, 6, len(MACHINE)))
    for k, name in enumerate(LINK_NAMES):
        cart = CART_OF_LINK[name]
        d_theta[:, k, PLATFORM + 3 * k:PLATFORM + 3 * k + 3] = out.d_platform[:, 3 * k:3 * k + 3]
        d_theta[:, k, BASE + 3 * k:BASE + 3 * k + 3] = out.d_base[:, 3 * k:3 * k + 3]
        d_theta[:, k, TILTS + 2 * (cart - 1):TILTS + 2 * cart] = (
            out.d_direction[:, 3 * k:3 * k + 3] @ a.direction_tilts[cart - 1])
        d_theta[:, k, OFFSETS + cart - 1] += out.d_offset[:, k]
        if name in TELESCOPIC_LINKS:
            d_theta[:, k, OFFSETS + TELESCOPIC_LINKS[name] - 1] += out.d_length[:, k]
        else:
            d_theta[:, k, LENGTHS + FIXED_LINKS.index(name)] = out.d_length[:, k]
    return out.residual, out.d_pose.reshape(rows, 6, 6), d_theta


def _newton(error_model, theta, q, poses6):
    """Newton on Phi = 0 from poses6, every row at once; returns the poses and which converged."""
    poses = np.array(poses6, dtype=float)
    done = np.zeros(len(poses), dtype=bool)
    for _ in range(NEWTON_STEPS):
        out, _ = evaluate(error_model, theta, q, poses)
        jac = out.d_pose.reshape(-1, 6, 6)
        ok = np.abs(np.linalg.det(jac)) > 1e-300
        step = np.zeros_like(poses)
        step[ok] = -np.linalg.solve(jac[ok], out.residual[ok][..., None])[..., 0]
        poses += step
        converged = np.max(np.abs(step), axis=1) < NEWTON_TOLERANCE
        if converged.all():
            break
        done = converged
    residual, _ = evaluate(error_model, theta, q, poses)
    solved = np.sum(residual.residual ** 2, axis=1) < RESIDUAL_TOLERANCE
    return poses, solved & np.isfinite(poses).all(axis=1)


def forward(error_model: ErrorModel, theta, q, start_poses6, start_q=None, where=None) -> np.ndarray:
    """The pose (N, 6) of each row of readings q (N, 5) on the branch of start_poses6.

    With start_q (the readings of the start poses, one row or N), the readings are walked from
    them to q in CONTINUATION_STEPS steps; without, Newton starts at start_poses6 (a warm start
    from a nearby solution). ForwardKinematicsError names the failing rows (`where`: a label per
    row, such as the CSV line)."""
    q = np.asarray(q, dtype=float)
    poses = np.broadcast_to(np.asarray(start_poses6, dtype=float), (len(q), 6)).copy()
    if start_q is None:
        poses, solved = _newton(error_model, theta, q, poses)
    else:
        q0 = np.broadcast_to(np.asarray(start_q, dtype=float), q.shape)
        solved = np.ones(len(q), dtype=bool)
        for step in range(1, CONTINUATION_STEPS + 1):
            poses, ok = _newton(error_model, theta, q0 + (q - q0) * (step / CONTINUATION_STEPS), poses)
            solved &= ok
    if not solved.all():
        bad = np.flatnonzero(~solved)
        labels = [str(where[i]) if where is not None else f"row {i + 1}" for i in bad[:5]]
        raise ForwardKinematicsError(
            f"forward kinematics found no solution on the machine's branch for {len(bad)} reading(s) "
            f"({', '.join(labels)}{', ...' if len(bad) > 5 else ''}): the readings are far from the "
            "nominal machine, or a singular pose lies between them and home")
    return poses


def pose_jacobian(error_model: ErrorModel, theta, q, poses6) -> np.ndarray:
    """d(pose)/d(theta) (N, 6, 51) at solutions of the constraints (implicit function theorem)."""
    _, d_pose, d_theta = constraint_jacobian(error_model, theta, q, poses6)
    return -np.linalg.solve(d_pose, d_theta)


def inverse(error_model: ErrorModel, theta, poses5, start_beta, start_q):
    """beta (N,) and readings q (N, 5) at each pose5 (N, 5), Newton on Phi = 0 in (beta, q) from the
    start (one row or N): the branch of the start. Returns beta, q and which rows converged."""
    poses5 = np.asarray(poses5, dtype=float)
    rows = len(poses5)
    beta = np.broadcast_to(np.asarray(start_beta, dtype=float), (rows,)).copy()
    q = np.broadcast_to(np.asarray(start_q, dtype=float), (rows, 5)).copy()
    for _ in range(NEWTON_STEPS):
        poses6 = np.column_stack([poses5, beta])
        out, _ = evaluate(error_model, theta, q, poses6)
        jac = np.zeros((rows, 6, 6))
        jac[:, :, 0] = out.d_pose.reshape(rows, 6, 6)[:, :, 5]
        for k, name in enumerate(LINK_NAMES):
            jac[:, k, CART_OF_LINK[name]] += out.d_offset[:, k]          # dPhi/dq_cart = dPhi/do_cart
            if name in TELESCOPIC_LINKS:
                jac[:, k, TELESCOPIC_LINKS[name]] += out.d_length[:, k]  # dPhi/dq4 = dPhi/do4
        ok = np.abs(np.linalg.det(jac)) > 1e-300
        step = np.zeros((rows, 6))
        step[ok] = -np.linalg.solve(jac[ok], out.residual[ok][..., None])[..., 0]
        beta += step[:, 0]
        q += step[:, 1:]
        if np.max(np.abs(step)) < NEWTON_TOLERANCE:
            break
    out, _ = evaluate(error_model, theta, q, np.column_stack([poses5, beta]))
    solved = (np.sum(out.residual ** 2, axis=1) < RESIDUAL_TOLERANCE) & np.isfinite(q).all(axis=1)
    return beta, q, solved
