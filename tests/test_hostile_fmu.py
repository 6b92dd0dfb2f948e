"""Hostile callers of the FMUs (both models, FMI 2 and 3): out-of-range and non-finite values are
refused when set, naming the variable, the value and the range; every output is finite or the
call fails; null arrays and wrong counts are errors with a message, never a crash. Regression
tests of the reproduced defects, Hypothesis property tests through fmpy, and a C fuzz harness
(tests/c/fuzz_fmi.c) under AddressSanitizer and UBSan.

The fuzz run is short here; FMU_FUZZ_SEQUENCES (sequences per FMU, default 1000) and
FMU_FUZZ_SEED (default 1) make it long, e.g.

    FMU_FUZZ_SEQUENCES=200000 FMU_FUZZ_SEED=7 \
        .venv/bin/pytest -q -s tests/test_hostile_fmu.py -k fuzz -p no:cacheprovider

A failure prints the sequence of calls and the command that replays it alone.
"""
from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from ctypes import c_uint
from pathlib import Path

import pytest
from hypothesis import strategies as st
from hypothesis import given

from conftest import proxy_fmi2_logger, restore_fmpy_logging
from gantrytau.machine.machine import default_machine
from gantrytau.fmu.build import build_all, fmi_headers, fmu_path, models, render_fmu

ROOT = Path(__file__).resolve().parent.parent
MODELS = {model.name: model for model in models(default_machine())}
ALL = [(name, fmi) for name in MODELS for fmi in (2, 3)]
STOPS_CLEANLY = {"GantryTauDynamicPlant"}  # doStep may return Discard (design/dynamic-plant.md)


def ranged(model_name):
    """The variables with a range: every Real and Integer parameter and input."""
    return [v for v in MODELS[model_name].variables if v.min is not None]


def variable(model_name, name):
    return next(v for v in MODELS[model_name].variables if v.name == name)


def acceptable(v, value) -> bool:
    return math.isfinite(value) and v.min <= value <= v.max


@pytest.fixture(scope="session")
def hostile_fmus(tmp_path_factory):
    """The four FMUs, built once, and each unzipped once: (model, fmi) -> (fmu file, folder)."""
    from fmpy import extract

    folder = tmp_path_factory.mktemp("hostile_fmu")
    build_all(folder)
    return {(model, fmi): (fmu_path(model, fmi, folder),
                           Path(extract(str(fmu_path(model, fmi, folder)), unzipdir=str(folder / f"{model}-{fmi}"))))
            for model, fmi in ALL}



@pytest.fixture(scope="module", autouse=True)
def fmpy_logging():
    yield
    restore_fmpy_logging()

