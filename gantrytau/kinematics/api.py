"""The public Python API: one interface over the C backend (ctypes) and the pure-Python one.

Poses are (X, Y, Z, alpha, gamma) in m and rad; beta is reported in (-pi, pi]. A mode is the
seed's three flags "ba1 ba2 ba3" as a string, e.g. "010" (0 = right-hand, 1 = left-hand).

Both backends keep one contract: every number returned is finite, or the status is not "ok";
"ok" means the answer satisfies its equations (the IK: all six link equations to 1e-9 m). A
length (X, Y, Z, q) beyond abi.MAX_LENGTH m, an angle (alpha, gamma, a given beta) beyond
abi.MAX_ANGLE rad, NaN or inf is "invalid_input"; a previous beta (near_beta) may be any finite
angle. A wrong number of values, or a value that is not a number, is a UserError.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gantrytau.core import abi
from gantrytau.core.cpus import available_cpus
from gantrytau.core.errors import UserError
from gantrytau.kinematics import backends
from gantrytau.machine.folder import resolve

STATUS_NAMES = abi.STATUS_NAMES   # status code -> name
LINK_NAMES = abi.LINK_LABELS      # link code -> "A".."F", "D/E", or None
LIMIT_NAMES = abi.LIMIT_LABELS    # limit code -> "q1", "A_base", "B-C", "A-platform", ..., or None
BACKENDS = {"c": "gantrytau.kinematics.c_backend", "python": "gantrytau.kinematics.python_twin"}


def _vector(values, size: int, what: str) -> tuple[float, ...]:
    """values as `size` floats, or a UserError naming `what` (e.g. "a pose is (X, Y, Z, alpha, gamma)")."""
    try:
        vector = tuple(map(float, values))
    except (TypeError, ValueError, OverflowError) as error:
        raise UserError(f"{what}, and each value a number ({error})") from None
    if len(vector) != size:
        raise UserError(f"{what}, got {len(vector)} values")
    return vector


def _scalar(value, what: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError) as error:
        raise UserError(f"{what} must be a number ({error})") from None


_MODE_NAMES = tuple(format(m, "03b") for m in range(8))
_MODES = {name: m for m, name in enumerate(_MODE_NAMES)}


def limit_text(limit: str, excess: float) -> str:
    """A broken limit as messages name it: "the range of q1 by 0.0123 m", "the cone of joint
    A_base by 2.1 deg", "A-C overlapping by 3.2 mm"."""
    code = _LIMIT_CODES[limit]
    if code < 5:
        return f"the range of {limit} by {excess:.6g} m"
    if code < abi.FIRST_COLLISION_LIMIT:
        return f"the cone of joint {limit} by {math.degrees(excess):.4g} deg"
    return f"{limit} overlapping by {1e3 * excess:.4g} mm"


_LIMIT_CODES = {label: code for code, label in abi.LIMIT_LABELS.items() if label}


def mode_to_int(mode: str) -> int:
    m = _MODES.get(mode) if isinstance(mode, str) else None
    if m is None:
        raise UserError(f"mode must be three flags 'ba1 ba2 ba3' of 0 or 1, like '000', got {mode!r}")
    return m


def mode_to_str(mode: int) -> str:
    return _MODE_NAMES[mode]


# the results: plain slotted dataclasses (a frozen one sets each field through
# object.__setattr__, too slow for the scalar API's budget of 2 us over its C call); treat them
# as read-only
@dataclass(slots=True)
class Solution:
    """An IK solution; limit names the first limit it breaks ("q1", "A_base", "B-C", "A-platform",
    ...; None when it keeps them all) and excess by how much (m, or rad for a cone)."""
    mode: str
    beta: float
    q: tuple[float, ...]
    limit: str | None = None
    excess: float = 0.0

    def as_dict(self) -> dict:
        out = {"mode": self.mode, "beta": self.beta, "q": list(self.q)}
        if self.limit is not None:
            out["limit"], out["excess"] = self.limit, self.excess
        return out


