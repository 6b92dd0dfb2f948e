"""Kinematics over arrays of poses: the results as named numpy arrays, and the pure-Python
backend's batches (loops over gantrytau.kinematics.python_twin, the same answers as the C batch functions of
gantrytau_batch.h, which gantrytau/kinematics/c_backend.py binds).

Each result has `status` (N,) codes, `STATUS_NAMES[code]` their names (and `status_names()` the
names per pose); where a pose failed, its numbers are zero.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantrytau.core import abi

STATUS_NAMES = abi.STATUS_NAMES
LINK_NAMES = abi.LINK_LABELS
LIMIT_NAMES = abi.LIMIT_LABELS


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
    (abi.LINK_LABELS), -1 where none; limit (N,) the first limit the solution breaks
    (abi.LIMIT_LABELS, -1 where none: status joint_limit or collision, the solution kept) and
    excess (N,) by how much (m, or rad for a cone)."""
    status: np.ndarray
    link: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    mode: np.ndarray
    limit: np.ndarray
    excess: np.ndarray

    def limit_names(self) -> list[str | None]:
        return [LIMIT_NAMES[code] for code in self.limit.tolist()]


@dataclass(frozen=True)
class IKAllBatch(_Named):
    """Every real solution per pose: count (N,), and beta (N, M), q (N, M, 5), mode (N, M) with
    M = abi.MAX_SOLUTIONS, of which the first count[i] are pose i's; limit (N, M) and excess
    (N, M) mark each solution past a limit, as IKBatch's (-1 and 0 within them all)."""
    status: np.ndarray
    link: np.ndarray
    count: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    mode: np.ndarray
    limit: np.ndarray
    excess: np.ndarray


@dataclass(frozen=True)
class JacobianBatch(_Named):
    status: np.ndarray
    beta: np.ndarray
    q: np.ndarray
    j5x5: np.ndarray      # (N, 5, 5) dq/d(X, Y, Z, alpha, gamma)
    j5x6: np.ndarray      # (N, 5, 6) dq/d(X, Y, Z, alpha, beta, gamma)


@dataclass(frozen=True)
class LimitBatch(_Named):
    """Every limit's margin at each pose's solution: margins (N, abi.LIMIT_COUNT) in
    abi.LIMIT_LABELS order, positive inside (m; rad for the cones), and the verdict per pose
    (status ok, joint_limit or collision)."""
    status: np.ndarray
    margins: np.ndarray

    @staticmethod
    def names() -> list[str]:
        return [LIMIT_NAMES[code] for code in range(abi.LIMIT_COUNT)]


@dataclass(frozen=True)
class FKBatch(_Named):
    status: np.ndarray
    pose: np.ndarray      # (N, 6) X, Y, Z, alpha, beta, gamma
    iterations: np.ndarray


def solutions_as_arrays(solutions: np.ndarray):
    """(beta, q, mode, limit, excess) of a structured array of gt_solution (c_backend.SOLUTION_DTYPE)."""
    return tuple(np.ascontiguousarray(solutions[name]) for name in ("beta", "q", "mode", "limit", "excess"))


class PythonBatch:
    """The batch methods of c_backend.CLibrary over a pure-Python solver (same arrays in and out;
    one pose after the other: there is no GIL-free work to share among threads)."""

    def __init__(self, solver, solution_dtype):
        self.solver, self.dtype = solver, solution_dtype

    def _solutions(self, shape):
        solutions = np.zeros(shape, self.dtype)
        solutions["limit"] = -1
        return solutions

    @staticmethod
    def _put(solutions, index, raw, mark=(-1, 0.0)):
        """The row's beta, q, mode and mark (its trig, the C IK's sines kept for later calls, stays zero:
        unused, as a solution made by hand)."""
        if raw is not None:
            row = solutions[index]
            (row["beta"], row["q"], row["mode"]), (row["limit"], row["excess"]) = raw, mark

    @staticmethod
    def _put_refusal(solutions, index, answer):
        """The limit a refused solution broke (limit_check.Refused), as C leaves it in the zeroed row."""
        if hasattr(answer, "limit"):
            solutions[index]["limit"], solutions[index]["excess"] = answer.limit, answer.excess

    def ik_batch(self, poses, mode, threads):
        n = len(poses)
        solutions, status, link = self._solutions(n), np.zeros(n, np.intc), np.zeros(n, np.intc)
        for i, pose in enumerate(poses.tolist()):
            answer = self.solver.ik(pose, mode)
            status[i], link[i], raw = answer
            self._put(solutions, i, raw)
            self._put_refusal(solutions, i, answer)
        return solutions, status, link

    def ik_all_batch(self, poses, threads):
        n = len(poses)
        solutions = self._solutions((n, abi.MAX_SOLUTIONS))
        count, status, link = (np.zeros(n, np.intc) for _ in range(3))
        for i, pose in enumerate(poses.tolist()):
            status[i], link[i], raws = self.solver.ik_all(pose)
            count[i] = len(raws)
            for j, (raw, mark) in enumerate(zip(raws, raws.marks)):
                self._put(solutions, (i, j), raw, mark)
        return solutions, count, status, link

    def ik_track_batch(self, poses, mode, beta_start):
        n = len(poses)
        solutions, status, link = self._solutions(n), np.zeros(n, np.intc), np.zeros(n, np.intc)
        beta = beta_start
        for i, pose in enumerate(poses.tolist()):
            answer = self.solver.ik_track(pose, mode, beta)
            status[i], link[i], raw = answer
            self._put(solutions, i, raw)
            self._put_refusal(solutions, i, answer)
            if status[i] == abi.STATUS["ok"]:
                beta = raw[0]
        return solutions, status, link

    def jacobians_batch(self, poses, solutions, threads, with_j5x6=True):
        n = len(poses)
        j5, j6, status = np.zeros((n, 5, 5)), np.zeros((n, 5, 6)), np.zeros(n, np.intc)
        for i, (pose, beta, q) in enumerate(zip(poses.tolist(), solutions["beta"].tolist(), solutions["q"].tolist())):
            status[i], j5[i], j6[i] = self.solver.jacobians(pose, beta, q)
        return j5, (j6 if with_j5x6 else None), status

    def limit_margins_batch(self, poses, solutions, threads):
        n = len(poses)
        margins, status = np.zeros((n, abi.LIMIT_COUNT)), np.zeros(n, np.intc)
        for i, (pose, beta, q) in enumerate(zip(poses.tolist(), solutions["beta"].tolist(), solutions["q"].tolist())):
            status[i], margins[i] = self.solver.limit_margins(pose, beta, q)
        return margins, status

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
