"""The pictures on a machine with tilted tracks and encoder offsets (issue 27 item 1, step 6 of
design/general-geometry.md): a machine folder generated for geometry/tilted_example.toml, then
its drawing (the joints where the kinematics put them, the tracks and carts along d_k, the cart
at the reading + offset), its MJCF (cart slides along d_k, every slide's value the reading) and
MuJoCo's check of our IK and FK on it (`verify`, as tests/test_mujoco.py runs it on the default).

The reference is tests/tilted_reference.py (numpy, from the geometry's floats)."""
from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest

from gantrytau.kinematics.seed_poses import SEED_POSES
from gantrytau.machine.folder import load_machine
from gantrytau.machine.generate import generate_machine
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES
from gantrytau.viz.drawing import CART_LENGTH, draw, machine_segments, seen_end_on, telescopic_legend, track_legend
from tilted_reference import B, D, O, TILTED_FILE, base, length, phis, platform

POSES = [pytest.param(list(pose), id=title) for title, pose in SEED_POSES]
SIMULATION_2 = [1.2, 0.8, 1.0, 0.2, 0.6]
SIDE, FRONT = (1, 2), (0, 2)


@pytest.fixture(scope="module")
def tilted_machine(tmp_path_factory):
    """The tilted example's machine folder, FMUs included (verify co-simulates the plant)."""
    folder = tmp_path_factory.mktemp("tilted_viz") / "machine"
    generate_machine(TILTED_FILE, folder)
    return load_machine(folder)


def _by_name(scene: dict) -> dict:
    return {segment["name"]: segment for segment in scene["segments"]}


def _pose6(scene: dict) -> list[float]:
    x, y, z, alpha, gamma = scene["pose"]
    return [x, y, z, alpha, scene["beta"], gamma]


def _mean(cart: int) -> np.ndarray:
    return np.mean([B[n] for n in LINK_NAMES if CART_OF_LINK[n] == cart], axis=0)


def _unit(vector) -> np.ndarray:
    return np.asarray(vector) / np.linalg.norm(vector)


# ---------------------------------------------------------------- the drawing

@pytest.mark.parametrize("pose", POSES)
def test_drawn_joints_are_the_kinematic_joints(tilted_machine, pose):
    scene = machine_segments(pose, machine=tilted_machine)
    segments, q, pose6 = _by_name(scene), scene["q"], _pose6(scene)
    assert max(abs(phis(pose6, q))) < 1e-12  # the drawn configuration is one of the tilted machine
    for name in LINK_NAMES:
        link = segments[f"link {name}"]
        # Kb = b + (q + o) d on the tilted track, at the reading plus its offset
        assert np.allclose(link["start"], base(q, name), rtol=0, atol=1e-12), name
        assert np.allclose(link["end"], platform(pose6, name), rtol=0, atol=1e-12), name
        assert link["length"] == pytest.approx(length(q, name), abs=1e-12)  # C, F: q4 + o4, q5 + o5
        assert math.dist(link["start"], link["end"]) == pytest.approx(link["length"], abs=1e-12)


@pytest.mark.parametrize("pose", POSES)
def test_tracks_and_carts_run_along_their_directions(tilted_machine, pose):
    scene = machine_segments(pose, machine=tilted_machine)
    segments, q = _by_name(scene), scene["q"]
    for cart in (1, 2, 3):
        track, bar = segments[f"track {cart}"], segments[f"cart {cart}"]
        start, end = np.array(track["start"]), np.array(track["end"])
        assert np.allclose(_unit(end - start), D[cart], rtol=0, atol=1e-12)
        assert np.linalg.norm(np.cross(_mean(cart) - start, D[cart])) < 1e-12  # through the centroid
        assert start[1:].tolist() != end[1:].tolist()  # not along X
        centre = _mean(cart) + (q[cart - 1] + O[cart]) * D[cart]
        assert bar["q"] == q[cart - 1]
        assert np.allclose(bar["position"], centre, rtol=0, atol=1e-12)
        assert np.allclose(np.subtract(bar["end"], bar["start"]), CART_LENGTH * D[cart], rtol=0, atol=1e-12)
        for name in (n for n in LINK_NAMES if CART_OF_LINK[n] == cart):
            # the crossbar is rigid on the cart: centre to base joint is b - centroid at every q
            crossbar = segments[f"cart {cart} - link {name}"]
            assert np.allclose(np.subtract(crossbar["end"], crossbar["start"]), B[name] - _mean(cart),
                               rtol=0, atol=1e-12), name


def test_the_side_view_sees_the_tilted_tracks_nearly_end_on(tilted_machine, tmp_path):
    scene = draw(SIMULATION_2, machine=tilted_machine, out=tmp_path / "robot.png")
    assert (tmp_path / "robot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for cart in (1, 2, 3):
        track = _by_name(scene)[f"track {cart}"]
        across = math.hypot(*(track["end"][a] - track["start"][a] for a in SIDE))
        assert 1e-3 < across < 5e-3  # a few mm: drawn as its cross-section
        assert seen_end_on(track, SIDE) and not seen_end_on(track, FRONT) and not seen_end_on(track, None)
    assert track_legend(scene) == "tracks 1-3 (along their directions)"
    assert telescopic_legend(scene) == "telescopic: C = q4 + o4, F = q5 + o5"


# ---------------------------------------------------------------- the MJCF and MuJoCo

@pytest.fixture(scope="module")
def mujoco():
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering, set before MuJoCo is first imported
    return pytest.importorskip("mujoco")


def _compiled(mujoco, text):
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("assembled").id)
    mujoco.mj_forward(model, data)
    return model, data


def _qpos(model, data, joint: str) -> float:
    return float(data.qpos[model.joint(joint).qposadr[0]])