class Instance:
    """One instance of a built FMU through fmpy, its log collected (a new slave per instance:
    freeInstance unloads the library)."""

    def __init__(self, fmus, model, fmi):
        from fmpy.fmi2 import FMU2Slave
        from fmpy.fmi3 import FMU3Slave

        filename, unzipped = fmus[(model, fmi)]
        description = _description(filename)
        self.model, self.fmi, self.messages = model, fmi, []
        self.variables = {v.name: v for v in description.modelVariables}
        token = description.guid if fmi == 2 else description.instantiationToken
        cls = FMU2Slave if fmi == 2 else FMU3Slave
        self.slave = cls(guid=token, unzipDirectory=str(unzipped), modelIdentifier=model, instanceName="hostile")
        self.time = 0.0
        if fmi == 2:
            from fmpy import calloc, free
            from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                                   fmi2CallbackLoggerTYPE)

            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, message:
                                                            self.messages.append((status, message.decode())))
            self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            proxy_fmi2_logger(self._callbacks)  # formats FMI 2's printf-style message; kept alive
            self.slave.instantiate(callbacks=self._callbacks)
        else:
            self.slave.instantiate(logMessage=lambda env, status, category, message:
                                   self.messages.append((status, message.decode())))

    def enter(self, stop_time=None):
        if self.fmi == 2:
            self.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
            self.slave.enterInitializationMode()
        else:
            self.slave.enterInitializationMode(startTime=0.0, stopTime=stop_time)

    def attempt(self, function, *args) -> bool:
        """True if the call returned OK or Warning; False (the message logged) if it failed."""
        from fmpy.fmi1 import FMICallException

        before = len(self.messages)
        try:
            function(*args)
            return True
        except FMICallException as error:
            # Discard (2) only from the model that stops cleanly where the motion leaves the
            # reachable set (the dynamic plant), the state of the last good step kept
            self.discarded = error.status == 2
            assert error.status >= 3 or (self.discarded and self.model in STOPS_CLEANLY), error
            assert len(self.messages) > before, f"{error} without a log message"
            return False

    def set(self, name, value) -> bool:
        function = getattr(self.slave, f"set{self.variables[name].type}")  # Real, Int32, ...: fmpy's names
        return self.attempt(function, [self.variables[name].valueReference], [value])

    def step(self, step) -> bool:
        ok = self.attempt(self.slave.doStep, self.time, step)
        if ok:
            self.time += step
        return ok

    def reals(self) -> dict[str, float]:
        """Every Real (Float64) variable: parameters, inputs, outputs and time."""
        names = [n for n, v in self.variables.items() if v.type in ("Real", "Float64")]
        get = self.slave.getReal if self.fmi == 2 else self.slave.getFloat64
        return dict(zip(names, get([self.variables[n].valueReference for n in names])))

    def last_error(self) -> str:
        return next((message for status, message in reversed(self.messages) if status >= 3), "")

    def free(self):
        self.slave.freeInstance()


_DESCRIPTIONS = {}


def _description(filename):
    from fmpy import read_model_description

    if filename not in _DESCRIPTIONS:
        _DESCRIPTIONS[filename] = read_model_description(str(filename))
    return _DESCRIPTIONS[filename]


def _finite(reals: dict[str, float]) -> bool:
    return all(math.isfinite(x) for x in reals.values())


# ---------------------------------------------------------------- the ranges


@pytest.mark.parametrize("model,fmi", ALL)
def test_model_descriptions_give_every_parameter_and_input_its_range(hostile_fmus, model, fmi):
    description = _description(hostile_fmus[(model, fmi)][0])
    declared = {v.name: v for v in description.modelVariables}
    table = MODELS[model].variables
    assert {v.name for v in table if v.min is not None} == {
        v.name for v in table if v.type in ("Real", "Integer") and v.causality in ("parameter", "input")}
    for v in table:
        if v.min is None:
            assert declared[v.name].min is None and declared[v.name].max is None, v.name
        else:
            assert (float(declared[v.name].min), float(declared[v.name].max)) == (v.min, v.max), v.name
            assert v.min <= v.start <= v.max, v.name


def test_a_start_value_outside_its_range_is_refused_at_build_time():
    from dataclasses import replace

    from gantrytau.fmu.build import _variable_context

    model = MODELS["GantryTauController"]
    kv = variable("GantryTauController", "Kv")
    broken = replace(model, variables=tuple(replace(kv, start=2e4) if v is kv else v for v in model.variables))
    with pytest.raises(ValueError, match=r"Kv: the start value 20000.0 is outside the range \[0.0, 10000.0\]"):
        _variable_context(broken)
    unbounded = replace(model, variables=tuple(replace(kv, min=None, max=None) if v is kv else v
                                               for v in model.variables))
    with pytest.raises(ValueError, match="Kv: a parameter needs a range"):
        _variable_context(unbounded)


