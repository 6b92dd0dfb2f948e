"""MuJoCo against our inverse dynamics (issue 28 item 7; gantrytau/viz/mujoco_dynamics.py): the
MJCF's masses are the mass model's, MuJoCo's accelerations under our forces are our q'' to
FORWARD_AGREEMENT (the loops stiffened), its projected inverse dynamics our forces to
INVERSE_AGREEMENT, on the default machine and on a generated tilted one; and it disagrees clearly
when our forces or our masses are wrong."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
mujoco = pytest.importorskip("mujoco")

from gantrytau.cli import main  # noqa: E402
from gantrytau.dynamics.inverse import InverseDynamics, Payload  # noqa: E402
from gantrytau.kinematics.seed_poses import SEED_POSES  # noqa: E402
from gantrytau.machine.folder import resolve  # noqa: E402
from gantrytau.viz.mjcf import ROD_AXIS_INERTIA, mjcf_text  # noqa: E402
from gantrytau.viz.mujoco_dynamics import (FORWARD_AGREEMENT, INVERSE_AGREEMENT, PLAIN_AGREEMENT,  # noqa: E402
                                           DynamicsMachine, motions_for, verify_dynamics, worst)

ROOT = Path(__file__).resolve().parents[1]
SIMULATION_2 = [1.2, 0.8, 1.0, 0.2, 0.6]
RATES = [0.3, -0.2, 0.25, 0.4, -0.3]
ACCELS = [2.0, -3.0, 1.0, 2.5, -1.5]


@pytest.fixture(scope="module")
def engine():
    return DynamicsMachine()


def _inertia_matrix(model, body):
    """The body's inertia about its centre of mass in the body frame, from MuJoCo's principal axes."""
    frame = np.zeros(9)
    mujoco.mju_quat2Mat(frame, model.body_iquat[body])
    frame = frame.reshape(3, 3)
    return frame @ np.diag(model.body_inertia[body]) @ frame.T


def test_the_mjcf_carries_the_mass_model():
    machine = resolve(None)
    masses = machine.geometry.mass_model
    model = mujoco.MjModel.from_xml_string(mjcf_text())
    for k in (1, 2, 3):
        assert model.body_mass[model.body(f"cart{k}").id] == float(masses.cart_mass[k - 1])
    for name, mass in zip("ABDE", masses.link_mass):
        body = model.body(f"link_{name}").id
        length = float(machine.geometry.link(name).length)
        assert model.body_mass[body] == float(mass)
        assert np.allclose(model.body_ipos[body], [0, 0, length / 2], atol=1e-15, rtol=0)
        across = float(mass) * length ** 2 / 12
        assert np.allclose(np.sort(model.body_inertia[body]), [ROD_AXIS_INERTIA * across, across, across], rtol=1e-12)
    for tube in masses.telescopic:
        outer, inner = model.body(f"link_{tube.link}").id, model.body(f"link_{tube.link}_slide").id
        assert model.body_mass[outer] == float(tube.outer_mass) and model.body_mass[inner] == float(tube.inner_mass)
        assert np.allclose(model.body_ipos[outer], [0, 0, float(tube.outer_length) / 2], atol=1e-15, rtol=0)
        assert np.allclose(model.body_ipos[inner], [0, 0, -float(tube.inner_length) / 2], atol=1e-15, rtol=0)
        across = float(tube.inner_mass) * float(tube.inner_length) ** 2 / 12
        assert np.allclose(np.sort(model.body_inertia[inner]), [ROD_AXIS_INERTIA * across, across, across], rtol=1e-12)
    platform = model.body("platform").id
    p = masses.platform
    assert model.body_mass[platform] == float(p.mass)
    assert np.allclose(model.body_ipos[platform], [float(v) for v in p.com], atol=1e-15, rtol=0)
    assert np.allclose(_inertia_matrix(model, platform), [[float(v) for v in row] for row in p.inertia],
                       atol=1e-15, rtol=0)
    total = float(sum(masses.inertial_parameters()[:12]))  # every mass of pi: carts, links, tubes, platform
    assert np.isclose(float(np.sum(model.body_mass)), total, rtol=1e-14, atol=0)


def test_a_full_platform_inertia_reaches_mujoco(tmp_path):
    # a products-of-inertia platform: MuJoCo's body inertia (in its principal frame) is the matrix
    from gantrytau.model.geometry import load_geometry
    from gantrytau.viz.mjcf import mass_properties

    text = (ROOT / "geometry" / "gantry_tau_default.toml").read_text()
    text = text.replace("inertia = [[0.030, 0.0, 0.0], [0.0, 0.025, 0.0], [0.0, 0.0, 0.042]]",
                        "inertia = [[0.030, 0.004, -0.002], [0.004, 0.025, 0.003], [-0.002, 0.003, 0.042]]")
    path = tmp_path / "skew.toml"
    path.write_text(text)
    values = mass_properties(load_geometry(path))["platform"]["fullinertia"]
    assert values == pytest.approx([0.030, 0.025, 0.042, 0.004, -0.002, 0.003], abs=1e-15)


@pytest.mark.parametrize("rates", [[0.0] * 5, RATES], ids=["at rest", "moving"])
@pytest.mark.parametrize("pose", [list(p) for _, p in SEED_POSES], ids=[t for t, _ in SEED_POSES])
def test_mujoco_agrees_with_our_forces(engine, pose, rates):
    row = engine.compare(pose, rates, ACCELS)
    assert row["loops_m"] < 1e-14                                    # the six loops closed
    assert row["forward"] <= FORWARD_AGREEMENT, row
    assert row["forward_all"] <= FORWARD_AGREEMENT, row
    assert row["inverse"] <= INVERSE_AGREEMENT and row["inverse_residual"] <= INVERSE_AGREEMENT, row


def test_random_motions_agree(engine):
    for group, motions in motions_for(engine.kinematics, 30).items():
        figures = worst(engine, motions)
        assert figures["forward"] <= FORWARD_AGREEMENT and figures["forward_all"] <= FORWARD_AGREEMENT, (group, figures)
        assert figures["inverse"] <= INVERSE_AGREEMENT, (group, figures)


def test_mujoco_includes_the_loops_velocity_product(engine):
    # why a moving mechanism agrees: MuJoCo's reference acceleration of each connect row is -J' v
    engine.compare(SIMULATION_2, RATES, ACCELS)
    d = engine.data
    product = engine.velocity_product()
    assert np.max(np.abs(product)) > 1e-2
    assert np.max(np.abs(d.efc_aref[:d.ne] + product)) < 1e-8


def test_scaled_forces_disagree_clearly(engine):
    ours = engine.compare(SIMULATION_2, RATES, ACCELS)
    wrong = engine.compare(SIMULATION_2, RATES, ACCELS, force=1.1 * np.asarray(ours["force"]))
    assert wrong["forward"] > 1e5 * FORWARD_AGREEMENT and wrong["forward"] > 1e-3


def test_a_doubled_platform_mass_disagrees_clearly():
    machine = resolve(None)
    p = machine.geometry.mass_model.platform
    heavy = InverseDynamics(machine=machine, payload=Payload(float(p.mass), tuple(float(v) for v in p.com)))
    row = DynamicsMachine(machine, inverse=heavy).compare(SIMULATION_2, RATES, ACCELS)
    assert row["inverse"] > 1e-2 and row["forward"] > 1e-2
    assert row["inverse_residual"] <= INVERSE_AGREEMENT   # the motion is still the machine's: only f is wrong


def test_the_mjcf_settings_alone_are_soft():
    # impedance 0.9999 (MuJoCo's cap) without the stiffening: MuJoCo's loops give way by ~1e-2
    engine = DynamicsMachine(stiffen=1.0)
    row = engine.compare(SIMULATION_2, RATES, ACCELS)
    assert 1e-4 < row["forward"] < PLAIN_AGREEMENT
    assert row["inverse"] <= INVERSE_AGREEMENT   # mj_inverse with the constraints off: softness does not enter


def test_the_kinematic_mjcf_keeps_no_gravity_and_its_damping():
    text = mjcf_text()
    assert 'gravity="0 0 0"' in text and '<joint damping="2.0" armature="0.01"/>' in text


def test_verify_mujoco_dynamics_cli(capsys):
    assert main(["verify-mujoco", "--dynamics", "--poses", "3", "--json"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["ok"] and figures["stiffened"]["moving"]["count"] == len(SEED_POSES) + 3
    assert figures["settings"]["gravity"] == [0.0, 0.0, -9.81]
    assert main(["verify-mujoco", "--dynamics", "--poses", "2"]) == 0
    out = capsys.readouterr().out
    assert "MuJoCo's q'' under our forces" in out and out.rstrip().endswith("agree")


def test_a_machine_without_masses_is_refused(tmp_path):
    from gantrytau.core.errors import UserError
    from gantrytau.viz.mujoco_dynamics import dynamics_settings

    class Bare:
        class geometry:
            mass_model = None
            source_file = "bare.toml"

    with pytest.raises(UserError, match="no \\[dynamics\\] table"):
        dynamics_settings(Bare)


# ---------------------------------------------------------------- a generated tilted machine

@pytest.fixture(scope="module")
def tilted_with_masses(tmp_path_factory):
    """geometry/tilted_example.toml with the default's [dynamics] tables, generated without FMUs."""
    from gantrytau.machine.folder import load_machine
    from gantrytau.machine.generate import generate_machine

    default = (ROOT / "geometry" / "gantry_tau_default.toml").read_text()
    start = default.index("\n[dynamics]\n")
    end = default.index("# The joint table", start)
    folder = tmp_path_factory.mktemp("tilted_dynamics")
    geometry = folder / "tilted_dynamics.toml"
    geometry.write_text((ROOT / "geometry" / "tilted_example.toml").read_text().rstrip() + "\n\n" + default[start:end])
    generate_machine(geometry, folder / "machine", fmus=False)
    return load_machine(folder / "machine")


def test_tilted_machine_agrees(tilted_with_masses):
    figures = verify_dynamics(10, machine=tilted_with_masses)
    assert figures["ok"], figures
    assert figures["stiffened"]["moving"]["forward"] <= FORWARD_AGREEMENT
