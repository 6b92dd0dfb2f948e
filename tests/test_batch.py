"""Batches (gantrytau_batch.h, Kinematics.*_batch): each row's answer is the single-pose
function's, bit for bit, for any thread count; the pure-Python batch gives the same to 1e-12;
bad arrays are a UserError naming the shape, bad C arguments GT_INVALID_INPUT."""
import ctypes
import math

import numpy as np
import pytest

from gantrytau.kinematics.backends import c_library
from gantrytau.core import abi
from gantrytau.kinematics.api import Kinematics
from gantrytau.core.errors import UserError

OK = abi.STATUS["ok"]


def _poses(n=240, seed=7):
    """Reachable poses of the box the shipped paths live in, a few unreachable, NaN and out of range."""
    rng = np.random.default_rng(seed)
    poses = np.column_stack([rng.uniform(0.6, 1.7, n), rng.uniform(0.70, 0.90, n), rng.uniform(0.74, 1.10, n),
                             rng.uniform(-0.25, 0.25, n), rng.uniform(-0.25, 0.25, n)])
    poses[5] = (1.0, 0.8, 5.0, 0.0, 0.0)       # unreachable
    poses[17, 2] = math.nan                      # invalid input
    poses[31, 0] = 2 * abi.MAX_LENGTH            # out of range
    return poses


def _track(n=200):
    """1 ms steps at 50 mm/s along X, turning slowly: a trajectory for tracking and warm FK."""
    t = np.arange(n) * 1e-3
    return np.column_stack([0.8 + 0.05 * t, np.full(n, 0.8), np.full(n, 1.0), 0.1 * t, -0.05 * t])


@pytest.fixture(scope="module")
def c():
    return Kinematics("c")


def test_ik_batch_is_the_single_pose_ik_row_by_row(c):
    poses = _poses()
    for mode in ("000", "011", "101"):
        batch = c.ik_batch(poses, mode, threads=1)
        for i, pose in enumerate(poses):
            single = c.ik(pose, mode)
            assert batch.status_names()[i] == single.status
            if single.status == "ok":
                solution = single.solutions[0]
                assert (batch.beta[i], tuple(batch.q[i]), batch.mode[i]) == (solution.beta, solution.q,
                                                                             int(solution.mode, 2))
            else:
                assert batch.beta[i] == 0.0 and not batch.q[i].any()
    statuses = set(c.ik_batch(poses).status_names())
    assert {"ok", "unreachable", "invalid_input"} <= statuses


def test_every_thread_count_gives_the_same_arrays(c):
    poses = _poses(301)
    one = c.ik_batch(poses, threads=1)
    every = c.ik_batch(poses, all_solutions=True, threads=1)
    jacobians = c.jacobian_batch(poses, threads=1)
    for threads in (2, 3, 7, 64, 1000):
        for a, b in ((one, c.ik_batch(poses, threads=threads)),
                     (every, c.ik_batch(poses, all_solutions=True, threads=threads)),
                     (jacobians, c.jacobian_batch(poses, threads=threads))):
            for name in a.__dataclass_fields__:
                assert np.array_equal(getattr(a, name), getattr(b, name)), (threads, name)


def test_all_solutions_batch_is_ik_all_row_by_row(c):
    poses = _poses(60)
    batch = c.ik_batch(poses, all_solutions=True, threads=2)
    for i, pose in enumerate(poses):
        single = c.ik(pose, all_solutions=True)
        assert batch.status_names()[i] == single.status and batch.count[i] == len(single.solutions)
        for j, solution in enumerate(single.solutions):
            assert (batch.beta[i, j], tuple(batch.q[i, j]), batch.mode[i, j]) == (solution.beta, solution.q,
                                                                                 int(solution.mode, 2))


def test_tracking_batch_follows_the_trajectory_from_the_beta_before(c):
    poses = _track()
    batch = c.ik_batch(poses, "000", near_beta=0.6)
    beta = 0.6
    for i, pose in enumerate(poses):
        single = c.ik(pose, "000", near_beta=beta)
        assert single.status == "ok" and batch.beta[i] == single.solutions[0].beta
        assert tuple(batch.q[i]) == single.solutions[0].q
        beta = single.solutions[0].beta


