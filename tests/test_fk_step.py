"""FK's Newton step in 3x3 blocks (C's gt_newton_step6, Python's solver._newton_step6): it solves
what elimination solved, falls back to elimination where its blocks are ill conditioned, and the
two twins give the same FK bit for bit (with a compiler that would fuse: test_fused_multiply_add.py)."""
import subprocess
from pathlib import Path

import numpy as np
import pytest

from gantrytau.kinematics import python_twin as solver

ROOT = Path(__file__).resolve().parent.parent


def test_the_c_blocks_solve_what_elimination_solves_and_fall_back_where_they_cannot(tmp_path):
    binary = tmp_path / "fk_step_blocks"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wshadow",
                    "-I", str(ROOT / "generated" / "c"), str(ROOT / "tests" / "c" / "fk_step_blocks.c"), "-lm",
                    "-o", str(binary)], check=True)
    result = subprocess.run([str(binary), "200000", "20261215"], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout
    lines = dict(line.split(": ", 1) for line in result.stdout.splitlines())
    assert set(lines) == {"well", "tripod", "schur"}
    for kind, line in lines.items():
        cases, failures, by_blocks = (int(part.split()[0]) for part in line.split(", "))
        assert cases == 200000 and failures == 0, (kind, line)
        # the singular blocks always fall back; random ones mostly go by the blocks
        assert (by_blocks > 150000) if kind == "well" else (by_blocks == 0), (kind, line)


def _random_systems(rng, n):
    return [(rng.uniform(-1, 1, (6, 6)), rng.uniform(-1, 1, 6)) for _ in range(n)]


def test_the_python_blocks_solve_random_systems():
    rng = np.random.default_rng(20261215)
    by_blocks = 0
    for a, b in _random_systems(rng, 2000):
        x = solver._newton_step6(a.tolist(), b.tolist())
        assert x is not None
        residual = np.max(np.abs(a @ np.array(x) - b))
        assert residual <= 1e-11 * (np.max(np.sum(np.abs(a), axis=1)) * np.max(np.abs(x)) + np.max(np.abs(b)))
        by_blocks += x != solver._solve6(a.tolist(), b.tolist())
    assert by_blocks > 1500


def test_the_python_blocks_fall_back_to_elimination_where_a_block_is_singular():
    rng = np.random.default_rng(7)
    for a, b in _random_systems(rng, 500):
        tripod = a.copy()
        tripod[2, :3] = tripod[0, :3]      # links A and C alike in X, Y, Z: the position block singular
        schur = a.copy()
        schur[4] = schur[1]                # links B and E alike: the whole singular
        for m in (tripod, schur):
            assert solver._newton_step6(m.tolist(), b.tolist()) == solver._solve6(m.tolist(), b.tolist())


def test_c_and_python_fk_are_the_same_bit_for_bit(random_poses, c_kinematics, py_kinematics):
    rng = np.random.default_rng(3)
    solved = 0
    for pose in random_poses[:300]:
        s = c_kinematics.ik(pose).solutions[0]
        exact = (*pose[:4], s.beta, pose[4])
        for spread in (0.0, 1e-3, 0.05, 0.3):  # a warm start, and guesses farther off
            guess = tuple(float(v) for v in np.array(exact) + spread * rng.uniform(-1, 1, 6))
            c, python = c_kinematics.fk(s.q, guess), py_kinematics.fk(s.q, guess)
            assert (c.status, c.pose, c.iterations) == (python.status, python.pose, python.iterations), (pose, guess)
            solved += c.status == "ok"
    assert solved >= 1000  # of 1200: the far guesses may fail alike
