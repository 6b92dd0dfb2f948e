"""The inverse dynamics along a planned path (issue 28 item 5): every sample's torques are the
inverse dynamics of the planned motion, the summary's peaks and RMS, the pre-flight's refusal of a
path that needs more than a motor's peak torque (naming time, move and actuator), and the
command line."""
from __future__ import annotations

import dataclasses
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from gantrytau.dynamics.along_path import CSV_COLUMNS, path_dynamics
from gantrytau.dynamics.inverse import InverseDynamics
from gantrytau.machine.machine import default_machine
from gantrytau.path.check import plan_and_check
from gantrytau.path.planner import make_trajectory
from gantrytau.path.program import load_path_program


@pytest.fixture(scope="module")
def short():
    return path_dynamics("short_path", dt=0.05)


def _weak_motors(peak):
    """The default machine with motors of the given peak torque (N m)."""
    machine = default_machine()
    drive = machine.drive_train
    machine.__dict__["drive_train"] = dataclasses.replace(
        drive, dynamics=dataclasses.replace(drive.dynamics, peak_torque=(peak,) * 5))
    return machine


def test_every_sample_is_the_inverse_dynamics_of_the_planned_motion(short):
    assert short.report.ok and len(short.rows) == short.report.samples
    trajectory = make_trajectory(load_path_program("short_path"), None, tstep=0.05)
    solver = InverseDynamics()
    for row in short.rows[::25]:
        pose, velocity, acceleration = trajectory.evaluate(row[0])
        result = solver.solve(pose, velocity, acceleration)
        assert result.status == "ok"
        assert np.allclose(row[2:7], result.force, rtol=1e-9, atol=1e-9)
        assert np.allclose(row[7:12], result.torque, rtol=1e-9, atol=1e-12)


def test_the_summary(short):
    summary = short.summary()
    for i, (name, row) in enumerate(summary.items()):
        torques = np.array([r[7 + i] for r in short.rows])
        assert row["peak_torque_Nm"] == pytest.approx(np.max(np.abs(torques)))
        assert row["rms_torque_Nm"] == pytest.approx(np.sqrt(np.mean(torques ** 2)))
        assert 0 < row["rms_torque_Nm"] <= row["peak_torque_Nm"] < row["peak_torque_limit_Nm"]
    assert short.csv_text().splitlines()[0] == ",".join(CSV_COLUMNS)


def test_a_path_beyond_a_motors_peak_torque_is_refused():
    planned = plan_and_check("short_path", dt=0.05, machine=_weak_motors(0.02))
    assert not planned.report.ok
    assert "moves[" in planned.report.failure and "t = " in planned.report.failure
    assert "N m of its motor, beyond its peak torque 0.0200 N m" in planned.report.failure
    assert re.match(r"t = \d+\.\d{3} s \(moves\[\d+\]\), pose \(.*\): q[1-5] needs \d+\.\d{4} N m", planned.report.failure)


def test_the_shipped_paths_keep_within_the_motors():
    for name, dt in (("short_path", 0.05), ("long_path", 0.05), ("fast_path", 0.002)):
        report = plan_and_check(name, dt=dt).report
        assert report.ok and len(report.peak_torques) == 5
        assert all(p < limit for p, limit in zip(report.peak_torques, report.torque_limits))
        if name == "fast_path":  # real accelerations: a third of the carts' peak torque, at 0.48 m/s
            assert max(report.peak_torques[:3]) > 0.25 * report.torque_limits[0]
            assert max(report.peak_speeds) > 0.45


def test_dynamics_of_a_path_on_the_command_line(tmp_path):
    run = subprocess.run([sys.executable, "-m", "gantrytau.cli", "dynamics", "short_path", "--dt", "0.05", "--json",
                          "--csv", "d.csv", "--plot", "d.png"], capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["ok"] and set(out["actuators"]) == {"q1", "q2", "q3", "q4", "q5"}
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "d.csv").read_text().splitlines()[0].startswith("t,move,force_q1")
    plan = subprocess.run([sys.executable, "-m", "gantrytau.cli", "plan", "short_path", "--dt", "0.05", "--json"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert len(json.loads(plan.stdout)["peak_torques_Nm"]) == 5
