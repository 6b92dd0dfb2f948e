"""The FMUs: validators, exported symbols, reproducible builds, compilation from sources,
misuse, the error targets, and a co-simulation master we did not write (ecospy)."""
import ctypes
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from gantrytau.fmu.build import BINARY_DIR, build_all, fmu_path
from gantrytau.fmu.master import cosimulate
from gantrytau.machine.machine import RUNTIME_INCLUDES

MODELS = ("GantryTauController", "GantryTauPlant")
# what FMU2Slave and FMU3Slave look up (FMI.md): 34 and 75 functions
FMI2_FUNCTIONS = """GetTypesPlatform GetVersion SetDebugLogging Instantiate FreeInstance SetupExperiment
EnterInitializationMode ExitInitializationMode Terminate Reset GetReal GetInteger GetBoolean GetString SetReal
SetInteger SetBoolean SetString GetFMUstate SetFMUstate FreeFMUstate SerializedFMUstateSize SerializeFMUstate
DeSerializeFMUstate GetDirectionalDerivative SetRealInputDerivatives GetRealOutputDerivatives DoStep CancelStep
GetStatus GetRealStatus GetIntegerStatus GetBooleanStatus GetStringStatus""".split()
FMI3_FUNCTIONS = """GetVersion SetDebugLogging InstantiateModelExchange InstantiateCoSimulation
InstantiateScheduledExecution FreeInstance EnterInitializationMode ExitInitializationMode EnterEventMode Terminate
Reset GetFloat32 GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16 GetInt32 GetUInt32 GetInt64 GetUInt64 GetBoolean
GetString GetBinary GetClock SetFloat32 SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32 SetInt64
SetUInt64 SetBoolean SetString SetBinary SetClock GetNumberOfVariableDependencies GetVariableDependencies
GetFMUState SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState DeserializeFMUState
GetDirectionalDerivative GetAdjointDerivative EnterConfigurationMode ExitConfigurationMode GetIntervalDecimal
GetIntervalFraction GetShiftDecimal GetShiftFraction SetIntervalDecimal SetIntervalFraction SetShiftDecimal
SetShiftFraction EvaluateDiscreteStates UpdateDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep SetTime
SetContinuousStates GetContinuousStateDerivatives GetEventIndicators GetContinuousStates
GetNominalsOfContinuousStates GetNumberOfEventIndicators GetNumberOfContinuousStates EnterStepMode
GetOutputDerivatives DoStep ActivateModelPartition""".split()


@pytest.fixture(scope="session")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder)
    return folder


ALL = [(model, fmi) for model in MODELS for fmi in (2, 3)]


@pytest.mark.parametrize("model,fmi", ALL)
def test_fmpy_validate(fmus, model, fmi):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_path(model, fmi, fmus))) == []


@pytest.mark.parametrize("model,fmi", ALL)
def test_fmutool_check(fmus, model, fmi):
    fmutool = Path(sys.executable).parent / "fmutool"
    result = subprocess.run([str(fmutool), "-input", str(fmu_path(model, fmi, fmus)), "-check"],
                            capture_output=True, text=True)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert f"compliant with FMI-{fmi}.0" in output and f"No semantic error against the FMI-{fmi} standard" in output
    assert "ERROR" not in output


@pytest.mark.parametrize("model,fmi", ALL)
def test_layout_and_exported_symbols(fmus, model, fmi, tmp_path):
    with zipfile.ZipFile(fmu_path(model, fmi, fmus)) as archive:
        names = set(archive.namelist())
        binary = f"binaries/{BINARY_DIR[fmi]}/{model}.so"
        assert binary in names and "modelDescription.xml" in names
        assert ("sources/buildDescription.xml" in names) == (fmi == 3)
        assert {"sources/gantrytau.c", "sources/gantrytau_path.c", "sources/config.h"} <= names
        assert {f"sources/{name}" for name in RUNTIME_INCLUDES} <= names  # the parts gantrytau.c includes
        (tmp_path / "lib.so").write_bytes(archive.read(binary))
    exported = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / "lib.so")], capture_output=True,
                              text=True, check=True).stdout.split()
    expected = {f"fmi{fmi}{name}" for name in (FMI2_FUNCTIONS if fmi == 2 else FMI3_FUNCTIONS)}
    assert len(expected) == (34 if fmi == 2 else 75)
    assert expected <= set(exported)
    # nothing of the kinematics leaks out (built with -fvisibility=hidden)
    assert not any(symbol.startswith("gt_") for symbol in exported)


def test_rebuild_is_byte_identical(fmus, tmp_path):
    build_all(tmp_path, versions=(2, 3))
    for model, fmi in ALL:
        assert fmu_path(model, fmi, tmp_path).read_bytes() == fmu_path(model, fmi, fmus).read_bytes()


def test_tokens_differ_between_fmus(fmus):
    from fmpy import read_model_description

    tokens = set()
    for model, fmi in ALL:
        description = read_model_description(str(fmu_path(model, fmi, fmus)))
        tokens.add(description.guid if fmi == 2 else description.instantiationToken)
    assert len(tokens) == 4


