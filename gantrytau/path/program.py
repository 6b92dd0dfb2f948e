"""Path programs: the seed's moveL list (Appendix C) as a TOML file, read and validated.

    loops = 1                        # repeat the moves this often, then return to the first
    moves = [[X, Y, Z, alpha, gamma, vel, zone], ...]   # m, rad, mm/s, mm (the seed's units)
    seed_compatible = false          # evaluate exactly as Appendix C, flaws included
    ori_speed = 0.5                  # rad/s: orientation speed limit (times pure turns)
    ori_accel = 1.0                  # rad/s^2: orientation acceleration at stops
    max_accel = 0.5                  # m/s^2: acceleration at the start, the stop, fine points

vel of move k is the speed of the segment that ends at move k; zone of move k is the corner
zone there (0: a "fine" point, stopped at). A bad file is refused with a message naming the
move and the field. `PathProgram.resource_text()` is the validated program in the one form the
controller FMU reads from its resources.

Every value is a finite number within these bounds (`BOUNDS`; sane for any machine of this
kind, far beyond this one's workspace and drives, which the pre-flight check holds a path to):

    X, Y, Z            |value| <= 100 m
    alpha, gamma       |value| <= 2 pi rad (one turn either way)
    vel                0.001 .. 10000 mm/s (the first move's vel may be 0 when loops = 1: unused)
    zone               0 .. 1000 mm
    max_accel          0.001 .. 100 m/s^2
    ori_speed          0.001 .. 100 rad/s
    ori_accel          0.001 .. 1000 rad/s^2
    loops              1 or more, at most MAX_POINTS points in all (moves x loops, + 1 if loops >= 2)

so every duration the planner computes is finite (the pre-flight bounds the samples).
"""
from __future__ import annotations

import math
import reprlib
from dataclasses import dataclass
from pathlib import Path

from gantrytau.core import resources
from gantrytau.core.abi import MAX_LENGTH, PATH_MAX_POINTS
from gantrytau.core.errors import UserError
from gantrytau.core.toml_files import read_toml

MAX_POINTS = PATH_MAX_POINTS  # after expanding the loops; the C planner's fixed capacity (no allocation)
COLUMNS = ("X", "Y", "Z", "alpha", "gamma", "vel", "zone")
OPTIONS = {"ori_speed": 0.5, "ori_accel": 1.0, "max_accel": 0.5}
# field: (lowest, highest, unit) of an accepted value; see the module docstring
BOUNDS = {
    "X": (-MAX_LENGTH, MAX_LENGTH, "m"), "Y": (-MAX_LENGTH, MAX_LENGTH, "m"), "Z": (-MAX_LENGTH, MAX_LENGTH, "m"),
    "alpha": (-2.0 * math.pi, 2.0 * math.pi, "rad"), "gamma": (-2.0 * math.pi, 2.0 * math.pi, "rad"),
    "vel": (0.001, 10000.0, "mm/s"), "zone": (0.0, 1000.0, "mm"),
    "max_accel": (0.001, 100.0, "m/s^2"), "ori_speed": (0.001, 100.0, "rad/s"), "ori_accel": (0.001, 1000.0, "rad/s^2"),
}
_SHOW = reprlib.Repr()
_SHOW.maxstring = _SHOW.maxother = 40
PATHS = resources.folder("paths")


class PathProgramError(UserError):
    """A path program that cannot be run; the message names the move and the field."""


@dataclass(frozen=True)
class PathProgram:
    moves: tuple[tuple[float, ...], ...]   # each X, Y, Z, alpha, gamma, vel (mm/s), zone (mm)
    loops: int
    seed_compatible: bool
    ori_speed: float
    ori_accel: float
    max_accel: float
    name: str

    def points(self) -> list[tuple[float, ...]]:
        """The seed's point list: the moves `loops` times, then (loops >= 2) the first again."""
        if self.loops == 1:
            return list(self.moves)
        return list(self.moves) * self.loops + [self.moves[0]]

    def resource_text(self) -> str:
        """The program as the controller FMU reads it from its resources (fmu/c/controller.c,
        read_program), in plain text that C's fscanf parses, every number written so that it
        reads back as the same double:

            gantrytau-path 1
            loops <loops>
            options <ori_speed> <ori_accel> <max_accel> <seed_compatible: 0 or 1>
            moves <number of moves>
            <X> <Y> <Z> <alpha> <gamma> <vel> <zone>      (one line per move, units as in the TOML)

        It is written only from a validated program, so the controller checks its layout, not
        its values (the C planner, gt_path_plan, refuses what it cannot plan)."""
        def numbers(values) -> str:
            return " ".join(repr(float(v)) for v in values)

        lines = ["gantrytau-path 1", f"loops {self.loops}",
                 f"options {numbers((self.ori_speed, self.ori_accel, self.max_accel))} {int(self.seed_compatible)}",
                 f"moves {len(self.moves)}"]
        lines += [numbers(move) for move in self.moves]
        return "\n".join(lines) + "\n"


