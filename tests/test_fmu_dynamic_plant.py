"""The dynamic plant FMU (GantryTauDynamicPlant, FMI 2 and 3; issue 29 items 1 to 3): fmpy's
validation, the open loop (tau = tau_ff exactly), issue 29 item 3's consistency with the inverse
dynamics driven through fmpy, against forward.py's simulate, the closed velocity loop's step
response, saturation, stopping cleanly, and the real-time factor in fmpy (measured, printed)."""
from __future__ import annotations

import math
import time

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Terminated
from fmpy.fmi3 import FMU3Slave

from gantrytau.dynamics.forward import ForwardDynamics
from gantrytau.fmu.build import build_all, fmu_path
from gantrytau.fmu.variables import SATURATED, V_BAND
from gantrytau.dynamics.forward import V_BAND as FORWARD_V_BAND

from conftest import restore_fmpy_logging

MODEL = "GantryTauDynamicPlant"
HOME = np.array([0.6542, 0.7964, 1.0886, 0.0, 0.0])
STEP_50MM = np.array([0.03, -0.03, 0.026458, 0.05, -0.05])   # 50 mm and 0.05 rad from home
DT = 1e-3
OPEN_LOOP = {**{f"Kp_w[{i}]": 0.0 for i in range(1, 6)}, **{f"Ki_w[{i}]": 0.0 for i in range(1, 6)},
             "T_current": 0.0}


@pytest.fixture(scope="module", autouse=True)
def fmpy_logging():
    yield
    restore_fmpy_logging()


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmu")
    build_all(folder)
    return folder


@pytest.fixture(scope="module")
def plant():
    return ForwardDynamics()


def _names(base, n):
    return [f"{base}[{i}]" for i in range(1, n + 1)]


class Slave:
    """One instance of the dynamic plant through fmpy's FMU2Slave / FMU3Slave."""

    def __init__(self, folder, fmi, tmp_path, tag, start=None, messages=None):
        path = fmu_path(MODEL, fmi, folder)
        description = read_model_description(str(path))
        unzipped = extract(str(path), unzipdir=str(tmp_path / f"{tag}-{fmi}"))
        cls = FMU2Slave if fmi == 2 else FMU3Slave
        token = description.guid if fmi == 2 else description.instantiationToken
        self.fmi, self.vr = fmi, {v.name: v.valueReference for v in description.modelVariables}
        self.slave = s = cls(guid=token, unzipDirectory=unzipped, modelIdentifier=MODEL, instanceName=tag)
        s.instantiate()
        if fmi == 2:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
        else:
            s.enterInitializationMode(startTime=0.0)
        if start:
            self.set(list(start), list(start.values()))
        s.exitInitializationMode()
        self.time = 0.0

    def set(self, names, values):
        refs = [self.vr[n] for n in names]
        (self.slave.setReal if self.fmi == 2 else self.slave.setFloat64)(refs, [float(v) for v in values])

    def get(self, names):
        refs = [self.vr[n] for n in names]
        return np.array((self.slave.getReal if self.fmi == 2 else self.slave.getFloat64)(refs))

    def status(self):
        return (self.slave.getInteger if self.fmi == 2 else self.slave.getInt32)([self.vr["status"]])[0]

    def saturated(self):
        return list(self.slave.getBoolean([self.vr[n] for n in _names("saturated", 5)]))

    def step(self, dt=DT):
        """doStep; (True, terminate) when it was made, (False, terminate) when discarded."""
        try:
            result = self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=dt)
        except FMICallException as error:
            if error.status != 2:
                raise
            return False, self.terminated()
        self.time += dt
        return True, (bool(result[1]) if self.fmi == 3 else False)

    def terminated(self):
        if self.fmi == 2:
            return bool(self.slave.getBooleanStatus(fmi2Terminated))
        return None  # FMI 3 says it in doStep's terminateSimulation (read in _discard_fmi3)

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()


@pytest.mark.parametrize("fmi", [2, 3])
def test_fmpy_validate(fmus, fmi):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu_path(MODEL, fmi, fmus))) == []


