"""The actuators' drive train (motor -> belt -> ball screw), read from a TOML file.

The optional `[dynamics]` table (issue 28, docs/model.md#mass-model) gives each actuator q1..q5
what the inverse dynamics adds to the mechanism's force: the rotor inertia at the motor shaft
(motor, belt and screw reflected to it, kg m^2), viscous (N s/m) and Coulomb (N, times
sign(q_dot)) friction at the actuator, and the motor's rated and peak torque (N m) for sizing:

    torque_i = (force_i + J_i n_i^2 q_ddot_i + b_i q_dot_i + c_i sign(q_dot_i)) / n_i,
    n_i = 2 pi belt_ratio_i / lead_i (rad/m)

Each value carries a source note, as a geometry's do. Without the table `DriveTrain.dynamics`
is None.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from gantrytau.core import resources
from gantrytau.core.errors import UserError
from gantrytau.core.toml_files import read_toml
from gantrytau.model.geometry import VALUE_SOURCES_TEXT, is_value_source

DEFAULT_DRIVE_TRAIN_FILE = resources.folder("geometry") / "drive_train.toml"
_KEYS = {"motor": ("max_speed_rpm", "velocity_loop_time_constant"), "carts": ("belt_ratio", "lead"),
         "telescopic": ("belt_ratio", "lead")}
DYNAMICS_KEYS = ("rotor_inertia", "viscous", "coulomb", "rated_torque", "peak_torque")
# sane ranges of the [dynamics] values (each at least 0; the torques above 0)
DYNAMICS_LIMITS = {"rotor_inertia": (10.0, "kg m^2"), "viscous": (1e6, "N s/m"), "coulomb": (1e6, "N"),
                   "rated_torque": (1e5, "N m"), "peak_torque": (1e5, "N m")}


class DriveTrainError(UserError):
    pass


@dataclass(frozen=True)
class DriveDynamics:
    """The drive train's [dynamics] table, each a value per actuator q1..q5."""
    rotor_inertia: tuple[float, ...]   # kg m^2 at the motor shaft (motor, belt, screw reflected to it)
    viscous: tuple[float, ...]         # N s/m at the actuator
    coulomb: tuple[float, ...]         # N at the actuator, times sign(q_dot), 0 at rest
    rated_torque: tuple[float, ...]    # N m, for sizing
    peak_torque: tuple[float, ...]     # N m
    sources: tuple[tuple[str, str], ...]  # one note per key of DYNAMICS_KEYS

    def as_dict(self) -> dict:
        values = {key: list(getattr(self, key)) for key in DYNAMICS_KEYS}
        return {**values, "source": dict(self.sources)}


@dataclass(frozen=True)
class DriveTrain:
    max_speed_rpm: float
    velocity_loop_time_constant: float
    belt_ratio: tuple[float, ...]  # q1..q5: motor revolutions per screw revolution
    lead: tuple[float, ...]        # q1..q5: m per screw revolution
    dynamics: DriveDynamics | None = None  # the [dynamics] table, None when the file has none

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
        if table == "dynamics":
            continue
        if table not in _KEYS:
            raise DriveTrainError(f"{path.name}: {table}: unknown table (allowed: "
                                  f"{', '.join(sorted([*_KEYS, 'dynamics']))})")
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
        dynamics=_dynamics(data["dynamics"], path.name) if "dynamics" in data else None,
    )


def _dynamics(table, name: str) -> DriveDynamics:
    """The [dynamics] table: five values per key, each finite and in its range, and a source each."""
    where = f"{name}: dynamics"
    if not isinstance(table, dict):
        raise DriveTrainError(f"{where}: expected a table with {', '.join(DYNAMICS_KEYS)} and source")
    allowed = (*DYNAMICS_KEYS, "source")
    for key in sorted(table, key=str):
        if key not in allowed:
            raise DriveTrainError(f"{where}.{key}: unknown key (allowed: {', '.join(allowed)})")
    for key in allowed:
        if key not in table:
            raise DriveTrainError(f"{where}.{key}: missing" + (" (every value needs its source)" if key == "source"
                                                               else ""))
    values = {}
    for key in DYNAMICS_KEYS:
        limit, unit = DYNAMICS_LIMITS[key]
        given = table[key]
        if not isinstance(given, list) or len(given) != 5:
            raise DriveTrainError(f"{where}.{key}: expected 5 values [q1, q2, q3, q4, q5] in {unit}, got {given!r}")
        for i, value in enumerate(given):
            field = f"{where}.{key}[{i}]"
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise DriveTrainError(f"{field}: expected a number, got {value!r}")
            if isinstance(value, float) and not math.isfinite(value):
                raise DriveTrainError(f"{field}: must be finite, got {value!r}")
            positive = key.endswith("_torque")
            if value < 0 or (positive and value == 0):
                raise DriveTrainError(f"{field}: must be {'positive' if positive else 'at least 0'}, got {value!r} {unit}")
            if value > limit:
                raise DriveTrainError(f"{field}: {value!r} {unit} is above the sane limit {limit:g} {unit}")
        values[key] = tuple(float(v) for v in given)
    for i, (rated, peak) in enumerate(zip(values["rated_torque"], values["peak_torque"])):
        if rated > peak:
            raise DriveTrainError(f"{where}.rated_torque[{i}]: the rated torque ({rated!r} N m) of q{i + 1} is above "
                                  f"its peak torque ({peak!r} N m)")
    source = table["source"]
    if not isinstance(source, dict):
        raise DriveTrainError(f"{where}.source: expected a table naming the source of each value")
    for key in sorted(source, key=str):
        if key not in DYNAMICS_KEYS:
            raise DriveTrainError(f"{where}.source.{key}: names no value of this table")
        if not is_value_source(source[key]):
            raise DriveTrainError(f"{where}.source.{key}: must be {VALUE_SOURCES_TEXT}, got {source[key]!r}")
    for key in DYNAMICS_KEYS:
        if key not in source:
            raise DriveTrainError(f"{where}.source.{key}: missing (every value needs its source)")
    return DriveDynamics(**values, sources=tuple(sorted(source.items())))
