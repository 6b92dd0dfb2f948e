"""Kinematic calibration end to end (issue 27 items 3 to 6): simulated campaigns on a machine built
with errors, the estimates against the truth, the calibrated machine's predictions on poses it
was not calibrated on, outliers, the pose design, and the `gantrytau calibrate` contract through
to `gantrytau generate` of the calibrated machine."""
from __future__ import annotations

import json
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from gantrytau.calibration import model, nominal, simulate
from gantrytau.calibration.design import design
from gantrytau.calibration.estimate import CalibrationError, calibrate
from gantrytau.calibration.measurements import MeasurementError, measurements_text, read_measurements
from gantrytau.calibration.parameters import MACHINE, NAMES, ErrorModel
from gantrytau.model.geometry import geometry_from_dict, load_geometry

GEOMETRY = load_geometry("default")
NOISE = simulate.TRACKER_NOISE


@pytest.fixture(scope="module")
def error_model():
    return ErrorModel(GEOMETRY)


@pytest.fixture(scope="module")
def inverse():
    return nominal.nominal_inverse(GEOMETRY)


@pytest.fixture(scope="module")
def unseen(inverse):
    """30 poses no campaign measures: nominal readings and poses."""
    poses5, beta, q = nominal.candidate_poses(GEOMETRY, 30, np.random.default_rng(1234), inverse)
    return q, np.column_stack([poses5, beta])


def _prediction_errors(error_model, result, truth: simulate.Campaign, unseen):
    """|T_est FK_est(q) - T_true FK_true(q)| on the unseen poses (noise-free truth)."""
    q, start = unseen
    true = model.forward(error_model, truth.true_theta, q, start)[:, :3] @ truth.tracker_rotation.T + truth.tracker_translation
    frame = result.tracker_frame
    mine = model.forward(error_model, result.theta, q, start)[:, :3] @ frame[:3, :3].T + frame[:3, 3]
    return np.linalg.norm(mine - true, axis=1)


def _gauge_free_errors(error_model, inverse, seed):
    """Random errors of a real build's size on the identifiable parameters only, so that the
    truth is in the calibration's gauge (the fixed ones at nominal) and can be compared value by value."""
    probe = simulate.campaign(error_model, inverse, 50, seed=seed, noise=0.0, errors=np.zeros(len(MACHINE)))
    found = calibrate(GEOMETRY, probe.q, probe.measured).identifiability
    errors = simulate.machine_errors(np.random.default_rng(seed + 1))
    keep = np.zeros(len(MACHINE), dtype=bool)
    keep[list(found.free_machine)] = True
    return np.where(keep, errors, 0.0)


def test_a_campaign_recovers_the_identifiable_parameters_within_three_sigma(error_model, inverse):
    errors = _gauge_free_errors(error_model, inverse, seed=21)
    truth = simulate.campaign(error_model, inverse, 50, seed=21, errors=errors)
    result = calibrate(GEOMETRY, truth.q, truth.measured)
    free = list(result.identifiability.free_machine)
    z = (result.theta[free] - truth.true_theta[free]) / result.sigma[free]
    assert np.all(np.abs(z) < 3.0), {NAMES[i]: round(float(v), 2) for i, v in zip(free, z) if abs(v) >= 3.0}
    # and the estimates are informative: far from the nominal they started at, in sigmas
    assert np.median(np.abs(result.theta[free] - error_model.nominal[free]) / result.sigma[free]) > 3.0
    # the tracker frame comes back too
    assert np.max(np.abs(result.tracker_frame[:3, :3] - truth.tracker_rotation)) < 1e-3
    assert result.noise == pytest.approx(NOISE, rel=0.25)