@dataclass(slots=True)
class IKResult:
    """The IK of a pose. With status joint_limit or collision (one branch asked for), limit names
    the limit its solution broke and excess by how much (m, or rad for a cone); the solution is
    refused (solutions is empty) as for any failure. With all_solutions every solution is kept,
    each marked with its own limit."""
    pose: tuple[float, ...]
    status: str
    link: str | None = None
    solutions: list[Solution] = field(default_factory=list)
    limit: str | None = None
    excess: float = 0.0

    def as_dict(self) -> dict:
        out = {"pose": list(self.pose), "status": self.status, "solutions": [s.as_dict() for s in self.solutions]}
        if self.link is not None:
            out["link"] = self.link
        if self.limit is not None:
            out["limit"], out["excess"] = self.limit, self.excess
        return out


@dataclass(slots=True)
class JacobianResult:
    status: str
    beta: float | None
    q: tuple[float, ...] | None
    j5x5: list[list[float]]
    j5x6: list[list[float]]

    def as_dict(self) -> dict:
        return {"status": self.status, "beta": self.beta, "q": None if self.q is None else list(self.q),
                "J5x5": self.j5x5, "J5x6": self.j5x6}


LINK_LETTERS = ("A", "B", "C", "D", "E", "F")
LIMIT_STATUSES = ("joint_limit", "collision")   # a solution past a limit: kept, and marked


@dataclass(slots=True)
class VelocityResult:
    """Inverse velocity kinematics at a pose on one branch: beta, q (its IK solution), d(beta)/dt,
    q_dot and, per link A..F, the platform and base joint velocities (m/s), the angular velocity
    (rad/s, (u x u_dot) / |u|^2 for u = Kp - Kb: no spin about the link's own axis) and the length
    rate (m/s: 0 for A, B, D, E, q4_dot and q5_dot for C and F). Zeros (beta, q None) unless "ok"."""
    pose: tuple[float, ...]
    rates: tuple[float, ...]
    status: str
    link: str | None
    beta: float | None
    q: tuple[float, ...] | None
    beta_dot: float
    q_dot: list[float]
    platform_joint_velocity: list[list[float]]
    base_joint_velocity: list[list[float]]
    angular_velocity: list[list[float]]
    length_rate: list[float]

    def as_dict(self) -> dict:
        links = {name: {"angular_velocity": self.angular_velocity[i], "length_rate": self.length_rate[i],
                        "platform_joint_velocity": self.platform_joint_velocity[i],
                        "base_joint_velocity": self.base_joint_velocity[i]}
                 for i, name in enumerate(LINK_LETTERS)}
        out = {"pose": list(self.pose), "rates": list(self.rates), "status": self.status, "beta": self.beta,
               "beta_dot": self.beta_dot, "q": None if self.q is None else list(self.q), "q_dot": self.q_dot,
               "links": links}
        if self.link is not None:
            out["link"] = self.link
        return out


@dataclass(slots=True)
class FKResult:
    status: str
    pose: tuple[float, ...]
    iterations: int

    def as_dict(self) -> dict:
        return {"status": self.status, "pose": list(self.pose), "iterations": self.iterations}


