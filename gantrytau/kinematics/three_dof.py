"""The machine in its 3-DoF configuration (telescopic links C and F locked): the seed's two models.

simplified (seed 2.2.1): three links L1, L2, L3 meet in one platform point P; each cart is
    q_i = X_P -/+ sqrt(L_i^2 - (Y_P - Y_i)^2 - (Z_P - Z_i)^2) (eq. 2.6-2.8, - right-hand,
    + left-hand), beta = +/- arccos((Z_P - Z_3) / sqrt(L_3^2 - (Y_P - Y_3)^2)) (eq. 2.11, the sign
    as eq. 2.28: + for a right-hand cart 3), and the TCP is P + (0, y_offset, 0) (eq. 2.16).
    Its parameters come from the geometry (SimplifiedParameters says which).
general (seed 2.2.2): the real machine with C and F at their locked lengths, so alpha = gamma
    = 0; IK, FK from q1..q3 and the 3x3 Jacobian over the specialised kernels of
    gantrytau/derive/kernel_expressions_3dof.py (generated/python/kernels_3dof.py), IK by the 5-DoF solver's algorithm
    (gantrytau/kinematics/python_twin.py: the same modes, statuses and branch policy).

Results have the 5-DoF shapes (api.IKResult and friends) with q of length 3 (q1, q2, q3).
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from gantrytau.core import abi
from gantrytau.kinematics.api import IKResult, Solution, mode_to_int, mode_to_str
from gantrytau.core.errors import UserError
from gantrytau.machine import default_kernels_3dof
from gantrytau.machine.folder import import_kernels
from gantrytau.machine.machine import FOLDER_LAYOUT, Machine, check_same_geometry
from gantrytau.model.geometry import Geometry
from gantrytau.kinematics.python_twin import (FK_MAX_ITERATIONS, FK_MAX_STEP, FK_RESIDUAL_TOLERANCE, MAX_LENGTH, SINGULAR_DETERMINANT,
                     SINGULAR_PIVOT, PythonSolver)
from gantrytau.kinematics.trig import trig_pose, wrap_angle

MODELS = ("general", "simplified")
LOCKING_TOLERANCE = 1e-9  # m: q4, q5 of the general model must be the locked lengths to this


def _pose3(pose) -> tuple[float, float, float]:
    values = tuple(float(v) for v in pose)
    if len(values) != 3:
        raise UserError(f"a 3-DoF pose is X, Y, Z (m): got {len(values)} values")
    return values


def _valid(values) -> bool:
    return all(math.isfinite(v) and abs(v) <= MAX_LENGTH for v in values)


# ---------------------------------------------------------------- the simplified model (2.2.1)

@dataclass(frozen=True)
class SimplifiedParameters:
    """L1, L2, L3: the lengths of links A, B, D (the seed's L1 = 1.25, L21 = 1.09, L31 = 1.25 m);
    base_yz: the (Y, Z) of their base joints (the geometry's base offsets; the carts move along
    X only); y_offset: the TCP's distance from the platform point along Y (eq. 2.16; the seed
    gives no value, its Fig. 2.6 is lost, and the geometry's TCP is the platform frame's origin,
    so 0 by default)."""
    lengths: tuple[float, float, float]
    base_yz: tuple[tuple[float, float], tuple[float, float], tuple[float, float]]
    y_offset: float = 0.0

    @classmethod
    def from_geometry(cls, geometry: Geometry, y_offset: float = 0.0) -> "SimplifiedParameters":
        if not geometry.ideal_tracks:
            # the seed's simplified model (2.2.1) has its carts along X and no encoder offsets
            raise UserError(f"{geometry.source_file}: the simplified 3-DoF model (seed 2.2.1) is the ideal machine's: "
                            "its tracks along X and no encoder offsets; this geometry's [tracks] table has others "
                            "(use the general model)")
        links = [geometry.link(name) for name in "ABD"]
        return cls(tuple(float(link.length) for link in links),
                   tuple((float(link.base_offset[1]), float(link.base_offset[2])) for link in links), float(y_offset))

    def as_dict(self) -> dict:
        return {"links": {f"L{i + 1}": {"link": name, "length": length, "base_y": yz[0], "base_z": yz[1]}
                          for i, (name, length, yz) in enumerate(zip("ABD", self.lengths, self.base_yz))},
                "y_offset": self.y_offset, "sources": SIMPLIFIED_SOURCES}


SIMPLIFIED_SOURCES = {
    "L1": "link A's length: the seed's L1 = 1.25 m (Appendix A)",
    "L2": "link B's length: the seed's L21 = 1.09 m (Appendix A; B and C are parallel, 2.2.2)",
    "L3": "link D's length: the seed's L31 = 1.25 m (Appendix A)",
    "base_y, base_z": "the base offsets of links A, B, D in the geometry (assumed, docs/model.md#assumed-geometry; the seed's "
                      "Y_i, Z_i of eq. 2.6-2.8 have no values)",
    "y_offset": "0: the seed gives none (Fig. 2.6 is lost), and the geometry's TCP is the platform frame's origin",
}


def simplified_ik(parameters: SimplifiedParameters, pose, mode: str = "000", all_solutions: bool = False) -> IKResult:
    """eq. 2.6-2.8, 2.11 and 2.16 at the TCP (X, Y, Z); mode bits: cart 1, cart 2, cart 3 (0 right-hand)."""
    pose = _pose3(pose)
    if not _valid(pose):
        return IKResult(pose, "invalid_input")
    x_p, y_p, z_p = pose[0], pose[1] - parameters.y_offset, pose[2]
    roots = []
    for name, length, (y_i, z_i) in zip("ABD", parameters.lengths, parameters.base_yz):
        radicand = length ** 2 - (y_p - y_i) ** 2 - (z_p - z_i) ** 2
        if radicand < 0.0:
            return IKResult(pose, "unreachable", name)
        roots.append(math.sqrt(radicand))
    length_3, (y_3, z_3) = parameters.lengths[2], parameters.base_yz[2]
    projection = math.sqrt(max(length_3 ** 2 - (y_p - y_3) ** 2, 0.0))  # eq. 2.10, >= the root above
    # eq. 2.9: |Z_P - Z_3| <= the projection, as the radicand of D is not negative
    angle = math.acos(max(-1.0, min(1.0, (z_p - z_3) / projection))) if projection > 0.0 else 0.0
    modes = range(8) if all_solutions else [mode_to_int(mode)]
    solutions = []
    for m in modes:
        signs = [1.0 if m & bit else -1.0 for bit in (4, 2, 1)]  # + left-hand, - right-hand
        q = tuple(x_p + s * r for s, r in zip(signs, roots))
        beta = angle if signs[2] < 0 else -angle
        if not any(s.q == q for s in solutions):  # a radicand of zero gives one solution, not two
            solutions.append(Solution(mode_to_str(m), beta, q))
    return IKResult(pose, "ok", None, solutions)


# ---------------------------------------------------------------- the general model (2.2.2)

@dataclass(slots=True)
class Jacobian3Result:
    status: str
    beta: float | None
    q: tuple[float, ...] | None
    j3x3: list[list[float]]

    def as_dict(self) -> dict:
        return {"status": self.status, "beta": self.beta, "q": None if self.q is None else list(self.q),
                "J3x3": self.j3x3}


@dataclass(slots=True)
class FK3Result:
    status: str
    pose: tuple[float, ...]      # X, Y, Z
    beta: float
    iterations: int

    def as_dict(self) -> dict:
        return {"status": self.status, "pose": list(self.pose), "beta": self.beta, "iterations": self.iterations}


class General3DoF:
    """IK, FK and the 3x3 Jacobian of the machine with C and F locked, over a 3-DoF kernels module
    (default: the package's generated/python/kernels_3dof.py)."""

    def __init__(self, kernels=None, limits: bool = True):
        if kernels is None:
            kernels = default_kernels_3dof
        self.kernels = kernels
        # limits=False: the mechanism alone, nothing refused past the geometry's [limits]
        self.solver = PythonSolver(kernels, limits=limits)
        # what q4, q5 read when C and F are locked (the lengths, less any encoder offsets)
        self.locked = (getattr(kernels, "LOCKED_READING_C", kernels.LOCKED_LENGTH_C),
                       getattr(kernels, "LOCKED_READING_F", kernels.LOCKED_LENGTH_F))
        home = self.ik(kernels.HOME_POSE5[:3])
        if home.status != "ok":
            raise UserError(f"3-DoF model: the home pose {kernels.HOME_POSE5[:3]} has no solution ({home.status})")

    def _solution(self, raw, mark=(-1, 0.0)) -> Solution:
        beta, q, mode = raw
        # locked C and F keep alpha = gamma = 0 only if B || C and D || F (the geometry's design)
        if max(abs(q[3] - self.locked[0]), abs(q[4] - self.locked[1])) > LOCKING_TOLERANCE:
            raise UserError(f"3-DoF model: at alpha = gamma = 0 links C and F read q4, q5 = {q[3]:.9g}, {q[4]:.9g} m, "
                            f"not their locked {self.locked[0]:.9g}, {self.locked[1]:.9g} m: in this geometry B and C "
                            "(or D and F) are not parallel, so locking them does not keep the platform level")
        return Solution(mode_to_str(mode), beta, tuple(q[:3]), abi.LIMIT_LABELS[mark[0]], mark[1])

    def ik(self, pose, mode: str = "000", near_beta: float | None = None, all_solutions: bool = False) -> IKResult:
        pose = _pose3(pose)
        pose5 = [*pose, 0.0, 0.0]
        limit, excess = None, 0.0
        if all_solutions:
            if near_beta is not None:
                raise UserError("all_solutions gives every branch; near_beta picks one: give either, not both")
            status, link, raws = self.solver.ik_all(pose5)
            solutions = [self._solution(r, mark) for r, mark in zip(raws, raws.marks)]
            if abi.STATUS_NAMES[status] in ("joint_limit", "collision"):  # every solution past a limit
                limit, excess = solutions[0].limit, solutions[0].excess
        else:
            m = mode_to_int(mode)
            answer = (self.solver.ik(pose5, m) if near_beta is None
                      else self.solver.ik_track(pose5, m, float(near_beta)))
            status, link, raw = answer
            solutions = [] if raw is None else [self._solution(raw)]
            if hasattr(answer, "limit"):  # refused past a limit (limit_check.Refused)
                limit, excess = abi.LIMIT_LABELS[answer.limit], answer.excess
        return IKResult(pose, abi.STATUS_NAMES[status], abi.LINK_LABELS[link], solutions, limit, excess)

    def jacobian(self, pose, mode: str = "000", near_beta: float | None = None) -> Jacobian3Result:
        """J3x3 = dq/d(X, Y, Z) on the branch IK picks."""
        zeros = [[0.0] * 3 for _ in range(3)]
        result = self.ik(pose, mode, near_beta)
        if result.status != "ok":
            return Jacobian3Result(result.status, None, None, zeros)
        solution = result.solutions[0]
        out = self.kernels.jacobian3(trig_pose([*result.pose, 0.0, 0.0], solution.beta), list(solution.q))
        if (any(abs(p) <= 2.0 * SINGULAR_PIVOT for p in (out.pivot_a, out.pivot_b, out.pivot_d))
                or abs(out.arm3_determinant) <= SINGULAR_DETERMINANT):
            return Jacobian3Result("singular", solution.beta, solution.q, zeros)
        j = out.j3x3
        return Jacobian3Result("ok", solution.beta, solution.q, [list(j[3 * r:3 * r + 3]) for r in range(3)])

    def fk(self, q, guess=None) -> FK3Result:
        """(X, Y, Z) and beta from q1..q3: Newton on links A, B, D, E in (X, Y, Z, beta), from guess
        (X, Y, Z, beta) or the home pose on its principal branch."""
        q = tuple(float(v) for v in q)
        if len(q) != 3:
            raise UserError(f"3-DoF FK takes q1, q2, q3 (m): got {len(q)} values")
        failed = FK3Result("invalid_input", (0.0, 0.0, 0.0), 0.0, 0)
        if not _valid(q) or (guess is not None and (len(guess) != 4 or not _valid(guess))):
            return failed
        if guess is None:
            home = self.ik(self.kernels.HOME_POSE5[:3])
            x = np.array([*home.pose, home.solutions[0].beta])
        else:
            x = np.array(guess, dtype=float)
        for iterations in range(FK_MAX_ITERATIONS + 1):
            out = self.kernels.constraints3(trig_pose([x[0], x[1], x[2], 0.0, 0.0], x[3]), list(q))
            phi, dphi = np.array(out.phi), np.array(out.dphi).reshape(4, 4)
            if np.max(np.abs(phi)) <= FK_RESIDUAL_TOLERANCE:
                if not _valid(x[:3]):
                    break
                return FK3Result("ok", tuple(float(v) for v in x[:3]), wrap_angle(float(x[3])), iterations)
            if iterations == FK_MAX_ITERATIONS:
                break
            try:
                step = np.linalg.solve(dphi, -phi)
            except np.linalg.LinAlgError:
                return FK3Result("singular", (0.0, 0.0, 0.0), 0.0, iterations)
            if not np.all(np.isfinite(step)) or np.linalg.cond(dphi) > 1e12:
                return FK3Result("singular", (0.0, 0.0, 0.0), 0.0, iterations)
            largest = float(np.max(np.abs(step)))
            x = x + step * (FK_MAX_STEP / largest if largest > FK_MAX_STEP else 1.0)
            if not np.all(np.isfinite(x)):
                break
        return FK3Result("not_converged", (0.0, 0.0, 0.0), 0.0, FK_MAX_ITERATIONS)


@lru_cache(maxsize=None)
def general_3dof(machine: Machine) -> General3DoF:
    """The machine in its 3-DoF configuration, over its generated 3-DoF kernels (their geometry
    checked as the 5-DoF kernels'); one per machine."""
    if machine.folder is None:
        module, where = default_kernels_3dof, "generated/python/kernels_3dof.py"
    else:
        path = machine.folder / FOLDER_LAYOUT["kernels_3dof"]
        module, where = import_kernels(path, hashlib.sha256(path.read_bytes()).hexdigest()[:16]), str(path)
    check_same_geometry(module.GEOMETRY_HASH, where, machine.kernels.GEOMETRY_HASH, machine.kernels_where)
    return General3DoF(module)
