"""The `gantrytau` command: IK, Jacobians, FK, regeneration and the demo.

Each command is a thin wrapper over a plain function (`plan_and_check`, `cosimulate_path`, the
`gantrytau.api` calls) that the demo and other Python code call too.

Exit status: 0 when the command ran (a pose that cannot be solved is reported in its output,
with its status), 1 when a path fails its check or the FMUs end in error, 2 for a user error
(`gantrytau.errors.UserError`: a bad argument, an unreadable or malformed input file, an output
file that cannot be written). Any other exception is a bug and shows its traceback.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from gantrytau.errors import UserError
from gantrytau.files import write_atomically

if TYPE_CHECKING:
    from gantrytau.fmu.master import CosimResult
    from gantrytau.path_program import PathProgram
    from gantrytau.planner import SeedTrajectory, Trajectory
    from gantrytau.preflight import PreflightReport

CSV_HEADER = ["X", "Y", "Z", "alpha", "gamma"]
SEED_POSES = (
    ("home pose (seed ch. 4 and Appendix C)", (0.6542, 0.7964, 1.0886, 0.0, 0.0)),
    ("Simulation 1 (seed 2.2.4)", (1.2, 0.8, 1.0, 0.0, 0.0)),
    ("Simulation 2 (seed 2.2.4, NOTES erratum 4)", (1.2, 0.8, 1.0, 0.2, 0.6)),
)


class UsageError(UserError):
    """A command line the command cannot run: wrong number of values, conflicting options."""


def _json_value(value):
    """JSON has no NaN or infinity: they are written as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_json_value(v) for v in value]
    if isinstance(value, dict):
        return {k: _json_value(v) for k, v in value.items()}
    return value


def _dump(obj) -> str:
    return json.dumps(_json_value(obj), allow_nan=False)


def _kinematics(backend: str):
    from gantrytau.api import Kinematics

    return Kinematics(backend)


def _print_ik_text(result) -> None:
    pose = ", ".join(f"{v:.6g}" for v in result.pose)
    line = f"pose ({pose}): {result.status}"
    if result.link:
        line += f" (link {result.link})"
    print(line)
    for s in result.solutions:
        q = "  ".join(f"q{i + 1}={v:+.6f}" for i, v in enumerate(s.q))
        print(f"  mode {s.mode}  beta={s.beta:+.6f} rad  {q} m")


def _read_poses(path: str):
    """Rows of the CSV as (pose or None, raw values); the header must be X,Y,Z,alpha,gamma."""
    try:
        handle = open(path, newline="", encoding="utf-8")
    except OSError as error:
        raise UsageError(f"{path}: cannot read ({error.strerror})") from None
    with handle:
        rows = list(csv.reader(handle))
    if not rows or [c.strip() for c in rows[0]] != CSV_HEADER:
        raise UsageError(f"{path}: the first line must be the header {','.join(CSV_HEADER)}")
    poses = []
    for row in rows[1:]:
        if not row or all(not c.strip() for c in row):
            continue
        try:
            values = tuple(float(c) for c in row)
        except ValueError:
            values = None
        poses.append(values if values is not None and len(values) == 5 else None)
    return poses


def cmd_ik(args) -> int:
    kinematics = _kinematics(args.backend)
    if args.input:
        if args.values:
            raise UsageError("give either a pose X Y Z ALPHA GAMMA or --input POSES.csv, not both")
        for pose in _read_poses(args.input):
            if pose is None:
                print(_dump({"pose": None, "status": "invalid_input", "solutions": []}))
                continue
            result = kinematics.ik(pose, args.mode, args.near_beta, args.all)
            if args.json:
                print(_dump(result.as_dict()))
            else:
                _print_ik_text(result)
        return 0
    if len(args.values) != 5:
        raise UsageError("ik takes X Y Z ALPHA GAMMA (m, rad) or --input POSES.csv")
    result = kinematics.ik(args.values, args.mode, args.near_beta, args.all)
    if args.json:
        print(_dump(result.as_dict()))
    else:
        _print_ik_text(result)
    return 0


