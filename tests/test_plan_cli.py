"""`gantrytau plan` and the pre-flight check: refusals, CSV contract, plots, nothing half-written."""
import csv
import subprocess
import sys

import pytest

from gantrytau.kinematics.api import Kinematics
from gantrytau.path.check import plan_and_check
from gantrytau.model.drive_train import load_drive_train
from gantrytau.path.program import PATHS, path_program_from_dict
from gantrytau.path.planner import plan
from gantrytau.path.preflight import CSV_COLUMNS, preflight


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


# --- hostile path programs (the planner's own refusals are tested in test_planner.py) ---------

from gantrytau.kinematics.api import IKResult
from gantrytau.core.errors import UserError
from gantrytau.path.program import BOUNDS, MAX_POINTS, PathProgramError, load_path_program
from gantrytau.path.preflight import MAX_SAMPLES, sample_count

HOME_MOVE = [0.6542, 0.7964, 1.0886, 0.0, 0.0, 0, 0]


def _write_program(tmp_path, moves, extra=""):
    path = tmp_path / "path.toml"
    path.write_text(extra + "moves = [\n" + "".join(f"  {m},\n" for m in moves) + "]\n")
    return path


@pytest.mark.parametrize("moves, extra, message", [
    # reproducer 10: "cannot convert float NaN to integer" before
    ([HOME_MOVE, [1e300, 0.7964, 1.0886, 0.0, 0.0, 50, 0]], "", "moves[1].X: must be within -100 .. 100 m, got 1e+300"),
    # reproducer 9: a time list of billions of samples before (6.5 GB, or a MemoryError)
    ([HOME_MOVE, [1e154, 0.7964, 1.0886, 0.0, 0.0, 50, 0]], "", "moves[1].X: must be within -100 .. 100 m"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 0.0, 1e-6, 0]], "", "moves[1].vel: must be within 0.001 .. 10000 mm/s"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 0.0, 50, 0]], "max_accel = 1e-300\n",
     "max_accel: must be within 0.001 .. 100 m/s^2, got 1e-300"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 7.0, 50, 0]], "", "moves[1].gamma: must be within -6.28319 .. 6.28319 rad"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 0.0, 50, 1000.5]], "", "moves[1].zone: must be within 0 .. 1000 mm"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 0.0, 20000, 0]], "", "moves[1].vel: must be within 0.001 .. 10000 mm/s"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 0.0, 50, 0]], "ori_speed = 1e9\n", "ori_speed: must be within"),
    ([HOME_MOVE, [1.6542, 0.7964, 1.0886, 0.0, 0.0, 50, 0]], "ori_accel = 5000\n", "ori_accel: must be within"),
])
def test_values_out_of_range_are_refused_naming_move_and_field(tmp_path, moves, extra, message):
    result = run("plan", _write_program(tmp_path, moves, extra))
    assert result.returncode == 2 and "Traceback" not in result.stderr and "NaN" not in result.stderr
    assert result.stderr.startswith("gantrytau plan: path.toml: ") and message in result.stderr, result.stderr


def test_the_bounds_themselves_are_accepted():
    top = [BOUNDS[c][1] for c in ("X", "Y", "Z", "alpha", "gamma", "vel", "zone")]
    bottom = [BOUNDS[c][0] for c in ("X", "Y", "Z", "alpha", "gamma", "vel", "zone")]
    options = {key: BOUNDS[key][1] for key in ("max_accel", "ori_speed", "ori_accel")}
    program = path_program_from_dict({"moves": [bottom, top], **options})
    assert program.moves == (tuple(bottom), tuple(top))
    low = {key: BOUNDS[key][0] for key in ("max_accel", "ori_speed", "ori_accel")}
    assert path_program_from_dict({"moves": [bottom, top], **low}).max_accel == 0.001


