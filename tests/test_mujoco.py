"""MuJoCo as an independent multibody check (issue 12): the MJCF model, and the short version of
`gantrytau verify-mujoco` (the full run's figures are in the README)."""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, set before MuJoCo is first imported
mujoco = pytest.importorskip("mujoco")

from gantrytau.cli import main  # noqa: E402
from gantrytau.kinematics.seed_poses import SEED_POSES  # noqa: E402
from gantrytau.core.errors import UserError  # noqa: E402
from gantrytau.viz.mjcf import assembly, mjcf_text, rotation  # noqa: E402
from gantrytau.viz.mujoco_verify import Figures, MuJoCoMachine, angle_between, check_poses, verify  # noqa: E402

SIMULATION_2 = [1.2, 0.8, 1.0, 0.2, 0.6]


def compiled(pose):
    model = mujoco.MjModel.from_xml_string(mjcf_text(pose))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("assembled").id)
    mujoco.mj_forward(model, data)
    return model, data


def test_the_model_has_the_named_joints_constraints_and_actuators():
    model, _ = compiled(None)
    for k in (1, 2, 3, 4, 5):
        assert model.joint(f"q{k}").type == mujoco.mjtJoint.mjJNT_SLIDE
        assert model.actuator(f"q{k}").trntype == mujoco.mjtTrn.mjTRN_JOINT
    assert model.joint("platform").type == mujoco.mjtJoint.mjJNT_FREE
    assert model.neq == 6 and all(model.eq_type == mujoco.mjtEq.mjEQ_CONNECT)
    assert model.site("tcp").bodyid == model.body("platform").id
    assert model.nu == 5


@pytest.mark.parametrize("pose", [p for _, p in SEED_POSES], ids=[name for name, _ in SEED_POSES])
def test_the_keyframe_is_our_ik_assembled(pose):
    model, data = compiled(list(pose))
    placed = assembly(list(pose))
    assert np.max(np.abs(data.efc_pos[:data.ne])) < 1e-12   # every loop closed
    assert np.max(np.abs(data.site("tcp").xpos - pose[:3])) < 1e-12
    frame = data.site("tcp").xmat.reshape(3, 3)
    assert angle_between(rotation(pose[3], placed["beta"], pose[4]), frame) < 1e-12
    q = [data.qpos[model.joint(f"q{k}").qposadr[0]] for k in range(1, 6)]
    assert np.max(np.abs(np.subtract(q, placed["q"]))) < 1e-12
    assert np.allclose(data.ctrl, placed["q"], atol=0, rtol=0)


def test_angle_between_is_the_rotation_angle():
    r = rotation(0.0, 0.0, 0.0)
    for angle in (1e-9, 1e-3, 1.0, 3.0):
        assert abs(angle_between(r, rotation(angle, 0.0, 0.0)) - angle) < 1e-15 * max(1.0, angle / 1e-9)


def test_mjcf_cli_writes_the_model(tmp_path, capsys):
    out = tmp_path / "robot.xml"
    assert main(["mjcf", "--pose", *map(str, SIMULATION_2), "--out", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nq == 36
    assert main(["mjcf", "--pose", "0.9", "0.8", "5", "0", "0", "--out", str(tmp_path / "no.xml")]) == 2
    assert "unreachable" in capsys.readouterr().err and not (tmp_path / "no.xml").exists()
    assert main(["mjcf", "--out", str(tmp_path / "missing" / "robot.xml")]) == 2


@pytest.fixture(scope="module")
def engine():
    return MuJoCoMachine()


def test_a_wrong_q_is_caught(engine):
    # the check can fail: 0.1 mm off on cart 1 and MuJoCo settles the platform elsewhere
    pose = list(SIMULATION_2)
    placed = assembly(pose)
    placed["q"] = [placed["q"][0] + 1e-4, *placed["q"][1:]]
    engine.place(placed)
    engine.nudge()
    engine.settle()
    position, _ = engine.platform()
    assert np.max(np.abs(position - pose[:3])) > 1e-5


def test_short_verify_meets_its_thresholds():
    figures = verify(poses=4, path_stop=0.2, mode_poses=3)
    for group in ("ik", "fk"):
        for name, f in figures[group].items():
            assert f["count"] > 0 and not f["failures"], (group, name)
            assert f["max_position_error_m"] <= 1e-8 and f["max_angle_error_rad"] <= 1e-8, (group, name, f)
    assert figures["ik"]["path"]["count"] == 21
    modes = figures["modes"]
    assert modes["solutions"] >= 3 * 4 and not modes["failures"]
    assert modes["held"] + len(modes["returning"]) == modes["solutions"] and modes["held"] >= modes["solutions"] - 1
    plant = figures["plant"]
    assert plant["count"] == 21 and plant["max_position_error_m"] <= 1e-8 and plant["max_angle_error_rad"] <= 1e-8


def test_verify_mujoco_cli_json(capsys):
    code = main(["verify-mujoco", "--poses", "1", "--path-stop", "0.05", "--mode-poses", "1", "--json"])
    figures = json.loads(capsys.readouterr().out)
    assert code == 0 and figures["mujoco"] == mujoco.__version__
    assert set(figures) >= {"ik", "fk", "modes", "plant", "settings"}
    assert math.isfinite(figures["ik"]["random_poses"]["max_position_error_m"])


def test_render_writes_a_png(tmp_path):
    from gantrytau.viz.mujoco_verify import render

    try:
        out = render(tmp_path / "robot.png", width=320, height=240)
    except UserError as error:  # a machine without headless OpenGL: said, and nothing written
        assert "cannot render" in str(error) and not (tmp_path / "robot.png").exists()
        pytest.skip(str(error))
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_check_poses_counts_each_pose(engine):
    ik, fk = Figures(), Figures()
    check_poses(engine, [list(SIMULATION_2)], ik, fk)
    assert ik.count == fk.count == 1 and ik.max_position_m < 1e-8


def test_the_ideal_machine_keeps_its_axes_and_slide_refs():
    # carts along X written as before, each telescopic slide's ref its length (no encoder offsets)
    import re

    home = list(SEED_POSES[0][1])  # the geometry's home pose, where mjcf_text(None) assembles
    text = mjcf_text(None)
    assert text == mjcf_text(home)
    placed = assembly(home)
    assert re.findall(r'<joint name="q[123]" type="slide" axis="([^"]*)"', text) == ["1 0 0"] * 3
    refs = [float(r) for r in re.findall(r'<joint name="q[45]" type="slide" axis="0 0 1" ref="([^"]*)"', text)]
    assert refs == pytest.approx(placed["q"][3:], abs=1e-12)
    assert "along X (their value is the cart position)" in text