@pytest.mark.parametrize("seed", [31, 32])
def test_the_calibrated_machine_predicts_unseen_poses_within_twice_the_noise(error_model, inverse, unseen, seed):
    truth = simulate.campaign(error_model, inverse, 50, seed=seed)  # every parameter wrong, the fixed ones too
    result = calibrate(GEOMETRY, truth.q, truth.measured)
    assert result.rms_before > 1e-3            # millimetres before ...
    assert result.rms_after < 2 * np.sqrt(3) * NOISE   # ... the tracker's noise after
    errors = _prediction_errors(error_model, result, truth, unseen)
    assert np.sqrt(np.mean(errors ** 2)) < 2 * NOISE, errors
    nominal_errors = _prediction_errors(error_model, calibrate_nothing(error_model, truth), truth, unseen)
    assert np.sqrt(np.mean(nominal_errors ** 2)) > 100 * NOISE


def calibrate_nothing(error_model, truth):
    """The nominal machine with the best tracker frame: what an uncalibrated user has."""
    class Nominal:
        theta = error_model.nominal
        tracker_frame = np.eye(4)
    from gantrytau.calibration import tracker
    poses = model.forward(error_model, error_model.nominal, truth.q, truth.true_poses)
    rotation, translation = tracker.rigid_fit(poses[:, :3], truth.measured)
    Nominal.tracker_frame = tracker.homogeneous(rotation, translation)
    return Nominal


def test_an_outlier_is_reported_and_does_not_pull_the_fit(error_model, inverse, unseen):
    truth = simulate.campaign(error_model, inverse, 50, seed=41)
    measured = truth.measured.copy()
    measured[17] += [0.0, 0.003, 0.0]  # a 3 mm blunder: the reflector knocked
    result = calibrate(GEOMETRY, truth.q, measured)
    assert result.outliers == (17,)
    errors = _prediction_errors(error_model, result, truth, unseen)
    assert np.sqrt(np.mean(errors ** 2)) < 2 * NOISE


def test_too_few_measurements_are_refused(error_model, inverse):
    truth = simulate.campaign(error_model, inverse, 12, seed=5)
    with pytest.raises(CalibrationError, match=r"12 measurements give 36 equations for 36 identifiable parameters; the model has 45 .*at least 16 poses"):
        calibrate(GEOMETRY, truth.q, truth.measured)


def test_the_design_beats_random_poses():
    result = design(GEOMETRY, 25, seed=3, candidates=150)
    assert len(result.q) == 25 and result.identifiable == 45
    assert result.observability > 1.2 * result.random_observability
    ok = [nominal.nominal_inverse(GEOMETRY)(pose)[0] for pose in result.poses5]
    assert all(ok)


# --- the command line -------------------------------------------------------------------------

def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "gantrytau.cli", *args], cwd=cwd, capture_output=True, text=True)


@pytest.mark.parametrize("text, message", [
    ("q1,q2,q3,q4,q5,x,y\n", "line 1: expected the header q1,q2,q3,q4,q5,x,y,z"),
    ("q1,q2,q3,q4,q5,x,y,z\n0,0,0,1,1,0,0,0\n0,0,0,1,1,0,0\n", "line 3: expected 8 values"),
    ("q1,q2,q3,q4,q5,x,y,z\n0,0,0,1,1,0,0,zero\n", "line 2: z is not a number: 'zero'"),
    ("q1,q2,q3,q4,q5,x,y,z\n\n0,nan,0,1,1,0,0,0\n", "line 3: q2 = nan is not a finite value"),
    ("", "empty"),
])
def test_a_bad_measurements_file_names_its_line(tmp_path, text, message):
    path = tmp_path / "m.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(MeasurementError, match=message):
        read_measurements(path)
    run = _run("calibrate", str(path), "--out", "c.toml", cwd=tmp_path)
    assert run.returncode == 2 and message.split(": ")[-1] in run.stderr
    assert not (tmp_path / "c.toml").exists()


