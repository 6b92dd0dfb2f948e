"""The public Python API: one interface over the C backend (ctypes) and the pure-Python one.

Poses are (X, Y, Z, alpha, gamma) in m and rad; beta is reported in (-pi, pi]. A mode is the
seed's three flags "ba1 ba2 ba3" as a string, e.g. "010" (0 = right-hand, 1 = left-hand).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from importlib import import_module

from . import abi
from .errors import UserError

STATUS_NAMES = abi.STATUS_NAMES   # status code -> name
LINK_NAMES = abi.LINK_LABELS      # link code -> "A".."F", "D/E", or None
BACKENDS = {"c": "gantrytau.c_backend", "python": "gantrytau.solver"}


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
    """Inverse and forward kinematics and Jacobians through one backend ("c" or "python")."""

    def __init__(self, backend: str = "c"):
        if backend not in BACKENDS:
            raise UserError(f"backend must be one of {sorted(BACKENDS)}, got {backend!r}")
        self.backend = backend
        self._impl = import_module(BACKENDS[backend])

    def _solution(self, raw) -> Solution:
        beta, q, mode = raw
        return Solution(mode=mode_to_str(mode), beta=beta, q=tuple(q))

    def ik(self, pose, mode: str = "000", near_beta: float | None = None, all_solutions: bool = False) -> IKResult:
        pose = tuple(float(v) for v in pose)
        if len(pose) != 5:
            raise UserError(f"a pose is (X, Y, Z, alpha, gamma), got {len(pose)} values")
        if all_solutions:
            status, link, raw = self._impl.ik_all(pose)
            solutions = [self._solution(r) for r in raw]
        else:
            m = mode_to_int(mode)
            if near_beta is None:
                status, link, raw = self._impl.ik(pose, m)
            else:
                status, link, raw = self._impl.ik_track(pose, m, float(near_beta))
            solutions = [] if raw is None else [self._solution(raw)]
        return IKResult(pose=pose, status=STATUS_NAMES[status], link=LINK_NAMES[link], solutions=solutions)

    def beta_roots(self, pose):
        status, roots = self._impl.beta_roots(tuple(float(v) for v in pose))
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
        status, j5, j6 = self._impl.jacobians(tuple(pose), float(beta), tuple(q))
        return STATUS_NAMES[status], j5, j6

    def constraints(self, pose6, q):
        status, phi, dpose, dq = self._impl.constraints(tuple(pose6), tuple(q))
        return STATUS_NAMES[status], phi, dpose, dq

    def fk(self, q, guess=None) -> FKResult:
        q = tuple(float(v) for v in q)
        if len(q) != 5:
            raise UserError(f"forward kinematics takes q1..q5, got {len(q)} values")
        if guess is not None:
            guess = tuple(float(v) for v in guess)
            if len(guess) != 6:
                raise UserError(f"a guess is (X, Y, Z, alpha, beta, gamma), got {len(guess)} values")
        status, pose, iterations = self._impl.fk(q, guess)
        return FKResult(STATUS_NAMES[status], tuple(pose), iterations)
