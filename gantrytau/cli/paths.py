"""`gantrytau plan`, `cosim` and `demo`: path programs planned and checked, the FMUs
co-simulated on them, and the main job that shows it all on the seed's poses and paths."""
from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from gantrytau.cli.common import (UsageError, dump, kinematics_for, number_argument, path_program_argument,
                                  print_ik_text)
from gantrytau.core.errors import UserError
from gantrytau.kinematics.seed_poses import SEED_POSES
from gantrytau.path.check import PlannedPath, plan_and_check
from gantrytau.path.program import PATHS

if TYPE_CHECKING:
    from gantrytau.fmu.master import CosimResult

# a co-simulation whose tool strays this far (m) is not following its path: the shipped FMUs
# keep to 11 um on the long path, 1 mm without feed-forward
FAR_OFF_TCP_ERROR = 0.01

# the FMUs, the pictures and MuJoCo are imported by the commands that use them, so that a
# command starts in the time its own work needs (matplotlib, fmpy and MuJoCo take seconds)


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
    if report.peak_torques:
        print("peak motor torques (N m; RMS; motor peak):")
        for name, peak, rms, limit in zip(("q1", "q2", "q3", "q4", "q5"), report.peak_torques, report.rms_torques,
                                          report.torque_limits):
            print(f"  {name}: {peak:.4f} ({100.0 * peak / limit:.1f} % of {limit:.3f}; RMS {rms:.4f})")


def plan_summary(planned: PlannedPath, dt: float, wrote: list[str]) -> dict:
    """What `plan --json` prints: the check's verdict and figures, and the files written."""
    report = planned.report
    return {"path": planned.program.name, "ok": report.ok, "failure": report.failure, "dt_s": dt,
            "total_time_s": report.total_time, "samples": report.samples,
            "clipped_zones": sum("clipped" in w for w in planned.trajectory.warnings),
            "peak_speeds_m_s": list(report.peak_speeds), "speed_limits_m_s": list(report.speed_limits),
            "peak_torques_Nm": list(report.peak_torques), "rms_torques_Nm": list(report.rms_torques),
            "torque_limits_Nm": list(report.torque_limits),
            "warnings": list(planned.trajectory.warnings), "wrote": wrote}


def cmd_plan(args) -> int:
    # checked here, before the path file is read, so that the message names the option
    if not (args.dt > 0.0 and math.isfinite(args.dt)):
        raise UsageError(f"--dt must be a positive number of seconds, got {args.dt}")
    planned = plan_and_check(args.pathfile, dt=args.dt, seed_compatible=args.seed_compatible,
                             backend=args.backend, csv=args.csv, plot=args.plot, machine=args.machine)
    wrote = [str(f) for f in (args.csv, args.plot) if f and planned.report.ok]
    if args.json:
        print(dump(plan_summary(planned, args.dt, wrote)))
        return 0 if planned.report.ok else 1
    status = _print_check(planned)
    if status == 0:
        _print_plan_summary(planned, args.dt)
    for name in wrote:
        print(f"wrote {name}")
    return status


def _print_cosim(result: CosimResult, as_json: bool) -> int:
    """The summary on stdout; the exit status (1: an FMU ended in error)."""
    summary = result.summary()
    if as_json:
        print(dump(summary))
    else:
        print(f"{result.path_name}: FMI {result.fmi}, feed-forward {result.feedforward}, step {result.step} s: "
              f"max TCP error {1e6 * summary['max_tcp_error_m']:.3f} um, RMS {1e6 * summary['rms_tcp_error_m']:.3f} um; "
              f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s "
              f"({summary['realtime_factor']:.0f}x real time)")
    if summary["max_tcp_error_m"] > FAR_OFF_TCP_ERROR:
        print(f"warning: the TCP strays {1e3 * summary['max_tcp_error_m']:.1f} mm from the path (more than "
              f"{1e3 * FAR_OFF_TCP_ERROR:g} mm): the plant does not follow the controller; check --param and the "
              "feed-forward", file=sys.stderr)
    if result.final_status != (0, 0):
        print(f"gantrytau cosim: the FMUs ended with status {result.final_status} (controller, plant)", file=sys.stderr)
        return 1
    return 0


def _params(pairs) -> dict[str, str]:
    params = {}
    for pair in pairs or ():
        name, equals, value = pair.partition("=")
        if not equals or not name or not value:
            raise UsageError(f"--param {pair}: give NAME=VALUE (for example Kv=80 or plant.T_v=0.002)")
        params[name] = value
    return params


def cmd_cosim(args) -> int:
    from gantrytau.fmu.master import cosimulate_path

    result = cosimulate_path(args.pathfile, step=args.step, fmi=args.fmi, feedforward=args.feedforward,
                             csv=args.csv, plot=args.plot, machine=args.machine, params=_params(args.param))
    status = _print_cosim(result, as_json=args.json)
    if not args.json:
        for name in (args.csv, args.plot):
            if name:
                print(f"wrote {name}")
    return status