def test_the_contract_variables(fmus):
    """Issue 29 item 2's names, causalities and units, and the friction law in the description."""
    description = read_model_description(str(fmu_path(MODEL, 2, fmus)))
    by_name = {v.name: v for v in description.modelVariables}
    for base, causality, unit in (("w_cmd", "input", "rad/s"), ("tau_ff", "input", "N.m"),
                                  ("Kp_w", "parameter", "N.m.s/rad"), ("Ki_w", "parameter", "N.m/rad"),
                                  ("q_start", "parameter", "m"), ("q", "output", "m"), ("q_dot", "output", "m/s"),
                                  ("tau", "output", "N.m")):
        for name in _names(base, 5):
            assert by_name[name].causality == causality and by_name[name].unit == unit, name
    assert by_name["T_current"].causality == "parameter" and by_name["T_current"].unit == "s"
    assert all(by_name[n].causality == "output" for n in _names("tcp", 6))
    assert by_name["status"].causality == "output" and by_name["status"].type == "Integer"
    assert f"tanh(q_dot / {V_BAND} m/s)" in description.description and V_BAND == FORWARD_V_BAND
    assert str(SATURATED) in by_name["status"].description


@pytest.mark.parametrize("fmi", [2, 3])
def test_open_loop_torque_is_tau_ff(fmus, tmp_path, fmi):
    """Kp_w = Ki_w = 0, T_current = 0: the motor torque is tau_ff exactly, at every step, whatever
    w_cmd says."""
    rng = np.random.default_rng(fmi)
    s = Slave(fmus, fmi, tmp_path, "open", OPEN_LOOP)
    for _ in range(20):
        tau_ff = rng.uniform(-0.5, 0.5, 5)
        s.set(_names("tau_ff", 5) + _names("w_cmd", 5), list(tau_ff) + list(rng.uniform(-50, 50, 5)))
        assert s.step()[0]
        assert np.array_equal(s.get(_names("tau", 5)), tau_ff)
        assert s.status() == 0 and not any(s.saturated())
    assert np.max(np.abs(s.get(_names("q_dot", 5)))) > 1e-4      # it moved
    s.close()


def _quintic(step, duration):
    def plan(t):
        s = min(max(t / duration, 0.0), 1.0)
        p = 10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5
        v = (30 * s ** 2 - 60 * s ** 3 + 30 * s ** 4) / duration
        a = (60 * s - 180 * s ** 2 + 120 * s ** 3) / duration ** 2
        return HOME + p * step, v * step, a * step
    return plan


def _rest_to_rest_torques(plant, plan, duration, dt):
    """The inverse dynamics' torques of the plan at each step's mid-time, with the plant's own
    drive law (ForwardDynamics.motor_torque: tanh friction, as tests/test_forward_dynamics.py)."""
    inverse = plant.inverse
    beta, torques = inverse.solve(HOME, np.zeros(5), np.zeros(5)).beta, []
    for k in range(int(round(duration / dt))):
        x, x_dot, x_ddot = plan((k + 0.5) * dt)
        result = inverse.solve(x, x_dot, x_ddot, near_beta=beta)
        assert result.status == "ok"
        beta = result.beta
        torques.append(plant.motor_torque(result.force, result.q_dot, result.q_ddot))
    return np.array(torques)


