"""`gantrytau draw`: the segments of the machine at a pose, its PNG, and the command's JSON."""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import re

import pytest

from gantrytau.cli.pictures import register_draw as register
from gantrytau.kinematics.seed_poses import SEED_POSES
from gantrytau.viz.drawing import CART_LENGTH, TRACK_MARGIN, draw, machine_segments
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS

from conftest import HOME

POSES = [pytest.param(pose, id=title) for title, pose in SEED_POSES] + [pytest.param(HOME, id="home (geometry)")]
UNREACHABLE = (1.0, 0.8, 5.0, 0.0, 0.0)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _by_name(scene: dict) -> dict:
    return {segment["name"]: segment for segment in scene["segments"]}


def test_the_test_poses_include_the_seeds_and_the_home_pose():
    assert [pose for _, pose in SEED_POSES][:3] == [HOME, (1.2, 0.8, 1.0, 0.0, 0.0), (1.2, 0.8, 1.0, 0.2, 0.6)]


@pytest.mark.parametrize("pose", POSES)
def test_every_link_segment_has_its_links_length(pose, geometry):
    scene = machine_segments(pose)
    segments = _by_name(scene)
    q = scene["q"]
    for name in LINK_NAMES:
        segment = segments[f"link {name}"]
        link = geometry.link(name)
        expected = q[TELESCOPIC_LINKS[name] - 1] if link.telescopic else float(link.length)
        assert segment["telescopic"] is link.telescopic
        assert segment["length"] == expected
        assert abs(math.dist(segment["start"], segment["end"]) - expected) < 1e-12, name
        for value in (*segment["start"], *segment["end"]):
            assert type(value) is float


@pytest.mark.parametrize("pose", POSES)
def test_base_joints_lie_on_their_carts_track_at_q(pose, geometry):
    scene = machine_segments(pose)
    segments = _by_name(scene)
    q = scene["q"]
    for name in LINK_NAMES:
        link = geometry.link(name)
        cart = CART_OF_LINK[name]
        start = segments[f"link {name}"]["start"]
        offset = [float(v) for v in link.base_offset]
        assert start == [offset[0] + q[cart - 1], offset[1], offset[2]]
        # the track runs along X through the centroid (y, z) of its cart's joints and covers the joint
        track = segments[f"track {cart}"]
        assert track["start"][1:] == track["end"][1:]
        joints = [geometry.link(n) for n in LINK_NAMES if CART_OF_LINK[n] == cart]
        for axis in (1, 2):
            centre = float(sum(j.base_offset[axis] for j in joints) / len(joints))
            assert track["start"][axis] == centre
        assert track["start"][0] + TRACK_MARGIN - 1e-12 <= start[0] <= track["end"][0] - TRACK_MARGIN + 1e-12
        # the cart sits on its track at q_cart, its crossbar reaching this joint
        bar = segments[f"cart {cart}"]
        assert bar["q"] == q[cart - 1]
        assert bar["position"][0] == pytest.approx(q[cart - 1] + sum(float(j.base_offset[0]) for j in joints)
                                                   / len(joints), abs=1e-15)
        assert bar["end"][0] - bar["start"][0] == pytest.approx(CART_LENGTH, abs=1e-12)
        assert bar["start"][1:] == track["start"][1:]
        assert segments[f"cart {cart} - link {name}"]["end"] == start


@pytest.mark.parametrize("pose", POSES)
def test_platform_joints_and_tcp_agree_with_the_ik(pose, geometry):
    scene = machine_segments(pose)
    segments = _by_name(scene)
    assert scene["tcp"] == list(pose[:3])
    assert segments["TCP"]["start"] == segments["TCP"]["end"] == list(pose[:3])
    for name in LINK_NAMES:
        # each spoke from the TCP has the length of the joint's platform offset (a rigid body)
        spoke = segments[f"platform TCP-{name}"]
        assert spoke["start"] == scene["tcp"]
        assert spoke["end"] == segments[f"link {name}"]["end"]
        radius = math.hypot(*(float(v) for v in geometry.link(name).platform_offset))
        assert math.dist(spoke["start"], spoke["end"]) == pytest.approx(radius, abs=1e-12)
    for a, b in (("A", "B"), ("B", "C"), ("C", "A"), ("D", "E"), ("E", "F"), ("F", "D")):
        assert segments[f"platform {a}-{b}"]["start"] == segments[f"link {a}"]["end"]
        assert segments[f"platform {a}-{b}"]["end"] == segments[f"link {b}"]["end"]
    assert len(scene["q"]) == 5 and math.isfinite(scene["beta"])


def test_the_home_pose_matches_notes():
    scene = machine_segments(HOME)
    assert scene["beta"] == pytest.approx(0.62850, abs=1e-5)
    assert scene["q"][2] == pytest.approx(-0.0004, abs=1e-4)
    assert scene["q"][3:] == pytest.approx([1.09, 1.25], abs=1e-12)


def test_an_unreachable_pose_is_refused_with_the_iks_status_and_link():
    with pytest.raises(UserError, match=r"pose \(1, 0.8, 5, 0, 0\) is unreachable \(link D/E\)"):
        machine_segments(UNREACHABLE)


def test_a_bad_mode_is_a_user_error():
    with pytest.raises(UserError, match="mode"):
        machine_segments(HOME, mode="2")