def _print_seed_poses(kinematics) -> None:
    """IK, J5x5 and FK back of each of the seed's test poses."""
    for title, pose in SEED_POSES:
        print(f"== {title}")
        result = kinematics.ik(pose, "000")
        print_ik_text(result)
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
    from gantrytau.fmu.master import cosimulate_path
    from gantrytau.viz.animation import animate
    from gantrytau.viz.drawing import draw
    from gantrytau.viz.mujoco_verify import render

    output = Path(args.output)
    if output.exists() and not output.is_dir():
        raise UsageError(f"--output {output}: not a folder")
    try:
        output.mkdir(parents=True, exist_ok=True)  # the demo's own folder; other outputs need theirs to exist
    except OSError as error:
        raise UsageError(f"--output {output}: cannot make the folder ({error.strerror or error})") from None
    _print_seed_poses(kinematics_for(args.backend, args.machine))
    # the seed's two test poses drawn as its Figs 2.13-2.16
    for index, (_, pose) in enumerate(SEED_POSES[1:], start=1):
        figure = output / f"robot_simulation{index}.png"
        draw(pose, machine=args.machine, out=figure, backend=args.backend)
        print(f"  drew Simulation {index} into {figure}")
    status = 0
    # the shipped paths, planned and checked through the IK, with their plots
    for name in ("short_path", "long_path"):
        print(f"== path {name}.toml")
        csv_file, plot_file = output / f"{name}.csv", output / f"{name}.png"
        planned = plan_and_check(PATHS / f"{name}.toml", dt=0.01, backend=args.backend, csv=csv_file, plot=plot_file,
                                 machine=args.machine)
        if _print_check(planned) != 0:
            status = 1
            continue
        print(f"  planned and pre-flight checked; wrote {csv_file} and {plot_file}")
    # the SHORT PATH animated (8 s at 10 frames per second keep the demo short)
    animation_file = output / "short_path.gif"
    animate(PATHS / "short_path.toml", animation_file, fps=10, duration=8.0, machine=args.machine,
            backend=args.backend, progress=False)
    print(f"  animated the SHORT PATH into {animation_file}")
    # MuJoCo's view of the machine (issue 12), an extra: a machine without headless OpenGL says so
    try:
        image = render(output / "mujoco_home.png", machine=args.machine)
        print(f"  rendered MuJoCo's model of the machine at the home pose into {image}")
    except UserError as error:
        print(f"  no MuJoCo image: {error}")
    # the main job: both FMUs built and co-simulated on the long path
    print("== co-simulation of the long path (controller and plant FMUs, FMI 2, fmpy)")
    csv_file, plot_file = output / "cosim_long_path.csv", output / "cosim_long_path.png"
    result = cosimulate_path(PATHS / "long_path.toml", step=0.001, fmi=2, feedforward=1, csv=csv_file, plot=plot_file,
                             machine=args.machine)
    if _print_cosim(result, as_json=False) != 0:
        status = 1
    print(f"  wrote {csv_file} and {plot_file}")
    return status


def register_plan(sub) -> None:
    plan_parser = sub.add_parser("plan", help="plan a path program, check it through the IK, write CSV / plot")
    plan_parser.add_argument("pathfile", metavar="PATHFILE", type=path_program_argument,
                             help="path program: a TOML file, or a shipped one by name (short_path, long_path)")
    plan_parser.add_argument("--dt", type=number_argument, default=0.01, help="sampling (control) period, s (default 0.01)")
    plan_parser.add_argument("--csv", metavar="OUT.csv", help="write every sample (the pre-flight's columns) here")
    plan_parser.add_argument("--plot", metavar="OUT.png", help="plot the samples here")
    plan_parser.add_argument("--seed-compatible", action="store_true", help="evaluate exactly as the seed's Appendix C")
    plan_parser.add_argument("--json", action="store_true",
                             help="print the check's verdict, figures and the files written as JSON")
    plan_parser.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")
    plan_parser.set_defaults(run=cmd_plan)


def register_cosim(sub) -> None:
    cosim = sub.add_parser("cosim", help="co-simulate the controller and plant FMUs on a path (fmpy)")
    cosim.add_argument("pathfile", nargs="?", default=None, metavar="PATHFILE", type=path_program_argument,
                       help="path program: a TOML file or a shipped one by name (default: the seed's SHORT PATH)")
    cosim.add_argument("--step", type=number_argument, default=0.001, help="communication step, s (default 0.001)")
    cosim.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="the FMI version of both FMUs (default 2)")
    cosim.add_argument("--feedforward", type=int, choices=(0, 1, 2), default=1,
                       help="the controller's feed-forward through J5x5: 0 none, 1 velocity (default), "
                            "2 velocity and acceleration")
    cosim.add_argument("--param", action="append", metavar="NAME=VALUE",
                       help="set a parameter of the FMUs (Kv, T_v, w_max, belt_ratio[i], lead[i], q_start[i], ...); "
                            "controller.NAME or plant.NAME for one of them; repeatable")
    cosim.add_argument("--csv", metavar="OUT", help="write every communication step's values here")
    cosim.add_argument("--plot", metavar="OUT.png", help="plot the run here")
    cosim.add_argument("--json", action="store_true", help="print the summary as JSON")
    cosim.set_defaults(run=cmd_cosim)


def register_demo(sub) -> None:
    demo = sub.add_parser("demo", help="IK, Jacobian and FK of the seed's test poses and home pose; the shipped "
                                        "paths planned, checked and plotted")
    demo.add_argument("--out", "--output", dest="output", default="build/demo",
                      help="folder for the paths' CSV and plots (default build/demo)")
    demo.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")
    demo.set_defaults(run=cmd_demo)