@pytest.fixture(scope="module")
def cli_campaign(tmp_path_factory, error_model, inverse):
    folder = tmp_path_factory.mktemp("calibrate")
    truth = simulate.campaign(error_model, inverse, 50, seed=51)
    (folder / "tracker.csv").write_text(measurements_text(truth.q, truth.measured), encoding="utf-8")
    run = _run("calibrate", "tracker.csv", "--geometry", "default", "--out", "calibrated.toml", "--report",
               "report.md", "--plot", "residuals.png", "--json", cwd=folder)
    assert run.returncode == 0, run.stderr
    return folder, truth, json.loads(run.stdout)


def test_the_json_contract(cli_campaign):
    _, truth, figures = cli_campaign
    frame = np.array(figures["tracker_frame"])
    assert frame.shape == (4, 4) and np.allclose(frame[3], [0, 0, 0, 1])
    assert np.max(np.abs(frame[:3, :3] - truth.tracker_rotation)) < 5e-3  # p_tracker = T p_machine
    assert figures["rms_before_m"] > 1e-3 and figures["rms_after_m"] < 3e-5
    assert "A.base_offset.x" in figures["unidentifiable"] and len(figures["unidentifiable"]) == 12
    assert figures["measurements"] == 50 and figures["outliers"] == []


def test_the_calibrated_geometry_file(cli_campaign):
    folder, _, figures = cli_campaign
    text = (folder / "calibrated.toml").read_text(encoding="utf-8")
    data = tomllib.loads(text)
    calibrated = geometry_from_dict(data, "calibrated.toml")
    assert calibrated.content_hash() != GEOMETRY.content_hash() and not calibrated.ideal_tracks
    sha = figures["measurements_sha256"]
    assert data["links"]["A"]["source"]["length"] == f"calibrated, sha256 {sha}, tracker.csv"
    assert data["tracks"]["source"]["encoder_offset"].startswith("calibrated, sha256 ")
    # a fixed parameter keeps its value and its source
    assert data["links"]["E"]["base_offset"] == [0.0, 0.0, 0.188] and data["links"]["E"]["source"]["base_offset"] == "seed"
    assert (folder / "residuals.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (folder / "report.md").read_text(encoding="utf-8")
    assert "## Not identifiable, fixed at nominal" in report and "A.base_offset.x ~ +1 q1.encoder_offset" in report


def test_the_calibrated_machine_generated_predicts_the_truth(cli_campaign, error_model, unseen):
    """What a user does next: generate the calibrated machine, and its own FK (the folder's C
    library) matches the machine as built on poses the campaign never measured."""
    folder, truth, figures = cli_campaign
    run = _run("generate", "--geometry", "calibrated.toml", "--out", "machine", cwd=folder)
    assert run.returncode == 0, run.stderr
    from gantrytau.kinematics.api import Kinematics
    kinematics = Kinematics(machine=folder / "machine")
    q, start = unseen
    true = model.forward(error_model, truth.true_theta, q, start)
    frame = np.array(figures["tracker_frame"])
    errors = []
    for reading, guess, pose in zip(q, start, true):
        result = kinematics.fk(list(reading), guess=[*guess[:3], guess[3], guess[5], guess[4]])
        assert result.status == "ok", result
        mine = frame[:3, :3] @ np.array(result.pose[:3]) + frame[:3, 3]
        errors.append(np.linalg.norm(mine - (truth.tracker_rotation @ pose[:3] + truth.tracker_translation)))
    assert np.sqrt(np.mean(np.square(errors))) < 2 * NOISE, errors


def test_design_on_the_command_line(tmp_path):
    run = _run("calibrate", "--design", "20", "--out", "poses.csv", "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    figures = json.loads(run.stdout)
    assert figures["poses"] == 20 and figures["observability_index"] > figures["random_observability_index"]
    lines = (tmp_path / "poses.csv").read_text(encoding="utf-8").splitlines()
    assert lines[0] == "X,Y,Z,alpha,gamma,q1,q2,q3,q4,q5" and len(lines) == 21
