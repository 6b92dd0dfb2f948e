"""`gantrytau velocities`, `info`, `workspace` and `sweep`: studies of one machine, or of many."""
from __future__ import annotations

import json

from gantrytau.cli.common import (EXIT_NOT_SOLVED, NEGATIVE_NUMBER, UsageError, dump, number_argument,
                                  positive_int)
from gantrytau.core.errors import UserError
from gantrytau.kinematics.api import Kinematics
from gantrytau.machine.folder import resolve
from gantrytau.studies.info import format_info, machine_info, models
from gantrytau.studies.sweep import load_sweep, run_sweep
from gantrytau.studies.workspace import (DEFAULT_RESOLUTION, checked_bounds, evaluate_workspace, format_summary,
                                         grid_axes, orientation_values, plot_workspace, slice_index)


def cmd_velocities(args) -> int:
    """Print the velocities as JSON (--json) or as text; exit status 0 when solved."""
    if len(args.values) != 5:
        raise UsageError("velocities takes X Y Z ALPHA GAMMA (m, rad)")
    if args.rates is None:
        raise UsageError("velocities needs --rates VX VY VZ WA WG (m/s, rad/s)")
    kinematics = Kinematics(args.backend, machine=args.machine)
    result = kinematics.velocities(args.values, args.rates, args.mode, getattr(args, "near_beta", None))
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    accels = _accelerations(args, kinematics, result)
    if args.json:
        out = result.as_dict()
        if accels is not None:
            extra = accels.as_dict()
            for name, link in extra.pop("links").items():
                out["links"][name].update(link)
            out.update(extra)
        print(dump(out))
        return status
    print(f"status {result.status}, beta {result.beta}, beta_dot {result.beta_dot}")
    print(f"q     {result.q}")
    print(f"q_dot {_row(result.q_dot)}")
    for name, link in result.as_dict()["links"].items():
        print(f"link {name}: length rate {link['length_rate']:+.6g} m/s, "
              f"angular velocity ({_row(link['angular_velocity'])}) rad/s")
        print(f"        platform joint ({_row(link['platform_joint_velocity'])}) m/s, "
              f"base joint ({_row(link['base_joint_velocity'])}) m/s")
    if accels is not None:
        print(f"beta_ddot {accels.beta_ddot:+.6g}")
        print(f"q_ddot {_row(accels.q_ddot)}")
        print(f"platform angular velocity ({_row(accels.platform_angular_velocity)}) rad/s, "
              f"acceleration ({_row(accels.platform_angular_acceleration)}) rad/s^2")
        for name, link in accels.as_dict()["links"].items():
            print(f"link {name}: angular acceleration ({_row(link['angular_acceleration'])}) rad/s^2, platform joint "
                  f"({_row(link['platform_joint_acceleration'])}), base joint ({_row(link['base_joint_acceleration'])}) "
                  "m/s^2")
    return status


def _accelerations(args, kinematics, result):
    """With --accels, the accelerations of the mechanism at the solution (None without, or unsolved)."""
    if args.accels is None or result.status != "ok":
        return None
    import math

    from gantrytau.dynamics.accelerations import accelerations
    from gantrytau.dynamics.inverse import MAX_ACCEL
    if not all(math.isfinite(v) and abs(v) <= MAX_ACCEL for v in args.accels):
        raise UsageError(f"--accels: each acceleration must be finite and within +-{MAX_ACCEL:g} (m/s^2, rad/s^2)")
    return accelerations(kinematics.machine, args.values, result.beta, result.q, args.rates, args.accels)


def register_velocities(subparsers) -> None:
    """Add the `velocities` subcommand to `subparsers` (an argparse add_subparsers())."""
    parser = subparsers.add_parser("velocities", help="inverse velocity kinematics of every link at a pose")
    parser.add_argument("values", nargs="*", type=number_argument, metavar="X Y Z ALPHA GAMMA")
    parser.add_argument("--rates", nargs=5, type=number_argument, default=None, metavar=("VX", "VY", "VZ", "WA", "WG"),
                        help="the pose rates: dX/dt, dY/dt, dZ/dt (m/s), d(alpha)/dt, d(gamma)/dt (rad/s)")
    parser.add_argument("--accels", nargs=5, type=number_argument, default=None,
                        metavar=("AX", "AY", "AZ", "AA", "AG"),
                        help="also the accelerations of every part for these pose accelerations (m/s^2, rad/s^2)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    parser.add_argument("--near-beta", type=number_argument, default=None, help="track: the root nearest this beta (rad)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")
    # as build_parser does for its own subcommands: "-0.2" and "-2e-1" are values, not options
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_velocities)


def _row(values) -> str:
    return " ".join(f"{v:+.6g}" for v in values)


def cmd_info(args) -> int:
    machine = resolve(getattr(args, "machine", None))
    info = machine_info(machine.geometry, machine.drive_train)
    info.update(models(machine))
    if getattr(args, "json", False):
        print(json.dumps(info, allow_nan=False))
    else:
        print(format_info(info))
    return 0


