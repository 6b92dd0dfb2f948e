"""Measurement poses that maximise the observability index (docs/guides/calibration.md#design).

From CANDIDATES random poses the nominal machine reaches inside every limit, poses are added
one at a time, each the one that most increases log det(J^T J) of the identifiable parameters
(a greedy D-optimal design, which raises Borm and Menq's O1, the geometric mean of the singular
values); the first few are the best-spread ones. Deterministic for a seed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.calibration import measurement, model
from gantrytau.calibration.estimate import home_start
from gantrytau.calibration.identifiability import analyse, observability_index
from gantrytau.calibration.nominal import candidate_poses, nominal_inverse
from gantrytau.calibration.parameters import ErrorModel
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import Geometry

CANDIDATES = 400
RIDGE = 1e-12        # added to J^T J so the first poses, fewer than the parameters, have a determinant


@dataclass(frozen=True)
class Design:
    poses5: np.ndarray       # (N, 5)
    beta: np.ndarray         # (N,)
    q: np.ndarray            # (N, 5) the readings to command
    observability: float     # O1 of the design
    random_observability: float   # O1 of the first N random candidates, for comparison
    identifiable: int


def _stacked(error_model, q, poses6):
    reference = measurement.Reference(np.eye(3), np.zeros(3))
    parameters = np.concatenate([error_model.nominal, np.zeros(6)])
    return measurement.jacobian(error_model, reference, parameters, q, poses6)


def design(geometry: Geometry, count: int, seed: int = 0, candidates: int = CANDIDATES) -> Design:
    if count < 1:
        raise UserError(f"--design {count}: the number of poses must be positive")
    error_model = ErrorModel(geometry)
    rng = np.random.default_rng(seed)
    poses5, beta, q = candidate_poses(geometry, max(candidates, count), rng, nominal_inverse(geometry))
    home6, home_q = home_start(geometry)
    poses6 = model.forward(error_model, error_model.nominal, q, home6, home_q)
    rows = _stacked(error_model, q, poses6).reshape(len(q), 3, -1)
    free = list(analyse(rows.reshape(-1, rows.shape[2])).free)
    per_pose = rows[:, :, free]
    scale = np.linalg.norm(per_pose.reshape(-1, len(free)), axis=0)
    scaled = per_pose / np.where(scale > 0, scale, 1.0)
    information = RIDGE * np.eye(len(free))
    chosen: list[int] = []
    for _ in range(count):
        best, best_gain = None, -np.inf
        inverse = np.linalg.inv(information)
        for i in range(len(q)):
            if i in chosen:
                continue
            block = scaled[i]
            # log det(M + B^T B) - log det(M) = log det(I + B M^-1 B^T)
            gain = np.linalg.slogdet(np.eye(3) + block @ inverse @ block.T)[1]
            if gain > best_gain:
                best, best_gain = i, gain
        chosen.append(best)
        information = information + scaled[best].T @ scaled[best]
    chosen_rows = per_pose[chosen].reshape(-1, len(free))
    random_rows = per_pose[:count].reshape(-1, len(free))
    return Design(poses5[chosen], beta[chosen], q[chosen], observability_index(chosen_rows, range(len(free))),
                  observability_index(random_rows, range(len(free))), len(free))


def design_text(result: Design) -> str:
    """The CSV of the proposed poses: where to go and what the encoders will read there."""
    lines = ["X,Y,Z,alpha,gamma,q1,q2,q3,q4,q5"]
    for pose, q in zip(result.poses5, result.q):
        lines.append(",".join(repr(float(v)) for v in (*pose, *q)))
    return "\n".join(lines) + "\n"