@pytest.mark.parametrize("fmi", [2, 3])
def test_follows_the_inverse_dynamics_open_loop(fmus, tmp_path, plant, fmi):
    """Issue 29 item 3 through fmpy: from rest at home, driven open loop with the inverse dynamics'
    torques of 50 mm and 0.05 rad in 0.5 s (quintic), held at mid-step, 1 ms: the TCP follows to
    1e-6 m (measured about 4e-7, the hold's error), and the FMU equals forward.py's simulate with
    the same torques to the integrator's error."""
    duration = 0.5
    plan = _quintic(STEP_50MM, duration)
    torques = _rest_to_rest_torques(plant, plan, duration, DT)
    start = plant.inverse.solve(HOME, np.zeros(5), np.zeros(5))
    s = Slave(fmus, fmi, tmp_path, "consistency",
              {**OPEN_LOOP, **dict(zip(_names("q_start", 5), start.q))})
    tcp, q = [s.get(_names("tcp", 6))], [s.get(_names("q", 5))]
    for tau in torques:
        s.set(_names("tau_ff", 5), tau)
        assert s.step()[0]
        assert s.status() == 0
        tcp.append(s.get(_names("tcp", 6)))
        q.append(s.get(_names("q", 5)))
    s.close()
    tcp, q = np.array(tcp), np.array(q)
    planned = np.array([plan(k * DT)[0] for k in range(len(tcp))])
    error = float(np.max(np.linalg.norm(tcp[:, :3] - planned[:, :3], axis=1)))
    angles = float(np.max(np.abs(tcp[:, [3, 5]] - planned[:, 3:])))
    # forward.py with the same held torques, and as many substeps as the FMU takes or more
    runs = {n: plant.simulate(start.q, np.zeros(5), lambda t, qq, qd: torques[int(round(t / DT))], duration, DT, n)
            for n in (1, 4)}
    against = {n: float(np.max(np.abs(r.q - q))) for n, r in runs.items()}
    print(f"\nFMI {fmi}: TCP error {error:.2e} m, angles {angles:.2e} rad over 0.5 s at 1 ms; "
          f"against forward.py's simulate: {against[1]:.1e} m (1 substep), {against[4]:.1e} m (4 substeps)")
    assert error < 1e-6, error
    assert angles < 1e-5, angles
    assert min(against.values()) < 1e-9, against


@pytest.mark.parametrize("fmi", [2, 3])
def test_closed_loop_step_response(fmus, tmp_path, plant, fmi):
    """The velocity loops with their default gains (tuned on the reflected inertia at home to the
    drive train's T_v): a step of 50 rad/s (80 mm/s) in cart 1's speed command, the others held
    at 0. The motor speed settles on the command (the integral takes the friction and gravity),
    the other axes stay still; with T_current = 0.2 ms as well."""
    for t_current in (0.0, 2e-4):
        s = Slave(fmus, fmi, tmp_path, f"step{t_current}", {"T_current": t_current})
        s.set(_names("w_cmd", 5), [50.0, 0, 0, 0, 0])
        speeds = []
        for _ in range(150):
            assert s.step()[0]
            speeds.append(plant.n * s.get(_names("q_dot", 5)))
        speeds = np.array(speeds)
        rise = int(np.argmax(speeds[:, 0] > 45.0))
        print(f"\nFMI {fmi}, T_current {t_current}: w1 at 90 % after {rise} ms, at 150 ms {speeds[-1, 0]:.3f} rad/s, "
              f"largest other {np.max(np.abs(speeds[:, 1:])):.3f} rad/s, overshoot {np.max(speeds[:, 0]) - 50:.2f}")
        assert 0 < rise < 30
        assert abs(speeds[-1, 0] - 50.0) < 0.5
        assert np.max(np.abs(speeds[-20:, 1:])) < 0.5
        assert s.status() == 0
        s.close()


@pytest.mark.parametrize("fmi", [2, 3])
def test_saturation(fmus, tmp_path, plant, fmi):
    """A torque past peak_torque is applied as peak_torque, with the saturated flags and status;
    with the loop closed, the integrator does not wind up while saturated."""
    peak = plant.peak_torque
    s = Slave(fmus, fmi, tmp_path, "saturation", OPEN_LOOP)
    s.set(_names("tau_ff", 5), [10.0, 0, 0, 0, -5.0])
    assert s.step()[0]
    tau = s.get(_names("tau", 5))
    assert tau[0] == peak[0] and tau[4] == -peak[4] and np.all(tau[1:4] == 0.0)
    assert s.saturated() == [True, False, False, False, True] and s.status() == SATURATED
    s.set(_names("tau_ff", 5), np.zeros(5))
    assert s.step()[0] and s.status() == 0 and not any(s.saturated())
    s.close()
    # closed loop: a speed command the drive cannot reach in 20 ms saturates it; then back to 0:
    # without windup the torque leaves the saturation at once
    s = Slave(fmus, fmi, tmp_path, "windup")
    s.set(_names("w_cmd", 5), [2000.0, 0, 0, 0, 0])
    for _ in range(20):
        assert s.step()[0]
    assert s.saturated()[0] and s.status() == SATURATED
    s.set(_names("w_cmd", 5), np.zeros(5))
    assert s.step()[0]
    assert s.get(_names("tau", 5))[0] < 0.0     # braking: the integral did not keep it at +peak
    s.close()


