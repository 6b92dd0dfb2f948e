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
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .abi import PATH_MAX_POINTS
from .errors import UserError
from .toml_files import read_toml

MAX_POINTS = PATH_MAX_POINTS  # after expanding the loops; the C planner's fixed capacity (no allocation)
COLUMNS = ("X", "Y", "Z", "alpha", "gamma", "vel", "zone")
OPTIONS = {"ori_speed": 0.5, "ori_accel": 1.0, "max_accel": 0.5}
PATHS = Path(__file__).resolve().parent.parent / "paths"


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


def _number(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise PathProgramError(f"{field}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise PathProgramError(f"{field}: must be finite, got {value!r}")
    return float(value)


def path_program_from_dict(data, name: str = "<dict>") -> PathProgram:
    try:
        if not isinstance(data, dict):
            raise PathProgramError("top level: expected a table")
        allowed = {"loops", "moves", "seed_compatible", *OPTIONS}
        for key in sorted(data):
            if key not in allowed:
                raise PathProgramError(f"{key}: unknown key (allowed: {', '.join(sorted(allowed))})")
        loops = data.get("loops", 1)
        if isinstance(loops, bool) or not isinstance(loops, int) or loops < 1:
            raise PathProgramError(f"loops: expected a whole number >= 1, got {loops!r}")
        seed_compatible = data.get("seed_compatible", False)
        if not isinstance(seed_compatible, bool):
            raise PathProgramError(f"seed_compatible: expected true or false, got {seed_compatible!r}")
        options = {}
        for key, default in OPTIONS.items():
            value = _number(data.get(key, default), key)
            if value <= 0.0:
                raise PathProgramError(f"{key}: must be positive, got {value!r}")
            options[key] = value
        raw = data.get("moves")
        if not isinstance(raw, list) or len(raw) < 2:
            raise PathProgramError("moves: expected a list of at least 2 moves [X, Y, Z, alpha, gamma, vel, zone]")
        moves = []
        for index, move in enumerate(raw):
            where = f"moves[{index}]"
            if not isinstance(move, list) or len(move) != len(COLUMNS):
                count = len(move) if isinstance(move, list) else "not a list"
                raise PathProgramError(f"{where}: expected 7 values [X, Y, Z, alpha, gamma, vel, zone], got {count}")
            values = tuple(_number(v, f"{where}.{column}") for v, column in zip(move, COLUMNS))
            vel, zone = values[5], values[6]
            # the first move's vel times the return from the last move, so it matters with loops >= 2
            if (index > 0 or loops >= 2) and vel <= 0.0:
                raise PathProgramError(f"{where}.vel: the speed into this move must be positive (mm/s), got {vel!r}")
            if vel < 0.0:
                raise PathProgramError(f"{where}.vel: must not be negative, got {vel!r}")
            if zone < 0.0:
                raise PathProgramError(f"{where}.zone: must not be negative (mm), got {zone!r}")
            moves.append(values)
        count = len(moves) * loops + (1 if loops >= 2 else 0)
        if count > MAX_POINTS:
            raise PathProgramError(f"moves: {len(moves)} moves x {loops} loops make {count} points, "
                                   f"more than the planner's {MAX_POINTS}")
    except PathProgramError as error:
        raise PathProgramError(f"{name}: {error}") from None
    return PathProgram(moves=tuple(moves), loops=loops, seed_compatible=seed_compatible, name=name, **options)


def load_path_program(path: str | Path) -> PathProgram:
    path = Path(path)
    return path_program_from_dict(read_toml(path, PathProgramError, "path program"), name=path.name)
