"""`gantrytau plan` and the pre-flight check: refusals, CSV contract, plots, nothing half-written."""
import csv
import subprocess
import sys

import pytest

from gantrytau.api import Kinematics
from gantrytau.cli import plan_and_check
from gantrytau.drive_train import load_drive_train
from gantrytau.path_program import PATHS, path_program_from_dict
from gantrytau.planner import plan
from gantrytau.preflight import CSV_COLUMNS, preflight


def run(*args):
    return subprocess.run([sys.executable, "-m", "gantrytau.cli", *map(str, args)], capture_output=True, text=True)


def test_summary_of_the_short_path():
    result = run("plan", PATHS / "short_path.toml")
    assert result.returncode == 0, result.stderr
    assert "total time 85.100 s" in result.stdout and "8511 samples" in result.stdout
    assert "0 clipped zone(s)" in result.stdout and "q5:" in result.stdout


def test_csv_and_plot(tmp_path):
    out, png = tmp_path / "long.csv", tmp_path / "long.png"
    result = run("plan", PATHS / "long_path.toml", "--dt", "0.05", "--csv", out, "--plot", png)
    assert result.returncode == 0, result.stderr
    assert "clipped to 25.0 mm" in result.stderr
    with open(out, newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == CSV_COLUMNS
    assert rows[0][:6] == ["t", "X", "Y", "Z", "alpha", "gamma"]
    assert float(rows[1][0]) == 0.0 and float(rows[-1][0]) == pytest.approx(99.0799, abs=1e-3)
    assert png.stat().st_size > 10000 and png.read_bytes()[:4] == b"\x89PNG"


def test_seed_compatible_flag(tmp_path):
    result = run("plan", PATHS / "short_path.toml", "--seed-compatible")
    assert result.returncode == 0 and "total time 85.000 s" in result.stdout


def _write(tmp_path, moves):
    path = tmp_path / "path.toml"
    path.write_text("moves = [\n" + "".join(f"  {m},\n" for m in moves) + "]\n")
    return path


def test_unreachable_path_is_refused_and_nothing_written(tmp_path):
    moves = [[0.6542, 0.7964, 1.0886, 0.0, 0.0, 0, 0], [0.6542, 0.7964, 2.8, 0.0, 0.0, 50, 0]]
    out = tmp_path / "out.csv"
    result = run("plan", _write(tmp_path, moves), "--csv", out)
    assert result.returncode == 1
    # near the edge of the workspace cart 3 would have to race before the pose is out of reach
    assert "fails its pre-flight check" in result.stderr and "moves[1]" in result.stderr
    assert "q3 would move at" in result.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [tmp_path / "path.toml"]


def test_path_starting_out_of_reach_names_the_link(tmp_path):
    moves = [[0.6542, 2.5, 1.0886, 0.0, 0.0, 0, 0], [0.9542, 2.5, 1.0886, 0.0, 0.0, 50, 0]]
    result = run("plan", _write(tmp_path, moves))
    assert result.returncode == 1
    assert "t = 0.000 s (moves[0])" in result.stderr and "IK unreachable, link D/E" in result.stderr


def test_too_fast_path_is_refused():
    moves = [[0.6542, 0.7964, 1.0886, 0.0, 0.0, 0, 0], [1.6542, 0.7964, 1.0886, 0.0, 0.0, 900, 0]]
    trajectory = plan(path_program_from_dict({"moves": moves, "max_accel": 5.0}, "fast.toml"))
    report = preflight(trajectory, Kinematics("c"), load_drive_train(), 0.01)
    assert not report.ok and "beyond its drive's 0.5000 m/s" in report.failure


def test_bad_path_file_message(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("moves = [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 50]]\n")
    result = run("plan", path)
    assert result.returncode == 2 and "bad.toml: moves[1]: expected 7 values" in result.stderr


def test_plan_and_check_returns_the_report_and_writes_the_samples(tmp_path):
    out = tmp_path / "short.csv"
    planned = plan_and_check(PATHS / "short_path.toml", dt=0.01, csv=out)
    assert planned.report.ok and planned.report.samples == 8511
    assert planned.report.total_time == pytest.approx(85.1) and planned.trajectory.warnings == []
    with open(out, newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == CSV_COLUMNS and len(rows) == 1 + 8511


def test_plan_and_check_writes_nothing_for_a_refused_path(tmp_path):
    moves = [[0.6542, 2.5, 1.0886, 0.0, 0.0, 0, 0], [0.9542, 2.5, 1.0886, 0.0, 0.0, 50, 0]]
    path, out = _write(tmp_path, moves), tmp_path / "out.csv"
    planned = plan_and_check(path, csv=out, plot=tmp_path / "out.png")
    assert not planned.report.ok and "IK unreachable" in planned.report.failure
    assert list(tmp_path.iterdir()) == [path]


@pytest.mark.parametrize("option", ["--csv", "--plot"])
def test_unwritable_output_is_a_user_error_and_nothing_written(tmp_path, option):
    target = tmp_path / "out"
    target.mkdir()  # a folder where the file should go: not writable, even by root
    result = run("plan", PATHS / "short_path.toml", option, target)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert f"gantrytau plan: {target}: cannot write (Is a directory)" in result.stderr
    assert list(tmp_path.iterdir()) == [target] and list(target.iterdir()) == []
