"""What every command shares: exit statuses, number arguments, JSON output, the IK as text."""
from __future__ import annotations

import argparse
import json
import math

from gantrytau.core.errors import UsageError  # noqa: F401 - the commands' error, raised from here too
from gantrytau.core.numbers import NEGATIVE_NUMBER, parse_number  # noqa: F401
from gantrytau.kinematics.api import Kinematics, limit_text
from gantrytau.machine.folder import resolve
from gantrytau.core import resources
from gantrytau.model.drive_train import SHIPPED_DRIVE_TRAINS
from gantrytau.model.geometry import SHIPPED_GEOMETRIES
from gantrytau.path.program import shipped_path_programs

# what a user may name instead of a file: the package's own, found wherever it is installed

EXIT_NOT_SOLVED = 3  # the one pose of ik, jacobian or fk has no solution


def json_value(value):
    """JSON has no NaN or infinity: they are written as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [json_value(v) for v in value]
    if isinstance(value, dict):
        return {k: json_value(v) for k, v in value.items()}
    return value


def dump(obj) -> str:
    return json.dumps(json_value(obj), allow_nan=False)


def number_argument(text: str) -> float:
    """argparse's type for a number on the command line: strict, as in a CSV."""
    try:
        return parse_number(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def positive_int(text: str) -> int:
    """argparse's type for a count: a positive whole number."""
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    return int(text)


def kinematics_for(backend: str | None, machine=None, limits: bool = True) -> Kinematics:
    return Kinematics(backend or "c", machine=machine, limits=limits)


def machine_of(machine):
    return resolve(machine)


def print_ik_text(result, prefix: str = "") -> None:
    pose = ", ".join(f"{v:.6g}" for v in result.pose)
    line = f"{prefix}pose ({pose}): {result.status}"
    if result.link:
        line += f" (link {result.link})"
    if result.limit:
        line += f": past {limit_text(result.limit, result.excess)}"
    print(line)
    # the usable solutions first, each group in the API's order (--json keeps that order)
    for s in sorted(result.solutions, key=lambda s: bool(s.limit)):
        q = "  ".join(f"q{i + 1}={v:+.6f}" for i, v in enumerate(s.q))
        past = f"  past {limit_text(s.limit, s.excess)}" if s.limit else ""
        print(f"  mode {s.mode}  beta={s.beta:+.6f} rad  {q} m{past}")


def _file_or_shipped(text: str, shipped: dict) -> str:
    """argparse's type for an input file: the loaders' own rule (resources.file_or_shipped), as
    text, so that the command's messages and JSON name what it read."""
    return str(resources.file_or_shipped(text, shipped))


def path_program_argument(text: str) -> str:
    """A path program: a file, or a shipped one by name (short_path, long_path)."""
    return _file_or_shipped(text, shipped_path_programs())


def geometry_argument(text: str) -> str:
    """A geometry: a file, or the shipped one by name (default, gantry_tau_default)."""
    return _file_or_shipped(text, SHIPPED_GEOMETRIES)


def drive_train_argument(text: str) -> str:
    """A drive train: a file, or the shipped one by name (default, drive_train)."""
    return _file_or_shipped(text, SHIPPED_DRIVE_TRAINS)
