"""The FMUs' variables, one table per model: the single source of each FMU's
modelDescription.xml (FMI 2 and 3) and of its C header (value references, indices, start
values, ranges).

Every Real and Integer parameter and input has a range [min, max]: the FMI `min`/`max`
attributes in both model descriptions, and config.h's table, from which the FMU core
(fmu/c/fmu_core.c, fmu_set) refuses an out-of-range or non-finite value when it is set, naming
the variable, the value and the range. The ranges are generous (far beyond any sane machine or
drive) but finite, so that no output overflows at an ordinary step; the core also checks every
output after initialization and after each step, and fails the call (the outputs keeping their
previous values) when one is not finite, as a huge step can make it:

    Kv                  [0, 1e4] 1/s       position loop gain (default 50)
    feedforward         0, 1 or 2
    T_v (controller)    [0, 10] s          0: no lag to compensate (feedforward = 2)
    T_v (plant)         [1e-6, 10] s       the velocity loop needs a positive time constant
    w_max               [1e-3, 1e5] rad/s  1e5 rad/s is about 1e6 rpm (default 3000 rpm = 314 rad/s)
    belt_ratio[i]       [1e-3, 1e3]        (defaults 2 and 1)
    lead[i]             [1e-4, 1] m        per revolution (defaults 0.02 and 0.01 m)
    q_meas[i], q_start[i]   carts q1..q3 [-10, 10] m, telescopic links q4, q5 [0, 10] m (the
                        links are 1.09 to 1.25 m long; the home pose is q = (-0.15, -0.35, 0,
                        1.09, 1.25) m)
    w_cmd[i] (plant)    [-1e6, 1e6] rad/s  the plant clips it to w_max

Outputs carry no range: the models compute them.

Dependencies (ModelStructure, FMI 2 and 3): no output depends on an input at the same
communication point. The plant's outputs are its state, and the controller computes its
commands for [t_k+1, t_k+2] from q_meas at t_k (fmu/c/controller.c), so `dependencies=""`
everywhere in Outputs, and no master sees an algebraic loop. At initialization (InitialUnknowns)
each output lists what its first value is computed from: the plant's q[i] from q_start[i], its
tcp and status from all of q_start; the controller's w_cmd[i] from q_meas[i] with Kv,
feedforward, belt_ratio[i], lead[i] and path, its references and status from path alone.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from gantrytau.kinematics.api import Kinematics
from gantrytau.model.drive_train import DriveTrain


@dataclass(frozen=True)
class Variable:
    name: str
    type: str            # Real, Integer, Boolean, String
    causality: str       # parameter, input, output, independent
    variability: str     # fixed, tunable, discrete, continuous
    description: str
    start: object = None  # None for calculated outputs
    unit: str | None = None
    min: float | int | None = None  # the range of a parameter or input (Real, Integer); both or neither
    max: float | int | None = None
    initial_dependencies: tuple[str, ...] = ()  # an output's: the inputs and parameters its initial value uses


@dataclass(frozen=True)
class Model:
    name: str
    description: str
    variables: tuple[Variable, ...]
    c_source: str        # fmu/c/<this>.c, the model's step
    state_header: str    # fmu/c/<this>.h, its model_state
    default_stop_time: float


UNITS = ("1/s", "m", "m/s", "rad", "rad/s", "s")


def _each(value, count):
    return list(value) if isinstance(value, (list, tuple)) else [value] * count


def _vector(base, count, type_, causality, variability, description, unit, start=None, range_=(None, None),
            depends=lambda i: ()):
    """count variables base[1]..base[count]; depends(i) names the initial dependencies of element i."""
    units, starts = _each(unit, count), _each(start, count)
    lows, highs = _each(range_[0], count), _each(range_[1], count)
    return [Variable(f"{base}[{i + 1}]", type_, causality, variability, f"{description} {i + 1}", starts[i], units[i],
                     lows[i], highs[i], tuple(depends(i)))
            for i in range(count)]


def _element(base: str, i: int) -> str:
    return f"{base}[{i + 1}]"


PATH_ONLY = ("path",)
ALL_Q_START = tuple(_element("q_start", i) for i in range(5))


# The ranges (the module's docstring says why these)
KV_RANGE = (0.0, 1e4)                     # 1/s
FEEDFORWARD_RANGE = (0, 2)
CONTROLLER_T_V_RANGE = (0.0, 10.0)        # s
PLANT_T_V_RANGE = (1e-6, 10.0)            # s
W_MAX_RANGE = (1e-3, 1e5)                 # rad/s
BELT_RATIO_RANGE = (1e-3, 1e3)
LEAD_RANGE = (1e-4, 1.0)                  # m per revolution
CART_RANGE = (-10.0, 10.0)                # m, q1..q3
TELESCOPIC_RANGE = (0.0, 10.0)            # m, q4, q5
ACTUATOR_RANGE = ([CART_RANGE[0]] * 3 + [TELESCOPIC_RANGE[0]] * 2, [CART_RANGE[1]] * 3 + [TELESCOPIC_RANGE[1]] * 2)
W_CMD_RANGE = (-1e6, 1e6)                 # rad/s


def home_actuators(machine) -> tuple[float, ...]:
    """q at the machine's home pose (principal right-hand branch): where both shipped paths start."""
    geometry = machine.geometry
    result = Kinematics("python", machine=machine).ik(tuple(float(v) for v in geometry.home_pose), "000")
    if result.status != "ok":
        raise ValueError(f"the home pose of {geometry.source_file} has no IK solution: {result.status}")
    return result.solutions[0].q