def _show(value) -> str:
    """A value as a message quotes it: short, whatever its size or depth."""
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        return f"an integer of {int(value.bit_length() * math.log10(2)) + 1} digits or so"
    return _SHOW.repr(value)


def parse_number(value, field: str) -> float:
    """A finite number from a TOML or Python value, else a PathProgramError naming the field."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PathProgramError(f"{field}: expected a number, got {_show(value)}")
    try:
        number = float(value)
    except OverflowError:  # an integer beyond any double
        raise PathProgramError(f"{field}: must be finite, got {_show(value)}") from None
    if not math.isfinite(number):
        raise PathProgramError(f"{field}: must be finite, got {_show(value)}")
    return number


def _within(value: float, field: str, column: str) -> float:
    low, high, unit = BOUNDS[column]
    if not low <= value <= high:
        raise PathProgramError(f"{field}: must be within {low:g} .. {high:g} {unit}, got {_show(value)}")
    return value


def path_program_from_dict(data, name: str = "<dict>") -> PathProgram:
    try:
        if not isinstance(data, dict):
            raise PathProgramError("top level: expected a table")
        allowed = {"loops", "moves", "seed_compatible", *OPTIONS}
        for key in sorted(map(str, data)):
            if key not in allowed:
                raise PathProgramError(f"{_show(key)[1:-1]}: unknown key (allowed: {', '.join(sorted(allowed))})")
        loops = data.get("loops", 1)
        if isinstance(loops, bool) or not isinstance(loops, int) or loops < 1:
            raise PathProgramError(f"loops: expected a whole number >= 1, got {_show(loops)}")
        seed_compatible = data.get("seed_compatible", False)
        if not isinstance(seed_compatible, bool):
            raise PathProgramError(f"seed_compatible: expected true or false, got {_show(seed_compatible)}")
        options = {}
        for key, default in OPTIONS.items():
            value = parse_number(data.get(key, default), key)
            if value <= 0.0:
                raise PathProgramError(f"{key}: must be positive, got {_show(value)}")
            options[key] = _within(value, key, key)
        raw = data.get("moves")
        if not isinstance(raw, list) or len(raw) < 2:
            raise PathProgramError("moves: expected a list of at least 2 moves [X, Y, Z, alpha, gamma, vel, zone]")
        # the capacity first: a program too long for the planner is that, whatever its values
        count = len(raw) * loops + (1 if loops >= 2 else 0)
        if count > MAX_POINTS:
            back = " and the return to the first move" if loops >= 2 else ""
            raise PathProgramError(f"moves: {len(raw)} moves x {_show(loops)} loops{back} make {_show(count)} points, "
                                   f"more than the planner's {MAX_POINTS} (its fixed capacity of points)")
        moves = []
        for index, move in enumerate(raw):
            where = f"moves[{index}]"
            if not isinstance(move, list) or len(move) != len(COLUMNS):
                count = len(move) if isinstance(move, list) else "not a list"
                raise PathProgramError(f"{where}: expected 7 values [X, Y, Z, alpha, gamma, vel, zone], got {count}")
            values = tuple(parse_number(v, f"{where}.{column}") for v, column in zip(move, COLUMNS))
            vel, zone = values[5], values[6]
            # the first move's vel times the return from the last move, so it matters with loops >= 2
            if (index > 0 or loops >= 2) and vel <= 0.0:
                raise PathProgramError(f"{where}.vel: the speed into this move must be positive (mm/s), got {vel!r}")
            if vel < 0.0:
                raise PathProgramError(f"{where}.vel: must not be negative, got {vel!r}")
            if zone < 0.0:
                raise PathProgramError(f"{where}.zone: must not be negative (mm), got {zone!r}")
            for value, column in zip(values, COLUMNS):
                if not (column == "vel" and value == 0.0):  # an unused first vel of 0 (checked above)
                    _within(value, f"{where}.{column}", column)
            moves.append(values)
    except PathProgramError as error:
        raise PathProgramError(f"{name}: {error}") from None
    return PathProgram(moves=tuple(moves), loops=loops, seed_compatible=seed_compatible, name=name, **options)


def shipped_path_programs() -> dict[str, Path]:
    """The shipped path programs by name, with and without .toml (short_path, long_path.toml)."""
    shipped = {p.stem: p for p in sorted(PATHS.glob("*.toml"))}
    return {**shipped, **{p.name: p for p in shipped.values()}}


def load_path_program(path: str | Path) -> PathProgram:
    """The path program in a TOML file, or a shipped one by name (`short_path`, `long_path`)."""
    path = resources.file_or_shipped(path, shipped_path_programs())
    return path_program_from_dict(read_toml(path, PathProgramError, "path program"), name=path.name)
