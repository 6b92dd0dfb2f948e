"""Co-simulation master for the controller and plant FMUs, on fmpy's low-level API.

Fixed communication step, Jacobi scheme: at each communication point both FMUs' outputs are
exchanged (controller w_cmd -> plant, plant q -> controller q_meas), then both step from the
same time. The controller is written for this scheme (see fmu/c/controller.c). The path program
is written into the extracted controller's resources (PathProgram.resource_text, the form the
FMU reads); the FMU file itself is not changed. The run lasts as long as the C planner, the one
the controller runs, says the path does.
"""
from __future__ import annotations

import ctypes
import math
import shutil
import tempfile
import time as clock
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from gantrytau.kinematics.backends import c_library
from gantrytau.path.c_planner import CTrajectory
from gantrytau.core.errors import UserError
from gantrytau.core.files import write_number_csv
from gantrytau.machine.folder import resolve
from gantrytau.path.program import PATHS, PathProgram, load_path_program

from gantrytau.fmu.build import BUILD, fmu_path, fmus_for
from gantrytau.fmu.variables import KV_RANGE

COLUMNS = (["t"] + [f"tcp_ref_{c}" for c in ("X", "Y", "Z", "alpha", "gamma")] + ["beta_ref"]
           + [f"tcp_{c}" for c in ("X", "Y", "Z", "alpha", "beta", "gamma")]
           + [f"q_ref{i}" for i in range(1, 6)] + [f"q{i}" for i in range(1, 6)]
           + [f"w_cmd{i}" for i in range(1, 6)] + ["tcp_error"] + [f"q_error{i}" for i in range(1, 6)])


@dataclass
class CosimResult:
    columns: list[str]
    data: np.ndarray  # one row per communication point
    sim_time: float
    wall_time: float
    path_name: str
    fmi: int
    feedforward: int
    step: float
    final_status: tuple[int, int]  # controller, plant (0 = ok)

    def column(self, name: str) -> np.ndarray:
        return self.data[:, self.columns.index(name)]

    def summary(self) -> dict:
        error = self.column("tcp_error")
        return {
            "max_tcp_error_m": float(np.max(error)),
            "rms_tcp_error_m": float(math.sqrt(np.mean(error * error))),
            "sim_time_s": self.sim_time,
            "wall_time_s": self.wall_time,
            "realtime_factor": self.sim_time / self.wall_time if self.wall_time > 0 else math.inf,
        }


class _Model:
    """One FMU instance with preallocated value-reference arrays for the hot loop."""

    def __init__(self, filename: Path, fmi: int, instance: str, workdir: Path):
        self.description = read_model_description(str(filename))
        self.unzipdir = extract(str(filename), unzipdir=str(workdir / instance))
        self.vr = {v.name: v.valueReference for v in self.description.modelVariables}
        cls = FMU2Slave if fmi == 2 else FMU3Slave
        self.slave = cls(guid=self.description.guid if fmi == 2 else self.description.instantiationToken,
                         unzipDirectory=self.unzipdir, modelIdentifier=self.description.coSimulation.modelIdentifier,
                         instanceName=instance)
        self.fmi = fmi

    def references(self, names):
        array = (ctypes.c_uint * len(names))(*[self.vr[n] for n in names])
        return array, (ctypes.c_double * len(names))()

    def get(self, refs):
        vr, values = refs
        if self.fmi == 2:
            self.slave.fmi2GetReal(self.slave.component, vr, len(vr), values)
        else:
            self.slave.fmi3GetFloat64(self.slave.component, vr, len(vr), values, len(vr))
        return values

    def set(self, refs, values):
        vr, _ = refs
        if self.fmi == 2:
            self.slave.fmi2SetReal(self.slave.component, vr, len(vr), values)
        else:
            self.slave.fmi3SetFloat64(self.slave.component, vr, len(vr), values, len(vr))


def _names(base, count):
    return [f"{base}[{i}]" for i in range(1, count + 1)]


