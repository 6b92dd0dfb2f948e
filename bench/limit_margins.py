"""The smallest margin of every limit of the default geometry over what its defaults were
chosen to contain: both shipped paths every 10 ms (tracking IK, as the pre-flight) and a grid
of the box X 0.6-1.7, Y 0.70-0.90, Z 0.74-1.10 m, alpha, gamma within +-0.25 rad (23 x 5 x 10
x 7 x 7 = 56,350 poses, its faces included), on the principal mode-000 branch.

The poses are solved without the limits (Kinematics(limits=False): a pose past one would
otherwise have no solution to measure), then every margin is measured at each solution
(gt_limit_margins_batch): positive inside, m (ranges, clearances) or rad (cones). Run:
.venv/bin/python bench/limit_margins.py
"""
from __future__ import annotations

import math

import numpy as np

from gantrytau.core import abi
from gantrytau.kinematics.api import Kinematics
from gantrytau.path.program import PATHS, load_path_program
from gantrytau.path.planner import make_trajectory
from gantrytau.path.preflight import sample_times

BOX = ((0.6, 1.7, 23), (0.70, 0.90, 5), (0.74, 1.10, 10), (-0.25, 0.25, 7), (-0.25, 0.25, 7))


def path_solutions(kinematics: Kinematics, name: str):
    trajectory = make_trajectory(load_path_program(PATHS / f"{name}.toml"))
    poses = np.array([trajectory.evaluate(t)[0] for t in sample_times(trajectory.total_time, 0.01)])
    batch = kinematics.ik_batch(poses[1:], near_beta=kinematics.ik(poses[0]).solutions[0].beta)
    first = kinematics.ik_batch(poses[:1])
    return poses, np.concatenate([first.status, batch.status]), np.concatenate([first.beta, batch.beta]), \
        np.vstack([first.q, batch.q])


def box_solutions(kinematics: Kinematics):
    axes = [np.linspace(lo, hi, n) for lo, hi, n in BOX]
    poses = np.array(np.meshgrid(*axes, indexing="ij")).reshape(5, -1).T
    batch = kinematics.ik_batch(poses)
    return poses, batch.status, batch.beta, batch.q


def main() -> None:
    kinematics = Kinematics("c", limits=False)
    names = [abi.LIMIT_LABELS[code] for code in range(abi.LIMIT_COUNT)]
    exempt = set(kinematics.machine.geometry.limits.collision_exempt)
    sets = {"short_path": path_solutions(kinematics, "short_path"), "long_path": path_solutions(kinematics, "long_path"),
            "box": box_solutions(kinematics)}
    smallest = {}
    for label, (poses, status, beta, q) in sets.items():
        solved = status == abi.STATUS["ok"]
        margins = kinematics.limit_margins_batch(poses[solved], beta[solved], q[solved]).margins
        smallest[label] = margins.min(axis=0)
        print(f"{label}: {int(solved.sum())} of {len(poses)} poses solved")
    print(f"{'limit':<12} " + " ".join(f"{label:>11}" for label in sets) + "   (smallest margin: mm, or deg for a cone)")
    for code, name in enumerate(names):
        cone = abi.FIRST_COLLISION_LIMIT > code >= 5
        values = [smallest[label][code] * (180.0 / math.pi if cone else 1000.0) for label in sets]
        note = "  exempt (measured, not checked)" if name in exempt else ""
        print(f"{name:<12} " + " ".join(f"{v:11.1f}" for v in values) + note)
    lengths = [c for c, n in enumerate(names) if n not in exempt and not 5 <= c < abi.FIRST_COLLISION_LIMIT]
    cones = list(range(5, abi.FIRST_COLLISION_LIMIT))
    least_length = min(min(smallest[label][lengths]) for label in sets)
    least_cone = min(min(smallest[label][cones]) for label in sets)
    print(f"smallest margin of every checked limit: {1000.0 * least_length:.1f} mm (ranges, clearances), "
          f"{math.degrees(least_cone):.1f} deg (cones)")


if __name__ == "__main__":
    main()