def cmd_jacobian(args) -> int:
    if len(args.values) != 5:
        raise UsageError("jacobian takes X Y Z ALPHA GAMMA (m, rad)")
    result = _kinematics(args.backend).jacobian(args.values, args.mode, args.near_beta)
    if args.json:
        print(_dump(result.as_dict()))
        return 0
    print(f"status {result.status}, beta {result.beta}, q {result.q}")
    for name, matrix in (("J5x5 = dq/d(X,Y,Z,alpha,gamma)", result.j5x5),
                         ("J5x6 = dq/d(X,Y,Z,alpha,beta,gamma)", result.j5x6)):
        print(name)
        for row in matrix:
            print("  " + " ".join(f"{v:+.6f}" for v in row))
    return 0


def cmd_fk(args) -> int:
    if len(args.values) != 5:
        raise UsageError("fk takes Q1 Q2 Q3 Q4 Q5 (m)")
    result = _kinematics(args.backend).fk(args.values, args.guess)
    if args.json:
        print(_dump(result.as_dict()))
    else:
        print(f"status {result.status} after {result.iterations} iterations: pose (X,Y,Z,alpha,beta,gamma) = "
              + ", ".join(f"{v:.9f}" for v in result.pose))
    return 0


def cmd_regenerate(args) -> int:
    from gantrytau.codegen.render import GENERATED, regenerate
    from gantrytau.geometry import DEFAULT_GEOMETRY_FILE, load_geometry

    geometry = load_geometry(args.geometry or DEFAULT_GEOMETRY_FILE)
    destination = Path(args.output) if args.output else GENERATED
    for path in regenerate(geometry, destination):
        print(f"wrote {path}")
    return 0


def _write_csv(rows, columns, output) -> None:
    """All or nothing; a file that cannot be written is the user's to fix, not a bug."""
    def write_rows(handle) -> None:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([repr(float(v)) for v in row] for row in rows)

    write_atomically(output, write_rows)


@dataclass
class PlannedPath:
    """A path program, its trajectory and the pre-flight check of it (`report.ok`: it may run)."""
    program: PathProgram
    trajectory: Trajectory | SeedTrajectory
    report: PreflightReport


def plan_and_check(pathfile: str | Path, *, dt: float = 0.01, seed_compatible: bool = False, backend: str = "c",
                   csv: str | Path | None = None, plot: str | Path | None = None) -> PlannedPath:
    """Plan the path program in `pathfile` and check every sample, `dt` s apart, through the IK
    and the Jacobian against the drives; only a path that passes is written (samples to `csv`,
    their plot to `plot`). `seed_compatible` forces Appendix C as written; otherwise the
    program's own `seed_compatible` decides."""
    from gantrytau.drive_train import load_drive_train
    from gantrytau.path_program import load_path_program
    from gantrytau.planner import make_trajectory
    from gantrytau.preflight import CSV_COLUMNS, preflight

    program = load_path_program(pathfile)
    trajectory = make_trajectory(program, True if seed_compatible else None, tstep=dt)
    report = preflight(trajectory, _kinematics(backend), load_drive_train(), dt, keep_rows=bool(csv or plot))
    planned = PlannedPath(program, trajectory, report)
    if not report.ok:
        return planned  # a path that fails is not to be run, so nothing of it is written
    if csv:
        _write_csv(report.rows, CSV_COLUMNS, csv)
    if plot:
        from gantrytau.plots import plot_path

        mode = "seed-compatible" if (seed_compatible or program.seed_compatible) else "default planner"
        plot_path(report.rows, CSV_COLUMNS, f"{program.name} ({mode}, dt = {dt} s)", plot)
    return planned


def _print_check(planned: PlannedPath) -> int:
    """The planner's warnings and a failed check on stderr; the exit status (1: the path is refused)."""
    for warning in planned.trajectory.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if planned.report.ok:
        return 0
    print(f"gantrytau plan: {planned.program.name} fails its pre-flight check at {planned.report.failure}; "
          "nothing written", file=sys.stderr)
    return 1


def _print_plan_summary(planned: PlannedPath, dt: float) -> None:
    report = planned.report
    clipped = sum("clipped" in w for w in planned.trajectory.warnings)
    print(f"{planned.program.name}: total time {report.total_time:.3f} s, {report.samples} samples at dt = {dt} s, "
          f"{clipped} clipped zone(s)")
    print("peak actuator speeds (m/s; drive limit):")
    for name, peak, limit in zip(("q1", "q2", "q3", "q4", "q5"), report.peak_speeds, report.speed_limits):
        print(f"  {name}: {peak:.4f} ({100.0 * peak / limit:.1f} % of {limit:.3f})")


