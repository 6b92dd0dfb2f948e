"""Kinematics over arrays of poses: the results as named numpy arrays, and the pure-Python
backend's batches (loops over gantrytau.solver, the same answers as the C batch functions of
gantrytau_batch.h, which gantrytau/c_backend.py binds).

Each result has `status` (N,) codes, `STATUS_NAMES[code]` their names (and `status_names()` the
names per pose); where a pose failed, its numbers are zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import abi

STATUS_NAMES = abi.STATUS_NAMES
LINK_NAMES = abi.LINK_LABELS


class _Named:
    status: np.ndarray

    def status_names(self) -> list[str]:
        return [STATUS_NAMES[code] for code in self.status]

    @property
    def ok(self) -> np.ndarray:
        return self.status == abi.STATUS["ok"]


@dataclass(frozen=True)
class IKBatch(_Named):
    """One solution per pose: beta (N,), q (N, 5), mode (N,); link (N,) the failing link code
    (abi.LINK_LABELS), -1 where none."""
    status: np.ndarray
    link: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    mode: np.ndarray


@dataclass(frozen=True)
class IKAllBatch(_Named):
    """Every real solution per pose: count (N,), and beta (N, M), q (N, M, 5), mode (N, M) with
    M = abi.MAX_SOLUTIONS, of which the first count[i] are pose i's."""
    status: np.ndarray
    link: np.ndarray
    count: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    mode: np.ndarray


@dataclass(frozen=True)
class JacobianBatch(_Named):
    status: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    j5x5: np.ndarray      # (N, 5, 5) dq/d(X, Y, Z, alpha, gamma)
    j5x6: np.ndarray      # (N, 5, 6) dq/d(X, Y, Z, alpha, beta, gamma)


@dataclass(frozen=True)
class FKBatch(_Named):
    status: np.ndarray
    pose: np.ndarray      # (N, 6) X, Y, Z, alpha, beta, gamma
    iterations: np.ndarray


def solutions_as_arrays(solutions: np.ndarray):
    """(beta, q, mode) of a structured array of gt_solution (c_backend.SOLUTION_DTYPE)."""
    return np.ascontiguousarray(solutions["beta"]), np.ascontiguousarray(solutions["q"]), \
        np.ascontiguousarray(solutions["mode"])


class PythonBatch:
    """The batch methods of c_backend.CLibrary over a pure-Python solver (same arrays in and out;
    one pose after the other: there is no GIL-free work to share among threads)."""

    def __init__(self, solver, solution_dtype):
        self.solver, self.dtype = solver, solution_dtype

    def _solutions(self, shape):
        return np.zeros(shape, self.dtype)

    @staticmethod
    def _put(solutions, index, raw):
        if raw is not None:
            beta, q, mode = raw
            solutions[index] = (beta, q, mode)

    def ik_batch(self, poses, mode, threads):
        n = len(poses)
        solutions, status, link = self._solutions(n), np.zeros(n, np.intc), np.zeros(n, np.intc)
        for i, pose in enumerate(poses.tolist()):
            status[i], link[i], raw = self.solver.ik(pose, mode)
            self._put(solutions, i, raw)
        return solutions, status, link

    def ik_all_batch(self, poses, threads):
        n = len(poses)
        solutions = self._solutions((n, abi.MAX_SOLUTIONS))
        count, status, link = (np.zeros(n, np.intc) for _ in range(3))
        for i, pose in enumerate(poses.tolist()):
            status[i], link[i], raws = self.solver.ik_all(pose)
            count[i] = len(raws)
            for j, raw in enumerate(raws):
                self._put(solutions, (i, j), raw)
        return solutions, count, status, link

    def ik_track_batch(self, poses, mode, beta_start):
        n = len(poses)
        solutions, status, link = self._solutions(n), np.zeros(n, np.intc), np.zeros(n, np.intc)
        beta = beta_start
        for i, pose in enumerate(poses.tolist()):
            status[i], link[i], raw = self.solver.ik_track(pose, mode, beta)
            self._put(solutions, i, raw)
            if status[i] == abi.STATUS["ok"]:
                beta = raw[0]
        return solutions, status, link

    def jacobians_batch(self, poses, solutions, threads, with_j5x6=True):
        n = len(poses)
        j5, j6, status = np.zeros((n, 5, 5)), np.zeros((n, 5, 6)), np.zeros(n, np.intc)
        for i, (pose, beta, q) in enumerate(zip(poses.tolist(), solutions["beta"].tolist(), solutions["q"].tolist())):
            status[i], j5[i], j6[i] = self.solver.jacobians(pose, beta, q)
        return j5, (j6 if with_j5x6 else None), status

    def fk_track_batch(self, q, guess6):
        n = len(q)
        poses6, iterations, status = np.zeros((n, 6)), np.zeros(n, np.intc), np.zeros(n, np.intc)
        guess = None if guess6 is None else list(guess6)
        for i, row in enumerate(q.tolist()):
            status[i], pose, iterations[i] = self.solver.fk(row, guess)
            poses6[i] = pose
            if status[i] == abi.STATUS["ok"]:
                guess = pose
        return poses6, iterations, status

    def constraints_batch(self, poses6, q, threads):
        n = len(q)
        phi, dpose, dq, status = np.zeros((n, 6)), np.zeros((n, 6, 6)), np.zeros((n, 6, 5)), np.zeros(n, np.intc)
        for i, (pose, row) in enumerate(zip(poses6.tolist(), q.tolist())):
            status[i], phi[i], dpose[i], dq[i] = self.solver.constraints(pose, row)
        return phi, dpose, dq, status