@pytest.mark.parametrize("fmi", [2, 3])
def test_stops_cleanly(fmus, tmp_path, fmi):
    """Torques that drive the machine out of its reachable set: doStep discards the step that
    fails, the outputs keep the last good state, status says why, the FMU asks to terminate
    (FMI 2: fmi2Terminated, FMI 3: terminateSimulation), and later steps are refused alike."""
    s = Slave(fmus, fmi, tmp_path, "stop", OPEN_LOOP)
    s.set(_names("tau_ff", 5), [0.0, 0.0, 0.0, 0.0, 1.9])
    last = None
    for _ in range(2000):
        before = s.get(_names("q", 5))
        made, terminate = s.step()
        if not made:
            last = before
            break
    assert last is not None, "the machine never left its reachable set"
    assert s.status() in (3, 5)
    assert np.array_equal(s.get(_names("q", 5)), last)
    assert np.all(np.isfinite(s.get(_names("tcp", 6))))
    if fmi == 2:
        assert terminate
    else:
        try:
            result = s.slave.doStep(currentCommunicationPoint=s.time, communicationStepSize=DT)
            raise AssertionError(f"a step after the stop was made: {result}")
        except FMICallException as error:
            assert error.status == 2
    assert not s.step()[0]
    s.close()


def test_fmi3_terminate_simulation(fmus, tmp_path):
    """FMI 3's doStep sets terminateSimulation on the discarded step (read through the raw call)."""
    import ctypes
    from fmpy.fmi3 import fmi3Boolean, fmi3Float64

    s = Slave(fmus, 3, tmp_path, "terminate3", OPEN_LOOP)
    s.set(_names("tau_ff", 5), [0.0, 0.0, 0.0, 0.0, 1.9])
    raw = s.slave.dll.fmi3DoStep
    raw.argtypes = [ctypes.c_void_p, fmi3Float64, fmi3Float64, fmi3Boolean, ctypes.POINTER(fmi3Boolean),
                    ctypes.POINTER(fmi3Boolean), ctypes.POINTER(fmi3Boolean), ctypes.POINTER(fmi3Float64)]
    raw.restype = ctypes.c_int
    event, terminate, early, last = fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()
    for k in range(2000):
        status = raw(s.slave.component, k * DT, DT, True, ctypes.byref(event), ctypes.byref(terminate),
                     ctypes.byref(early), ctypes.byref(last))
        if status != 0:
            break
    assert status == 2 and terminate.value and math.isclose(last.value, k * DT, abs_tol=1e-12)


def test_q_start_without_fk_fails_initialization(fmus, tmp_path):
    with pytest.raises(FMICallException):
        Slave(fmus, 2, tmp_path, "nofk", {"q_start[1]": 5.0, "q_start[4]": 0.1})


@pytest.mark.parametrize("fmi", [2, 3])
def test_real_time_factor(fmus, plant, fmi):
    """Measured, not asserted: simulated over wall time in fmpy's simulate_fmu at 1 ms, open loop
    (holding the machine at home against gravity) and with the velocity loops closed (default
    gains, cart 1 at 20 rad/s, T_current 0 and 0.2 ms)."""
    path = str(fmu_path(MODEL, fmi, fmus))
    rest = plant.inverse.solve(HOME, np.zeros(5), np.zeros(5))
    hold = dict(zip(_names("tau_ff", 5), plant.motor_torque(rest.force, np.zeros(5), np.zeros(5))))
    figures = []
    for label, start in (("open loop", OPEN_LOOP), ("velocity loop", {}), ("velocity loop, T_current 0.2 ms",
                                                                          {"T_current": 2e-4})):
        start = {**start, "w_cmd[1]": 20.0} if label != "open loop" else {**start, **hold}
        begin = time.perf_counter()
        simulate_fmu(path, start_time=0.0, stop_time=2.0, step_size=DT, output_interval=DT, start_values=start,
                     output=_names("q", 5) + ["status"])
        figures.append(f"{label} {2.0 / (time.perf_counter() - begin):.1f}x")
    print(f"\nFMI {fmi} real-time factor in fmpy at 1 ms (2 s simulated): " + ", ".join(figures))