def test_mjcf_carts_and_tracks_run_along_their_directions(mujoco, tilted_machine):
    from gantrytau.viz.mjcf import mjcf_text

    model, data = _compiled(mujoco, mjcf_text(machine=tilted_machine))
    for cart in (1, 2, 3):
        assert np.allclose(model.joint(f"q{cart}").axis, D[cart], rtol=0, atol=1e-12)
        # a capsule's axis is its frame's Z (MuJoCo may turn it end for end)
        capsule_axis = data.geom(f"track{cart}").xmat.reshape(3, 3)[:, 2]
        assert np.linalg.norm(np.cross(capsule_axis, D[cart])) < 1e-12
        # the slide moves the cart's links along d_k: the ball joint of its first link
        ball = model.body(f"link_{'ABD'[cart - 1]}").id
        before = np.array(data.xpos[ball])
        data.qpos[model.joint(f"q{cart}").qposadr[0]] += 0.1
        mujoco.mj_kinematics(model, data)
        assert np.allclose(data.xpos[ball] - before, 0.1 * D[cart], rtol=0, atol=1e-12)
        mujoco.mj_resetDataKeyframe(model, data, model.key("assembled").id)
        mujoco.mj_forward(model, data)


@pytest.mark.parametrize("pose", POSES)
def test_the_keyframe_is_the_readings_assembled(mujoco, tilted_machine, pose):
    from gantrytau.viz.mjcf import assembly, mjcf_text
    from gantrytau.viz.mujoco_verify import angle_between, rotation

    model, data = _compiled(mujoco, mjcf_text(pose, machine=tilted_machine))
    placed = assembly(pose, machine=tilted_machine)
    assert np.max(np.abs(data.efc_pos[:data.ne])) < 1e-12   # every loop closed at the readings
    assert np.max(np.abs(data.site("tcp").xpos - pose[:3])) < 1e-12
    assert angle_between(rotation(pose[3], placed["beta"], pose[4]), data.site("tcp").xmat.reshape(3, 3)) < 1e-12
    q = [_qpos(model, data, f"q{k}") for k in range(1, 6)]
    assert np.max(np.abs(np.subtract(q, placed["q"]))) < 1e-12   # read back: the readings, not q + o
    assert np.allclose(data.ctrl, placed["q"], atol=0, rtol=0)
    for k in (4, 5):  # the slide's ref (qpos0) is the reading too: the link is ref + o long there
        assert model.qpos0[model.joint(f"q{k}").qposadr[0]] == pytest.approx(placed["q"][k - 1], abs=1e-12)
    for cart in (1, 2, 3):  # the cart's body (its mass) at centroid + (q + o) d
        centre = _mean(cart) + (placed["q"][cart - 1] + O[cart]) * D[cart]
        assert np.allclose(data.body(f"cart{cart}").xipos, centre, rtol=0, atol=1e-12)


@pytest.mark.parametrize("pose", POSES)
def test_place_assembles_the_configuration(mujoco, tilted_machine, pose):
    from gantrytau.viz.mjcf import assembly
    from gantrytau.viz.mujoco_verify import MuJoCoMachine

    engine = MuJoCoMachine(tilted_machine)  # compiled at home, placed at the pose
    placed = assembly(pose, machine=tilted_machine)
    engine.place(placed)
    assert np.max(np.abs(engine.data.efc_pos[:engine.data.ne])) < 1e-12  # every loop closed before settling
    assert np.max(np.abs(np.subtract(engine.q(), placed["q"]))) < 1e-12  # the slides hold the readings


def test_mujoco_verify_on_the_tilted_machine(mujoco, tilted_machine):
    from gantrytau.viz.mujoco_verify import verify

    figures = verify(poses=4, path_stop=0.2, mode_poses=3, machine=tilted_machine)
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


def _engine_with(mujoco, tilted_machine, monkeypatch, change):
    """A MuJoCoMachine of the tilted machine whose MJCF text went through `change` first."""
    import gantrytau.viz.mujoco_verify as verify_module

    original = verify_module.mjcf_text
    monkeypatch.setattr(verify_module, "mjcf_text", lambda *args, **kwargs: change(original(*args, **kwargs)))
    return verify_module.MuJoCoMachine(tilted_machine)


def _settled_error(engine, placed) -> float:
    engine.place(placed)
    engine.nudge()
    engine.settle()
    position, _ = engine.platform()
    return float(np.max(np.abs(position - placed["pose"][:3])))


def test_the_check_catches_carts_along_x(mujoco, tilted_machine, monkeypatch):
    # the check can fail: with the cart slides along X instead of d_k, the platform settles away
    from gantrytau.viz.mjcf import assembly

    along_x = _engine_with(mujoco, tilted_machine, monkeypatch,
                           lambda text: re.sub(r'(<joint name="q[123]" type="slide" axis=")[^"]*"', r'\g<1>1 0 0"', text))
    placed = assembly(SIMULATION_2, machine=tilted_machine)
    assert _settled_error(along_x, placed) > 1e-5


def test_the_check_catches_a_reading_taken_for_the_position(mujoco, tilted_machine):
    # the check can fail: the actuators commanded q + o (the offset counted twice) settle elsewhere
    from gantrytau.viz.mjcf import assembly
    from gantrytau.viz.mujoco_verify import MuJoCoMachine

    engine = MuJoCoMachine(tilted_machine)
    placed = assembly(SIMULATION_2, machine=tilted_machine)
    assert _settled_error(engine, placed) < 1e-8
    engine.place(placed)
    engine.data.ctrl[:] = [v + O[k] for k, v in enumerate(placed["q"], start=1)]
    engine.settle()
    position, _ = engine.platform()
    assert np.max(np.abs(position - placed["pose"][:3])) > 1e-4