# ---------------------------------------------------------------- the reproduced defects


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("name,value,message", [
    ("q_meas[1]", 1e308, "q_meas[1] = 1e+308 is outside its range [-10, 10] m"),
    ("Kv", 1e308, "Kv = 1e+308 is outside its range [0, 10000] 1/s"),
    ("T_v", 1e308, "T_v = 1e+308 is outside its range [0, 10] s"),
    ("Kv", -1e-300, "Kv = -1e-300 is outside its range [0, 10000] 1/s"),
    ("q_meas[4]", -0.5, "q_meas[4] = -0.5 is outside its range [0, 10] m"),
    ("feedforward", 3, "feedforward = 3 is outside its range [0, 2]"),
    ("T_v", 10.000000000000002, "T_v = 10.000000000000002 is outside its range [0, 10] s"),
])
def test_controller_refuses_an_out_of_range_value_and_its_outputs_stay_finite(hostile_fmus, fmi, name, value,
                                                                              message):
    """Defect 14: q_meas[1] = 1e308 or Kv = 1e308 gave w_cmd[1] = -inf, T_v = 1e308 with
    feedforward = 2 gave inf, with status OK."""
    instance = Instance(hostile_fmus, "GantryTauController", fmi)
    instance.enter()
    assert instance.set("feedforward", 2)
    assert not instance.set(name, value)
    assert message in instance.last_error()
    assert instance.attempt(instance.slave.exitInitializationMode)
    for _ in range(3):
        if variable("GantryTauController", name).causality == "input":
            assert not instance.set(name, value)
        assert instance.step(0.001)
        assert _finite(instance.reals())
    start = variable("GantryTauController", name).start
    if name != "feedforward":
        assert instance.reals()[name] == start  # the refused set changed nothing
    instance.free()


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_extremes_of_every_range_give_finite_outputs(hostile_fmus, fmi):
    instance = Instance(hostile_fmus, "GantryTauController", fmi)
    instance.enter()
    for name, value in [("Kv", 1e4), ("T_v", 10.0), ("feedforward", 2)] + [
            (f"belt_ratio[{i}]", 1e3) for i in range(1, 6)] + [(f"lead[{i}]", 1e-4) for i in range(1, 6)]:
        assert instance.set(name, value), instance.last_error()
    for i in range(1, 6):
        assert instance.set(f"q_meas[{i}]", variable("GantryTauController", f"q_meas[{i}]").min)
    assert instance.attempt(instance.slave.exitInitializationMode)
    for step in (1e-3, 1e-4, 0.05):
        assert instance.step(step)
        reals = instance.reals()
        assert _finite(reals)
    assert abs(reals["w_cmd[1]"]) > 1e9  # huge, as asked for, but finite
    instance.free()


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_step_whose_outputs_would_not_be_finite_fails_and_the_outputs_keep_their_values(hostile_fmus, fmi):
    """The plant, every parameter in range, and a step so long that the positions overflow."""
    instance = Instance(hostile_fmus, "GantryTauPlant", fmi)
    instance.enter()  # no stop time
    for i in range(1, 6):
        assert instance.set(f"w_cmd[{i}]", 1e6)
    assert instance.attempt(instance.slave.exitInitializationMode)
    before = instance.reals()
    assert not instance.step(1.7e308)
    error = instance.last_error()
    assert "the model computed q[1] = inf, not a finite number; the outputs keep their previous values" in error
    after = instance.reals()
    assert _finite(after) and after == before
    instance.free()


@pytest.mark.parametrize("fmi", [2, 3])
def test_a_refused_set_of_several_values_changes_none(hostile_fmus, fmi):
    instance = Instance(hostile_fmus, "GantryTauPlant", fmi)
    instance.enter()
    assert instance.attempt(instance.slave.exitInitializationMode)
    vr = [instance.variables[f"w_cmd[{i}]"].valueReference for i in range(1, 4)]
    set_real = instance.slave.setReal if fmi == 2 else instance.slave.setFloat64
    assert not instance.attempt(set_real, vr, [1.0, 2.0, math.inf])
    assert "w_cmd[3]: inf is not a finite number" in instance.last_error()
    assert not instance.attempt(set_real, vr, [1.0, -2e6, 3.0])
    assert "w_cmd[2] = -2e+06 is outside its range [-1e+06, 1e+06] rad/s" in instance.last_error()
    assert [instance.reals()[f"w_cmd[{i}]"] for i in range(1, 4)] == [0.0, 0.0, 0.0]
    instance.free()


