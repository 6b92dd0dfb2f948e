"""The accelerations of the mechanism (issue 28 item 2) against central differences in time of the
velocity kinematics (`Kinematics.velocities`, the generated link_velocities kernel) along
trajectories, on the default and the tilted machine, and `velocities --accels` on the command line."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from gantrytau.dynamics.accelerations import accelerations
from gantrytau.kinematics.api import Kinematics
from gantrytau.machine.generate import generate_machine
from gantrytau.model.rotation import rotation_matrix
from gantrytau.core import resources


@pytest.fixture(scope="module")
def tilted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tilted_accels") / "machine"
    generate_machine(resources.folder("geometry") / "tilted_example.toml", folder, fmus=False)
    return folder


def _trajectory(seed):
    rng = np.random.default_rng(seed)
    x0 = np.array([rng.uniform(0.8, 1.4), rng.uniform(0.74, 0.86), rng.uniform(0.85, 1.0),
                   rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15)])
    amplitude, omega = rng.uniform(0.02, 0.08, 5), rng.uniform(1.0, 3.0, 5)
    return (lambda t: x0 + amplitude * np.sin(omega * t), lambda t: amplitude * omega * np.cos(omega * t),
            lambda t: -amplitude * omega ** 2 * np.sin(omega * t))


def _omega(kinematics, x, xd, velocity):
    """The platform's angular velocity from R(t) by central differences (an independent route)."""
    h = 1e-6
    rs = []
    for s in (-h, h):
        r = kinematics.velocities(list(x + s * xd), list(xd))
        rs.append(np.array(rotation_matrix(r.pose[3], r.beta, r.pose[4])))
    r0 = np.array(rotation_matrix(velocity.pose[3], velocity.beta, velocity.pose[4]))
    w = (rs[1] - rs[0]) / (2 * h) @ r0.T
    return np.array([w[2, 1], w[0, 2], w[1, 0]])


@pytest.mark.parametrize("which", ["default", "tilted"])
def test_accelerations_against_differences_of_velocities(which, tilted):
    machine = None if which == "default" else tilted
    kinematics = Kinematics("python", machine=machine)
    worst = {}
    for seed in range(3):
        x, xd, xdd = _trajectory(seed)
        for t in (0.0, 0.7, 1.3):
            here = kinematics.velocities(list(x(t)), list(xd(t)))
            assert here.status == "ok"
            a = accelerations(kinematics.machine, x(t), here.beta, here.q, xd(t), xdd(t))
            h = 1e-5
            ahead = kinematics.velocities(list(x(t + h)), list(xd(t + h)))
            behind = kinematics.velocities(list(x(t - h)), list(xd(t - h)))

            def diff(field):
                return (np.array(getattr(ahead, field)) - np.array(getattr(behind, field))) / (2 * h)
            checks = {"q_ddot": (a.q_ddot, diff("q_dot")), "beta_ddot": ([a.beta_ddot], [(ahead.beta_dot - behind.beta_dot) / (2 * h)]),
                      "link angular": (a.link_angular_acceleration, diff("angular_velocity")),
                      "platform joints": (a.platform_joint_acceleration, diff("platform_joint_velocity")),
                      "base joints": (a.base_joint_acceleration, diff("base_joint_velocity")),
                      "platform omega": (a.platform_angular_velocity, _omega(kinematics, x(t), xd(t), here))}
            w_ahead = accelerations(kinematics.machine, x(t + h), ahead.beta, ahead.q, xd(t + h), xdd(t + h))
            w_behind = accelerations(kinematics.machine, x(t - h), behind.beta, behind.q, xd(t - h), xdd(t - h))
            checks["platform omega dot"] = (a.platform_angular_acceleration,
                                            (np.array(w_ahead.platform_angular_velocity)
                                             - np.array(w_behind.platform_angular_velocity)) / (2 * h))
            for name, (mine, numeric) in checks.items():
                worst[name] = max(worst.get(name, 0.0), float(np.max(np.abs(np.array(mine) - np.array(numeric)))))
    assert all(v < 1e-6 for v in worst.values()), worst


def test_velocities_accels_on_the_command_line():
    run = subprocess.run([sys.executable, "-m", "gantrytau.cli", "velocities", "1.0", "0.8", "1.0", "0.1", "-0.1",
                          "--rates", "0.1", "0", "-0.05", "0", "0.2", "--accels", "1", "0", "0.5", "0", "0", "--json"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert len(out["q_ddot"]) == 5 and len(out["platform_angular_acceleration"]) == 3
    assert set(out["links"]["C"]) >= {"angular_velocity", "angular_acceleration", "platform_joint_acceleration",
                                      "base_joint_acceleration"}
    plain = subprocess.run([sys.executable, "-m", "gantrytau.cli", "velocities", "1.0", "0.8", "1.0", "0.1", "-0.1",
                            "--rates", "0.1", "0", "-0.05", "0", "0.2", "--json"], capture_output=True, text=True)
    assert "q_ddot" not in json.loads(plain.stdout)  # without --accels the output is as before
