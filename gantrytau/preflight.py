"""Pre-flight check of a planned path: every sample through the IK and the 5x5 Jacobian.

The path is sampled at the control period. Each sample is solved by tracking IK from the one
before (the principal branch at the start), and the actuator speeds are J5x5 times the tool
velocity. The first sample that is unreachable or singular, and any actuator faster than its
drive allows, fail the path: a path that fails is not to be run.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .api import Kinematics
from .drive_train import DriveTrain
from .errors import UserError

ACTUATORS = ("q1", "q2", "q3", "q4", "q5")


@dataclass
class Samples:
    """The sampled path, one row per sample (columns as CSV_COLUMNS)."""
    rows: list[tuple[float, ...]] = field(default_factory=list)


CSV_COLUMNS = (["t", "X", "Y", "Z", "alpha", "gamma"]
               + [f"d{c}" for c in ("X", "Y", "Z", "alpha", "gamma")]
               + [f"dd{c}" for c in ("X", "Y", "Z", "alpha", "gamma")]
               + ["beta"] + list(ACTUATORS) + [f"d{a}" for a in ACTUATORS])


@dataclass
class PreflightReport:
    ok: bool
    total_time: float
    samples: int
    peak_speeds: tuple[float, ...]     # m/s, q1..q5
    speed_limits: tuple[float, ...]
    failure: str | None = None
    rows: list[tuple[float, ...]] = field(default_factory=list)


def preflight(trajectory, kinematics: Kinematics, drive: DriveTrain, dt: float, mode: str = "000",
              keep_rows: bool = False) -> PreflightReport:
    if not (dt > 0.0 and math.isfinite(dt)):
        raise UserError(f"dt must be a positive number of seconds, got {dt!r}")
    limits = drive.actuator_speed_limits()
    peaks = [0.0] * 5
    rows = []
    count = int(math.floor(trajectory.total_time / dt + 1e-9)) + 1
    times = [i * dt for i in range(count)]
    if times[-1] < trajectory.total_time:
        times.append(trajectory.total_time)
    beta = None
    failure = None
    for t in times:
        pose, velocity, acceleration = trajectory.evaluate(t)
        result = kinematics.ik(pose, mode, near_beta=beta)
        where = f"t = {t:.3f} s (moves[{trajectory.move_at(t)}]), pose {tuple(round(v, 5) for v in pose)}"
        if result.status != "ok":
            link = f", link {result.link}" if result.link else ""
            failure = f"{where}: IK {result.status}{link}"
            break
        solution = result.solutions[0]
        beta = solution.beta
        status, j5x5, _ = kinematics.jacobians_at(pose, solution.beta, solution.q)
        if status != "ok":
            failure = f"{where}: Jacobian {status}"
            break
        qdot = [sum(j5x5[r][c] * velocity[c] for c in range(5)) for r in range(5)]
        for i in range(5):
            peaks[i] = max(peaks[i], abs(qdot[i]))
        over = [i for i in range(5) if abs(qdot[i]) > limits[i]]
        if over:
            i = over[0]
            failure = (f"{where}: {ACTUATORS[i]} would move at {abs(qdot[i]):.4f} m/s, "
                       f"beyond its drive's {limits[i]:.4f} m/s")
            break
        if keep_rows:
            rows.append((t, *pose, *velocity, *acceleration, solution.beta, *solution.q, *qdot))
    return PreflightReport(ok=failure is None, total_time=trajectory.total_time, samples=len(times),
                           peak_speeds=tuple(peaks), speed_limits=limits, failure=failure, rows=rows)