def test_too_many_points_names_the_count_and_the_capacity_not_a_speed(tmp_path):
    # 6 moves x 50 loops + the return: 301 points; the first move's vel 0 (fine for one loop)
    # used to be named instead
    moves = [HOME_MOVE] + [[0.7 + 0.05 * i, 0.8, 1.0, 0.0, 0.0, 50, 0] for i in range(5)]
    loops = max(50, MAX_POINTS // 6 + 1)  # 50 at the capacity of 256 (tests/test_abi.py changes it)
    result = run("plan", _write_program(tmp_path, moves, f"loops = {loops}\n"))
    assert result.returncode == 2
    assert (f"path.toml: moves: 6 moves x {loops} loops and the return to the first move make {6 * loops + 1} "
            f"points, more than the planner's {MAX_POINTS} (its fixed capacity of points)") in result.stderr
    with pytest.raises(PathProgramError, match="an integer of 302 digits or so loops"):
        path_program_from_dict({"moves": [HOME_MOVE, HOME_MOVE], "loops": 10 ** 301})


def test_a_path_needing_too_many_samples_is_refused_naming_its_duration_and_dt(tmp_path):
    # 1 mm at 0.001 mm/s: 1000 s, 2,000,000 samples at 0.5 ms
    moves = [HOME_MOVE, [0.6552, 0.7964, 1.0886, 0.0, 0.0, 0.001, 0]]
    result = run("plan", _write_program(tmp_path, moves), "--dt", "0.0005", "--csv", tmp_path / "out.csv")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "gantrytau plan: the path takes 1000 s: at dt = 0.0005 s that is 2,000,0" in result.stderr
    assert f"samples, more than the pre-flight's {MAX_SAMPLES:,}" in result.stderr
    assert list(tmp_path.iterdir()) == [tmp_path / "path.toml"]
    tiny = run("plan", PATHS / "short_path.toml", "--dt", "1e-300")
    assert tiny.returncode == 2 and "the path takes 85.1 s: at dt = 1e-300 s that is 8.51e+301 samples" in tiny.stderr
    assert sample_count(85.1, 85.1 / (MAX_SAMPLES - 1)) == MAX_SAMPLES
    with pytest.raises(UserError, match="more than the pre-flight's"):
        sample_count(85.1, 85.1 / MAX_SAMPLES)
    with pytest.raises(UserError, match="the path's duration is nan s"):
        sample_count(float("nan"), 0.01)


class _FailingKinematics:
    """The real IK, until its `fail_at`th call, which is unreachable."""

    def __init__(self, fail_at):
        self.real, self.calls, self.fail_at = Kinematics("c"), 0, fail_at

    def ik(self, pose, mode="000", near_beta=None):
        self.calls += 1
        if self.calls >= self.fail_at:
            return IKResult(pose=tuple(pose), status="unreachable", link="A")
        return self.real.ik(pose, mode, near_beta=near_beta)

    def jacobians_at(self, *args):
        return self.real.jacobians_at(*args)


def test_the_preflight_samples_lazily_in_constant_memory():
    import tracemalloc

    trajectory = plan(load_path_program(PATHS / "short_path.toml"))
    kinematics = _FailingKinematics(fail_at=3)
    tracemalloc.start()
    try:
        report = preflight(trajectory, kinematics, load_drive_train(), 1e-4)  # 851,001 samples
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert report.samples == 851_001 and not report.ok and kinematics.calls == 3
    assert report.failure.startswith("t = 0.000 s (moves[0])") and "IK unreachable, link A" in report.failure
    assert peak < 200_000, f"peak {peak} bytes"  # the list of 851,001 times alone was 27 MB
    refused = _FailingKinematics(fail_at=1)
    with pytest.raises(UserError, match="at dt = 1e-05 s that is 8,510,001 samples"):
        preflight(trajectory, refused, load_drive_train(), 1e-5)
    assert refused.calls == 0  # refused before any sample


def test_the_streamed_csv_holds_exactly_the_checked_samples(tmp_path):
    out, png = tmp_path / "short.csv", tmp_path / "short.png"
    planned = plan_and_check(PATHS / "short_path.toml", dt=0.05, csv=out, plot=png)
    with open(out, newline="") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == CSV_COLUMNS and len(rows) == 1 + planned.report.samples == 1 + len(planned.report.rows)
    assert [tuple(map(float, row)) for row in rows[1:]] == planned.report.rows
    assert sorted(p.name for p in tmp_path.iterdir()) == ["short.csv", "short.png"]
