"""`gantrytau animate`: the frames of a path program and of a cosim CSV, the GIF, the command."""
from __future__ import annotations

import argparse
import contextlib
import csv
import io
import math

import pytest

from gantrytau.cli.pictures import register_animate as register
from gantrytau.viz.animation import CSV_COLUMNS, MAX_FRAMES, animate, animation_frames, frame_times
from gantrytau.kinematics.api import Kinematics
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import LINK_NAMES
from gantrytau.path.program import PATHS, load_path_program
from gantrytau.path.planner import make_trajectory

from conftest import HOME

SHORT = PATHS / "short_path.toml"
FPS = 2.0
DURATION = 5.0  # s of playing time: the 85.1 s SHORT PATH sampled at 11 instants


@pytest.fixture(scope="module")
def short_frames():
    return animation_frames(SHORT, fps=FPS, duration=DURATION)


@pytest.fixture(scope="module")
def trajectory():
    return make_trajectory(load_path_program(SHORT), None, tstep=0.01)


def test_short_path_frames_count_and_ends(short_frames, trajectory):
    assert len(short_frames) == FPS * DURATION + 1
    assert short_frames[0].time == 0.0
    assert short_frames[0].pose == pytest.approx(HOME, abs=1e-12)
    assert short_frames[-1].time == trajectory.total_time
    assert short_frames[-1].pose == pytest.approx(load_path_program(SHORT).moves[-1][:5], abs=1e-12)
    times = [f.time for f in short_frames]
    assert times == pytest.approx([trajectory.total_time * k / (FPS * DURATION) for k in range(len(times))])


def test_each_frames_tcp_is_the_trajectorys_pose(short_frames, trajectory):
    for frame in short_frames:
        pose, _, _ = trajectory.evaluate(frame.time)
        assert frame.pose == pytest.approx(pose, abs=1e-12)
        (tcp,) = [s for s in frame.segments if s["kind"] == "point"]
        assert tcp["start"] == pytest.approx(list(pose[:3]), abs=1e-12)


def test_every_link_segment_has_its_links_length(short_frames, geometry):
    for frame in short_frames:
        links = {s["link"]: s for s in frame.segments if s["kind"] == "link"}
        assert sorted(links) == sorted(LINK_NAMES)
        for name in LINK_NAMES:
            link = geometry.link(name)
            expected = frame.q[3 if name == "C" else 4] if link.telescopic else float(link.length)
            assert math.dist(links[name]["start"], links[name]["end"]) == pytest.approx(expected, abs=1e-12)


def test_frames_track_beta_and_q_continuously(short_frames):
    kinematics = Kinematics("c")
    for frame in short_frames:
        solution = kinematics.ik(frame.pose, "000", near_beta=frame.beta).solutions[0]
        assert solution.beta == pytest.approx(frame.beta, abs=1e-12)
        assert solution.q == pytest.approx(frame.q, abs=1e-12)


def test_the_default_duration_is_real_time_up_to_ten_seconds():
    assert len(frame_times(0.0, 3.0, 4)) == 13               # 3 s played in 3 s
    assert len(frame_times(0.0, 85.1, 20)) == 201            # 85.1 s played in 10 s
    assert frame_times(0.0, 85.1, 20)[-1] == 85.1
    with pytest.raises(UserError, match=f"more than the {MAX_FRAMES}"):
        frame_times(0.0, 85.1, 20, duration=60)
    for bad in (0, -1, math.nan, math.inf):
        with pytest.raises(UserError, match="fps"):
            frame_times(0.0, 1.0, bad)
        with pytest.raises(UserError, match="duration"):
            frame_times(0.0, 1.0, 10, duration=bad)


def _write_cosim_csv(path, poses, drop=None, extra=("tcp_ref_X",)):
    """A cosim-like CSV: a row per pose 1 s apart, its IK (tracked) as tcp_beta and q."""
    kinematics = Kinematics("c")
    columns = [c for c in ("t", *extra, *CSV_COLUMNS[1:]) if c != drop]
    rows, beta = [], None
    for k, pose in enumerate(poses):
        solution = kinematics.ik(pose, "000", near_beta=beta).solutions[0]
        beta = solution.beta
        values = {"t": float(k), "tcp_ref_X": pose[0], "tcp_X": pose[0], "tcp_Y": pose[1], "tcp_Z": pose[2],
                  "tcp_alpha": pose[3], "tcp_beta": beta, "tcp_gamma": pose[4],
                  **{f"q{i + 1}": v for i, v in enumerate(solution.q)}}
        rows.append([repr(values[c]) for c in columns])
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows(rows)
    return path