def cmd_plan(args) -> int:
    # checked here, before the path file is read, so that the message names the option
    if not (args.dt > 0.0 and math.isfinite(args.dt)):
        raise UsageError(f"--dt must be a positive number of seconds, got {args.dt}")
    planned = plan_and_check(args.pathfile, dt=args.dt, seed_compatible=args.seed_compatible,
                             backend=args.backend, csv=args.csv, plot=args.plot)
    status = _print_check(planned)
    if status == 0 and not args.csv:  # with a CSV the file is the answer
        _print_plan_summary(planned, args.dt)
    return status


def cosimulate_path(pathfile: str | Path | None = None, *, step: float = 0.001, fmi: int = 2, feedforward: int = 1,
                    csv: str | Path | None = None, plot: str | Path | None = None) -> CosimResult:
    """Co-simulate the controller and plant FMUs (FMI `fmi`, built first if out of date) on the
    path program in `pathfile` (default the seed's SHORT PATH); the result, also written to
    `csv` and plotted to `plot`."""
    from gantrytau.fmu.build import BUILD, build_all
    from gantrytau.fmu.master import cosimulate

    build_all(BUILD, versions=(fmi,), only_if_stale=True)
    result = cosimulate(pathfile, step=step, fmi=fmi, feedforward=feedforward)
    if csv:
        _write_csv(result.data, result.columns, csv)
    if plot:
        from gantrytau.plots import plot_cosim

        plot_cosim(result, plot)
    return result


def _print_cosim(result: CosimResult, as_json: bool) -> int:
    """The summary on stdout; the exit status (1: an FMU ended in error)."""
    summary = result.summary()
    if as_json:
        print(_dump(summary))
    else:
        print(f"{result.path_name}: FMI {result.fmi}, feed-forward {result.feedforward}, step {result.step} s: "
              f"max TCP error {1e6 * summary['max_tcp_error_m']:.3f} um, RMS {1e6 * summary['rms_tcp_error_m']:.3f} um; "
              f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s "
              f"({summary['realtime_factor']:.0f}x real time)")
    if result.final_status != (0, 0):
        print(f"gantrytau cosim: the FMUs ended with status {result.final_status} (controller, plant)", file=sys.stderr)
        return 1
    return 0


def cmd_cosim(args) -> int:
    result = cosimulate_path(args.pathfile, step=args.step, fmi=args.fmi, feedforward=args.feedforward,
                             csv=args.csv, plot=args.plot)
    return _print_cosim(result, as_json=args.json)


def _print_seed_poses(kinematics) -> None:
    """IK, J5x5 and FK back of each of the seed's test poses."""
    for title, pose in SEED_POSES:
        print(f"== {title}")
        result = kinematics.ik(pose, "000")
        _print_ik_text(result)
        if result.status != "ok":
            continue
        jac = kinematics.jacobian(pose, "000")
        print(f"  J5x5 ({jac.status}), rows q1..q5, columns X Y Z alpha gamma:")
        for row in jac.j5x5:
            print("    " + " ".join(f"{round(v, 5) + 0.0:+.5f}" for v in row))
        fk = kinematics.fk(result.solutions[0].q)
        error = max(abs(a - b) for a, b in zip(fk.pose, (*pose[:4], result.solutions[0].beta, pose[4])))
        print(f"  FK from these q: {fk.status} in {fk.iterations} iterations, "
              f"max deviation from the pose {error:.2e}")