def _short_run(folder, fmi, seconds=2.0):
    result = cosimulate(step=0.001, fmi=fmi, feedforward=1, folder=folder, stop_time=seconds)
    return result.data


@pytest.mark.parametrize("fmi", [2, 3])
def test_compiled_from_sources_runs_the_same(fmus, fmi, tmp_path):
    from fmpy import extract
    from fmpy.build import build_platform_binary

    folder = tmp_path / "rebuilt"
    folder.mkdir()
    for model in MODELS:
        unzipped = Path(extract(str(fmu_path(model, fmi, fmus)), unzipdir=str(tmp_path / model)))
        shutil.rmtree(unzipped / "binaries")
        build_platform_binary(unzipped)
        assert (unzipped / "binaries" / BINARY_DIR[fmi] / f"{model}.so").exists()
        archive = shutil.make_archive(str(folder / f"{model}-fmi{fmi}"), "zip", unzipped)
        os.rename(archive, fmu_path(model, fmi, folder))
    np.testing.assert_allclose(_short_run(folder, fmi), _short_run(fmus, fmi), rtol=0, atol=1e-12)


@pytest.mark.parametrize("fmi", [2, 3])
def test_error_targets_on_the_short_path(fmus, fmi):
    errors = {ff: cosimulate(fmi=fmi, feedforward=ff, folder=fmus).summary()["max_tcp_error_m"] for ff in (0, 1, 2)}
    assert 0.5e-3 < errors[0] < 2e-3      # no feed-forward: v / Kv = 1 mm of lag
    assert errors[1] <= 20e-6             # velocity feed-forward
    assert errors[2] <= 5e-6              # velocity and acceleration feed-forward


def test_fmi2_and_fmi3_agree_exactly(fmus):
    np.testing.assert_array_equal(_short_run(fmus, 2, 5.0), _short_run(fmus, 3, 5.0))


def test_seed_step_of_10_ms_works(fmus):
    summary = cosimulate(step=0.01, fmi=2, feedforward=1, folder=fmus).summary()
    assert summary["max_tcp_error_m"] <= 100e-6


# ---------------------------------------------------------------- misuse


def _slave(fmus, model, fmi, guid=None):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    filename = str(fmu_path(model, fmi, fmus))
    description = read_model_description(filename)
    token = description.guid if fmi == 2 else description.instantiationToken
    cls = FMU2Slave if fmi == 2 else FMU3Slave
    slave = cls(guid=guid or token, unzipDirectory=extract(filename), modelIdentifier=model, instanceName="misuse")
    return slave, {v.name: v.valueReference for v in description.modelVariables}


def _initialized(fmus, model, fmi, stop_time=1.0):
    slave, vr = _slave(fmus, model, fmi)
    slave.instantiate()
    if fmi == 2:
        slave.setupExperiment(startTime=0.0, stopTime=stop_time)
        slave.enterInitializationMode()
    else:
        slave.enterInitializationMode(startTime=0.0, stopTime=stop_time)
    return slave, vr


@pytest.mark.parametrize("fmi", [2, 3])
def test_do_step_before_initialization_is_an_error(fmus, fmi, capfd):
    from fmpy.fmi1 import FMICallException

    slave, _ = _slave(fmus, "GantryTauPlant", fmi)
    slave.instantiate()
    with pytest.raises(FMICallException):
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.001)
    assert "must not be called in instantiated" in capfd.readouterr().out
    slave.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_step_past_stop_time_is_an_error(fmus, fmi, capfd):
    from fmpy.fmi1 import FMICallException

    slave, _ = _initialized(fmus, "GantryTauPlant", fmi, stop_time=0.002)
    slave.exitInitializationMode()
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.001)
    slave.doStep(currentCommunicationPoint=0.001, communicationStepSize=0.001)
    with pytest.raises(FMICallException):
        slave.doStep(currentCommunicationPoint=0.002, communicationStepSize=0.001)
    assert "passes the stop time" in capfd.readouterr().out
    slave.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_nan_input_is_refused(fmus, fmi, capfd):
    from fmpy.fmi1 import FMICallException

    slave, vr = _initialized(fmus, "GantryTauController", fmi)
    slave.exitInitializationMode()
    set_real = slave.setReal if fmi == 2 else slave.setFloat64
    with pytest.raises(FMICallException):
        set_real([vr["q_meas[2]"]], [float("nan")])
    assert "q_meas[2]: nan is not a finite number" in capfd.readouterr().out
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.001)  # it goes on
    slave.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_fixed_parameter_after_initialization_is_refused(fmus, fmi, capfd):
    from fmpy.fmi1 import FMICallException

    slave, vr = _initialized(fmus, "GantryTauController", fmi)
    slave.exitInitializationMode()
    set_real = slave.setReal if fmi == 2 else slave.setFloat64
    with pytest.raises(FMICallException):
        set_real([vr["Kv"]], [10.0])
    assert "Kv is a fixed parameter and cannot be set after initialization" in capfd.readouterr().out
    slave.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_wrong_token_is_refused(fmus, fmi, capfd):
    slave, _ = _slave(fmus, "GantryTauPlant", fmi, guid="{11111111-2222-3333-4444-555555555555}")
    with pytest.raises(Exception, match="[Ff]ailed to instantiate"):
        slave.instantiate()
    assert "wrong instantiation token / GUID" in capfd.readouterr().out


