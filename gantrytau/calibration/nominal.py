"""The nominal machine's inverse kinematics with every limit, for choosing measurement poses: the
default machine's library when the geometry is the shipped one, else the Python twin over
kernels rendered for the geometry (a few seconds; nothing is left on disk)."""
from __future__ import annotations

import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from gantrytau.model.geometry import Geometry

# pose5 -> (ok, beta, q) of the principal solution inside every limit
InverseKinematics = Callable[[list], tuple[bool, float, list]]


def nominal_inverse(geometry: Geometry) -> InverseKinematics:
    from gantrytau.machine.machine import default_machine

    if geometry.content_hash() == default_machine().kernels.GEOMETRY_HASH:
        from gantrytau.kinematics.api import Kinematics

        kinematics = Kinematics()

        def solve(pose5):
            result = kinematics.ik(list(pose5))
            if result.status != "ok":
                return False, 0.0, []
            return True, result.solutions[0].beta, list(result.solutions[0].q)
        return solve
    return _twin_inverse(geometry)


def _twin_inverse(geometry: Geometry) -> InverseKinematics:
    from gantrytau.codegen.render import render_all
    from gantrytau.kinematics.python_twin import OK, PythonSolver
    from gantrytau.machine.folder import import_kernels

    rendered = render_all(geometry)
    with tempfile.TemporaryDirectory(prefix="gantrytau-nominal-") as folder:
        path = Path(folder) / "kernels.py"
        path.write_text(rendered["python/kernels.py"], encoding="utf-8")
        solver = PythonSolver(import_kernels(path, f"calibration_{geometry.content_hash()}"))

    def solve(pose5):
        status, _, solution = solver.ik(list(pose5))
        if status != OK:
            return False, 0.0, []
        return True, float(solution[0]), [float(v) for v in solution[1]]
    return solve


def candidate_poses(geometry: Geometry, count: int, rng: np.random.Generator, inverse: InverseKinematics,
                    half_widths=(0.55, 0.12, 0.2, 0.25, 0.25), centre=None):
    """`count` random poses in a box about the home pose (or `centre`) that the nominal machine
    reaches inside every limit: poses5 (count, 5), beta (count,), readings q (count, 5)."""
    centre = np.array([float(v) for v in geometry.home_pose] if centre is None else centre, dtype=float)
    poses, betas, readings = [], [], []
    attempts = 0
    while len(poses) < count:
        attempts += 1
        if attempts > 200 * count + 1000:
            raise RuntimeError(f"found only {len(poses)} of {count} reachable poses about {centre.tolist()}")
        pose = centre + rng.uniform(-1.0, 1.0, 5) * np.asarray(half_widths)
        ok, beta, q = inverse(pose)
        if ok:
            poses.append(pose)
            betas.append(beta)
            readings.append(q)
    return np.array(poses), np.array(betas), np.array(readings)
