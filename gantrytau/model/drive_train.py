"""The actuators' drive train (motor -> belt -> ball screw), read from a TOML file."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from gantrytau.core import resources
from gantrytau.core.errors import UserError
from gantrytau.core.toml_files import read_toml

DEFAULT_DRIVE_TRAIN_FILE = resources.folder("geometry") / "drive_train.toml"
_KEYS = {"motor": ("max_speed_rpm", "velocity_loop_time_constant"), "carts": ("belt_ratio", "lead"),
         "telescopic": ("belt_ratio", "lead")}


class DriveTrainError(UserError):
    pass


@dataclass(frozen=True)
class DriveTrain:
    max_speed_rpm: float
    velocity_loop_time_constant: float
    belt_ratio: tuple[float, ...]  # q1..q5: motor revolutions per screw revolution
    lead: tuple[float, ...]        # q1..q5: m per screw revolution

    def motor_speed_per_actuator_speed(self) -> tuple[float, ...]:
        """rad/s of motor per m/s of actuator, q1..q5."""
        return tuple(2.0 * math.pi * ratio / lead for ratio, lead in zip(self.belt_ratio, self.lead))

    def actuator_speed_limits(self) -> tuple[float, ...]:
        """m/s of each actuator at the motor speed limit."""
        motor = self.max_speed_rpm * 2.0 * math.pi / 60.0
        return tuple(motor / gain for gain in self.motor_speed_per_actuator_speed())


# the shipped drive train by name, wherever a drive-train file is taken
SHIPPED_DRIVE_TRAINS = {"default": DEFAULT_DRIVE_TRAIN_FILE, DEFAULT_DRIVE_TRAIN_FILE.stem: DEFAULT_DRIVE_TRAIN_FILE}


def load_drive_train(path: str | Path = DEFAULT_DRIVE_TRAIN_FILE) -> DriveTrain:
    """The drive train in a TOML file, or the shipped one by name (`default`, `drive_train`)."""
    path = resources.file_or_shipped(path, SHIPPED_DRIVE_TRAINS)
    data = read_toml(path, DriveTrainError, "drive train")
    values = {}
    for table in sorted(set(data) | set(_KEYS)):
        if table not in _KEYS:
            raise DriveTrainError(f"{path.name}: {table}: unknown table (allowed: {', '.join(sorted(_KEYS))})")
        section = data.get(table)
        if not isinstance(section, dict):
            raise DriveTrainError(f"{path.name}: {table}: missing")
        for key in sorted(set(section) | set(_KEYS[table])):
            if key not in _KEYS[table]:
                raise DriveTrainError(f"{path.name}: {table}.{key}: unknown key")
            value = section.get(key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise DriveTrainError(f"{path.name}: {table}.{key}: expected a positive number, got {value!r}")
            values[(table, key)] = float(value)
    carts, telescopic = ("carts",) * 3, ("telescopic",) * 2
    return DriveTrain(
        max_speed_rpm=values[("motor", "max_speed_rpm")],
        velocity_loop_time_constant=values[("motor", "velocity_loop_time_constant")],
        belt_ratio=tuple(values[(t, "belt_ratio")] for t in carts + telescopic),
        lead=tuple(values[(t, "lead")] for t in carts + telescopic),
    )