# Defect 15, in a child process: a crash there fails the test, not the session.
_NULL_ARRAYS = """
import json, sys
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3ValueReference, fmi3Int32, fmi3Boolean, fmi3Float64, fmi3String

filename, unzipped, calls = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
description = read_model_description(filename)
vr = {v.name: v.valueReference for v in description.modelVariables}
ctype = {"Int32": fmi3Int32, "Boolean": fmi3Boolean, "Float64": fmi3Float64, "String": fmi3String}
results = []
for function, name, n_refs, n_values, null_refs, null_values in calls:
    messages = []
    slave = FMU3Slave(guid=description.instantiationToken, unzipDirectory=unzipped,
                      modelIdentifier=description.coSimulation.modelIdentifier, instanceName="null")
    slave.instantiate(logMessage=lambda env, status, category, message: messages.append(message.decode()))
    slave.enterInitializationMode(startTime=0.0)
    refs = None if null_refs else (fmi3ValueReference * n_refs)(*([vr[name]] * n_refs))
    values = None if null_values else (ctype[function[7:]] * n_values)()
    try:
        getattr(slave, function)(slave.component, refs, n_refs, values, n_values)
        status = 0
    except FMICallException as error:
        status = error.status
    results.append([status, messages])
    slave.freeInstance()
print(json.dumps(results))
"""