def register_info(subparsers) -> None:
    """Add `info [--json]` to a parser's subparsers (run=cmd_info)."""
    parser = subparsers.add_parser("info", help="the machine: mobility (5-DoF and 3-DoF), links, joints, carts, "
                                                "home pose and the source of every value")
    parser.add_argument("--json", action="store_true", help="print the description as JSON")
    parser.set_defaults(run=cmd_info)


def cmd_workspace(args) -> int:
    alphas, gammas = orientation_values(args.alpha, "alpha"), orientation_values(args.gamma, "gamma")
    bounds = None if args.bounds is None else checked_bounds(args.bounds)
    kinematics = Kinematics("c", machine=getattr(args, "machine", None))
    geometry = kinematics.machine.geometry
    home = [float(v) for v in geometry.home_pose]
    slice_x = home[0] if args.slice_x is None else args.slice_x
    slice_y = home[1] if args.slice_y is None else args.slice_y
    x, y, _ = grid_axes(geometry, args.resolution, bounds)
    slice_index(x, slice_x, "X"), slice_index(y, slice_y, "Y")   # refused before the work
    result = evaluate_workspace(kinematics, alphas, gammas, args.resolution, bounds, args.mode, args.threads,
                                quiet=args.quiet)
    plot_workspace(result, args.out, slice_x, slice_y)
    summary = result.summary()
    if args.json:
        print(json.dumps(summary, allow_nan=False))
    else:
        print(format_summary(summary, args.out))
    return 0


def register_workspace(subparsers) -> None:
    """Add `workspace` to a parser's subparsers (run=cmd_workspace)."""
    parser = subparsers.add_parser(
        "workspace", help="the workspace on a grid: volume, bounds, condition number and limit margins; "
                          "slices drawn to a PNG")
    parser.add_argument("--alpha", default="0", help="rad: a value or MIN:MAX[:K] (K values, default 3); the "
                        "workspace is then where every orientation is reachable. Negative: --alpha=-0.2:0.2")
    parser.add_argument("--gamma", default="0", help="rad: as --alpha")
    parser.add_argument("--resolution", type=number_argument, default=DEFAULT_RESOLUTION,
                        help=f"grid spacing, m (default {DEFAULT_RESOLUTION})")
    parser.add_argument("--bounds", nargs=6, type=number_argument, metavar=("XMIN", "XMAX", "YMIN", "YMAX", "ZMIN", "ZMAX"),
                        help="the box, m (default: what the links can reach within the geometry's limits; "
                             "required for a geometry without limits)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3' (default 000)")
    parser.add_argument("--slice-x", type=number_argument, default=None, help="X of the YZ slice, m (default home X)")
    parser.add_argument("--slice-y", type=number_argument, default=None, help="Y of the XZ slice, m (default home Y)")
    parser.add_argument("--threads", type=positive_int, default=None, help="threads (default: every core)")
    parser.add_argument("--out", required=True, metavar="MAP.png", help="the slices, PNG")
    parser.add_argument("--json", action="store_true", help="the figures as JSON on stdout")
    parser.add_argument("--quiet", action="store_true", help="no progress bar on stderr")
    parser.set_defaults(run=cmd_workspace)


def cmd_sweep(args) -> int:
    if args.workers is not None and args.workers < 1:
        raise UserError("--workers must be at least 1")
    if args.in_process and args.scheduler:
        raise UserError("--in-process runs without Dask; --scheduler names a Dask cluster: give one, not both")
    sweep = load_sweep(args.sweepfile)
    rows = run_sweep(sweep, args.out, scheduler=args.scheduler, in_process=args.in_process, workers=args.workers,
                     threads=args.threads, keep_machines=args.keep_machines, quiet=args.quiet)
    failed = sum(r["status"] != "ok" for r in rows)
    print(f"sweep: {len(rows)} designs, {len(rows) - failed} evaluated, {failed} failed; wrote {args.out}/results.csv")
    return 0


def register_sweep(subparsers) -> None:
    """Add `sweep` to a parser's subparsers (run=cmd_sweep)."""
    parser = subparsers.add_parser("sweep", help="a design study: geometries from a sweep file, each generated, "
                                                 "compiled and its workspace measured, on Dask")
    parser.add_argument("sweepfile", metavar="SWEEP.toml", help="the study (examples/sweep_example.toml)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a running Dask scheduler "
                        "(default: a local cluster)")
    parser.add_argument("--in-process", action="store_true", help="no Dask: the designs one after the other here")
    parser.add_argument("--workers", type=int, default=None, help="local cluster's worker processes (default: cores)")
    parser.add_argument("--threads", type=int, default=None,
                        help="threads of each design's workspace evaluation (default: cores / workers)")
    parser.add_argument("--keep-machines", action="store_true",
                        help="keep each design's machine folder in DIR/machines (by default they are removed)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    parser.add_argument("--out", required=True, metavar="DIR", help="results.csv, results.parquet, sweep.png")
    parser.set_defaults(run=cmd_sweep)