def parameter_settings(controller, plant, params: dict[str, str]) -> list[tuple[object, object, object]]:
    """The (model, variable, value) to set for each NAME=VALUE of `params`: NAME is a parameter
    (causality parameter, not `path`) of either FMU, "controller.NAME" or "plant.NAME" for one of
    them; a bare name both have (T_v, belt_ratio[i], lead[i]) is set in both. VALUE is checked
    against the variable's type and range here, so that a wrong one is named before any step."""
    models = {"controller": controller, "plant": plant}
    settings = []
    for key, text in params.items():
        scope, _, name = key.rpartition(".")
        if name in ("feedforward", "path"):  # they have their own arguments, and the result reports them
            raise UserError(f"--param {key}: give {name} as its own option (--{name} / the path file)")
        chosen = [models[scope]] if scope in models else list(models.values())
        if scope and scope not in models:
            raise UserError(f"--param {key}: the scope must be controller or plant, got {scope!r}")
        found = [(m, v) for m in chosen for v in m.description.modelVariables
                 if v.name == name and v.causality == "parameter" and v.type in ("Real", "Float64", "Integer", "Int32")]
        if not found:
            available = sorted({f"{label}.{v.name}" for label, m in models.items() for v in m.description.modelVariables
                                if v.causality == "parameter" and v.name != "path"})
            raise UserError(f"--param {key}: no such parameter; the FMUs have {', '.join(available)}")
        for model, variable in found:
            integer = variable.type in ("Integer", "Int32")
            try:
                value = int(text) if integer else float(text)
            except ValueError:
                raise UserError(f"--param {key}={text}: {variable.name} is {'an integer' if integer else 'a number'}") from None
            low, high = variable.min, variable.max
            if not math.isfinite(value) or (low is not None and not float(low) <= value <= float(high)):
                raise UserError(f"--param {key}={text}: {variable.name} must be within [{low}, {high}]"
                                + (f" {variable.unit}" if variable.unit else ""))
            settings.append((model, variable, value))
    return settings


def _apply(settings) -> None:
    for model, variable, value in settings:
        integer = variable.type in ("Integer", "Int32")
        if model.fmi == 2:
            (model.slave.setInteger if integer else model.slave.setReal)([variable.valueReference], [value])
        else:
            (model.slave.setInt32 if integer else model.slave.setFloat64)([variable.valueReference], [value])


def _check_arguments(step: float, fmi: int, feedforward: int, kv: float) -> None:
    if not (step > 0.0 and math.isfinite(step)):
        raise UserError(f"the communication step must be a positive number of seconds, got {step}")
    if fmi not in (2, 3):
        raise UserError(f"fmi must be 2 or 3, got {fmi}")
    if feedforward not in (0, 1, 2):
        raise UserError(f"feedforward must be 0, 1 or 2, got {feedforward}")
    if not KV_RANGE[0] <= kv <= KV_RANGE[1]:  # the FMU refuses it too; say so before building anything
        raise UserError(f"Kv must be within [{KV_RANGE[0]:g}, {KV_RANGE[1]:g}] 1/s, got {kv}")


def _initialise(controller: _Model, plant: _Model, fmi: int, stop_time: float, resource: str, feedforward: int,
                kv: float, settings) -> None:
    """Both FMUs instantiated and through initialisation: the controller given its path resource,
    feed-forward and Kv, then every --param setting."""
    for model in (controller, plant):
        model.slave.instantiate()
        if fmi == 2:
            model.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
            model.slave.enterInitializationMode()
        else:
            model.slave.enterInitializationMode(startTime=0.0, stopTime=stop_time)
    c = controller.slave
    if fmi == 2:
        c.setString([controller.vr["path"]], [resource])
        c.setInteger([controller.vr["feedforward"]], [feedforward])
        c.setReal([controller.vr["Kv"]], [kv])
    else:
        c.setString([controller.vr["path"]], [resource])
        c.setInt32([controller.vr["feedforward"]], [feedforward])
        c.setFloat64([controller.vr["Kv"]], [kv])
    _apply(settings)
    for model in (controller, plant):
        model.slave.exitInitializationMode()