COSIM_POSES = [HOME, (1.0, 0.8, 1.0, 0.1, 0.0), (1.2, 0.8, 1.0, 0.2, 0.1), (1.2, 0.8, 1.0, 0.2, 0.6),
               (1.4, 0.75, 0.9, 0.0, 0.2)]


def test_frames_from_a_cosim_csv(tmp_path, geometry):
    path = _write_cosim_csv(tmp_path / "run.csv", COSIM_POSES)
    frames = animation_frames(path, fps=1)  # 4 s in real time: a frame per row
    kinematics = Kinematics("c")
    assert [f.time for f in frames] == [0.0, 1.0, 2.0, 3.0, 4.0]
    for frame, pose in zip(frames, COSIM_POSES):
        assert frame.pose == pytest.approx(pose, abs=1e-12)
        solution = kinematics.ik(pose, "000", near_beta=frame.beta).solutions[0]
        assert frame.q == pytest.approx(solution.q, abs=1e-12)
        links = {s["link"]: s for s in frame.segments if s["kind"] == "link"}
        for name in ("A", "B", "D", "E"):
            assert math.dist(links[name]["start"], links[name]["end"]) == pytest.approx(
                float(geometry.link(name).length), abs=1e-12)
    # more frames than rows: each frame is the nearest row (the earlier one of two as near)
    frames = animation_frames(path, fps=2)
    assert [f.time for f in frames] == [0.0, 0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0]


@pytest.mark.parametrize("column", ["tcp_gamma", "q5", "t"])
def test_a_csv_missing_a_column_is_refused_naming_it(tmp_path, column):
    path = _write_cosim_csv(tmp_path / "run.csv", COSIM_POSES[:2], drop=column)
    with pytest.raises(UserError, match=rf"no column {column}\b"):
        animation_frames(path, fps=1)


def _edit(path, line: int, column: str, change) -> None:
    """Set `column` on (1-based) `line` of the CSV at `path` to change(its text)."""
    text = path.read_text().splitlines()
    header, row = text[0].split(","), text[line - 1].split(",")
    row[header.index(column)] = change(row[header.index(column)])
    text[line - 1] = ",".join(row)
    path.write_text("\n".join(text) + "\n")


def test_a_csv_whose_q_is_not_the_ik_of_its_pose_is_refused(tmp_path):
    path = _write_cosim_csv(tmp_path / "run.csv", COSIM_POSES[:3])
    _edit(path, 3, "q1", lambda value: repr(float(value) + 1e-3))
    with pytest.raises(UserError, match=r"line 3, t = 1 s: .*q1"):
        animation_frames(path, fps=1)


@pytest.mark.parametrize("bad", ["oops", "nan", "inf", ""])
def test_a_csv_value_that_is_not_a_number_is_refused(tmp_path, bad):
    path = _write_cosim_csv(tmp_path / "run.csv", COSIM_POSES[:2])
    _edit(path, 3, "tcp_Z", lambda value: bad)
    with pytest.raises(UserError, match=r"line 3, column tcp_Z: not a finite number"):
        animation_frames(path, fps=1)


def test_a_csv_whose_time_goes_back_is_refused(tmp_path):
    path = _write_cosim_csv(tmp_path / "run.csv", COSIM_POSES[:3])
    _edit(path, 4, "t", lambda value: "0.5")
    with pytest.raises(UserError, match=r"line 4, column t: .*must not decrease"):
        animation_frames(path, fps=1)


def test_a_pose_the_ik_cannot_solve_names_the_time_and_status(tmp_path):
    program = tmp_path / "far.toml"
    program.write_text("loops = 1\nmoves = [\n  [0.6542, 0.7964, 1.0886, 0.0, 0.0, 0, 0],\n"
                       "  [0.6542, 1.5, 1.0886, 0.0, 0.0, 100, 0],\n]\n")
    out = tmp_path / "far.gif"
    with pytest.raises(UserError, match=r"far.toml: t = [0-9.]+ s: pose \(.*\) is unreachable \(link D/E\): "
                                        "nothing written"):
        animate(program, out, fps=4)
    assert list(tmp_path.iterdir()) == [program]