@pytest.mark.parametrize("fmi", [2, 3])
def test_unknown_path_program_fails_initialization(fmus, fmi, capfd):
    from fmpy.fmi1 import FMICallException

    slave, vr = _initialized(fmus, "GantryTauController", fmi)
    slave.setString([vr["path"]], ["no_such_path"])
    with pytest.raises(FMICallException):
        slave.exitInitializationMode()
    out = capfd.readouterr().out
    assert "no_such_path" in out and "available: short_path, long_path" in out
    slave.freeInstance()


# ---------------------------------------------------------------- a master we did not write


def _ecospy():
    tbb = Path(sys.prefix) / "lib" / "libtbb.so.12"  # ecospy's library needs oneTBB (the tbb wheel)
    if tbb.exists():
        ctypes.CDLL(str(tbb), mode=ctypes.RTLD_GLOBAL)
    import ecospy

    return ecospy


@pytest.mark.parametrize("fmi", [2, 3])
def test_ecospy_equals_fmpy(fmus, fmi):
    ecospy = _ecospy()
    structure = ecospy.EcosSimulationStructure()
    structure.add_model("controller", str(fmu_path("GantryTauController", fmi, fmus)))
    structure.add_model("plant", str(fmu_path("GantryTauPlant", fmi, fmus)))
    for i in range(1, 6):
        structure.make_real_connection(f"controller::w_cmd[{i}]", f"plant::w_cmd[{i}]")
        structure.make_real_connection(f"plant::q[{i}]", f"controller::q_meas[{i}]")
    structure.add_parameter_set("initial", {"controller::feedforward": 1})
    simulation = ecospy.EcosSimulation(structure=structure, step_size=0.001)
    simulation.init(parameter_set="initial")
    names = [f"plant::tcp[{i}]" for i in range(1, 7)] + [f"controller::q_ref[{i}]" for i in range(1, 6)]
    rows = []
    for _ in range(0, 85100, 100):
        rows.append([simulation.get_real(n) for n in names])
        simulation.step(100)
    simulation.terminate()
    ours = cosimulate(fmi=fmi, feedforward=1, folder=fmus)
    columns = [ours.columns.index(f"tcp_{c}") for c in ("X", "Y", "Z", "alpha", "beta", "gamma")]
    columns += [ours.columns.index(f"q_ref{i}") for i in range(1, 6)]
    theirs = np.array(rows)
    assert np.max(np.abs(ours.data[::100][:len(theirs)][:, columns] - theirs)) <= 1e-9


# ---------------------------------------------------------------- the path program in the FMU


def test_resources_hold_the_path_programs_in_one_form(fmus):
    from gantrytau.path.program import PATHS, load_path_program

    with zipfile.ZipFile(fmu_path("GantryTauController", 2, fmus)) as archive:
        resources = {name: archive.read(name).decode() for name in archive.namelist() if name.startswith("resources/")}
    assert resources == {f"resources/{name}.path": load_path_program(PATHS / f"{name}.toml").resource_text()
                         for name in ("short_path", "long_path")}


@pytest.mark.parametrize("step", [0.01, 0.001])
def test_seed_compatible_path_takes_the_step_as_tstep(fmus, tmp_path, step):
    from gantrytau.path.c_planner import CTrajectory
    from gantrytau.path.program import PATHS, load_path_program

    # the SHORT PATH with tzone = 1.2045 s: a 10 ms sample falls where the blend, one Tstep late,
    # has started for Tstep = 1 ms but not for 10 ms; and no sample falls on one of Appendix C's
    # jumps, where a time a rounding off would take the other branch
    pathfile = tmp_path / "seed_short_path.toml"
    pathfile.write_text((PATHS / "short_path.toml").read_text().replace(", 50, 60]", ", 50, 60.225]")
                        + "seed_compatible = true\n")
    result = cosimulate(pathfile, step=step, fmi=2, feedforward=1, folder=fmus)
    assert result.final_status == (0, 0)
    seed = CTrajectory(load_path_program(pathfile), True, step)
    expected = np.array([seed.evaluate(t)[0] for t in result.column("t")])
    columns = [f"tcp_ref_{c}" for c in ("X", "Y", "Z", "alpha", "gamma")]
    ours = np.column_stack([result.column(c) for c in columns])
    np.testing.assert_allclose(ours, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("arguments,message", [
    ({"step": 0.0}, "the communication step must be a positive number of seconds, got 0.0"),
    ({"fmi": 1}, "fmi must be 2 or 3, got 1"),
    ({"feedforward": 3}, "feedforward must be 0, 1 or 2, got 3"),
])
def test_bad_master_arguments_are_user_errors(fmus, arguments, message):
    from gantrytau.core.errors import UserError

    with pytest.raises(UserError, match=message):
        cosimulate(folder=fmus, **arguments)
