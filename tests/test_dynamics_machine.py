"""The inverse dynamics of a machine of one's own (issue 28's contract): a geometry with its own
masses and a drive train with its own motors, generated into a folder, and `gantrytau --machine
DIR dynamics --json` against an independent model of that machine (Lagrange by CasADi,
tests/dynamics_reference.py, with the drive's torque formula) to 1e-6 relative; the Python API
and its batch give the same."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from dynamics_reference import CasadiDynamics, Machine
from gantrytau import inverse_dynamics, inverse_dynamics_batch, load_drive_train, load_geometry
from gantrytau.core import resources
from gantrytau.machine.generate import generate_machine

MOTIONS = [([1.0, 0.8, 1.0, 0.1, -0.1], [0.1, 0.0, -0.05, 0.0, 0.2], [1.0, 0.0, 0.5, 0.0, 0.0]),
           ([1.3, 0.75, 0.9, -0.15, 0.05], [-0.2, 0.05, 0.1, 0.3, -0.1], [-2.0, 1.0, 0.5, 3.0, -1.0]),
           ([0.8, 0.85, 1.05, 0.0, 0.2], [0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0])]


def _own_files(folder):
    geometry = resources.folder("geometry") / "gantry_tau_default.toml"
    text = geometry.read_text(encoding="utf-8")
    for old, new in (("cart_mass = [10.0, 12.5, 13.5]", "cart_mass = [11.5, 9.0, 16.0]"), ("mass = 4.5", "mass = 7.25"),
                     ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.1, -0.2, -9.79]")):
        assert old in text, old
        text = text.replace(old, new, 1)
    (folder / "geometry.toml").write_text(text, encoding="utf-8")
    drive = (resources.folder("geometry") / "drive_train.toml").read_text(encoding="utf-8")
    drive = drive.replace("rotor_inertia = [", "rotor_inertia = [1e-4, 1e-4, 1e-4, 4e-5, 4e-5] # was [", 1)
    (folder / "drive_train.toml").write_text(drive, encoding="utf-8")
    return folder / "geometry.toml", folder / "drive_train.toml"


@pytest.fixture(scope="module")
def own(tmp_path_factory):
    folder = tmp_path_factory.mktemp("own_dynamics")
    geometry_file, drive_file = _own_files(folder)
    generate_machine(geometry_file, folder / "machine", drive_file, fmus=False)
    return folder / "machine", load_geometry(geometry_file), load_drive_train(drive_file)


def _expected(geometry, drive, z, rates, accels):
    force, zd, zdd = CasadiDynamics(Machine(geometry)).forces(z, np.array(rates), np.array(accels))
    d = drive.dynamics
    n = np.array(drive.motor_speed_per_actuator_speed())
    q_dot, q_ddot = zd[6:], zdd[6:]
    moving = np.where(np.abs(q_dot) > 1e-9, np.sign(q_dot), 0.0)
    torque = (force + np.array(d.rotor_inertia) * n ** 2 * q_ddot + np.array(d.viscous) * q_dot
              + np.array(d.coulomb) * moving) / n
    return force, torque


def test_the_command_line_on_a_machine_of_ones_own(own):
    folder, geometry, drive = own
    for pose, rates, accels in MOTIONS:
        run = subprocess.run([sys.executable, "-m", "gantrytau.cli", "--machine", str(folder), "dynamics", *map(str, pose),
                              "--rates", *map(str, rates), "--accels", *map(str, accels), "--json"],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        out = json.loads(run.stdout)
        z = np.array([*pose[:4], out["beta"], pose[4], *out["q"]])
        force, torque = _expected(geometry, drive, z, rates, accels)
        assert np.allclose(out["force"], force, rtol=1e-6, atol=1e-9)
        assert np.allclose(out["torque"], torque, rtol=1e-6, atol=1e-12)
        default = inverse_dynamics(pose, rates, accels)
        assert np.max(np.abs(np.array(default.force) - out["force"])) > 1.0  # its own masses, not the default's


def test_the_api_and_its_batch(own):
    folder, _, _ = own
    poses, rates, accels = (np.array([m[i] for m in MOTIONS]) for i in range(3))
    batch = inverse_dynamics_batch(poses, rates, accels, machine=folder)
    for i, (pose, rate, accel) in enumerate(MOTIONS):
        one = inverse_dynamics(pose, rate, accel, machine=folder)
        assert batch.status[i] == one.status == "ok"
        assert np.array_equal(batch.force[i], one.force) and np.array_equal(batch.torque[i], one.torque)
    python = inverse_dynamics_batch(poses, rates, accels, machine=folder, backend="python")
    assert np.allclose(python.force, batch.force, rtol=1e-12, atol=1e-9)
