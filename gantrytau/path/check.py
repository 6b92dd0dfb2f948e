"""A path program planned and checked before it runs: every sample through the IK and the
Jacobian against the drives (gantrytau.path.preflight); only a path that passes is written."""
from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

from gantrytau.core.files import write_atomically
from gantrytau.kinematics.api import Kinematics
from gantrytau.path.planner import SeedTrajectory, Trajectory, make_trajectory
from gantrytau.path.preflight import CSV_COLUMNS, PreflightReport, preflight
from gantrytau.path.program import PathProgram, load_path_program


class _PathRefused(Exception):
    """A path failed its pre-flight check while its samples were streamed into the CSV."""

def _preflight_into_csv(check, output) -> PreflightReport:
    """Run `check(sink)` (the pre-flight) with each sample's row written to `output` as it comes,
    through a temporary file that becomes `output` only if the path passes (so memory stays
    constant, and a refused path writes nothing)."""
    report = None

    def write_rows(handle) -> None:
        nonlocal report
        writer = csv.writer(handle)
        writer.writerow(CSV_COLUMNS)
        report = check(lambda row: writer.writerow([repr(float(v)) for v in row]))
        if not report.ok:
            raise _PathRefused

    try:
        write_atomically(output, write_rows)
    except _PathRefused:
        pass
    return report

def inverse_dynamics_of(machine, backend: str = "c"):
    """The machine's inverse dynamics for the pre-flight's torque check, or None when its geometry
    or drive train has no mass model (the check is then the kinematic one alone)."""
    if getattr(machine.geometry, "mass_model", None) is None or getattr(machine.drive_train, "dynamics", None) is None:
        return None
    from gantrytau.dynamics.inverse import InverseDynamics

    return InverseDynamics(machine, backend)


@dataclass
class PlannedPath:
    """A path program, its trajectory and the pre-flight check of it (`report.ok`: it may run)."""
    program: PathProgram
    trajectory: Trajectory | SeedTrajectory
    report: PreflightReport


def plan_and_check(pathfile: str | Path, *, dt: float = 0.01, seed_compatible: bool = False, backend: str = "c",
                   csv: str | Path | None = None, plot: str | Path | None = None, machine=None) -> PlannedPath:
    """Plan the path program in `pathfile` (a file, or a shipped one by name: `short_path`) and check every sample, `dt` s apart, through the IK
    and the Jacobian against the drives; only a path that passes is written (samples to `csv`,
    their plot to `plot`). `seed_compatible` forces Appendix C as written; otherwise the
    program's own `seed_compatible` decides. `machine`: a machine folder (default: the package's)."""
    program = load_path_program(pathfile)
    trajectory = make_trajectory(program, True if seed_compatible else None, tstep=dt)
    kinematics = Kinematics(backend or "c", machine=machine)
    drive = kinematics.machine.drive_train

    dynamics = inverse_dynamics_of(kinematics.machine, backend or "c")

    def check(sink=None) -> PreflightReport:
        return preflight(trajectory, kinematics, drive, dt, keep_rows=bool(plot), sink=sink, dynamics=dynamics)

    # the samples stream into the CSV (a temporary file until the path has passed)
    report = _preflight_into_csv(check, csv) if csv else check()
    planned = PlannedPath(program, trajectory, report)
    if not report.ok:
        return planned  # a path that fails is not to be run, so nothing of it is written
    if plot:
        from gantrytau.viz.plots import plot_path

        mode = "seed-compatible" if (seed_compatible or program.seed_compatible) else "default planner"
        plot_path(report.rows, CSV_COLUMNS, f"{program.name} ({mode}, dt = {dt} s)", plot)
    return planned