def test_jacobian_batch_is_the_single_pose_jacobian(c):
    poses = _poses(80)
    batch = c.jacobian_batch(poses, threads=2)
    for i, pose in enumerate(poses):
        single = c.jacobian(pose)
        assert batch.status_names()[i] == single.status
        assert np.array_equal(batch.j5x5[i], np.array(single.j5x5)) and np.array_equal(batch.j5x6[i],
                                                                                       np.array(single.j5x6))


def test_fk_batch_warm_starts_from_the_pose_before(c):
    poses = _track()
    q = c.ik_batch(poses, near_beta=0.6).q
    batch = c.fk_batch(q)
    guess = None
    for i in range(len(q)):
        single = c.fk(q[i], guess)
        assert batch.status_names()[i] == single.status and tuple(batch.pose[i]) == single.pose
        assert batch.iterations[i] == single.iterations
        guess = single.pose
    assert np.abs(batch.pose[:, [0, 1, 2, 3, 5]] - poses).max() < 1e-9


def test_constraints_batch_is_the_single_pose_constraints(c):
    poses = _track(30)
    solved = c.ik_batch(poses, near_beta=0.6)
    poses6 = np.column_stack([poses[:, :4], solved.beta, poses[:, 4]])
    status, phi, dpose, dq = c.constraints_batch(poses6, solved.q, threads=3)
    for i in range(len(poses)):
        single = c.constraints(poses6[i], solved.q[i])
        assert single[0] == "ok" == abi.STATUS_NAMES[status[i]]
        assert np.array_equal(phi[i], single[1]) and np.array_equal(dpose[i], single[2])
        assert np.array_equal(dq[i], single[3])
    assert np.abs(phi).max() < 1e-9


def test_the_python_batch_agrees_with_the_c_batch():
    poses = _poses(60)
    c, python = Kinematics("c"), Kinematics("python")
    for kind in ({}, {"all_solutions": True}):
        a, b = c.ik_batch(poses, **kind), python.ik_batch(poses, **kind)
        assert np.array_equal(a.status, b.status) and np.array_equal(a.mode, b.mode)
        assert np.abs(a.q - b.q).max() <= 1e-12 and np.abs(a.beta - b.beta).max() <= 1e-12
    a, b = c.jacobian_batch(poses), python.jacobian_batch(poses)
    assert np.array_equal(a.status, b.status) and np.abs(a.j5x6 - b.j5x6).max() <= 1e-12
    q = c.ik_batch(_track(), near_beta=0.6).q
    a, b = c.fk_batch(q), python.fk_batch(q)
    assert np.array_equal(a.status, b.status) and np.abs(a.pose - b.pose).max() <= 1e-12


def test_empty_batches_give_empty_arrays(c):
    batch = c.ik_batch(np.zeros((0, 5)))
    assert batch.q.shape == (0, 5) and batch.status.shape == (0,)
    assert c.ik_batch([], all_solutions=True).q.shape == (0, abi.MAX_SOLUTIONS, 5)
    assert c.fk_batch(np.zeros((0, 5))).pose.shape == (0, 6)


@pytest.mark.parametrize("poses,message", [
    (np.zeros((3, 4)), r"\(N, 5\) array .* got shape \(3, 4\)"),
    (np.zeros(5), r"got shape \(5,\)"),
    ([["a", 1, 2, 3, 4]], "of numbers"),
])
def test_a_badly_shaped_array_is_a_user_error_naming_the_shape(c, poses, message):
    with pytest.raises(UserError, match=message):
        c.ik_batch(poses)


@pytest.mark.parametrize("threads", [0, -1, 1.5, True, "2"])
def test_a_bad_thread_count_is_a_user_error(c, threads):
    with pytest.raises(UserError, match="threads must be a positive whole number"):
        c.ik_batch(np.zeros((1, 5)), threads=threads)


