"""FMU state (issue 13 part 5): get, set, free and serialize in both FMI versions, for both FMUs.
Run the coupled pair to t, save, run on, restore, run on again: the same outputs to the bit; a
serialized state restored in fresh instances: the same again."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from gantrytau.fmu.build import build_all, fmu_path

from conftest import proxy_fmi2_logger, restore_fmpy_logging

STEP, SAVE_AT, RUN_ON = 0.001, 500, 700  # steps: save after 0.5 s, compare 0.7 s further


@pytest.fixture(scope="module", autouse=True)
def fmpy_logging():
    yield
    restore_fmpy_logging()


def _instantiate(slave, fmi, messages):
    """Instantiate with a logger of our own that collects (status, message)."""
    if fmi == 2:
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, message:
                                                  messages.append((status, message.decode())))
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        proxy_fmi2_logger(callbacks)
        slave.instantiate(callbacks=callbacks)
    else:
        slave.instantiate(logMessage=lambda env, status, category, message: messages.append((status, message.decode())))


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder)
    return folder


class Pair:
    """The controller and plant, coupled as gantrytau/fmu/master.py couples them (Jacobi, fixed step)."""

    def __init__(self, folder, fmi, tmp_path, tag, initialize=True):
        self.fmi, self.slaves, self.vr, self.messages = fmi, {}, {}, []
        for name in ("GantryTauController", "GantryTauPlant"):
            path = fmu_path(name, fmi, folder)
            description = read_model_description(str(path))
            unzipped = extract(str(path), unzipdir=str(tmp_path / f"{tag}-{name}"))
            cls = FMU2Slave if fmi == 2 else FMU3Slave
            token = description.guid if fmi == 2 else description.instantiationToken
            slave = cls(guid=token, unzipDirectory=unzipped, modelIdentifier=name, instanceName=f"{tag}-{name}")
            _instantiate(slave, fmi, self.messages)
            if initialize:
                if fmi == 2:
                    slave.setupExperiment(startTime=0.0, stopTime=10.0)
                    slave.enterInitializationMode()
                else:
                    slave.enterInitializationMode(startTime=0.0, stopTime=10.0)
            self.slaves[name] = slave
            self.vr[name] = {v.name: v.valueReference for v in description.modelVariables}
        if initialize:
            for slave in self.slaves.values():
                slave.exitInitializationMode()
        self.c, self.p = self.slaves["GantryTauController"], self.slaves["GantryTauPlant"]
        self.get = (lambda s, refs: s.getReal(refs)) if fmi == 2 else (lambda s, refs: s.getFloat64(refs))
        self.set = (lambda s, refs, v: s.setReal(refs, v)) if fmi == 2 else (lambda s, refs, v: s.setFloat64(refs, v))
        names = lambda base, n: [f"{base}[{i}]" for i in range(1, n + 1)]  # noqa: E731
        self.w_cmd_out = [self.vr["GantryTauController"][n] for n in names("w_cmd", 5)]
        self.q_meas = [self.vr["GantryTauController"][n] for n in names("q_meas", 5)]
        self.w_cmd_in = [self.vr["GantryTauPlant"][n] for n in names("w_cmd", 5)]
        self.q_out = [self.vr["GantryTauPlant"][n] for n in names("q", 5)]
        self.tcp = [self.vr["GantryTauPlant"][n] for n in names("tcp", 6)]

    def run(self, start_step, steps):
        rows = []
        for k in range(start_step, start_step + steps):
            command, measured = self.get(self.c, self.w_cmd_out), self.get(self.p, self.q_out)
            rows.append(list(measured) + list(command) + list(self.get(self.p, self.tcp)))
            self.set(self.p, self.w_cmd_in, command)
            self.set(self.c, self.q_meas, measured)
            self.c.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
            self.p.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
        return np.array(rows)

    def states(self):
        return {name: s.getFMUstate() if self.fmi == 2 else s.getFMUState() for name, s in self.slaves.items()}

    def restore(self, states):
        for name, s in self.slaves.items():
            (s.setFMUstate if self.fmi == 2 else s.setFMUState)(states[name])

    def serialize(self, states):
        return {name: bytes((s.serializeFMUstate if self.fmi == 2 else s.serializeFMUState)(states[name]))
                for name, s in self.slaves.items()}

    def deserialize(self, blobs):
        return {name: (s.deSerializeFMUstate if self.fmi == 2 else s.deserializeFMUState)(blobs[name])
                for name, s in self.slaves.items()}

    def free(self, states):
        for name, s in self.slaves.items():
            (s.freeFMUstate if self.fmi == 2 else s.freeFMUState)(states[name])

    def close(self):
        for s in self.slaves.values():
            s.terminate()
            s.freeInstance()


@pytest.mark.parametrize("fmi", (2, 3))
def test_save_run_restore_run_is_identical(fmus, fmi, tmp_path):
    pair = Pair(fmus, fmi, tmp_path, "a")
    pair.run(0, SAVE_AT)
    saved = pair.states()
    first = pair.run(SAVE_AT, RUN_ON)
    pair.restore(saved)
    again = pair.run(SAVE_AT, RUN_ON)
    assert np.array_equal(first, again)
    assert np.ptp(first[:, 0]) > 1e-4  # the carts moved over the compared stretch
    blobs = pair.serialize(saved)
    pair.free(saved)
    pair.close()

    fresh = Pair(fmus, fmi, tmp_path, "b", initialize=False)  # instantiated only: the state is all it gets
    states = fresh.deserialize(blobs)
    fresh.restore(states)
    restored = fresh.run(SAVE_AT, RUN_ON)
    assert np.array_equal(first, restored)
    fresh.free(states)
    fresh.close()


@pytest.mark.parametrize("fmi", (2, 3))
def test_bytes_that_are_no_state_of_this_fmu_are_refused(fmus, fmi, tmp_path):
    pair = Pair(fmus, fmi, tmp_path, "c")
    saved = pair.states()
    blobs = pair.serialize(saved)
    other = {"GantryTauController": blobs["GantryTauPlant"], "GantryTauPlant": blobs["GantryTauController"]}
    with pytest.raises(FMICallException):
        pair.deserialize(other)  # the plant's state offered to the controller
    assert any("not a state serialized by this FMU" in message for _, message in pair.messages)
    with pytest.raises(FMICallException):
        pair.deserialize({name: blob[:-1] for name, blob in blobs.items()})
    pair.free(saved)
    pair.close()
