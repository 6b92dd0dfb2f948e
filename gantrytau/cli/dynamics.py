"""`gantrytau dynamics`: the actuator forces and motor torques of a motion at one pose (issue 28;
docs/model.md#dynamics)."""
from __future__ import annotations

from gantrytau.cli.common import EXIT_NOT_SOLVED, NEGATIVE_NUMBER, UsageError, dump, number_argument

PAYLOAD_HELP = ("a payload on the platform, added to its mass model: MASS (kg), then optionally its centre of "
                "mass CX CY CZ (m, platform frame, from the TCP), then its inertia about that centre IXX IYY "
                "IZZ IXY IXZ IYZ (kg m^2, platform frame): 1, 4 or 10 numbers")


def payload_from(values):
    """A Payload from --payload's 1, 4 or 10 numbers, or None."""
    from gantrytau.dynamics.inverse import Payload

    if values is None:
        return None
    if len(values) not in (1, 4, 10):
        raise UsageError(f"--payload takes 1, 4 or 10 numbers (MASS [CX CY CZ [IXX IYY IZZ IXY IXZ IYZ]]), "
                         f"got {len(values)}")
    mass = values[0]
    if not mass >= 0.0 or mass > 1e4:
        raise UsageError(f"--payload: the mass must be within 0..10000 kg, got {mass}")
    com = tuple(values[1:4]) if len(values) >= 4 else (0.0, 0.0, 0.0)
    if any(abs(c) > 10.0 for c in com):
        raise UsageError(f"--payload: the centre of mass must be within 10 m of the TCP, got {list(com)}")
    inertia = ((0.0,) * 3,) * 3
    if len(values) == 10:
        xx, yy, zz, xy, xz, yz = values[4:]
        inertia = ((xx, xy, xz), (xy, yy, yz), (xz, yz, zz))
    return Payload(mass, com, inertia)


def cmd_dynamics(args) -> int:
    from gantrytau.dynamics.inverse import InverseDynamics

    if len(args.values) != 5:
        raise UsageError("dynamics takes X Y Z ALPHA GAMMA (m, rad)")
    if args.rates is None or args.accels is None:
        raise UsageError("dynamics needs --rates VX VY VZ WA WG (m/s, rad/s) and --accels AX AY AZ AA AG "
                         "(m/s^2, rad/s^2)")
    solver = InverseDynamics(args.machine, args.backend, payload_from(args.payload))
    result = solver.solve(args.values, args.rates, args.accels, args.mode, args.near_beta)
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    if args.json:
        print(dump(result.as_dict()))
        return status
    print(f"status {result.status}, beta {result.beta}, beta_dot {result.beta_dot}, beta_ddot {result.beta_ddot}")
    for name, values, unit in (("q", result.q, "m"), ("q_dot", result.q_dot, "m/s"),
                               ("q_ddot", result.q_ddot, "m/s^2"), ("force", result.force, "N"),
                               ("torque", result.torque, "N m"), ("motor speed", result.motor_speed, "rad/s"),
                               ("power", result.power, "W")):
        print(f"{name:12s} {' '.join(f'{v:+.6g}' for v in values)}  ({unit})")
    return status


def register_dynamics(subparsers) -> None:
    """Add `dynamics` to a parser's subparsers (run=cmd_dynamics)."""
    parser = subparsers.add_parser("dynamics", help="inverse dynamics: actuator forces and motor torques of a motion")
    parser.add_argument("values", nargs="*", type=number_argument, metavar="X Y Z ALPHA GAMMA")
    parser.add_argument("--rates", nargs=5, type=number_argument, default=None, metavar=("VX", "VY", "VZ", "WA", "WG"),
                        help="the pose rates: dX/dt, dY/dt, dZ/dt (m/s), d(alpha)/dt, d(gamma)/dt (rad/s)")
    parser.add_argument("--accels", nargs=5, type=number_argument, default=None,
                        metavar=("AX", "AY", "AZ", "AA", "AG"),
                        help="the pose accelerations: d2X/dt2, ... (m/s^2), d2(alpha)/dt2, d2(gamma)/dt2 (rad/s^2)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    parser.add_argument("--near-beta", type=number_argument, default=None, help="track: the root nearest this beta (rad)")
    parser.add_argument("--payload", nargs="+", type=number_argument, default=None, metavar="V", help=PAYLOAD_HELP)
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--backend", choices=("c", "python"), default="c",
                        help="the IK and Jacobians in generated C (default) or Python; the dynamics kernels are "
                             "the generated Python's")
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_dynamics)
