"""`gantrytau velocities`: the inverse velocity kinematics of every link at one pose.

For a pose (X, Y, Z, alpha, gamma) on a branch and its rates (VX, VY, VZ, alpha-dot, gamma-dot)
it prints d(beta)/dt, q_dot and, for each link A..F, the velocities of its platform and base
joints, its angular velocity ((u x u_dot) / |u|^2 for u = Kp - Kb: a link between two ball
joints has no spin about its own axis) and its length rate (0 for A, B, D, E; q4_dot, q5_dot
for C, F). The numbers come from the generated link_velocities kernel (gt_link_velocities in
C, PythonSolver.link_velocities in Python) through gantrytau.api.Kinematics.velocities.
"""
from __future__ import annotations


def _row(values) -> str:
    return " ".join(f"{v:+.6g}" for v in values)


def cmd_velocities(args) -> int:
    """Print the velocities as JSON (--json) or as text; exit status 0 when solved."""
    from gantrytau.kinematics.api import Kinematics
    from gantrytau.cli.commands import EXIT_NOT_SOLVED, UsageError, _dump

    if len(args.values) != 5:
        raise UsageError("velocities takes X Y Z ALPHA GAMMA (m, rad)")
    if args.rates is None:
        raise UsageError("velocities needs --rates VX VY VZ WA WG (m/s, rad/s)")
    kinematics = Kinematics(args.backend, machine=args.machine)
    result = kinematics.velocities(args.values, args.rates, args.mode, getattr(args, "near_beta", None))
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    if args.json:
        print(_dump(result.as_dict()))
        return status
    print(f"status {result.status}, beta {result.beta}, beta_dot {result.beta_dot}")
    print(f"q     {result.q}")
    print(f"q_dot {_row(result.q_dot)}")
    for name, link in result.as_dict()["links"].items():
        print(f"link {name}: length rate {link['length_rate']:+.6g} m/s, "
              f"angular velocity ({_row(link['angular_velocity'])}) rad/s")
        print(f"        platform joint ({_row(link['platform_joint_velocity'])}) m/s, "
              f"base joint ({_row(link['base_joint_velocity'])}) m/s")
    return status


def register(subparsers) -> None:
    """Add the `velocities` subcommand to `subparsers` (an argparse add_subparsers())."""
    from gantrytau.cli.commands import _NEGATIVE_NUMBER, _number_argument

    parser = subparsers.add_parser("velocities", help="inverse velocity kinematics of every link at a pose")
    parser.add_argument("values", nargs="*", type=_number_argument, metavar="X Y Z ALPHA GAMMA")
    parser.add_argument("--rates", nargs=5, type=_number_argument, default=None, metavar=("VX", "VY", "VZ", "WA", "WG"),
                        help="the pose rates: dX/dt, dY/dt, dZ/dt (m/s), d(alpha)/dt, d(gamma)/dt (rad/s)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    parser.add_argument("--near-beta", type=_number_argument, default=None, help="track: the root nearest this beta (rad)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")
    # as build_parser does for its own subcommands: "-0.2" and "-2e-1" are values, not options
    parser._negative_number_matcher = _NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_velocities)
