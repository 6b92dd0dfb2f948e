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
    # values built into the binary (the dynamic plant's masses and drive): name -> numbers, written
    # by fmu/build.py as <c_source>_data.h; none for the other models
    constants: tuple[tuple[str, tuple[float, ...]], ...] = ()


UNITS = ("1/s", "m", "m/s", "rad", "rad/s", "s")
# units only the dynamic plant uses: its model description defines them after UNITS (the other
# models' descriptions stay as they were)
EXTRA_UNITS = ("N.m", "N.m.s/rad", "N.m/rad")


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


# ---------------------------------------------------------------- the dynamic plant (issue 29)

KP_W_RANGE = (0.0, 1e3)                   # N m s/rad
KI_W_RANGE = (0.0, 1e6)                   # N m/rad
T_CURRENT_RANGE = (0.0, 1.0)              # s
TAU_FF_RANGE = (-1e4, 1e4)                # N m (the drive saturates it at peak_torque)
SATURATED = 9                             # the dynamic plant's status while a drive is saturated: the FMU's
                                          # own code, after the gt_status codes 0..8
V_BAND = 5e-4                             # m/s: the Coulomb friction's band, tanh(q_dot / V_BAND) (forward.py)
INTEGRAL_TIME_FACTOR = 10.0               # the default Ki_w = Kp_w / (10 T_v)


def _check_saturated_code():
    from gantrytau.core.abi import STATUS
    if SATURATED in STATUS.values():
        raise ValueError(f"the dynamic plant's saturation code {SATURATED} is now a gt_status: choose another")


def dynamic_plant_values(machine, home):
    """What the dynamic plant builds in from the machine (its mass model and drive train) and its
    default gains: the velocity loop of each axis tuned to the drive train's velocity-loop time
    constant T_v on the reflected inertia at the home pose, Kp_w = (J_r + M_q,ii / n^2) / T_v, and
    Ki_w = Kp_w / (10 T_v). None when the machine has no mass model or drive dynamics."""
    import numpy as np
    from gantrytau.dynamics.forward import ForwardDynamics
    from gantrytau.dynamics.inverse import MassModelMissing

    try:
        plant = ForwardDynamics(machine, backend="python")
    except MassModelMissing:
        return None
    inverse = plant.inverse
    home_pose = [float(v) for v in machine.geometry.home_pose]
    solved = inverse.solve(home_pose, np.zeros(5), np.zeros(5))
    m_q = plant.mechanism(solved.q, np.zeros(5), [*home_pose[:4], solved.beta, home_pose[4]]).m_q
    n = plant.n
    t_v = machine.drive_train.velocity_loop_time_constant
    kp = (plant.rotor_inertia + np.diag(m_q) / n ** 2) / t_v
    constants = (("INERTIAL", tuple(map(float, inverse.inertial))), ("TUBES", tuple(map(float, inverse.tubes))),
                 ("GRAVITY", tuple(map(float, plant.gravity))), ("ROTOR_INERTIA", tuple(map(float, plant.rotor_inertia))),
                 ("VISCOUS", tuple(map(float, plant.viscous))), ("COULOMB", tuple(map(float, plant.coulomb))),
                 ("GAIN", tuple(map(float, n))), ("PEAK_TORQUE", tuple(map(float, plant.peak_torque))),
                 ("V_BAND", (V_BAND,)))
    return constants, tuple(float(k) for k in kp), tuple(float(k / (INTEGRAL_TIME_FACTOR * t_v)) for k in kp)


def dynamic_plant_model(machine, home: tuple[float, ...], stop_time: float = SHORT_PATH_TIME) -> Model | None:
    """The dynamic plant of a machine (issue 29, items 1 and 2), None without a mass model."""
    _check_saturated_code()
    values = dynamic_plant_values(machine, home)
    if values is None:
        return None
    constants, kp, ki = values
    peak = dict(constants)["PEAK_TORQUE"]
    all_tau = lambda i: (_element("tau_ff", i), _element("w_cmd", i), _element("Kp_w", i))
    variables = [
        TIME,
        *_vector("Kp_w", 5, "Real", "parameter", "fixed", "velocity loop's proportional gain on the motor speed, drive",
                 "N.m.s/rad", list(kp), KP_W_RANGE),
        *_vector("Ki_w", 5, "Real", "parameter", "fixed", "velocity loop's integral gain, drive", "N.m/rad", list(ki),
                 KI_W_RANGE),
        Variable("T_current", "Real", "parameter", "fixed",
                 "current loop's time constant (first order); 0: an ideal current loop", 0.0, "s", *T_CURRENT_RANGE),
        *_vector("q_start", 5, "Real", "parameter", "fixed", "actuator position at the start (at rest)", "m",
                 list(home), ACTUATOR_RANGE),
        *_vector("w_cmd", 5, "Real", "input", "continuous", "motor speed command, drive", "rad/s", 0.0, W_CMD_RANGE),
        *_vector("tau_ff", 5, "Real", "input", "continuous",
                 "motor torque feed-forward, added to the velocity loop's output, drive", "N.m", 0.0, TAU_FF_RANGE),
        *_vector("q", 5, "Real", "output", "continuous", "actuator position", "m",
                 depends=lambda i: (_element("q_start", i),)),
        *_vector("q_dot", 5, "Real", "output", "continuous", "actuator speed", "m/s"),
        *_vector("tau", 5, "Real", "output", "continuous",
                 f"motor torque applied (saturated at peak_torque {', '.join(map(str, peak))} N m), drive", "N.m",
                 depends=all_tau),
        *_vector("tcp", 6, "Real", "output", "continuous",
                 "tool pose by forward kinematics (X, Y, Z, alpha, beta, gamma), component",
                 ["m", "m", "m", "rad", "rad", "rad"], depends=lambda i: ALL_Q_START),
        *_vector("saturated", 5, "Boolean", "output", "discrete", "the torque command is at peak_torque, drive", None,
                 depends=all_tau),
        Variable("status", "Integer", "output", "discrete",
                 "0 ok; 3 singular, 5 not_converged: the motion left the reachable set and the FMU stopped (doStep "
                 f"Discard, the state of the last good step kept); 7 joint_limit, 8 collision while past a limit; "
                 f"{SATURATED} saturated while a drive's torque command is past peak_torque",
                 initial_dependencies=ALL_Q_START + tuple(_element("tau_ff", i) for i in range(5))
                 + tuple(_element("w_cmd", i) for i in range(5)) + tuple(_element("Kp_w", i) for i in range(5))),
    ]
    return Model("GantryTauDynamicPlant",
                 "Gantry-Tau dynamic plant: the mechanism's dynamics in actuator space (mass matrix, bias and gravity "
                 "from the generated kernels) with five servo drives (PI velocity loop on the motor speed, torque "
                 "saturation at peak_torque, first-order current loop, rotor inertia, viscous friction and Coulomb "
                 f"friction as coulomb tanh(q_dot / {V_BAND} m/s)), RK4 inside doStep, the pose by warm forward "
                 "kinematics", tuple(variables), "dynamic_plant", "dynamic_plant", stop_time, constants)
