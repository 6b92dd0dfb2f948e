"""`gantrytau draw`, `animate`, `mjcf` and `verify-mujoco`: the machine drawn, animated, exported
to MuJoCo and checked by it."""
from __future__ import annotations

import json
from pathlib import Path

from gantrytau.cli.common import NEGATIVE_NUMBER, UsageError, dump, number_argument, path_program_argument
from gantrytau.core.errors import UserError
from gantrytau.core.files import write_atomically
from gantrytau.viz.animation import DEFAULT_FPS, DEFAULT_MAX_DURATION, MAX_FPS, MAX_FRAMES, animate
from gantrytau.viz.drawing import VIEWS, check_views, draw, locked_scene, machine_segments
from gantrytau.viz.mjcf import mjcf_text
from gantrytau.viz.mujoco_verify import HOLDS, verify


def cmd_draw(args) -> int:
    """`gantrytau draw`: the PNG (--out), the segments as JSON on stdout (--json), or both."""
    values = list(args.values)
    if args.dof == 3 and len(values) == 3:
        values += [0.0, 0.0]
    if len(values) != 5:
        raise UsageError("draw takes X Y Z ALPHA GAMMA (m, rad)" + (" or, with --dof 3, X Y Z" if args.dof == 3 else ""))
    if not args.out and not args.json:
        raise UsageError("draw needs --out FILE.png, --json, or both")
    machine = getattr(args, "machine", None)
    views = check_views(args.views)
    scene = machine_segments(values, args.mode, machine, args.backend)
    if args.dof == 3:
        scene = locked_scene(scene)
    if args.out:
        draw(values, args.mode, machine, args.out, views, args.backend, scene=scene)
    if args.json:
        print(dump(scene))
    else:
        print(f"wrote {args.out}")
    return 0


def register_draw(subparsers) -> None:
    """Add the `draw` subcommand to `subparsers` (an argparse add_subparsers())."""
    parser = subparsers.add_parser("draw", help="draw the machine at a pose (PNG; segments as JSON)")
    parser.add_argument("values", nargs="*", type=number_argument, metavar="X Y Z ALPHA GAMMA")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    parser.add_argument("--dof", type=int, choices=(5, 3), default=5,
                        help="3: the 3-DoF configuration (C and F locked, alpha = gamma = 0; X Y Z suffice)")
    parser.add_argument("--out", metavar="OUT.png", default=None, help="write the drawing here (PNG)")
    parser.add_argument("--views", default=",".join(VIEWS),
                        help=f"comma-separated panels among {','.join(VIEWS)} (default all four, a 2x2 grid)")
    parser.add_argument("--json", action="store_true",
                        help="print the segments (links A..F, tracks, carts, platform, TCP) as JSON")
    parser.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")
    # as build_parser does for its own subcommands: "-0.2" and "-2e-1" are values, not options
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_draw)


def cmd_animate(args) -> int:
    """`gantrytau animate`: render, then one line on stdout saying what was written."""
    summary = animate(args.source, args.out, fps=args.fps, duration=args.duration, view=args.view,
                      machine=getattr(args, "machine", None), backend=args.backend, mode=args.mode)
    start, end = summary["time_span"]
    print(f"wrote {summary['out']}: {summary['frames']} frames at {summary['fps']:g} fps "
          f"({summary['duration']:g} s) for t = {start:g} .. {end:g} s, in {summary['render_seconds']:.1f} s")
    return 0


def register_animate(subparsers) -> None:
    """Add the `animate` subcommand to `subparsers` (an argparse add_subparsers())."""
    parser = subparsers.add_parser("animate", help="animate the machine along a path program or a cosim CSV (GIF)")
    parser.add_argument("source", metavar="PATH.toml|RUN.csv", type=path_program_argument,
                        help="a path program, or a CSV written by `gantrytau cosim --csv`")
    parser.add_argument("--out", required=True, metavar="OUT.gif",
                        help="the animation: .gif, or .mp4 where ffmpeg is installed")
    parser.add_argument("--fps", type=number_argument, default=DEFAULT_FPS,
                        help=f"frames per second (default {DEFAULT_FPS:g}, at most {MAX_FPS:g})")
    parser.add_argument("--duration", type=number_argument, default=None, metavar="S",
                        help="playing time, s: the whole path is shown, faster or slower (default: real time, "
                             f"at most {DEFAULT_MAX_DURATION:g} s); at most {MAX_FRAMES} frames in all")
    parser.add_argument("--view", choices=VIEWS, default="3d", help="the panel (default 3d)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    parser.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_animate)


def cmd_mjcf(args) -> int:
    out = Path(args.out)
    if out.is_dir():
        raise UserError(f"{out}: cannot write (it is a folder)")
    if not (out.parent if str(out.parent) else Path(".")).is_dir():
        raise UserError(f"{out}: cannot write (no folder {out.parent})")
    text = mjcf_text(args.pose, args.mode, getattr(args, "machine", None))
    write_atomically(out, text)
    print(dump({"wrote": str(out)}) if args.json else f"wrote {out}")
    return 0


def register_mjcf(subparsers) -> None:
    """Add `mjcf` to a parser's subparsers (run=cmd_mjcf)."""
    parser = subparsers.add_parser("mjcf", help="an MJCF model of the machine for MuJoCo, assembled at a pose")
    parser.add_argument("--pose", nargs=5, type=number_argument, default=None, metavar=("X", "Y", "Z", "ALPHA", "GAMMA"),
                        help="assemble it here (default: the home pose)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3' (default 000)")
    parser.add_argument("--out", metavar="robot.xml", required=True, help="the MJCF file")
    parser.add_argument("--json", action="store_true", help="print the file written as JSON")
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_mjcf)


