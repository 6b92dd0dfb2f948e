"""Estimating the identifiable parameters from tracker measurements (docs/guides/calibration.md#estimation).

1. Forward kinematics of every reading on the nominal machine, by continuation from home (so
   each stays on the machine's branch), and the tracker's reference frame by a rigid fit of those
   TCPs to the measurements: the residuals "before" are what the nominal machine leaves.
2. The identifiable parameters at that solution (gantrytau/calibration/identifiability.py).
3. Levenberg-Marquardt (scipy's least_squares, method "lm") on them and the tracker frame; then,
   from there, the same problem under a robust loss (Huber, its scale 3 robust standard
   deviations of the first fit's residuals), so a few bad measurements do not pull the fit.
   A measurement whose residual is more than OUTLIER_SIGMAS robust deviations is an outlier:
   reported, and left out of the final Levenberg-Marquardt fit and of the covariance.
4. Covariance sigma^2 (J^T J)^-1 of the estimates at the solution, sigma^2 from the inliers'
   residuals (3 N - p degrees of freedom).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from gantrytau.calibration import measurement, model, tracker
from gantrytau.calibration.identifiability import (STRUCTURALLY_FIXED, Identifiability, analyse,
                                                   observability_index)
from gantrytau.calibration.parameters import MACHINE, NAMES, ErrorModel
from gantrytau.core.errors import UserError
from gantrytau.derive.geometry_check import check_geometry_model
from gantrytau.model.geometry import Geometry

HUBER_SIGMAS = 3.0       # the robust loss's scale, in robust standard deviations of a coordinate
OUTLIER_SIGMAS = 6.0     # a measurement this many robust deviations off (its 3-D residual) is an outlier
MAD_TO_SIGMA = 1.4826    # the median absolute deviation of a Gaussian, in its standard deviations


class CalibrationError(UserError):
    """Measurements that cannot calibrate this machine (too few, or not informative)."""


@dataclass(frozen=True)
class Calibration:
    geometry: Geometry
    parameters: np.ndarray            # the 57 estimates (fixed ones at nominal; the tracker's r, dt)
    nominal: np.ndarray               # the 57 nominal values (the tracker's relative to the reference)
    sigma: np.ndarray                 # standard deviation of each estimate (0 for the fixed)
    covariance: np.ndarray            # of the free parameters, in identifiability.free order
    identifiability: Identifiability
    tracker_frame: np.ndarray         # 4x4, p_tracker = T p_machine
    residuals_before: np.ndarray      # (N, 3) measured - predicted, the nominal machine (best tracker frame)
    residuals_after: np.ndarray       # (N, 3) with the calibrated machine
    outliers: tuple[int, ...]         # row indices
    noise: float                      # m, the estimated standard deviation of a coordinate
    observability: float
    poses_before: np.ndarray          # (N, 6): forward kinematics of the readings, nominal machine
    poses_after: np.ndarray           # (N, 6): calibrated machine

    @staticmethod
    def _rms(residuals) -> float:
        return float(np.sqrt(np.mean(np.sum(residuals ** 2, axis=1)))) if len(residuals) else 0.0

    @property
    def inliers(self) -> np.ndarray:
        keep = np.ones(len(self.residuals_after), dtype=bool)
        keep[list(self.outliers)] = False
        return keep

    @property
    def rms_before(self) -> float:
        return self._rms(self.residuals_before[self.inliers])

    @property
    def rms_after(self) -> float:
        return self._rms(self.residuals_after[self.inliers])

    @property
    def theta(self) -> np.ndarray:
        return self.parameters[:len(MACHINE)]


def home_start(geometry: Geometry):
    """The home pose (6) and its readings: the start of every continuation."""
    home = check_geometry_model(geometry)
    return [float(v) for v in geometry.home_pose] + [home.beta], list(home.q)


def _robust_sigma(residuals) -> float:
    flat = np.asarray(residuals).ravel()
    return float(MAD_TO_SIGMA * np.median(np.abs(flat - np.median(flat))))


class _Problem:
    """The least-squares problem in the free parameters' changes from nominal."""

    def __init__(self, error_model, reference, q, measured, start_poses, free):
        self.error_model, self.reference = error_model, reference
        self.q, self.measured = q, measured
        self.poses = start_poses
        self.free = np.asarray(free)
        self.base = np.concatenate([error_model.nominal, np.zeros(6)])
        self.keep = np.ones(len(q), dtype=bool)  # the measurements the fit uses

    def all_residuals(self, x):
        poses = self._poses(x)
        return measurement.predict(self.reference, self.parameters(x), poses[:, :3]) - self.measured

    def parameters(self, x):
        full = self.base.copy()
        full[self.free] += x
        return full

    def _poses(self, x):
        theta = self.parameters(x)[:len(MACHINE)]
        self.poses = model.forward(self.error_model, theta, self.q, self.poses)
        return self.poses

    def residual(self, x):
        return self.all_residuals(x)[self.keep].ravel()

    def jacobian(self, x):
        poses = self._poses(x)
        rows = measurement.jacobian(self.error_model, self.reference, self.parameters(x), self.q, poses)
        return rows.reshape(len(self.q), 3, -1)[self.keep][:, :, self.free].reshape(-1, len(self.free))