def test_a_source_that_is_neither_toml_nor_csv_is_refused(tmp_path):
    with pytest.raises(UserError, match=r"\.toml.*\.csv"):
        animation_frames(tmp_path / "run.txt", fps=1)


def test_a_shipped_path_by_its_name(short_frames):
    frames = animation_frames("short_path.toml", fps=FPS, duration=DURATION)
    assert [f.pose for f in frames] == [f.pose for f in short_frames]


def _gif_frames(path) -> int:
    from PIL import Image

    with Image.open(path) as image:
        assert image.format == "GIF"
        return image.n_frames


def test_a_gif_is_written(tmp_path):
    out = tmp_path / "short.gif"
    summary = animate(SHORT, out, fps=FPS, duration=2.0, view="front")
    assert out.read_bytes()[:6] == b"GIF89a"
    assert summary["frames"] == 5
    assert _gif_frames(out) == 5
    assert list(tmp_path.iterdir()) == [out]  # no temporary left beside it


@pytest.mark.parametrize("view", ["3d", "side", "top"])
def test_every_view_renders(tmp_path, view):
    out = tmp_path / f"{view}.gif"
    animate(SHORT, out, fps=1, duration=1.0, view=view)
    assert _gif_frames(out) == 2


def test_an_unwritable_out_leaves_nothing(tmp_path):
    with pytest.raises(UserError, match="no folder"):
        animate(SHORT, tmp_path / "missing" / "short.gif", fps=1, duration=1.0)
    folder = tmp_path / "a_folder.gif"
    folder.mkdir()
    with pytest.raises(UserError, match="it is a folder"):
        animate(SHORT, folder, fps=1, duration=1.0)
    with pytest.raises(UserError, match=r"\.gif"):
        animate(SHORT, tmp_path / "short.png", fps=1, duration=1.0)
    assert list(tmp_path.iterdir()) == [folder] and not list(folder.iterdir())


def test_a_failure_while_writing_leaves_nothing(tmp_path, monkeypatch):
    from matplotlib.animation import PillowWriter

    def broken(self, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(PillowWriter, "grab_frame", broken)
    with pytest.raises(UserError, match="No space left on device"):
        animate(SHORT, tmp_path / "short.gif", fps=1, duration=1.0)
    assert list(tmp_path.iterdir()) == []


def test_mp4_without_ffmpeg_is_refused_clearly(tmp_path, monkeypatch):
    import gantrytau.viz.animation as animation

    monkeypatch.setattr(animation, "_ffmpeg", lambda: None)
    with pytest.raises(UserError, match=r"\.mp4 needs ffmpeg.*write a \.gif"):
        animate(SHORT, tmp_path / "short.mp4", fps=1, duration=1.0)
    assert list(tmp_path.iterdir()) == []


def _run(argv):
    parser = argparse.ArgumentParser(prog="gantrytau")
    sub = parser.add_subparsers(dest="command")
    register(sub)
    args = parser.parse_args(argv)
    args.machine = None
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        status = args.run(args)
    return status, stdout.getvalue()


def test_the_subcommand(tmp_path):
    out = tmp_path / "short.gif"
    status, printed = _run(["animate", str(SHORT), "--out", str(out), "--fps", "2", "--duration", "1.5",
                            "--view", "top"])
    assert status == 0
    assert printed.startswith(f"wrote {out}: 4 frames at 2 fps")
    assert _gif_frames(out) == 4


def test_the_subcommand_from_a_csv(tmp_path):
    path = _write_cosim_csv(tmp_path / "run.csv", COSIM_POSES)
    out = tmp_path / "run.gif"
    status, printed = _run(["animate", str(path), "--out", str(out), "--fps", "1"])
    assert status == 0 and "5 frames" in printed
    assert _gif_frames(out) == 5


def test_the_subcommands_errors_are_user_errors(tmp_path):
    with pytest.raises(UserError, match="more than the 600"):
        _run(["animate", str(SHORT), "--out", str(tmp_path / "x.gif"), "--fps", "50", "--duration", "20"])
    with pytest.raises(SystemExit):
        with contextlib.redirect_stderr(io.StringIO()):
            _run(["animate", str(SHORT), "--out", str(tmp_path / "x.gif"), "--view", "isometric"])
    assert list(tmp_path.iterdir()) == []