def test_the_png_is_written(tmp_path):
    out = tmp_path / "robot.png"
    scene = draw(SEED_POSES[2][1], out=out)
    data = out.read_bytes()
    assert data[:8] == PNG_SIGNATURE
    assert len(data) > 20_000
    assert len(scene["segments"]) > 6
    assert os.listdir(tmp_path) == ["robot.png"]  # no temporary left


def test_one_view_draws_too(tmp_path):
    out = tmp_path / "front.png"
    draw(HOME, out=out, views=("front",))
    assert out.read_bytes()[:8] == PNG_SIGNATURE


def test_unknown_views_are_refused(tmp_path):
    with pytest.raises(UserError, match="views"):
        draw(HOME, out=tmp_path / "x.png", views=("3d", "back"))
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("where", ["missing/robot.png", "a_folder"])
def test_an_unwritable_out_is_refused_leaving_nothing(tmp_path, where):
    (tmp_path / "a_folder").mkdir()
    before = sorted(os.listdir(tmp_path))
    out = tmp_path / where
    with pytest.raises(UserError, match=re.escape(str(out))):
        draw(HOME, out=out)
    assert sorted(os.listdir(tmp_path)) == before
    assert os.listdir(tmp_path / "a_folder") == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_is_refused_leaving_nothing(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        with pytest.raises(UserError, match="cannot write"):
            draw(HOME, out=folder / "robot.png")
        assert os.listdir(folder) == []
    finally:
        folder.chmod(0o755)


def test_an_unreachable_pose_writes_no_png(tmp_path):
    with pytest.raises(UserError, match="unreachable"):
        draw(UNREACHABLE, out=tmp_path / "robot.png")
    assert os.listdir(tmp_path) == []


# ---------------------------------------------------------------- the command, through a small parser

def _run(argv: list[str]) -> tuple[int, str]:
    parser = argparse.ArgumentParser(prog="gantrytau")
    sub = parser.add_subparsers(dest="command", required=True)
    register(sub)
    args = parser.parse_args(["draw", *argv])
    args.machine = None
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        status = args.run(args)
    return status, stdout.getvalue()


def test_draw_json_prints_the_link_segments():
    status, text = _run(["1.2", "0.8", "1.0", "0.2", "0.6", "--json"])
    assert status == 0
    scene = json.loads(text)
    names = [segment["name"] for segment in scene["segments"]]
    assert names[:6] == [f"link {n}" for n in LINK_NAMES]
    assert {"track 1", "track 2", "track 3", "cart 1", "cart 2", "cart 3", "TCP"} <= set(names)
    assert scene["pose"] == [1.2, 0.8, 1.0, 0.2, 0.6]
    expected = machine_segments((1.2, 0.8, 1.0, 0.2, 0.6))
    assert scene["segments"] == expected["segments"]
    assert scene["q"] == expected["q"] and scene["beta"] == expected["beta"]
    for segment in scene["segments"][:6]:
        assert len(segment["start"]) == len(segment["end"]) == 3


def test_draw_json_and_out_writes_both(tmp_path):
    out = tmp_path / "robot.png"
    status, text = _run(["0.6542", "0.7964", "1.0886", "0", "0", "--out", str(out), "--json"])
    assert status == 0
    assert json.loads(text)["segments"][0]["name"] == "link A"
    assert out.read_bytes()[:8] == PNG_SIGNATURE


def test_draw_out_alone_says_what_it_wrote(tmp_path):
    out = tmp_path / "robot.png"
    status, text = _run(["1.2", "0.8", "1.0", "0", "0", "--out", str(out), "--views", "3d,top"])
    assert status == 0
    assert text.strip() == f"wrote {out}"
    assert out.read_bytes()[:8] == PNG_SIGNATURE


def test_draw_takes_negative_numbers_as_values():
    status, text = _run(["1.2", "0.8", "1.0", "-2e-1", "-0.1", "--json"])
    assert status == 0
    assert json.loads(text)["pose"][3:] == [-0.2, -0.1]


@pytest.mark.parametrize("argv, match", [
    (["1.2", "0.8", "1.0", "0", "--json"], "X Y Z ALPHA GAMMA"),
    (["1.2", "0.8", "1.0", "0", "0"], "--out"),
    (["1.0", "0.8", "5.0", "0", "0", "--json"], r"unreachable \(link D/E\)"),
])
def test_draw_refuses_with_a_user_error(argv, match):
    with pytest.raises(UserError, match=match):
        _run(argv)


def test_draw_refuses_a_bad_number():
    with pytest.raises(SystemExit), contextlib.redirect_stderr(io.StringIO()):
        _run(["1.2", "0.8", "1_0", "0", "0", "--json"])


def test_the_ideal_machine_keeps_its_legend_and_end_on_side_view():
    # the tracks along X exactly: seen exactly end on in the side view, and said so in the legend
    from gantrytau.viz.drawing import seen_end_on, telescopic_legend, track_legend

    scene = machine_segments(HOME)
    tracks = [s for s in scene["segments"] if s["kind"] == "track"]
    assert all(seen_end_on(t, (1, 2)) and not seen_end_on(t, (0, 2)) and not seen_end_on(t, (0, 1)) for t in tracks)
    assert all(t["start"][1:] == t["end"][1:] for t in tracks)
    assert track_legend(scene) == "tracks 1-3 (along X)"
    assert telescopic_legend(scene) == "telescopic: C = q4, F = q5"
