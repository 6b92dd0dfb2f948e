"""Pre-flight check of a planned path: every sample through the IK and the 5x5 Jacobian.

The path is sampled at the control period. Each sample is solved by tracking IK from the one
before (the principal branch at the start), and the actuator speeds are J5x5 times the tool
velocity. The first sample that is unreachable, singular or past a limit of the geometry (an
actuator's range, a joint's cone, two links or a link and the platform overlapping: the failure
names the time, the move, the limit and by how much), and any actuator faster than its drive
allows, fail the path: a path that fails is not to be run. With a mass model (the machine's
geometry and drive train have their [dynamics] tables) each sample's motor torques come from the
inverse dynamics (gantrytau.dynamics.inverse), and one beyond its motor's peak torque fails the path
too, naming the time, the move and the actuator.

The samples are generated one at a time (`sample_times`), and a path that would need more than
`MAX_SAMPLES` (1,000,000: 1000 s at dt = 1 ms, 10,000 s at 10 ms) is refused before any is
taken, with a message naming its duration and dt. Each good sample goes to `sink` as it is
checked (the CLI streams them into its CSV); only `keep_rows` keeps them all.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from gantrytau.kinematics.api import Kinematics, limit_text
from gantrytau.model.drive_train import DriveTrain
from gantrytau.core.errors import UserError

ACTUATORS = ("q1", "q2", "q3", "q4", "q5")
MAX_SAMPLES = 1_000_000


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
    # with a mass model (else empty): the largest |torque| and the RMS torque of each motor (N m),
    # and each motor's peak torque
    peak_torques: tuple[float, ...] = ()
    rms_torques: tuple[float, ...] = ()
    torque_limits: tuple[float, ...] = ()


def sample_count(total_time: float, dt: float) -> int:
    """How many samples `sample_times` gives; a UserError naming the duration and dt if the
    duration is not a finite time or the count is beyond MAX_SAMPLES."""
    if not (dt > 0.0 and math.isfinite(dt)):
        raise UserError(f"dt must be a positive number of seconds, got {dt!r}")
    if not (total_time >= 0.0 and math.isfinite(total_time)):
        raise UserError(f"the path's duration is {total_time!r} s, which cannot be sampled")
    steps = total_time / dt + 1e-9
    if steps < 2.0 ** 53:  # counted exactly (false for an overflow to infinity too)
        count = int(math.floor(steps)) + 1
        samples = count + (1 if (count - 1) * dt < total_time else 0)
        if samples <= MAX_SAMPLES:
            return samples
        shown = f"{samples:,}"
    else:
        shown = f"{steps:.3g}"
    raise UserError(f"the path takes {total_time:.6g} s: at dt = {dt:g} s that is {shown} samples, more than "
                    f"the pre-flight's {MAX_SAMPLES:,} (sample less often or shorten the path)")


def sample_times(total_time: float, dt: float) -> Iterator[float]:
    """0, dt, 2 dt, ... up to the end of the path, and its end time if that falls between:
    generated one at a time, never as a list (checked by `sample_count` first)."""
    sample_count(total_time, dt)
    count = int(math.floor(total_time / dt + 1e-9)) + 1
    for i in range(count):
        yield i * dt
    if (count - 1) * dt < total_time:
        yield total_time


def preflight(trajectory, kinematics: Kinematics, drive: DriveTrain, dt: float, mode: str = "000",
              keep_rows: bool = False, sink: Callable[[tuple[float, ...]], None] | None = None,
              dynamics=None, on_torque: Callable | None = None) -> PreflightReport:
    """Check the trajectory sampled every `dt` s (see the module docstring). Each good sample's
    row (columns as CSV_COLUMNS) goes to `sink` if given, and into the report's rows if
    `keep_rows`. With `dynamics` (an InverseDynamics) the motor torques are checked too, and
    `on_torque(t, move, force, torque, speed, power)` sees each sample's."""
    samples = sample_count(trajectory.total_time, dt)
    limits = drive.actuator_speed_limits()
    peaks = [0.0] * 5
    rows = []
    beta = None
    failure = None
    torque_peaks, torque_squares = [0.0] * 5, [0.0] * 5
    torque_limits = tuple(dynamics.drive.peak_torque) if dynamics is not None else ()
    for t in sample_times(trajectory.total_time, dt):
        pose, velocity, acceleration = trajectory.evaluate(t)
        result = kinematics.ik(pose, mode, near_beta=beta)
        where = f"t = {t:.3f} s (moves[{trajectory.move_at(t)}]), pose {tuple(round(v, 5) for v in pose)}"
        if result.status != "ok":
            link = f", link {result.link}" if result.link else ""
            past = f": {limit_text(result.limit, result.excess)}" if result.limit else ""
            failure = f"{where}: IK {result.status}{link}{past}"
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
        if dynamics is not None:
            failure = _check_torques(dynamics, pose, solution, velocity, acceleration, where, t, trajectory,
                                     torque_peaks, torque_squares, on_torque)
            if failure:
                break
        if keep_rows or sink is not None:
            row = (t, *pose, *velocity, *acceleration, solution.beta, *solution.q, *qdot)
            if sink is not None:
                sink(row)
            if keep_rows:
                rows.append(row)
    rms = tuple(math.sqrt(v / samples) for v in torque_squares) if dynamics is not None else ()
    return PreflightReport(ok=failure is None, total_time=trajectory.total_time, samples=samples,
                           peak_speeds=tuple(peaks), speed_limits=limits, failure=failure, rows=rows,
                           peak_torques=tuple(torque_peaks) if dynamics is not None else (), rms_torques=rms,
                           torque_limits=torque_limits)


def _check_torques(dynamics, pose, solution, velocity, acceleration, where, t, trajectory, peaks, squares,
                   on_torque) -> str | None:
    """The sample's motor torques: the failure text if one is beyond its motor's peak torque."""
    force, z_dot, z_ddot = dynamics.forces_at(pose, solution.beta, solution.q, velocity, acceleration)
    torque, speed, power = dynamics.torques(force, z_dot[6:], z_ddot[6:])
    if on_torque is not None:
        on_torque(t, trajectory.move_at(t), force, torque, speed, power)
    limits = dynamics.drive.peak_torque
    for i in range(5):
        peaks[i] = max(peaks[i], abs(float(torque[i])))
        squares[i] += float(torque[i]) ** 2
    over = [i for i in range(5) if not abs(float(torque[i])) <= limits[i]]
    if over:
        i = over[0]
        return (f"{where}: {ACTUATORS[i]} needs {abs(float(torque[i])):.4f} N m of its motor, beyond its "
                f"peak torque {limits[i]:.4f} N m")
    return None
