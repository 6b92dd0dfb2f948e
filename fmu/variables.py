"""The FMUs' variables, one table per model: the single source of each FMU's
modelDescription.xml (FMI 2 and 3) and of its C header (value references, indices, start
values)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from gantrytau.api import Kinematics
from gantrytau.drive_train import DriveTrain
from gantrytau.geometry import Geometry


@dataclass(frozen=True)
class Variable:
    name: str
    type: str            # Real, Integer, Boolean, String
    causality: str       # parameter, input, output, independent
    variability: str     # fixed, tunable, discrete, continuous
    description: str
    start: object = None  # None for calculated outputs
    unit: str | None = None


@dataclass(frozen=True)
class Model:
    name: str
    description: str
    variables: tuple[Variable, ...]
    c_source: str        # fmu/c/<this>.c, the model's step
    state_header: str    # fmu/c/<this>.h, its model_state
    default_stop_time: float


UNITS = ("1/s", "m", "m/s", "rad", "rad/s", "s")


def _vector(base, count, type_, causality, variability, description, unit, start=None):
    units = unit if isinstance(unit, (list, tuple)) else [unit] * count
    starts = start if isinstance(start, (list, tuple)) else [start] * count
    return [Variable(f"{base}[{i + 1}]", type_, causality, variability, f"{description} {i + 1}", starts[i], units[i])
            for i in range(count)]


def home_actuators(geometry: Geometry) -> tuple[float, ...]:
    """q at the seed's home pose (principal right-hand branch): where both shipped paths start."""
    result = Kinematics("python").ik(tuple(float(v) for v in geometry.home_pose), "000")
    if result.status != "ok":
        raise ValueError(f"the home pose of {geometry.source_file} has no IK solution: {result.status}")
    return result.solutions[0].q


def _drive_parameters(drive: DriveTrain):
    return (_vector("belt_ratio", 5, "Real", "parameter", "fixed", "motor revolutions per screw revolution, actuator",
                    None, list(drive.belt_ratio))
            + _vector("lead", 5, "Real", "parameter", "fixed", "ball-screw lead (m per revolution), actuator", "m",
                      list(drive.lead)))


TIME = Variable("time", "Real", "independent", "continuous", "simulation time", None, "s")


def controller_model(geometry: Geometry, drive: DriveTrain) -> Model:
    home = home_actuators(geometry)
    variables = [
        TIME,
        Variable("Kv", "Real", "parameter", "fixed", "position loop gain", 50.0, "1/s"),
        Variable("feedforward", "Integer", "parameter", "fixed",
                 "0: none, 1: velocity, 2: velocity and acceleration (through J5x5)", 1),
        Variable("path", "String", "parameter", "fixed", "path program in the FMU's resources (without .path)",
                 "short_path"),
        Variable("T_v", "Real", "parameter", "fixed", "drives' velocity-loop time constant (acceleration feed-forward)",
                 drive.velocity_loop_time_constant, "s"),
        *_drive_parameters(drive),
        *_vector("q_meas", 5, "Real", "input", "continuous", "measured actuator position", "m", list(home)),
        *_vector("w_cmd", 5, "Real", "output", "discrete", "motor speed command, actuator", "rad/s"),
        *_vector("q_ref", 5, "Real", "output", "discrete", "reference actuator position", "m"),
        *_vector("qd_ref", 5, "Real", "output", "discrete", "reference actuator speed", "m/s"),
        *_vector("tcp_ref", 5, "Real", "output", "discrete", "reference tool pose (X, Y, Z, alpha, gamma), component",
                 ["m", "m", "m", "rad", "rad"]),
        Variable("beta_ref", "Real", "output", "discrete", "platform rotation beta of the reference", None, "rad"),
        Variable("status", "Integer", "output", "discrete", "0 ok; else the gt_status of the failing IK"),
        Variable("done", "Boolean", "output", "discrete", "the path is finished"),
    ]
    return Model("GantryTauController", "Gantry-Tau controller: path planner, tracking IK, feed-forward through the "
                 "5x5 Jacobian, P position loop per actuator", tuple(variables), "controller", "controller", 85.1)


def plant_model(geometry: Geometry, drive: DriveTrain) -> Model:
    home = home_actuators(geometry)
    w_max = drive.max_speed_rpm * 2.0 * math.pi / 60.0
    variables = [
        TIME,
        Variable("T_v", "Real", "parameter", "fixed", "velocity-loop time constant of each servo drive",
                 drive.velocity_loop_time_constant, "s"),
        Variable("w_max", "Real", "parameter", "fixed", "motor speed limit", w_max, "rad/s"),
        *_drive_parameters(drive),
        *_vector("q_start", 5, "Real", "parameter", "fixed", "actuator position at the start", "m", list(home)),
        *_vector("w_cmd", 5, "Real", "input", "continuous", "motor speed command, actuator", "rad/s", 0.0),
        *_vector("q", 5, "Real", "output", "continuous", "actuator position", "m"),
        *_vector("tcp", 6, "Real", "output", "continuous",
                 "tool pose by forward kinematics (X, Y, Z, alpha, beta, gamma), component",
                 ["m", "m", "m", "rad", "rad", "rad"]),
        Variable("status", "Integer", "output", "discrete", "0 ok; else the gt_status of forward kinematics"),
    ]
    return Model("GantryTauPlant", "Gantry-Tau plant: five servo axes (first-order velocity loop, speed limit, belt, "
                 "ball screw) and forward kinematics as the laser tracker", tuple(variables), "plant", "plant", 85.1)