def _drive_parameters(drive: DriveTrain):
    return (_vector("belt_ratio", 5, "Real", "parameter", "fixed", "motor revolutions per screw revolution, actuator",
                    None, list(drive.belt_ratio), BELT_RATIO_RANGE)
            + _vector("lead", 5, "Real", "parameter", "fixed", "ball-screw lead (m per revolution), actuator", "m",
                      list(drive.lead), LEAD_RANGE))


TIME = Variable("time", "Real", "independent", "continuous", "simulation time", None, "s")


SHORT_PATH_TIME = 85.1  # s, the SHORT PATH's length: the default experiment of the shipped FMUs


def controller_model(drive: DriveTrain, home: tuple[float, ...], path_name: str = "short_path",
                     stop_time: float = SHORT_PATH_TIME) -> Model:
    variables = [
        TIME,
        Variable("Kv", "Real", "parameter", "fixed", "position loop gain", 50.0, "1/s", *KV_RANGE),
        Variable("feedforward", "Integer", "parameter", "fixed",
                 "0: none, 1: velocity, 2: velocity and acceleration (through J5x5)", 1, None, *FEEDFORWARD_RANGE),
        Variable("path", "String", "parameter", "fixed", "path program in the FMU's resources (without .path)",
                 path_name),
        Variable("T_v", "Real", "parameter", "fixed", "drives' velocity-loop time constant (acceleration feed-forward)",
                 drive.velocity_loop_time_constant, "s", *CONTROLLER_T_V_RANGE),
        *_drive_parameters(drive),
        *_vector("q_meas", 5, "Real", "input", "continuous", "measured actuator position", "m", list(home),
                 ACTUATOR_RANGE),
        *_vector("w_cmd", 5, "Real", "output", "discrete", "motor speed command, actuator", "rad/s",
                 depends=lambda i: (_element("q_meas", i), "Kv", "feedforward", _element("belt_ratio", i),
                                    _element("lead", i), "path")),
        *_vector("q_ref", 5, "Real", "output", "discrete", "reference actuator position", "m",
                 depends=lambda i: PATH_ONLY),
        *_vector("qd_ref", 5, "Real", "output", "discrete", "reference actuator speed", "m/s",
                 depends=lambda i: PATH_ONLY),
        *_vector("tcp_ref", 5, "Real", "output", "discrete", "reference tool pose (X, Y, Z, alpha, gamma), component",
                 ["m", "m", "m", "rad", "rad"], depends=lambda i: PATH_ONLY),
        Variable("beta_ref", "Real", "output", "discrete", "platform rotation beta of the reference", None, "rad",
                 initial_dependencies=PATH_ONLY),
        Variable("status", "Integer", "output", "discrete",
                 "0 ok; else the gt_status of the failing IK (7 joint_limit, 8 collision: past a limit)",
                 initial_dependencies=PATH_ONLY),
        Variable("done", "Boolean", "output", "discrete", "the path is finished", initial_dependencies=PATH_ONLY),
    ]
    return Model("GantryTauController", "Gantry-Tau controller: path planner, tracking IK, feed-forward through the "
                 "5x5 Jacobian, P position loop per actuator", tuple(variables), "controller", "controller", stop_time)


def plant_model(drive: DriveTrain, home: tuple[float, ...], stop_time: float = SHORT_PATH_TIME) -> Model:
    w_max = drive.max_speed_rpm * 2.0 * math.pi / 60.0
    variables = [
        TIME,
        Variable("T_v", "Real", "parameter", "fixed", "velocity-loop time constant of each servo drive",
                 drive.velocity_loop_time_constant, "s", *PLANT_T_V_RANGE),
        Variable("w_max", "Real", "parameter", "fixed", "motor speed limit", w_max, "rad/s", *W_MAX_RANGE),
        *_drive_parameters(drive),
        *_vector("q_start", 5, "Real", "parameter", "fixed", "actuator position at the start", "m", list(home),
                 ACTUATOR_RANGE),
        *_vector("w_cmd", 5, "Real", "input", "continuous", "motor speed command, actuator", "rad/s", 0.0,
                 W_CMD_RANGE),
        *_vector("q", 5, "Real", "output", "continuous", "actuator position", "m",
                 depends=lambda i: (_element("q_start", i),)),
        *_vector("tcp", 6, "Real", "output", "continuous",
                 "tool pose by forward kinematics (X, Y, Z, alpha, beta, gamma), component",
                 ["m", "m", "m", "rad", "rad", "rad"], depends=lambda i: ALL_Q_START),
        Variable("status", "Integer", "output", "discrete",
                 "0 ok; else the gt_status of forward kinematics, or 7 joint_limit, 8 collision while the machine "
                 "is past a limit",
                 initial_dependencies=ALL_Q_START),
    ]
    return Model("GantryTauPlant", "Gantry-Tau plant: five servo axes (first-order velocity loop, speed limit, belt, "
                 "ball screw) and forward kinematics as the laser tracker", tuple(variables), "plant", "plant", stop_time)
