"""The `gantrytau` command: IK, Jacobians, FK, regeneration and the demo.

Each command is a thin wrapper over a plain function of the package (`gantrytau.path.check.plan_and_check`,
`gantrytau.fmu.master.cosimulate_path`, `gantrytau.kinematics.api.Kinematics`) that Python code calls
too; nothing in the package imports the command line. One module per family of commands:
kinematics (ik, jacobian, fk), pipeline (regenerate, generate, fmu), paths (plan, cosim, demo),
studies (velocities, info, workspace, sweep), pictures (draw, animate, mjcf, verify-mujoco),
calibrate (tracker measurements to a calibrated geometry), dynamics (inverse dynamics at a pose).

Exit status: 0 when the command ran, 1 when a path fails its check or the FMUs end in error,
2 for a user error (`gantrytau.core.errors.UserError`: a bad argument, an unreadable or malformed
input file, an output file that cannot be written), 3 when the one pose of `ik`, `jacobian` or
`fk` has no solution (unreachable, singular, ...: the result is printed as usual, with its
status). `ik --input` reports each row's status (and each bad row's error) and exits 0. Any
other exception is a bug and shows its traceback.

Numbers are read as gantrytau.core.numbers defines them; a CSV of poses as
gantrytau.kinematics.pose_csv does.
"""
from __future__ import annotations

import argparse
import os
import signal
import sys

from gantrytau import __version__
from gantrytau.cli import calibrate, dynamics, kinematics, paths, pictures, pipeline, studies
from gantrytau.cli.common import NEGATIVE_NUMBER
from gantrytau.core.errors import UserError
from gantrytau.kinematics.api import mode_to_int

MACHINE_HELP = ("run the command on the machine folder DIR written by `gantrytau generate` "
                "(default: the packaged default machine)")
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE  # what a shell reports for a tool that a closed pipe ended

# the subcommands in the order `gantrytau --help` lists them
REGISTER = (kinematics.register_ik, kinematics.register_jacobian, kinematics.register_fk,
            pipeline.register_regenerate, pipeline.register_generate, paths.register_plan, paths.register_cosim,
            pipeline.register_fmu, paths.register_demo, studies.register_velocities, dynamics.register_dynamics,
            studies.register_info,
            pictures.register_draw, pictures.register_animate, pictures.register_mjcf,
            pictures.register_verify_mujoco, studies.register_workspace, studies.register_sweep,
            calibrate.register_calibrate, pipeline.register_init)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gantrytau", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"gantrytau {__version__}")
    parser.add_argument("--machine", metavar="DIR", default=None, help=MACHINE_HELP)
    sub = parser.add_subparsers(dest="command", required=True)
    for register in REGISTER:
        register(sub)
    # --machine before or after the subcommand; SUPPRESS: absent after it, the value before it stays
    for command in sub.choices.values():
        command.add_argument("--machine", metavar="DIR", default=argparse.SUPPRESS, help=MACHINE_HELP)
    # argparse takes "-2e-1" for an option (its test for a negative number knows no exponent);
    # no option of ours looks like a number, so every negative number is a value
    for each in (parser, *sub.choices.values()):
        each._negative_number_matcher = NEGATIVE_NUMBER
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if getattr(args, "mode", None) is not None:
            mode_to_int(args.mode)  # a bad mode is refused before any work is done
        status = args.run(args)
        sys.stdout.flush()  # here, so that a closed pipe is met inside the try, not at exit
        return status
    except UserError as error:  # only the user's errors: anything else is a bug and shows its traceback
        print(f"gantrytau {args.command}: {error}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader went away (`gantrytau info --json | head -c 10`): stop quietly, as any Unix tool;
        # stdout now points at nothing, so that Python's flush at exit cannot fail again
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_BROKEN_PIPE