def _fmi3_calls(fmus, model, calls):
    """[(status, log messages)] of each (function, variable, nValueReferences, nValues, refs NULL,
    values NULL), each on a new instance in initialization mode, in a child process."""
    filename, unzipped = fmus[(model, 3)]
    result = subprocess.run([sys.executable, "-c", _NULL_ARRAYS, str(filename), str(unzipped), json.dumps(calls)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, f"the child process died ({result.returncode}):\n{result.stdout}{result.stderr}"
    return json.loads(result.stdout.splitlines()[-1])


NULL_ARRAY_CALLS = [
    ("fmi3GetInt32", "feedforward"), ("fmi3SetInt32", "feedforward"), ("fmi3GetBoolean", "done"),
    ("fmi3SetBoolean", "done"), ("fmi3GetFloat64", "Kv"), ("fmi3SetFloat64", "Kv"), ("fmi3GetString", "path"),
    ("fmi3SetString", "path"),
]


def test_fmi3_null_arrays_are_errors_with_a_message(hostile_fmus):
    """Defect 15: fmi3GetInt32, SetInt32, GetBoolean and SetBoolean with values = NULL and n = 1
    crashed (SIGSEGV); so must none, and valueReferences = NULL neither."""
    calls = [[f, name, 1, 1, False, True] for f, name in NULL_ARRAY_CALLS]
    calls += [[f, name, 1, 1, True, False] for f, name in NULL_ARRAY_CALLS]
    for (function, name, _, _, null_refs, _), (status, messages) in zip(
            calls, _fmi3_calls(hostile_fmus, "GantryTauController", calls)):
        assert status == 3, (function, null_refs)
        array = "valueReferences" if null_refs else "values"
        assert f"{function}: null array ({array}) for 1 value references and 1 values" in messages, messages


def test_fmi3_counts_that_do_not_match_are_errors_with_a_message(hostile_fmus):
    """Defect 15: fmi3GetInt32, GetBoolean and GetString with nValues != nValueReferences
    returned Error with no log message."""
    calls = [[f, name, 1, n_values, False, False] for f, name in NULL_ARRAY_CALLS for n_values in (0, 2)]
    for (function, _, _, n_values, _, _), (status, messages) in zip(
            calls, _fmi3_calls(hostile_fmus, "GantryTauController", calls)):
        assert status == 3, function
        assert (f"{function}: {n_values} values for 1 value references (every variable is a scalar: one value each)"
                in messages), messages


def test_fmi2_null_value_arrays_are_errors_with_a_message(hostile_fmus):
    """The same check (one, in the core) serves the FMI 2 calls, which did not crash."""
    instance = Instance(hostile_fmus, "GantryTauController", 2)
    instance.enter()
    refs = (c_uint * 1)(instance.variables["feedforward"].valueReference)
    for function in ("fmi2GetInteger", "fmi2SetInteger", "fmi2GetBoolean", "fmi2SetBoolean", "fmi2GetReal"):
        assert not instance.attempt(getattr(instance.slave, function), instance.slave.component, refs, 1, None)
        assert f"{function}: null array (values)" in instance.last_error()
    instance.free()


# ---------------------------------------------------------------- property tests (Hypothesis)


def _values(v):
    """Any value a caller might send for v: in its range, at and just past its ends, anything."""
    if v.type == "Integer":
        return st.one_of(st.integers(v.min, v.max), st.integers(-2 ** 31, 2 ** 31 - 1),
                         st.sampled_from([v.min - 1, v.max + 1]))
    edges = [v.min, v.max, math.nextafter(v.min, -math.inf), math.nextafter(v.max, math.inf), 0.0, -0.0, 1e308,
             -1e308, 5e-324, math.inf, -math.inf, math.nan]
    return st.one_of(st.floats(v.min, v.max), st.sampled_from(edges), st.floats(allow_nan=True, allow_infinity=True))


@pytest.mark.property
@given(data=st.data())
def test_a_value_is_refused_exactly_when_it_is_outside_its_range(hostile_fmus, data):
    model, fmi = data.draw(st.sampled_from(ALL), label="fmu")
    v = data.draw(st.sampled_from(ranged(model)), label="variable")
    value = data.draw(_values(v), label="value")
    in_step_mode = v.causality == "input" and data.draw(st.booleans(), label="in step mode")
    instance = Instance(hostile_fmus, model, fmi)
    try:
        instance.enter()
        if in_step_mode:
            assert instance.attempt(instance.slave.exitInitializationMode)
        accepted = instance.set(v.name, value)
        assert accepted == acceptable(v, value), (v.name, value, instance.last_error())
        if not accepted:
            error = instance.last_error()
            assert ((f"{v.name} = " in error and "is outside its range" in error)
                    or (f"{v.name}: " in error and "is not a finite number" in error)), error
        if in_step_mode:
            assert instance.reals()[v.name] == (value if accepted else v.start)
    finally:
        instance.free()


@pytest.mark.property
@given(data=st.data())
def test_after_initialization_and_a_few_steps_every_output_is_finite(hostile_fmus, data):
    """Either a set is refused (exactly when out of range), or after initialization and a few
    steps every output is finite."""
    model, fmi = data.draw(st.sampled_from(ALL), label="fmu")
    chosen = data.draw(st.lists(st.sampled_from(ranged(model)), max_size=8, unique_by=lambda v: v.name),
                       label="variables")
    inputs = [v for v in ranged(model) if v.causality == "input"]
    instance = Instance(hostile_fmus, model, fmi)
    try:
        instance.enter()
        moved_start = False
        for v in chosen:
            value = data.draw(_values(v), label=v.name)
            assert instance.set(v.name, value) == acceptable(v, value), (v.name, value)
            moved_start |= v.name.startswith("q_start") and acceptable(v, value) and value != v.start
        if not instance.attempt(instance.slave.exitInitializationMode):
            # only a plant started where forward kinematics finds no pose
            assert moved_start and "q_start has no forward kinematics solution" in instance.last_error()
            return
        assert _finite(instance.reals())
        for _ in range(data.draw(st.integers(1, 5), label="steps")):
            for v in data.draw(st.lists(st.sampled_from(inputs), max_size=3), label="inputs changed"):
                value = data.draw(_values(v), label=v.name)
                assert instance.set(v.name, value) == acceptable(v, value), (v.name, value)
            made = instance.step(data.draw(st.sampled_from([1e-3, 1e-4, 1e-2, 0.1]), label="step"))
            if not made and getattr(instance, "discarded", False):   # stopped cleanly: outputs still finite
                assert _finite(instance.reals())
                return
            assert made, instance.last_error()
            reals = instance.reals()
            assert _finite(reals), {name: x for name, x in reals.items() if not math.isfinite(x)}
    finally:
        instance.free()


# ---------------------------------------------------------------- the C fuzz harness

FUZZ_SEQUENCES = int(os.environ.get("FMU_FUZZ_SEQUENCES", "1000"))
FUZZ_SEED = int(os.environ.get("FMU_FUZZ_SEED", "1"))
# a short run compiles fast (-O0), a long one runs fast
SANITIZE = ("-std=c99", "-g", "-O1" if FUZZ_SEQUENCES > 20000 else "-O0", "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-Wall", "-Wextra", "-Werror")
SHARED_SOURCES = ("gantrytau.c", "gantrytau_path.c")  # the kinematics: the same in every FMU, compiled once


def _compile(arguments):
    result = subprocess.run([os.environ.get("CC", "gcc"), *SANITIZE, *arguments], capture_output=True, text=True)
    assert result.returncode == 0, " ".join(arguments) + "\n" + result.stderr
    return result


def _build_fuzzers(work: Path) -> dict:
    """(model, fmi) -> (harness binary, resource folder): each FMU's sources as gantrytau/fmu/build.py
    renders them (config.h included), with tests/c/fuzz_fmi.c."""
    rendered = {}
    for model, fmi in ALL:
        folder = work / f"{model}-fmi{fmi}"
        for name, data in render_fmu(MODELS[model], fmi).items():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            (folder / name).write_bytes(data)
        (folder / "resources").mkdir(exist_ok=True)
        rendered[(model, fmi)] = folder
    first = next(iter(rendered.values()))
    for other in rendered.values():
        for name in SHARED_SOURCES:
            assert (other / "sources" / name).read_bytes() == (first / "sources" / name).read_bytes()
    include = ["-I", str(first / "sources"), "-I", str(fmi_headers())]
    objects = [include + ["-c", str(first / "sources" / name), "-o", str(work / f"{name}.o")]
               for name in SHARED_SOURCES]
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        list(pool.map(_compile, objects))
        links = []
        for (model, fmi), folder in rendered.items():
            sources = [str(p) for p in sorted((folder / "sources").glob("*.c")) if p.name not in SHARED_SOURCES]
            links.append([f"-DFUZZ_FMI={fmi}", "-I", str(folder / "sources"), "-I", str(fmi_headers()),
                          str(ROOT / "tests" / "c" / "fuzz_fmi.c"), *sources,
                          *(str(work / f"{name}.o") for name in SHARED_SOURCES), "-lm", "-o", str(folder / "fuzz_fmi")])
        list(pool.map(_compile, links))
    return {key: (folder / "fuzz_fmi", folder / "resources") for key, folder in rendered.items()}


@pytest.mark.skipif(shutil.which(os.environ.get("CC", "gcc")) is None, reason="needs gcc")
def test_fuzz_the_fmi_entry_points_under_the_sanitizers(tmp_path):
    fuzzers = _build_fuzzers(tmp_path)
    environment = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0",
                       UBSAN_OPTIONS="print_stacktrace=1")
    runs = {key: subprocess.Popen([str(binary), str(resources) + "/", str(FUZZ_SEED), str(FUZZ_SEQUENCES)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment)
            for key, (binary, resources) in fuzzers.items()}
    failures = []
    for (model, fmi), process in runs.items():
        stdout, stderr = process.communicate()
        print(stdout.strip())
        if process.returncode != 0 or "no failure" not in stdout:
            binary, resources = fuzzers[(model, fmi)]
            failures.append(f"{model} FMI {fmi}: exit {process.returncode} (binary {binary}, RESOURCES = {resources}/)"
                            f"\n{stdout}\n{stderr[-8000:]}")
    assert not failures, "\n\n".join(failures)