def calibrate(geometry: Geometry, q, measured, labels=None) -> Calibration:
    """Calibrate `geometry` from readings q (N, 5) and tracker TCPs measured (N, 3)."""
    q = np.asarray(q, dtype=float)
    measured = np.asarray(measured, dtype=float)
    error_model = ErrorModel(geometry)
    home6, home_q = home_start(geometry)
    poses = model.forward(error_model, error_model.nominal, q, home6, home_q, where=labels)
    rotation, translation = tracker.rigid_fit(poses[:, :3], measured)
    reference = measurement.Reference(rotation, translation)
    before = measured - (poses[:, :3] @ rotation.T + translation)

    nominal = np.concatenate([error_model.nominal, np.zeros(6)])
    found = analyse(measurement.jacobian(error_model, reference, nominal, q, poses))
    free = np.array(found.free)
    if 3 * len(q) <= len(free):
        full = len(NAMES) - STRUCTURALLY_FIXED
        raise CalibrationError(f"{len(q)} measurements give {3 * len(q)} equations for {len(free)} identifiable "
                               f"parameters; the model has {full} (its {len(NAMES)} less the {STRUCTURALLY_FIXED} no "
                               f"measurement determines): measure at least {full // 3 + 1} poses, better 50 "
                               "(`gantrytau calibrate --design N` proposes them)")

    problem = _Problem(error_model, reference, q, measured, poses, free)
    first = least_squares(problem.residual, np.zeros(len(free)), jac=problem.jacobian, method="lm",
                          x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
    scale = max(_robust_sigma(first.fun), 1e-12)
    robust = least_squares(problem.residual, first.x, jac=problem.jacobian, method="trf", loss="huber",
                           f_scale=HUBER_SIGMAS * scale, x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                           max_nfev=200)
    x = robust.x
    outliers = tuple(int(i) for i in np.flatnonzero(np.linalg.norm(problem.all_residuals(x), axis=1)
                                                    > OUTLIER_SIGMAS * scale))
    inliers = np.ones(len(q), dtype=bool)
    inliers[list(outliers)] = False
    if outliers:  # the final estimate from the inliers alone (the robust loss still felt the outliers)
        problem.keep = inliers
        x = least_squares(problem.residual, x, jac=problem.jacobian, method="lm", x_scale="jac",
                          xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200).x
    residual = problem.all_residuals(x)
    poses_after = problem.poses.copy()
    jac = problem.jacobian(x)
    dof = 3 * int(inliers.sum()) - len(free)
    noise = float(np.sqrt(np.sum(residual[inliers] ** 2) / dof)) if dof > 0 else float("nan")
    covariance = noise ** 2 * np.linalg.pinv(jac.T @ jac)
    parameters = problem.parameters(x)
    sigma = np.zeros(len(NAMES))
    sigma[free] = np.sqrt(np.clip(np.diag(covariance), 0.0, None))
    tracker_rotation, tracker_translation = reference.frame(*measurement.split(parameters)[1:])
    return Calibration(geometry, parameters, nominal, sigma, covariance, found,
                       tracker.homogeneous(tracker_rotation, tracker_translation), -before, residual, outliers,
                       noise, observability_index(jac, range(len(free))), poses, poses_after)
