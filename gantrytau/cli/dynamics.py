"""`gantrytau dynamics`: the actuator forces and motor torques of a motion at one pose, or along a
planned path (issue 28; docs/model.md#dynamics)."""
from __future__ import annotations

from gantrytau.cli.common import EXIT_NOT_SOLVED, NEGATIVE_NUMBER, UsageError, dump, number_argument, path_program_argument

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


def _path(args) -> int:
    from gantrytau.core.files import write_atomically
    from gantrytau.dynamics.along_path import path_dynamics, plot_torques

    if args.rates is not None or args.accels is not None:
        raise UsageError("dynamics PATH.toml takes its rates and accelerations from the planned path: "
                         "leave out --rates and --accels")
    result = path_dynamics(path_program_argument(args.values[0]), args.dt, args.machine, args.backend,
                           payload_from(args.payload))
    if result.report.ok:  # a refused path writes nothing, as `plan`
        if args.csv:
            write_atomically(args.csv, result.csv_text())
        if args.plot:
            write_atomically(args.plot, plot_torques(result), text=False)
    if args.json:
        print(dump(result.as_dict()))
    else:
        print(f"{result.name}: {result.report.total_time:.3f} s, {len(result.rows)} samples at dt = {args.dt} s")
        if not result.report.ok:
            print(f"refused: {result.report.failure}")
        print("actuator  peak force (N)  peak torque (N m)  RMS torque (N m)  rated / peak (N m)  peak power (W)")
        for name, row in result.summary().items():
            print(f"{name:9s} {row['peak_force_N']:15.3f} {row['peak_torque_Nm']:18.4f} {row['rms_torque_Nm']:17.4f} "
                  f"{row['rated_torque_Nm']:9.3f} / {row['peak_torque_limit_Nm']:.3f} {row['peak_power_W']:15.3f}")
    return 0 if result.report.ok else 1


def _is_number(text: str) -> bool:
    try:
        number_argument(text)
    except Exception:  # noqa: BLE001 - argparse's type raises its own
        return False
    return True


def cmd_dynamics(args) -> int:
    from gantrytau.dynamics.inverse import InverseDynamics

    if len(args.values) == 1 and not _is_number(args.values[0]):
        return _path(args)
    if len(args.values) != 5 or not all(_is_number(v) for v in args.values):
        raise UsageError("dynamics takes X Y Z ALPHA GAMMA (m, rad), or a path program PATH.toml")
    args.values = [number_argument(v) for v in args.values]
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
    parser.add_argument("values", nargs="*", metavar="X Y Z ALPHA GAMMA | PATH.toml",
                        help="a pose (with --rates and --accels), or a path program (a file, or short_path, long_path)")
    parser.add_argument("--rates", nargs=5, type=number_argument, default=None, metavar=("VX", "VY", "VZ", "WA", "WG"),
                        help="the pose rates: dX/dt, dY/dt, dZ/dt (m/s), d(alpha)/dt, d(gamma)/dt (rad/s)")
    parser.add_argument("--accels", nargs=5, type=number_argument, default=None,
                        metavar=("AX", "AY", "AZ", "AA", "AG"),
                        help="the pose accelerations: d2X/dt2, ... (m/s^2), d2(alpha)/dt2, d2(gamma)/dt2 (rad/s^2)")
    parser.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    parser.add_argument("--near-beta", type=number_argument, default=None, help="track: the root nearest this beta (rad)")
    parser.add_argument("--payload", nargs="+", type=number_argument, default=None, metavar="V", help=PAYLOAD_HELP)
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--dt", type=number_argument, default=0.01, help="PATH.toml: the sample period (s, default 0.01)")
    parser.add_argument("--csv", default=None, metavar="OUT.csv", help="PATH.toml: every sample's forces, torques, "
                                                                      "motor speeds and powers")
    parser.add_argument("--plot", default=None, metavar="OUT.png", help="PATH.toml: the motor torques against time")
    parser.add_argument("--backend", choices=("c", "python"), default="c",
                        help="the IK and Jacobians in generated C (default) or Python; the dynamics kernels are "
                             "the generated Python's")
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.set_defaults(run=cmd_dynamics)
