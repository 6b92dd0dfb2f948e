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

from dataclasses import dataclass, field
from importlib import import_module

from . import abi
from .errors import UserError

STATUS_NAMES = abi.STATUS_NAMES   # status code -> name
LINK_NAMES = abi.LINK_LABELS      # link code -> "A".."F", "D/E", or None
BACKENDS = {"c": "gantrytau.c_backend", "python": "gantrytau.solver"}


def _vector(values, size: int, what: str) -> tuple[float, ...]:
    """values as `size` floats, or a UserError naming `what` (e.g. "a pose is (X, Y, Z, alpha, gamma)")."""
    try:
        vector = tuple(float(v) for v in values)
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


def mode_to_int(mode: str) -> int:
    if not (isinstance(mode, str) and len(mode) == 3 and set(mode) <= {"0", "1"}):
        raise UserError(f"mode must be three flags 'ba1 ba2 ba3' of 0 or 1, like '000', got {mode!r}")
    return int(mode, 2)


def mode_to_str(mode: int) -> str:
    return format(mode, "03b")


@dataclass(frozen=True)
class Solution:
    mode: str
    beta: float
    q: tuple[float, ...]

    def as_dict(self) -> dict:
        return {"mode": self.mode, "beta": self.beta, "q": list(self.q)}


@dataclass(frozen=True)
class IKResult:
    pose: tuple[float, ...]
    status: str
    link: str | None = None
    solutions: list[Solution] = field(default_factory=list)

    def as_dict(self) -> dict:
        out = {"pose": list(self.pose), "status": self.status, "solutions": [s.as_dict() for s in self.solutions]}
        if self.link is not None:
            out["link"] = self.link
        return out


@dataclass(frozen=True)
class JacobianResult:
    status: str
    beta: float | None
    q: tuple[float, ...] | None
    j5x5: list[list[float]]
    j5x6: list[list[float]]

    def as_dict(self) -> dict:
        return {"status": self.status, "beta": self.beta, "q": None if self.q is None else list(self.q),
                "J5x5": self.j5x5, "J5x6": self.j5x6}


@dataclass(frozen=True)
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

    def __init__(self, backend: str = "c", machine=None):
        if backend not in BACKENDS:
            raise UserError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
        from .machine import resolve

        self.backend = backend
        self.machine = resolve(machine)
        self._impl = (import_module(BACKENDS[backend]) if self.machine.folder is None
                      else self.machine.backend(backend))

    def _solution(self, raw) -> Solution:
        beta, q, mode = raw
        return Solution(mode=mode_to_str(mode), beta=beta, q=tuple(q))

    def ik(self, pose, mode: str = "000", near_beta: float | None = None, all_solutions: bool = False) -> IKResult:
        pose = _vector(pose, 5, "a pose is (X, Y, Z, alpha, gamma)")
        if all_solutions:
            status, link, raw = self._impl.ik_all(pose)
            solutions = [self._solution(r) for r in raw]
        else:
            m = mode_to_int(mode)
            if near_beta is None:
                status, link, raw = self._impl.ik(pose, m)
            else:
                status, link, raw = self._impl.ik_track(pose, m, _scalar(near_beta, "near_beta"))
            solutions = [] if raw is None else [self._solution(raw)]
        return IKResult(pose=pose, status=STATUS_NAMES[status], link=LINK_NAMES[link], solutions=solutions)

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
