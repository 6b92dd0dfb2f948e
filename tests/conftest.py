"""Shared fixtures: the default geometry, an independent numpy model, random reachable poses."""
from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

# Property tests: a short, deterministic run by default (CI); `make property` runs the long one.
settings.register_profile("ci", max_examples=200, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=20000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

from gantrytau.kinematics.api import Kinematics
from gantrytau.model.geometry import LINK_NAMES, load_geometry

# the files that take minutes (the wheel built and installed, the capacity copy, a machine
# folder built with CMake, the FMUs): first, so that on several workers (make test: pytest-xdist,
# a file per worker) none of them starts last and holds the run up alone
LONGEST_FIRST = ("test_wheel.py", "test_abi.py", "test_generate.py", "test_fmu.py", "test_hostile_geometry.py",
                 "test_hostile_fmu.py", "test_fused_multiply_add.py")


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: each file's own order kept

HOME = (0.6542, 0.7964, 1.0886, 0.0, 0.0)


def rotation(alpha, beta, gamma):
    """R = Rx(alpha) Rz(gamma) Ry(beta), written out again here from docs/model.md#frames."""
    ca, sa, cb, sb, cg, sg = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta), np.cos(gamma), np.sin(gamma)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    rz = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    return rx @ rz @ ry


class ReferenceModel:
    """Link lengths from (pose6, q), with nothing taken from derive/ or generated/."""

    def __init__(self, geometry):
        self.platform = {n: np.array([float(v) for v in geometry.link(n).platform_offset]) for n in LINK_NAMES}
        self.base = {n: np.array([float(v) for v in geometry.link(n).base_offset]) for n in LINK_NAMES}
        self.cart = {n: geometry.link(n).cart for n in LINK_NAMES}
        self.fixed = {n: float(geometry.link(n).length) for n in LINK_NAMES if not geometry.link(n).telescopic}

    def lengths(self, pose6, q):
        x, y, z, alpha, beta, gamma = pose6
        r = rotation(alpha, beta, gamma)
        out = {}
        for n in LINK_NAMES:
            kp = r @ self.platform[n] + np.array([x, y, z])
            kb = self.base[n] + np.array([q[self.cart[n] - 1], 0.0, 0.0])
            out[n] = float(np.linalg.norm(kp - kb))
        return out

    def length_errors(self, pose6, q):
        lengths = self.lengths(pose6, q)
        target = dict(self.fixed, C=q[3], F=q[4])
        return {n: lengths[n] - target[n] for n in LINK_NAMES}


@pytest.fixture(scope="session")
def geometry():
    return load_geometry()


@pytest.fixture(scope="session")
def reference(geometry):
    return ReferenceModel(geometry)


# The kinematics tests solve the mechanism: its IK without the geometry's [limits] (which
# refuse solutions past a cart's track end, a joint's cone or a collision), as every test did
# before the machine had limits; tests/test_limits.py tests the limits themselves.
@pytest.fixture(scope="session")
def c_kinematics():
    return Kinematics("c", limits=False)


@pytest.fixture(scope="session")
def py_kinematics():
    return Kinematics("python", limits=False)


@pytest.fixture(scope="session")
def random_poses(c_kinematics):
    """1000 reachable poses (principal mode 000 solvable) around the SHORT PATH's workspace."""
    rng = np.random.default_rng(20261212)
    poses = []
    while len(poses) < 1000:
        pose = (rng.uniform(0.3, 1.9), rng.uniform(0.6, 1.0), rng.uniform(0.65, 1.2),
                rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))
        if c_kinematics.ik(pose).status == "ok":
            poses.append(tuple(float(v) for v in pose))
    return poses


_FMPY_LOGGERS: list = []  # every logger handed to fmpy's proxy stays alive: the proxy keeps it in a global


def proxy_fmi2_logger(callbacks) -> None:
    """Route FMI 2 logging through fmpy's formatting proxy to callbacks.logger, kept alive."""
    from ctypes import byref

    from fmpy.logging import addLoggerProxy

    addLoggerProxy(byref(callbacks))
    _FMPY_LOGGERS.append(callbacks)


def restore_fmpy_logging() -> None:
    """fmpy's FMI 2 logger proxy keeps the last logger it was given in a global, and fmpy's default
    callbacks log through it: after a test module that gave it its own, point it back to fmpy's
    printLogMessage (what tests that read the FMU's messages on stdout expect)."""
    from fmpy.fmi2 import fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, printLogMessage

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(printLogMessage)
    proxy_fmi2_logger(callbacks)
