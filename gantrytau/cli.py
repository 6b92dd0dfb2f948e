"""The `gantrytau` command: IK, Jacobians, FK, regeneration and the demo.

Exit status: 0 when the command ran (a pose that cannot be solved is reported in its output,
with its status), 2 for a usage error or an unreadable input or geometry file.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

CSV_HEADER = ["X", "Y", "Z", "alpha", "gamma"]
SEED_POSES = (
    ("home pose (seed ch. 4 and Appendix C)", (0.6542, 0.7964, 1.0886, 0.0, 0.0)),
    ("Simulation 1 (seed 2.2.4)", (1.2, 0.8, 1.0, 0.0, 0.0)),
    ("Simulation 2 (seed 2.2.4, NOTES erratum 4)", (1.2, 0.8, 1.0, 0.2, 0.6)),
)


class UsageError(Exception):
    pass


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


def _write_csv(rows, columns, output: str) -> None:
    """All or nothing: written to a temporary file, renamed when complete."""
    import os
    import tempfile

    target = Path(output)
    fd, temporary = tempfile.mkstemp(dir=target.parent if str(target.parent) else ".", suffix=".csv")
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(columns)
            for row in rows:
                writer.writerow([repr(float(v)) for v in row])
        os.chmod(temporary, 0o644)
        os.replace(temporary, target)
    except BaseException:
        os.unlink(temporary)
        raise


def cmd_plan(args) -> int:
    from gantrytau.drive_train import load_drive_train
    from gantrytau.path_program import load_path_program
    from gantrytau.planner import make_trajectory
    from gantrytau.preflight import CSV_COLUMNS, preflight

    if not (args.dt > 0.0 and math.isfinite(args.dt)):
        raise UsageError(f"--dt must be a positive number of seconds, got {args.dt}")
    program = load_path_program(args.pathfile)
    trajectory = make_trajectory(program, True if args.seed_compatible else None, tstep=args.dt)
    for warning in trajectory.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    report = preflight(trajectory, _kinematics(args.backend), load_drive_train(), args.dt,
                       keep_rows=bool(args.csv or args.plot))
    if not report.ok:
        print(f"gantrytau plan: {program.name} fails its pre-flight check at {report.failure}; "
              "nothing written", file=sys.stderr)
        return 1
    if args.csv:
        _write_csv(report.rows, CSV_COLUMNS, args.csv)
    if args.plot:
        from gantrytau.plots import plot_path

        mode = "seed-compatible" if (args.seed_compatible or program.seed_compatible) else "default planner"
        plot_path(report.rows, CSV_COLUMNS, f"{program.name} ({mode}, dt = {args.dt} s)", args.plot)
    if not args.csv:
        clipped = sum("clipped" in w for w in trajectory.warnings)
        print(f"{program.name}: total time {report.total_time:.3f} s, {report.samples} samples at dt = {args.dt} s, "
              f"{clipped} clipped zone(s)")
        print("peak actuator speeds (m/s; drive limit):")
        for name, peak, limit in zip(("q1", "q2", "q3", "q4", "q5"), report.peak_speeds, report.speed_limits):
            print(f"  {name}: {peak:.4f} ({100.0 * peak / limit:.1f} % of {limit:.3f})")
    return 0


def cmd_cosim(args) -> int:
    from gantrytau.fmu.build import BUILD, build_all
    from gantrytau.fmu.master import cosimulate

    build_all(BUILD, versions=(args.fmi,), only_if_stale=True)
    result = cosimulate(args.pathfile, step=args.step, fmi=args.fmi, feedforward=args.feedforward)
    if args.csv:
        _write_csv(result.data, result.columns, args.csv)
    if args.plot:
        from gantrytau.plots import plot_cosim

        plot_cosim(result, args.plot)
    summary = result.summary()
    if args.json:
        print(_dump(summary))
    else:
        print(f"{result.path_name}: FMI {args.fmi}, feed-forward {args.feedforward}, step {args.step} s: "
              f"max TCP error {1e6 * summary['max_tcp_error_m']:.3f} um, RMS {1e6 * summary['rms_tcp_error_m']:.3f} um; "
              f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s "
              f"({summary['realtime_factor']:.0f}x real time)")
    if result.final_status != (0, 0):
        print(f"gantrytau cosim: the FMUs ended with status {result.final_status} (controller, plant)", file=sys.stderr)
        return 1
    return 0


def cmd_demo(args) -> int:
    kinematics = _kinematics(args.backend)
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
    # the shipped paths, planned and checked through the IK, with their plots
    from gantrytau.path_program import PATHS

    output = Path(args.output)
    output.mkdir(parents=True, exist_ok=True)
    status = 0
    for name in ("short_path", "long_path"):
        print(f"== path {name}.toml")
        plot_args = argparse.Namespace(pathfile=str(PATHS / f"{name}.toml"), dt=0.01, csv=str(output / f"{name}.csv"),
                                       plot=str(output / f"{name}.png"), seed_compatible=False, backend=args.backend)
        if cmd_plan(plot_args) != 0:
            status = 1
            continue
        print(f"  planned and pre-flight checked; wrote {plot_args.csv} and {plot_args.plot}")
    # the main job: both FMUs built and co-simulated on the long path
    print("== co-simulation of the long path (controller and plant FMUs, FMI 2, fmpy)")
    cosim_args = argparse.Namespace(pathfile=str(PATHS / "long_path.toml"), step=0.001, fmi=2, feedforward=1,
                                    csv=str(output / "cosim_long_path.csv"), plot=str(output / "cosim_long_path.png"),
                                    json=False)
    if cmd_cosim(cosim_args) != 0:
        status = 1
    print(f"  wrote {cosim_args.csv} and {cosim_args.plot}")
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
    from gantrytau.geometry import GeometryError
    from gantrytau.path_program import PathProgramError

    try:
        if getattr(args, "mode", None) is not None:
            mode_to_int(args.mode)
        return args.run(args)
    except (UsageError, GeometryError, PathProgramError, ValueError) as error:
        print(f"gantrytau {args.command}: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