class Kinematics:
    """Inverse and forward kinematics and Jacobians through one backend ("c" or "python") of one
    machine: the package's default machine, or a folder written by `gantrytau generate` (its
    manifest is checked first)."""

    def __init__(self, backend: str = "c", machine=None, limits: bool = True):
        if backend not in BACKENDS:
            raise UserError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
        self.backend = backend
        self.machine = resolve(machine)
        # limits=False: the mechanism's kinematics alone, nothing refused past the geometry's
        # [limits] (design and workspace studies; their margins are still measured)
        self.limits = bool(limits)
        self._impl = backends.backend(self.machine, backend, self.limits)

    @staticmethod
    def _solution(raw, mark=(-1, 0.0)) -> Solution:
        beta, q, mode = raw
        return Solution(_MODE_NAMES[mode], beta, tuple(q), LIMIT_NAMES[mark[0]], mark[1])

    def ik(self, pose, mode: str = "000", near_beta: float | None = None, all_solutions: bool = False) -> IKResult:
        pose = _vector(pose, 5, "a pose is (X, Y, Z, alpha, gamma)")
        limit, excess = None, 0.0
        if all_solutions:
            status, link, raw = self._impl.ik_all(pose)
            solutions = [self._solution(r, mark) for r, mark in zip(raw, raw.marks)]
            if STATUS_NAMES[status] in LIMIT_STATUSES:  # every solution past a limit: the first one's
                limit, excess = solutions[0].limit, solutions[0].excess
        else:
            m = mode_to_int(mode)
            if near_beta is None:
                answer = self._impl.ik(pose, m)
            else:
                answer = self._impl.ik_track(pose, m, _scalar(near_beta, "near_beta"))
            status, link, raw = answer
            solutions = [] if raw is None else [self._solution(raw)]
            if hasattr(answer, "limit"):  # refused past a limit (limit_check.Refused)
                limit, excess = LIMIT_NAMES[answer.limit], answer.excess
        return IKResult(pose, STATUS_NAMES[status], LINK_NAMES[link], solutions, limit, excess)

    def beta_roots(self, pose):
        status, roots = self._impl.beta_roots(_vector(pose, 5, "a pose is (X, Y, Z, alpha, gamma)"))
        return STATUS_NAMES[status], roots

    def jacobian(self, pose, mode: str = "000", near_beta: float | None = None) -> JacobianResult:
        result = self.ik(pose, mode, near_beta)
        zeros5, zeros6 = [[0.0] * 5 for _ in range(5)], [[0.0] * 6 for _ in range(5)]
        if result.status != "ok":
            return JacobianResult(result.status, None, None, zeros5, zeros6)
        solution = result.solutions[0]
        status, j5, j6 = self._impl.jacobians(result.pose, solution.beta, solution.q)
        return JacobianResult(STATUS_NAMES[status], solution.beta, solution.q, j5, j6)

    def jacobians_at(self, pose, beta: float, q) -> tuple[str, list, list]:
        status, j5, j6 = self._impl.jacobians(_vector(pose, 5, "a pose is (X, Y, Z, alpha, gamma)"),
                                              _scalar(beta, "beta"), _vector(q, 5, "q is q1..q5"))
        return STATUS_NAMES[status], j5, j6

    def velocities(self, pose, rates, mode: str = "000", near_beta: float | None = None) -> VelocityResult:
        """The IK of pose on the branch (mode, or tracking from near_beta) and the velocities of every
        link there for the pose rates (dX/dt, dY/dt, dZ/dt, d(alpha)/dt, d(gamma)/dt): a VelocityResult.
        Its status is the IK's when the IK fails, else that of the velocity kinematics."""
        rates = _vector(rates, 5, "rates are (VX, VY, VZ, alpha-dot, gamma-dot)")
        result = self.ik(pose, mode, near_beta)
        beta = q = None
        if result.status != "ok":
            status = abi.STATUS[result.status]
            values = (0.0, [0.0] * 5, *([[0.0] * 3 for _ in range(6)] for _ in range(3)), [0.0] * 6)
        else:
            solution = result.solutions[0]
            beta, q = solution.beta, solution.q
            status, *values = self._impl.link_velocities(result.pose, beta, q, rates)
        return VelocityResult(result.pose, rates, STATUS_NAMES[status], result.link, beta, q, *values)

    def limit_margins(self, pose, beta: float, q) -> tuple[str, dict[str, float]]:
        """Every limit's margin at a solution (beta, q) of pose: (verdict, {name: margin}), names in
        abi.LIMIT_LABELS order, margins positive inside (m; rad for the cones); the verdict is "ok",
        "joint_limit" or "collision" (the first broken limit's), as the IK's."""
        status, margins = self._impl.limit_margins(_vector(pose, 5, "a pose is (X, Y, Z, alpha, gamma)"),
                                                   _scalar(beta, "beta"), _vector(q, 5, "q is q1..q5"))
        return STATUS_NAMES[status], {LIMIT_NAMES[i]: m for i, m in enumerate(margins)}

    def constraints(self, pose6, q):
        status, phi, dpose, dq = self._impl.constraints(
            _vector(pose6, 6, "a pose6 is (X, Y, Z, alpha, beta, gamma)"), _vector(q, 5, "q is q1..q5"))
        return STATUS_NAMES[status], phi, dpose, dq

    def fk(self, q, guess=None) -> FKResult:
        q = _vector(q, 5, "forward kinematics takes q1..q5")
        if guess is not None:
            guess = _vector(guess, 6, "a guess is (X, Y, Z, alpha, beta, gamma)")
        status, pose, iterations = self._impl.fk(q, guess)
        return FKResult(STATUS_NAMES[status], tuple(pose), iterations)

    # ------------------------------------------------------------ batches (numpy)

    def _batch_backend(self):
        if self.backend == "c":
            return backends.c_library(self.machine, self.limits)
        from gantrytau.kinematics.batch import PythonBatch
        from gantrytau.kinematics.c_backend import SOLUTION_DTYPE

        return PythonBatch(backends.python_solver(self.machine, self.limits), SOLUTION_DTYPE)

    def ik_batch(self, poses, mode: str = "000", near_beta: float | None = None, threads: int | None = None,
                 all_solutions: bool = False):
        """The IK of each row of poses (N, 5): an IKBatch (or IKAllBatch with all_solutions).
        near_beta: track along the rows, each from the beta of the row solved before it (the
        first from near_beta), one after the other. threads (default: every core) share the
        other kinds; the results do not depend on their number."""
        from gantrytau.kinematics.batch import IKAllBatch, IKBatch, solutions_as_arrays

        poses = _rows(poses, 5, "poses are an (N, 5) array of (X, Y, Z, alpha, gamma)")
        threads = _threads(threads)
        backend = self._batch_backend()
        if all_solutions:
            if near_beta is not None:
                raise UserError("all_solutions gives every branch; near_beta picks one: give either, not both")
            solutions, count, status, link = backend.ik_all_batch(poses, threads)
            return IKAllBatch(status, link, count, *solutions_as_arrays(solutions))
        m = mode_to_int(mode)
        if near_beta is None:
            solutions, status, link = backend.ik_batch(poses, m, threads)
        else:
            solutions, status, link = backend.ik_track_batch(poses, m, _scalar(near_beta, "near_beta"))
        return IKBatch(status, link, *solutions_as_arrays(solutions))

    def ik_results(self, poses, mode: str = "000", all_solutions: bool = False) -> list[IKResult]:
        """ik_batch's answers as the IKResult of each pose, the same as ik() gives one by one."""
        batch = self.ik_batch(poses, mode, all_solutions=all_solutions, threads=1)
        statuses, links = batch.status.tolist(), batch.link.tolist()
        beta, q, modes = batch.beta.tolist(), batch.q.tolist(), batch.mode.tolist()
        limits, excess = batch.limit.tolist(), batch.excess.tolist()
        results = []
        for i, pose in enumerate(poses):
            if all_solutions:
                n = batch.count[i]
                rows = zip(beta[i][:n], q[i][:n], modes[i][:n], limits[i][:n], excess[i][:n])
            elif statuses[i] == abi.STATUS["ok"]:
                rows = [(beta[i], q[i], modes[i], limits[i], excess[i])]
            else:
                rows = []
            solutions = [Solution(mode_to_str(m), b, tuple(v), LIMIT_NAMES[k], e) for b, v, m, k, e in rows]
            limit, past = None, 0.0
            if STATUS_NAMES[statuses[i]] in LIMIT_STATUSES:
                limit, past = ((solutions[0].limit, solutions[0].excess) if all_solutions
                               else (LIMIT_NAMES[limits[i]], excess[i]))
            results.append(IKResult(pose=tuple(pose), status=STATUS_NAMES[statuses[i]], link=LINK_NAMES[links[i]],
                                    solutions=solutions, limit=limit, excess=past))
        return results

    def jacobian_batch(self, poses, mode: str = "000", near_beta: float | None = None, threads: int | None = None):
        """The IK of each row (as ik_batch) and the Jacobians there: a JacobianBatch."""
        from gantrytau.kinematics.batch import JacobianBatch, solutions_as_arrays

        poses = _rows(poses, 5, "poses are an (N, 5) array of (X, Y, Z, alpha, gamma)")
        threads = _threads(threads)
        backend = self._batch_backend()
        m = mode_to_int(mode)
        if near_beta is None:
            solutions, status, _ = backend.ik_batch(poses, m, threads)
        else:
            solutions, status, _ = backend.ik_track_batch(poses, m, _scalar(near_beta, "near_beta"))
        j5, j6, jacobian_status = backend.jacobians_batch(poses, solutions, threads)
        status = np.where(status == abi.STATUS["ok"], jacobian_status, status).astype(status.dtype)
        beta, q, *_ = solutions_as_arrays(solutions)
        return JacobianBatch(status, beta, q, j5, j6)

    def limit_margins_batch(self, poses, beta, q, threads: int | None = None):
        """Every limit's margin at the solution (beta[i], q[i]) of each row of poses (N, 5): a
        LimitBatch (margins (N, abi.LIMIT_COUNT), positive inside; the verdict per row)."""
        from gantrytau.kinematics.batch import LimitBatch
        from gantrytau.kinematics.c_backend import SOLUTION_DTYPE

        poses = _rows(poses, 5, "poses are an (N, 5) array of (X, Y, Z, alpha, gamma)")
        q = _rows(q, 5, "q is an (N, 5) array of q1..q5")
        beta = np.ascontiguousarray(beta, dtype=np.float64).reshape(-1)
        if not len(poses) == len(beta) == len(q):
            raise UserError(f"poses, beta and q need as many rows, got {len(poses)}, {len(beta)} and {len(q)}")
        solutions = np.zeros(len(poses), SOLUTION_DTYPE)
        solutions["beta"], solutions["q"] = beta, q
        margins, status = self._batch_backend().limit_margins_batch(poses, solutions, _threads(threads))
        return LimitBatch(status, margins)

    def fk_batch(self, q, guess=None):
        """Forward kinematics along the rows of q (N, 5), each row started from the pose of the
        row solved before it (the first from guess, or the home pose): an FKBatch."""
        from gantrytau.kinematics.batch import FKBatch

        q = _rows(q, 5, "q is an (N, 5) array of q1..q5")
        if guess is not None:
            guess = _vector(guess, 6, "a guess is (X, Y, Z, alpha, beta, gamma)")
        poses6, iterations, status = self._batch_backend().fk_track_batch(q, guess)
        return FKBatch(status, poses6, iterations)

    def constraints_batch(self, poses6, q, threads: int | None = None):
        """(status, phi (N, 6), dphi/dpose6 (N, 6, 6), dphi/dq (N, 6, 5)) for each row pair."""
        poses6 = _rows(poses6, 6, "poses6 are an (N, 6) array of (X, Y, Z, alpha, beta, gamma)")
        q = _rows(q, 5, "q is an (N, 5) array of q1..q5")
        if len(q) != len(poses6):
            raise UserError(f"poses6 and q need as many rows, got {len(poses6)} and {len(q)}")
        phi, dpose, dq, status = self._batch_backend().constraints_batch(poses6, q, _threads(threads))
        return status, phi, dpose, dq


def _rows(values, width: int, what: str) -> np.ndarray:
    """values as a C-contiguous float64 (N, width) array, or a UserError naming `what`."""
    try:
        array = np.ascontiguousarray(values, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise UserError(f"{what} of numbers ({error})") from None
    if array.ndim == 1 and array.size == 0:
        array = array.reshape(0, width)
    if array.ndim != 2 or array.shape[1] != width:
        raise UserError(f"{what}, got shape {array.shape}")
    if len(array) > 2**31 - 1:
        raise UserError(f"{what}: at most {2**31 - 1} rows in one call, got {len(array)}")
    return array


def _threads(threads) -> int:
    if threads is None:
        return available_cpus()
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise UserError(f"threads must be a positive whole number, got {threads!r}")
    return threads