def cmd_verify_mujoco_dynamics(args) -> int:
    """`verify-mujoco --dynamics`: our inverse dynamics against MuJoCo's (exit 1 when they disagree)."""
    from gantrytau.viz.mujoco_dynamics import verify_dynamics

    figures = verify_dynamics(args.poses, getattr(args, "machine", None))
    if args.json:
        print(json.dumps(figures, allow_nan=False))
        return 0 if figures["ok"] else 1
    s, agreement = figures["settings"], figures["agreement"]
    print(f"MuJoCo {figures['mujoco']}: gravity {s['gravity']}, no damping, no armature, actuators off (our forces "
          f"on q1..q5), connect solref {s['solref']} solimp {s['solimp']}, body_invweight0 x "
          f"{s['stiffen_body_invweight0']:g}")
    for group, f in figures["stiffened"].items():
        print(f"{group}: {f['count']} motions, MuJoCo's q'' under our forces {f['forward']:.3g} relative "
              f"(every joint {f['forward_all']:.3g}), its projected inverse dynamics {f['inverse']:.3g} "
              f"(fit residual {f['inverse_residual']:.3g}); held at {agreement['forward']:g} and "
              f"{agreement['inverse']:g}")
    for group, f in figures["plain"].items():
        print(f"{group}, the MJCF's constraint settings alone: q'' {f['forward']:.3g} relative (soft loops)")
    print("agree" if figures["ok"] else "DISAGREE")
    return 0 if figures["ok"] else 1


def cmd_verify_mujoco(args) -> int:
    if args.dynamics:
        return cmd_verify_mujoco_dynamics(args)
    figures = verify(args.poses, args.path, args.dt, args.path_stop, args.mode_poses, getattr(args, "machine", None))
    if args.json:
        print(json.dumps(figures, allow_nan=False))
        return 0
    for group in ("ik", "fk"):
        for name, f in figures[group].items():
            print(f"{group} {name}: {f['count']} configurations, position error {f['max_position_error_m']:.3g} m, "
                  f"angle error {f['max_angle_error_rad']:.3g} rad")
    m = figures["modes"]
    print(f"assembly modes: {m['held']} of {m['solutions']} settle back within {HOLDS:g}, {len(m['returning'])} "
          f"creep back (near singular), {len(m['failures'])} do not")
    p = figures["plant"]
    print(f"plant FMU q along the path: {p['count']} samples, TCP error {p['max_position_error_m']:.3g} m, "
          f"{p['max_angle_error_rad']:.3g} rad")
    return 0


def register_verify_mujoco(subparsers) -> None:
    """Add `verify-mujoco` to a parser's subparsers (run=cmd_verify_mujoco)."""
    parser = subparsers.add_parser("verify-mujoco", help="check the IK, FK, assembly modes and the plant FMU "
                                                         "against MuJoCo's multibody model of the machine")
    parser.add_argument("--poses", type=int, default=1000, help="random reachable poses (default 1000)")
    parser.add_argument("--path", default=None, metavar="PATHFILE", type=path_program_argument,
                        help="path program: a file or a shipped one by name (default the SHORT PATH)")
    parser.add_argument("--dt", type=number_argument, default=0.01, help="path sampling step, s (default 0.01)")
    parser.add_argument("--path-stop", type=number_argument, default=None, metavar="SECONDS",
                        help="follow the path only this far (default: to its end)")
    parser.add_argument("--mode-poses", type=int, default=20,
                        help="poses whose every assembly mode is checked (the seed's three first; default 20)")
    parser.add_argument("--dynamics", action="store_true",
                        help="instead: our inverse dynamics against MuJoCo's at the seed's poses and --poses random "
                             "motions, moving and at rest (docs/guides/mujoco.md#dynamics); exit 1 on disagreement")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.set_defaults(run=cmd_verify_mujoco)