def _run(controller: _Model, plant: _Model, n_steps: int, step: float) -> tuple[np.ndarray, float]:
    """The loop: each step's outputs into a row of COLUMNS, each FMU's inputs from the other's
    outputs (through views into the same buffers), then both step; the rows and the wall time."""
    c_out = controller.references(_names("tcp_ref", 5) + ["beta_ref"] + _names("q_ref", 5) + _names("w_cmd", 5))
    p_out = plant.references(_names("tcp", 6) + _names("q", 5))
    c_in = controller.references(_names("q_meas", 5))
    p_in = plant.references(_names("w_cmd", 5))
    data = np.empty((n_steps + 1, len(COLUMNS)))
    cv_array, pv_array = np.ctypeslib.as_array(c_out[1]), np.ctypeslib.as_array(p_out[1])
    command = (ctypes.c_double * 5).from_buffer(c_out[1], 11 * 8)   # w_cmd, a view into c_out
    measured = (ctypes.c_double * 5).from_buffer(p_out[1], 6 * 8)   # q, a view into p_out
    start = clock.perf_counter()
    for k in range(n_steps + 1):
        controller.get(c_out)
        plant.get(p_out)
        row = data[k]
        row[1:7] = cv_array[0:6]      # tcp_ref, beta_ref
        row[7:13] = pv_array[0:6]     # tcp
        row[13:18] = cv_array[6:11]   # q_ref
        row[18:23] = pv_array[6:11]   # q
        row[23:28] = cv_array[11:16]  # w_cmd
        if k == n_steps:
            break
        t = k * step
        plant.set(p_in, command)
        controller.set(c_in, measured)
        controller.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        plant.slave.doStep(currentCommunicationPoint=t, communicationStepSize=step)
    wall = clock.perf_counter() - start
    data[:, 0] = np.arange(n_steps + 1) * step
    data[:, 28] = np.linalg.norm(data[:, 7:10] - data[:, 1:4], axis=1)
    data[:, 29:34] = data[:, 13:18] - data[:, 18:23]  # actuator following errors q_ref - q
    return data, wall


def cosimulate(path: str | Path | None = None, step: float = 0.001, fmi: int = 2, feedforward: int = 1,
               kv: float = 50.0, folder: Path = BUILD, stop_time: float | None = None, machine=None,
               params: dict[str, str] | None = None) -> CosimResult:
    """Co-simulate `path` (default the SHORT PATH) to its end, or to stop_time, with the FMUs in
    `folder`; `machine` (default the package's) plans the reference with its C library. `params`:
    NAME=VALUE of any parameter of either FMU (parameter_settings), set after feedforward and Kv."""
    _check_arguments(step, fmi, feedforward, kv)
    program: PathProgram = load_path_program(path or PATHS / "short_path.toml")
    # the controller plans a seed_compatible path with the communication step as Tstep
    if stop_time is None:
        library = None if machine is None else c_library(resolve(machine))
        stop_time = CTrajectory(program, tstep=step, library=library).total_time
    n_steps = int(math.ceil(stop_time / step - 1e-9))
    stop_time = n_steps * step
    workdir = Path(tempfile.mkdtemp(prefix="gantrytau-cosim-"))
    try:
        controller = _Model(fmu_path("GantryTauController", fmi, folder), fmi, "controller", workdir)
        plant = _Model(fmu_path("GantryTauPlant", fmi, folder), fmi, "plant", workdir)
        resource = "cosim_path"
        Path(controller.unzipdir, "resources", f"{resource}.path").write_text(program.resource_text())
        settings = parameter_settings(controller, plant, params or {})
        _initialise(controller, plant, fmi, stop_time, resource, feedforward, kv, settings)
        data, wall = _run(controller, plant, n_steps, step)
        get_integer = "getInteger" if fmi == 2 else "getInt32"
        statuses = tuple(getattr(m.slave, get_integer)([m.vr["status"]])[0] for m in (controller, plant))
        for model in (controller, plant):
            model.slave.terminate()
            model.slave.freeInstance()
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    return CosimResult(list(COLUMNS), data, stop_time, wall, program.name, fmi, feedforward, step, statuses)


def cosimulate_path(pathfile: str | Path | None = None, *, step: float = 0.001, fmi: int = 2, feedforward: int = 1,
                    csv: str | Path | None = None, plot: str | Path | None = None, machine=None,
                    params: dict[str, str] | None = None) -> CosimResult:
    """Co-simulate the controller and plant FMUs (FMI `fmi`) of `machine` (a machine folder;
    default the package's own, its FMUs rebuilt first if out of date) on the path program in
    `pathfile` (default the seed's SHORT PATH); the result, also written to `csv` and plotted
    to `plot`."""
    machine = resolve(machine)
    result = cosimulate(pathfile, step=step, fmi=fmi, feedforward=feedforward, folder=fmus_for(machine, (fmi,)),
                        machine=machine, params=params)
    if csv:
        write_number_csv(result.data, result.columns, csv)
    if plot:
        from gantrytau.viz.plots import plot_cosim

        plot_cosim(result, plot)
    return result
