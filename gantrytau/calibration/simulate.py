"""A simulated measurement campaign: a machine built with errors, measured by a tracker with noise.

The errors are of the size a real build has (issue 27; docs/guides/calibration.md#simulated):
offsets and lengths up to 2 mm, tracks tilted up to 1 mrad, encoder offsets up to 5 mm, each
uniform in its range; the tracker stands somewhere in the room, turned by any angle, and adds
Gaussian noise to every coordinate. The controller commands the nominal machine's readings, so
the machine as built ends somewhere else; that TCP is what the tracker sees.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.calibration import model, tracker
from gantrytau.calibration.nominal import InverseKinematics, candidate_poses
from gantrytau.calibration.parameters import MACHINE, NAMES, ErrorModel, group_of

OFFSET_ERROR = 2e-3       # m: platform and base offsets, fixed lengths
TILT_ERROR = 1e-3         # rad: each track's two tilts
ENCODER_ERROR = 5e-3      # m
TRACKER_NOISE = 10e-6     # m, one standard deviation per coordinate


@dataclass(frozen=True)
class Campaign:
    true_theta: np.ndarray       # the machine as built (51)
    tracker_rotation: np.ndarray
    tracker_translation: np.ndarray
    q: np.ndarray                # the readings (N, 5)
    measured: np.ndarray         # the tracker's TCPs (N, 3)
    true_poses: np.ndarray       # where the machine as built was (N, 6)


def machine_errors(rng: np.random.Generator, offset=OFFSET_ERROR, tilt=TILT_ERROR, encoder=ENCODER_ERROR):
    """A random error vector (51) of the given sizes."""
    size = {"platform_offset": offset, "base_offset": offset, "length": offset, "tilt": tilt, "encoder_offset": encoder}
    return np.array([rng.uniform(-1.0, 1.0) * size[group_of(name)] for name in MACHINE])


def random_tracker(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    axis = rng.normal(size=3)
    r = tracker.rotation(axis / np.linalg.norm(axis) * rng.uniform(0.0, np.pi))
    return r, rng.uniform(-3.0, 3.0, 3)


def measure(error_model: ErrorModel, true_theta, rotation, translation, q, nominal_poses6, rng, noise=TRACKER_NOISE):
    """The tracker's view of readings q on the machine true_theta (FK warm from the nominal poses)."""
    true_poses = model.forward(error_model, true_theta, q, nominal_poses6)
    measured = true_poses[:, :3] @ rotation.T + translation + rng.normal(scale=noise, size=(len(q), 3))
    return true_poses, measured


def campaign(error_model: ErrorModel, inverse: InverseKinematics, count: int, seed: int,
             noise=TRACKER_NOISE, errors=None) -> Campaign:
    """`count` random reachable poses, commanded by their nominal readings, measured on a machine
    with random errors (or `errors`, a vector of 51)."""
    rng = np.random.default_rng(seed)
    true_theta = error_model.nominal + (machine_errors(rng) if errors is None else np.asarray(errors))
    rotation, translation = random_tracker(rng)
    poses5, betas, q = candidate_poses(error_model.geometry, count, rng, inverse)
    true_poses, measured = measure(error_model, true_theta, rotation, translation, q,
                                   np.column_stack([poses5, betas]), rng, noise)
    return Campaign(true_theta, rotation, translation, q, measured, true_poses)


def error_names() -> tuple[str, ...]:
    return NAMES
