"""`gantrytau ik`, `jacobian` and `fk`: one pose (or a CSV of poses) through the kinematics."""
from __future__ import annotations

import sys

from gantrytau.cli.common import EXIT_NOT_SOLVED, UsageError, dump, kinematics_for, machine_of, number_argument, print_ik_text
from gantrytau.kinematics.pose_csv import ik_rows
from gantrytau.kinematics.three_dof import General3DoF, SimplifiedParameters, general_3dof, simplified_ik


def _three_dof(args):
    """The machine's general 3-DoF model (C and F locked), for --dof 3: the Python solvers over
    its generated 3-DoF kernels."""
    if args.backend == "c":
        raise UsageError("--dof 3 runs the Python solvers over the generated 3-DoF kernels; the C library has no "
                         "3-DoF entry points: leave out --backend c (or give --backend python)")
    machine = machine_of(args.machine)
    if getattr(args, "no_limits", False):
        return General3DoF(general_3dof(machine).kernels, limits=False)
    return general_3dof(machine)


def cmd_ik_3dof(args) -> int:
    if args.input:
        raise UsageError("--dof 3 solves one pose X Y Z; --input streams 5-DoF poses")
    if len(args.values) != 3:
        raise UsageError("ik --dof 3 takes X Y Z (m)")
    if args.model == "simplified":
        if args.near_beta is not None:
            raise UsageError("the simplified model has no branches to track: --near-beta needs --model general")
        geometry = machine_of(args.machine).geometry
        result = simplified_ik(SimplifiedParameters.from_geometry(geometry), args.values, args.mode, args.all)
    else:
        result = _three_dof(args).ik(args.values, args.mode, args.near_beta, args.all)
    if args.json:
        print(dump(result.as_dict()))
    else:
        print_ik_text(result)
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_ik(args) -> int:
    if args.dof == 3:
        return cmd_ik_3dof(args)
    if args.model != "general":
        raise UsageError("--model simplified is a 3-DoF model: give --dof 3")
    kinematics = kinematics_for(args.backend, args.machine, not args.no_limits)
    if args.input:
        if args.values:
            raise UsageError("give either a pose X Y Z ALPHA GAMMA or --input POSES.csv, not both")
        source = sys.stdin.buffer if args.input == "-" else args.input  # -: the poses come down a pipe
        for row, result in ik_rows(source, kinematics, args.mode, args.near_beta, args.all):
            if result is None:
                if args.json:
                    print(dump({"line": row.line, "status": "invalid_input", "error": row.error}))
                else:
                    print(f"line {row.line}: invalid_input: {row.error}")
            elif args.json:
                print(dump({"line": row.line, **result.as_dict()}))
            else:
                print_ik_text(result, prefix=f"line {row.line}: ")
        return 0
    if len(args.values) != 5:
        raise UsageError("ik takes X Y Z ALPHA GAMMA (m, rad) or --input POSES.csv")
    result = kinematics.ik(args.values, args.mode, args.near_beta, args.all)
    if args.json:
        print(dump(result.as_dict()))
    else:
        print_ik_text(result)
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_jacobian_3dof(args) -> int:
    if len(args.values) != 3:
        raise UsageError("jacobian --dof 3 takes X Y Z (m)")
    result = _three_dof(args).jacobian(args.values, args.mode, args.near_beta)
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    if args.json:
        print(dump(result.as_dict()))
        return status
    print(f"status {result.status}, beta {result.beta}, q {result.q}")
    print("J3x3 = dq/d(X,Y,Z)")
    for row in result.j3x3:
        print("  " + " ".join(f"{v:+.6f}" for v in row))
    return status


def cmd_jacobian(args) -> int:
    if args.dof == 3:
        return cmd_jacobian_3dof(args)
    if len(args.values) != 5:
        raise UsageError("jacobian takes X Y Z ALPHA GAMMA (m, rad)")
    result = kinematics_for(args.backend, args.machine, not args.no_limits).jacobian(args.values, args.mode,
                                                                                   args.near_beta)
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    if args.json:
        print(dump(result.as_dict()))
        return status
    print(f"status {result.status}, beta {result.beta}, q {result.q}")
    for name, matrix in (("J5x5 = dq/d(X,Y,Z,alpha,gamma)", result.j5x5),
                         ("J5x6 = dq/d(X,Y,Z,alpha,beta,gamma)", result.j5x6)):
        print(name)
        for row in matrix:
            print("  " + " ".join(f"{v:+.6f}" for v in row))
    return status