def cmd_demo(args) -> int:
    from gantrytau.path_program import PATHS

    _print_seed_poses(_kinematics(args.backend))
    output = Path(args.output)
    output.mkdir(parents=True, exist_ok=True)  # the demo's own folder; other outputs need theirs to exist
    status = 0
    # the shipped paths, planned and checked through the IK, with their plots
    for name in ("short_path", "long_path"):
        print(f"== path {name}.toml")
        csv_file, plot_file = output / f"{name}.csv", output / f"{name}.png"
        planned = plan_and_check(PATHS / f"{name}.toml", dt=0.01, backend=args.backend, csv=csv_file, plot=plot_file)
        if _print_check(planned) != 0:
            status = 1
            continue
        print(f"  planned and pre-flight checked; wrote {csv_file} and {plot_file}")
    # the main job: both FMUs built and co-simulated on the long path
    print("== co-simulation of the long path (controller and plant FMUs, FMI 2, fmpy)")
    csv_file, plot_file = output / "cosim_long_path.csv", output / "cosim_long_path.png"
    result = cosimulate_path(PATHS / "long_path.toml", step=0.001, fmi=2, feedforward=1, csv=csv_file, plot=plot_file)
    if _print_cosim(result, as_json=False) != 0:
        status = 1
    print(f"  wrote {csv_file} and {plot_file}")
    return status


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gantrytau", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    def backend(p):
        p.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")

    ik = sub.add_parser("ik", help="inverse kinematics of a pose or a CSV of poses")
    ik.add_argument("values", nargs="*", type=float, metavar="X Y Z ALPHA GAMMA")
    ik.add_argument("--input", metavar="POSES.csv", help="CSV with header X,Y,Z,alpha,gamma; one JSON line per row")
    ik.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    ik.add_argument("--near-beta", type=float, default=None, help="track: the root nearest this beta (rad)")
    ik.add_argument("--all", action="store_true", help="every real solution")
    ik.add_argument("--json", action="store_true")
    backend(ik)
    ik.set_defaults(run=cmd_ik)

    jac = sub.add_parser("jacobian", help="the 5x5 and 5x6 inverse Jacobians at a pose")
    jac.add_argument("values", nargs="*", type=float, metavar="X Y Z ALPHA GAMMA")
    jac.add_argument("--mode", default="000")
    jac.add_argument("--near-beta", type=float, default=None)
    jac.add_argument("--json", action="store_true")
    backend(jac)
    jac.set_defaults(run=cmd_jacobian)

    fk = sub.add_parser("fk", help="forward kinematics from q1..q5")
    fk.add_argument("values", nargs="*", type=float, metavar="Q1 Q2 Q3 Q4 Q5")
    fk.add_argument("--guess", nargs=6, type=float, default=None, metavar=("X", "Y", "Z", "ALPHA", "BETA", "GAMMA"))
    fk.add_argument("--json", action="store_true")
    backend(fk)
    fk.set_defaults(run=cmd_fk)

    regen = sub.add_parser("regenerate", help="derive and emit generated/ from a geometry file")
    regen.add_argument("--geometry", metavar="FILE", help="geometry TOML (default geometry/gantry_tau_default.toml)")
    regen.add_argument("--output", metavar="DIR", help="write here instead of generated/")
    regen.set_defaults(run=cmd_regenerate)

    plan_parser = sub.add_parser("plan", help="plan a path program, check it through the IK, write CSV / plot")
    plan_parser.add_argument("pathfile", metavar="PATHFILE")
    plan_parser.add_argument("--dt", type=float, default=0.01, help="sampling (control) period, s (default 0.01)")
    plan_parser.add_argument("--csv", metavar="OUT.csv")
    plan_parser.add_argument("--plot", metavar="OUT.png")
    plan_parser.add_argument("--seed-compatible", action="store_true", help="evaluate exactly as the seed's Appendix C")
    backend(plan_parser)
    plan_parser.set_defaults(run=cmd_plan)

    cosim = sub.add_parser("cosim", help="co-simulate the controller and plant FMUs on a path (fmpy)")
    cosim.add_argument("pathfile", nargs="?", default=None, metavar="PATHFILE",
                       help="path program (default: the seed's SHORT PATH)")
    cosim.add_argument("--step", type=float, default=0.001, help="communication step, s (default 0.001)")
    cosim.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    cosim.add_argument("--feedforward", type=int, choices=(0, 1, 2), default=1)
    cosim.add_argument("--csv", metavar="OUT")
    cosim.add_argument("--plot", metavar="OUT.png")
    cosim.add_argument("--json", action="store_true")
    cosim.set_defaults(run=cmd_cosim)

    demo = sub.add_parser("demo", help="IK, Jacobian and FK of the seed's test poses and home pose; the shipped "
                                        "paths planned, checked and plotted")
    demo.add_argument("--output", default="build/demo", help="folder for the paths' CSV and plots (default build/demo)")
    backend(demo)
    demo.set_defaults(run=cmd_demo)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from gantrytau.api import mode_to_int

    try:
        if getattr(args, "mode", None) is not None:
            mode_to_int(args.mode)  # a bad mode is refused before any work is done
        return args.run(args)
    except UserError as error:  # only the user's errors: anything else is a bug and shows its traceback
        print(f"gantrytau {args.command}: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
