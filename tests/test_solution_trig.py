"""The cosines and sines an IK solution keeps (gt_solution.trig, trig_angles; issue 10).

gt_jacobians, gt_limit_margins and gt_link_velocities take them from the solution instead of
computing them again, but only where they belong to the pose's alpha and gamma and the
solution's beta exactly. A solution changed after the IK, another pose or a solution made by
hand must give what computing them afresh gives, bit for bit; the IK's own solution the same
to rounding.
"""
from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest

from gantrytau.core import abi
from gantrytau.kinematics import c_backend

_Solution = c_backend.STRUCTURES["gt_solution"]
POSES = [(1.2, 0.8, 1.0, 0.2, 0.25), (0.6542, 0.7964, 1.0886, 0.0, 0.0), (1.5, 0.75, 0.9, -0.2, 0.15)]


@pytest.fixture(scope="module")
def library():
    return c_backend.default().library


def _pose(values):
    return (ctypes.c_double * 5)(*values)


def _solve(library, pose, track_from=None):
    solution, link = _Solution(), ctypes.c_int()
    if track_from is None:
        status = library.gt_ik(_pose(pose), 0, ctypes.byref(solution), ctypes.byref(link))
    else:
        status = library.gt_ik_track(_pose(pose), 0, track_from, ctypes.byref(solution), ctypes.byref(link))
    assert status == abi.STATUS["ok"]
    return solution


def _by_hand(solution):
    """The same beta and q, nothing kept (as a caller who zeroed the struct and set them)."""
    return _Solution(solution.beta, solution.q, solution.mode)


def _outputs(library, pose, solution):
    j5, j6, margins = (ctypes.c_double * 25)(), (ctypes.c_double * 30)(), (ctypes.c_double * abi.LIMIT_COUNT)()
    rates = (ctypes.c_double * 5)(0.05, -0.02, 0.01, 0.1, -0.05)
    beta_dot, q_dot, lengths = ctypes.c_double(), (ctypes.c_double * 5)(), (ctypes.c_double * 6)()
    joints = [(ctypes.c_double * 18)() for _ in range(3)]
    statuses = (library.gt_jacobians(_pose(pose), ctypes.byref(solution), j5, j6),
                library.gt_limit_margins(_pose(pose), ctypes.byref(solution), margins, None),
                library.gt_link_velocities(_pose(pose), ctypes.byref(solution), rates, ctypes.byref(beta_dot), q_dot,
                                           *joints, lengths))
    values = np.array([*j5, *j6, *margins, beta_dot.value, *q_dot, *(v for j in joints for v in j), *lengths])
    return statuses, values


_MARGINS = slice(55, 55 + abi.LIMIT_COUNT)   # in _outputs' values, after J5x5 and J5x6


def _assert_close(values, fresh):
    """Equal to rounding; a cone's margin to 1e-7 rad: its angle is the arc cosine of a cosine near 1
    (a link near its cone's axis), where 1e-16 in the cosine is ~1e-8 in the angle."""
    others = np.ones(len(values), bool)
    others[_MARGINS] = False
    assert np.abs(values[others] - fresh[others]).max() <= 1e-12 * max(1.0, np.abs(fresh[others]).max())
    assert np.abs(values[_MARGINS] - fresh[_MARGINS]).max() <= 1e-7


@pytest.mark.parametrize("track", [False, True])
def test_the_kept_trig_gives_what_computing_it_gives(library, track):
    for pose in POSES:
        solution = _solve(library, pose, 0.3 if track else None)
        kept = np.frombuffer(solution.trig, dtype=float)
        assert np.array_equal(np.frombuffer(solution.trig_angles, dtype=float), [pose[3], pose[4], solution.beta])
        expected = [math.cos(pose[3]), math.sin(pose[3]), math.cos(pose[4]), math.sin(pose[4]),
                    math.cos(solution.beta), math.sin(solution.beta)]
        assert np.abs(kept - expected).max() <= 1e-15
        statuses, values = _outputs(library, pose, solution)
        fresh_statuses, fresh = _outputs(library, pose, _by_hand(solution))
        assert statuses == fresh_statuses == (0, 0, 0)
        _assert_close(values, fresh)


def test_a_solution_changed_or_at_another_pose_has_its_trig_computed_afresh(library):
    pose = POSES[0]
    solution = _solve(library, pose)
    moved_beta = _Solution.from_buffer_copy(solution)
    moved_beta.beta += 1e-9
    # (pose, solution, whether the kept trig belongs to them): only X moved, it still does
    cases = [(pose, moved_beta, False),                                  # beta changed after the IK
             ((*pose[:3], pose[3] + 1e-9, pose[4]), solution, False),    # another alpha
             ((*pose[:4], pose[4] - 1e-9), solution, False),             # another gamma
             ((pose[0] + 1e-3, *pose[1:]), solution, True)]
    for at, given, belongs in cases:
        statuses, values = _outputs(library, at, given)
        fresh_statuses, fresh = _outputs(library, at, _by_hand(given))
        assert statuses == fresh_statuses
        if belongs:
            _assert_close(values, fresh)
        else:
            assert np.array_equal(values, fresh)


def test_kept_values_that_are_not_cosines_and_sines_are_not_used(library):
    pose = POSES[2]
    solution = _solve(library, pose)
    for index in range(6):
        spoiled = _Solution.from_buffer_copy(solution)
        spoiled.trig[index] *= 1.5   # the key still matches, the pair is no longer a unit vector
        assert np.array_equal(_outputs(library, pose, spoiled)[1], _outputs(library, pose, _by_hand(solution))[1])


def test_a_failed_ik_keeps_nothing(library):
    solution, link = _Solution(), ctypes.c_int()
    status = library.gt_ik(_pose((9.0, 0.8, 1.0, 0.0, 0.0)), 0, ctypes.byref(solution), ctypes.byref(link))
    assert status != abi.STATUS["ok"]
    assert not any(solution.trig) and not any(solution.trig_angles)