def cmd_fk_3dof(args) -> int:
    if len(args.values) != 3:
        raise UsageError("fk --dof 3 takes Q1 Q2 Q3 (m)")
    if args.guess is not None and len(args.guess) != 4:
        raise UsageError("fk --dof 3 --guess takes X Y Z BETA (m, rad)")
    result = _three_dof(args).fk(args.values, args.guess)
    if args.json:
        print(dump(result.as_dict()))
    else:
        print(f"status {result.status} after {result.iterations} iterations: pose (X,Y,Z) = "
              + ", ".join(f"{v:.9f}" for v in result.pose) + f", beta = {result.beta:.9f}")
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_fk(args) -> int:
    if args.dof == 3:
        return cmd_fk_3dof(args)
    if len(args.values) != 5:
        raise UsageError("fk takes Q1 Q2 Q3 Q4 Q5 (m)")
    if args.guess is not None and len(args.guess) != 6:
        raise UsageError("fk --guess takes X Y Z ALPHA BETA GAMMA (m, rad; with --dof 3: X Y Z BETA)")
    result = kinematics_for(args.backend, args.machine).fk(args.values, args.guess)
    if args.json:
        print(dump(result.as_dict()))
    else:
        print(f"status {result.status} after {result.iterations} iterations: pose (X,Y,Z,alpha,beta,gamma) = "
              + ", ".join(f"{v:.9f}" for v in result.pose))
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def _backend_5dof(p):
    # None: C for the 5-DoF model, Python for --dof 3 (so that an explicit c can be refused)
    p.add_argument("--backend", choices=("c", "python"), default=None,
                   help="generated C (default) or Python; --dof 3 runs Python")


def _no_limits(p):
    p.add_argument("--no-limits", action="store_true",
                   help="the mechanism's kinematics alone: refuse nothing past the geometry's [limits] (the C is "
                        "then compiled with -DGT_HAS_LIMITS=0)")


def _dof(p):
    p.add_argument("--dof", type=int, choices=(5, 3), default=5,
                   help="3: the 3-DoF configuration, C and F locked (alpha = gamma = 0; X Y Z or Q1 Q2 Q3); "
                        "Python solvers over the generated 3-DoF kernels")


def register_ik(sub) -> None:
    ik = sub.add_parser("ik", help="inverse kinematics of a pose or a CSV of poses")
    ik.add_argument("values", nargs="*", type=number_argument, metavar="X Y Z ALPHA GAMMA")
    ik.add_argument("--input", metavar="POSES.csv",
                    help="CSV with header X,Y,Z,alpha,gamma (- for standard input), streamed: one result per line "
                         "as each line arrives (JSON with --json), a bad line's error with its line number")
    ik.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    ik.add_argument("--near-beta", type=number_argument, default=None, help="track: the root nearest this beta (rad)")
    ik.add_argument("--all", action="store_true", help="every real solution")
    ik.add_argument("--json", action="store_true", help="print the result as JSON (one object per line with --input)")
    _dof(ik)
    _no_limits(ik)
    ik.add_argument("--model", choices=("general", "simplified"), default="general",
                    help="with --dof 3: general (the real machine, C and F locked; default) or simplified "
                         "(seed 2.2.1: three links meeting in one point)")
    _backend_5dof(ik)
    ik.set_defaults(run=cmd_ik)


def register_jacobian(sub) -> None:
    jac = sub.add_parser("jacobian", help="the 5x5 and 5x6 inverse Jacobians at a pose")
    jac.add_argument("values", nargs="*", type=number_argument, metavar="X Y Z ALPHA GAMMA")
    jac.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    jac.add_argument("--near-beta", type=number_argument, default=None, help="track: the root nearest this beta (rad)")
    jac.add_argument("--json", action="store_true", help="print the Jacobians as JSON")
    _dof(jac)
    _no_limits(jac)
    _backend_5dof(jac)
    jac.set_defaults(run=cmd_jacobian)


def register_fk(sub) -> None:
    fk = sub.add_parser("fk", help="forward kinematics from q1..q5")
    fk.add_argument("values", nargs="*", type=number_argument, metavar="Q1 Q2 Q3 Q4 Q5")
    fk.add_argument("--guess", nargs="+", type=number_argument, default=None, metavar="V",
                    help="start here: X Y Z ALPHA BETA GAMMA (m, rad; default the home pose); with --dof 3: X Y Z BETA")
    fk.add_argument("--json", action="store_true", help="print the result as JSON")
    _dof(fk)
    _backend_5dof(fk)
    fk.set_defaults(run=cmd_fk)