def test_the_c_batch_functions_refuse_bad_arguments_and_write_nothing(c):
    library = c_library(c.machine).library
    from gantrytau.kinematics.c_backend import STRUCTURES

    status = (ctypes.c_int * 2)(99, 99)
    rows = ((ctypes.c_double * 5) * 2)()
    out = (STRUCTURES["gt_solution"] * 2)()
    link = (ctypes.c_int * 2)()
    invalid = abi.STATUS["invalid_input"]
    assert library.gt_ik_batch(rows, -1, 0, 1, out, status, link) == invalid
    assert library.gt_ik_batch(rows, 2, 0, -1, out, status, link) == invalid
    assert library.gt_ik_batch(None, 2, 0, 1, out, status, link) == invalid
    assert library.gt_ik_batch(rows, 2, 0, 1, out, None, link) == invalid
    assert library.gt_ik_track_batch(rows, 2, 0, 0.0, out, status, None) == invalid
    assert library.gt_fk_track_batch(None, 2, None, None, None, status) == invalid
    assert library.gt_jacobians_batch(rows, None, 2, 1, None, None, status) == invalid
    assert library.gt_constraints_batch(None, None, 2, 1, None, None, None, status) == invalid
    assert list(status) == [99, 99]  # nothing written
    assert library.gt_ik_batch(None, 0, 0, 1, None, None, None) == OK  # nothing to do


def test_the_principal_fast_path_equals_the_full_search(tmp_path):
    """gt_ik polishes only the roots |W| < 1 nearest first; on 100,000 random poses x 8 modes its
    answers are byte for byte those of the search over every root that it replaced."""
    import subprocess
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    binary = tmp_path / "principal"
    # the mechanism alone (-DGT_HAS_LIMITS=0): the limits would refuse most of this box's poses
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-DGT_HAS_LIMITS=0",
                    "-I", str(root / "generated" / "c"),
                    str(root / "tests" / "c" / "principal_equals_full_search.c"), "-lm", "-o", str(binary)], check=True)
    result = subprocess.run([str(binary), "100000", "20261214"], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout
    assert "800000 cases, 0 differ" in result.stdout
    counts = dict(part.rsplit(" ", 1) for part in result.stdout.split("; ")[1].strip().split(", "))
    assert all(int(counts[name]) > 10000 for name in ("ok", "unreachable", "no_solution_for_mode")), counts


@pytest.mark.skipif(__import__("gantrytau.core.cpus").core.cpus.available_cpus() < 2, reason="a pool needs 2 CPUs")
def test_a_pool_is_kept_per_thread_count_and_gives_the_same_arrays(c):
    """Threaded batches run on the library's gt_pool (workers kept between calls), made once per
    thread count; its answers are those of one thread, batch after batch."""
    library = c_library(c.machine, c.limits)
    poses = _poses(301)
    one = c.ik_batch(poses, threads=1)
    first = c.ik_batch(poses, threads=2)
    pool = library._pool(2)
    assert pool is not None and library._pool(2) is pool
    for _ in range(5):
        again = c.ik_batch(poses, threads=2)
        for name in one.__dataclass_fields__:
            assert np.array_equal(getattr(one, name), getattr(first, name)), name
            assert np.array_equal(getattr(one, name), getattr(again, name)), name
    assert library._pool(2) is pool and library._pool(1) is None


def test_a_pool_serves_several_python_threads_at_once(c):
    """One batch runs on the pool at a time; the others start threads of their own (gt_run):
    every caller gets the 1-thread answer."""
    import threading

    poses = _poses(301)
    one = c.ik_batch(poses, all_solutions=True, threads=1)
    results, errors = [None] * 6, []

    def call(k):
        try:
            results[k] = c.ik_batch(poses, all_solutions=True, threads=2)
        except Exception as error:  # noqa: BLE001 (reported below)
            errors.append(error)

    callers = [threading.Thread(target=call, args=(k,)) for k in range(len(results))]
    for caller in callers:
        caller.start()
    for caller in callers:
        caller.join()
    assert not errors
    for result in results:
        for name in one.__dataclass_fields__:
            assert np.array_equal(getattr(one, name), getattr(result, name)), name


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs fork")
def test_a_forked_child_starts_a_pool_of_its_own(c):
    """The parent's pool workers are not in a forked child: its batches must not wait for them."""
    import multiprocessing

    poses = _poses(301)
    c.ik_batch(poses, threads=2)  # the parent's pool exists before the fork
    one = c.ik_batch(poses, threads=1)
    with multiprocessing.get_context("fork").Pool(1) as children:
        q, status = children.apply_async(_child_batch, (poses,)).get(timeout=120)
    assert np.array_equal(q, one.q) and np.array_equal(status, one.status)


def _child_batch(poses):
    batch = Kinematics("c").ik_batch(poses, threads=2)
    return batch.q, batch.status
