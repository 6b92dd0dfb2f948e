"""The principal solution, as docs/model.md#roots defines it: among the mode's complete solutions
with |beta| < pi/2, one inside the limits before one outside, then the smallest |beta|, and two
whose |beta| differ by less than PRINCIPAL_TIE_BETA taken by the sign of beta (+ first). So it
exists whenever the mode has such a solution, and a pose 1e-12 away gives the same one.

Checked against that definition applied to every solution (ik with all_solutions), in C and in
Python, on random poses and on the poses where the roots come in +-beta pairs (alpha = gamma = 0
of the default geometry), where "the smallest |beta|" alone is a tie that rounding decides."""
import math

import numpy as np
import pytest

from gantrytau.core.abi import SETTING
from gantrytau.kinematics.api import Kinematics

TIE = SETTING["PRINCIPAL_TIE_BETA"]
MODES = ("000", "001", "010", "111")
# where the workspace is, with the tilts the paths use (m, rad)
BOX = ((0.4, 1.8), (0.4, 1.1), (0.6, 1.4), (-0.5, 0.5), (-0.5, 0.5))
# the grid of the outside check that found the ties (0.04 m), at alpha = gamma = 0
TIE_GRID = [np.arange(lo, hi + 1e-9, 0.04) for lo, hi in BOX[:3]]


def _preferred(a, b) -> bool:
    if abs(abs(a.beta) - abs(b.beta)) < TIE:
        return a.beta > b.beta
    return abs(a.beta) < abs(b.beta)


def principal_by_definition(every, mode):
    """The principal solution of `mode` by the definition, from every solution of the pose."""
    candidates = [s for s in every.solutions if s.mode == mode and abs(s.beta) < 0.5 * math.pi]
    pool = [s for s in candidates if s.limit is None] or candidates
    best = None
    for s in pool:
        if best is None or _preferred(s, best):
            best = s
    return best


def _agrees(kinematics, pose, mode):
    """ik(pose, mode) is the definition's choice from ik(pose, all_solutions=True); returns
    whether the pose was a +-beta tie between candidates of different verdicts."""
    every = kinematics.ik(pose, all_solutions=True)
    expected = principal_by_definition(every, mode)
    result = kinematics.ik(pose, mode)
    where = f"{kinematics.backend} {pose} mode {mode}"
    if expected is None:
        assert result.status not in ("ok", "joint_limit", "collision"), (where, result)
        return False
    if expected.limit is None:
        assert result.status == "ok", (where, result, expected)
        assert result.solutions[0].beta == pytest.approx(expected.beta, abs=1e-12), where
        assert result.solutions[0].q == pytest.approx(expected.q, abs=1e-12), where
    else:
        assert result.status in ("joint_limit", "collision") and result.limit == expected.limit, (where, result)
    pair = [s for s in every.solutions if s.mode == mode and abs(abs(s.beta) - abs(expected.beta)) < TIE
            and s.beta != pytest.approx(expected.beta, abs=TIE)]
    return any((s.limit is None) != (expected.limit is None) for s in pair)


@pytest.fixture(scope="module", params=["c", "python"])
def kinematics(request):
    return Kinematics(request.param)


def test_the_principal_solution_is_the_definitions_at_random_poses(kinematics):
    rng = np.random.default_rng(27)
    n = 1500 if kinematics.backend == "c" else 150
    poses = np.column_stack([rng.uniform(lo, hi, n) for lo, hi in BOX])
    for i, pose in enumerate(poses):
        _agrees(kinematics, tuple(pose), MODES[i % len(MODES)])


def test_a_mode_whose_nearest_root_leaves_a_cart_short_takes_its_complete_root(kinematics):
    """Its smallest-|beta| root on side 0 leaves cart A short, and another root of mode 000 with
    |beta| < pi/2 is complete: the mode is reachable (it was reported unreachable, link A)."""
    pose = (0.7390779959516591, 0.9288424068711865, 0.7510934048453495, 0.4579460633024133, 0.44300504251084094)
    result = Kinematics(kinematics.backend, limits=False).ik(pose)
    assert result.status == "ok" and result.solutions[0].beta == pytest.approx(-1.552829, abs=1e-6)
    _agrees(Kinematics(kinematics.backend, limits=False), pose, "000")


def test_a_pose_where_the_roots_pair_up_gives_one_answer_under_rounding(kinematics):
    """At alpha = gamma = 0 the D/E equation is even in beta. 1.2542 1.0764 1.0486 is one of the
    cells where +beta keeps the limits and -beta breaks q3's: 1e-12 of gamma must not flip it."""
    answers = {kinematics.ik((1.2542, 1.0764, 1.0486, a, g)).status for a, g in
               ((0.0, 0.0), (0.0, 1e-12), (0.0, -1e-12), (1e-12, 0.0), (-1e-12, 1e-12))}
    assert answers == {"ok"}
    free = Kinematics(kinematics.backend, limits=False)
    betas = {free.ik((1.2542, 1.0764, 1.0486, 0.0, g)).solutions[0].beta for g in (0.0, 1e-12, -1e-12)}
    assert max(betas) - min(betas) < 1e-9 and min(betas) > 0  # the tie goes to + beta


def test_the_tied_cells_of_the_workspace_grid_follow_the_definition_and_do_not_flip():
    """Every cell of the 0.04 m grid at alpha = gamma = 0: the batch's principal solution is the
    definition's, and 1e-12 of gamma or alpha changes neither its status nor its beta."""
    c = Kinematics("c")
    x, y, z = np.meshgrid(*TIE_GRID, indexing="ij")
    flat = np.column_stack([x.ravel(), y.ravel(), z.ravel(), np.zeros(x.size), np.zeros(x.size)])
    at_zero = c.ik_batch(flat, threads=2)
    for column, step in ((4, 1e-12), (4, -1e-12), (3, 1e-12)):
        moved = flat.copy()
        moved[:, column] += step
        near = c.ik_batch(moved, threads=2)
        assert np.array_equal(near.status, at_zero.status), np.flatnonzero(near.status != at_zero.status)[:10]
        ok = at_zero.status == 0
        assert np.max(np.abs(near.beta[ok] - at_zero.beta[ok])) < 1e-9
    # the definition at the cells where two candidates tie and differ in their verdict
    differing = sum(_agrees(c, tuple(pose), "000") for pose in flat)
    assert differing >= 3, "the grid no longer reaches a tie of different verdicts: the test checks nothing there"


def test_python_gives_cs_principal_solution_at_the_tied_cells():
    c, python = Kinematics("c"), Kinematics("python")
    x, y, z = np.meshgrid(*TIE_GRID, indexing="ij")
    for pose in np.column_stack([x.ravel(), y.ravel(), z.ravel()])[::37]:
        pose = (*pose, 0.0, 0.0)
        a, b = c.ik(pose), python.ik(pose)
        assert (a.status, a.limit) == (b.status, b.limit), pose
        if a.status == "ok":
            assert a.solutions[0].beta == pytest.approx(b.solutions[0].beta, abs=1e-12), pose
