"""The Python twin on a machine with tilted tracks and encoder offsets (issue 27 item 1, step 3 of
design/general-geometry.md): its kernels generated for geometry/tilted_example.toml into a
temporary folder, then IK against FK, every solution against a brute-force search over beta
(tests/tilted_reference.py, numpy, no W polynomial), the Jacobian against finite differences of
the IK, tracking along track 3, and the general 3-DoF model with its locked readings.

(The kernels module is rendered here directly, without a machine folder.)"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

from gantrytau.codegen.render import render_all
from gantrytau.core.errors import UserError
from gantrytau.kinematics.python_twin import OK, PythonSolver
from gantrytau.kinematics.three_dof import General3DoF, SimplifiedParameters
from gantrytau.machine.folder import import_kernels
from tilted_reference import D, GEOMETRY, O, brute_force_ik, phis


@pytest.fixture(scope="module")
def modules(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tilted_machine")
    rendered = render_all(GEOMETRY)
    out = {}
    for name in ("kernels", "kernels_3dof"):
        path = folder / f"{name}.py"
        path.write_text(rendered[f"python/{name}.py"], encoding="utf-8")
        out[name] = import_kernels(path, f"{GEOMETRY.content_hash()}_{name}")
    assert out["kernels"].GEOMETRY_HASH == GEOMETRY.content_hash()
    return out


@pytest.fixture(scope="module")
def solver(modules):
    return PythonSolver(modules["kernels"], limits=False)


def _poses(seed, count):
    rng = random.Random(seed)
    return [[rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10),
             rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25)] for _ in range(count)]


@pytest.mark.parametrize("seed", [11, 12])
def test_all_solutions_against_a_brute_force_search(solver, seed):
    for p5 in _poses(seed, 3):
        status, _, solutions = solver.ik_all(p5)
        reference = brute_force_ik(p5)
        assert status == OK and len(solutions) == len(reference) > 0
        for beta, q, _ in solutions:
            assert max(abs(phis([*p5[:3], p5[3], beta, p5[4]], q))) < 1e-12
            best = min(reference, key=lambda r: abs(r[0][4] - beta) + sum(abs(a - b) for a, b in zip(r[1], q)))
            assert abs(best[0][4] - beta) < 1e-9
            assert np.allclose(best[1], q, rtol=0, atol=1e-9), (p5, beta, q, best)


def test_ik_then_fk(solver):
    count = 0
    for p5 in _poses(13, 4):
        _, _, solutions = solver.ik_all(p5)
        for beta, q, _ in solutions:
            pose6 = [*p5[:3], p5[3], beta, p5[4]]
            guess = list(np.array(pose6) + [2e-3, -1e-3, 1e-3, 5e-3, -5e-3, 5e-3])
            status, found, _ = solver.fk(q, guess)
            assert status == OK
            assert max(abs(a - b) for a, b in zip(found, pose6)) < 1e-9
            count += 1
    assert count >= 16
    # from the home pose (FK's own start) to a pose near it, on the principal branch
    home = list(solver.kernels.HOME_POSE5)
    near = [home[0] + 0.05, home[1] - 0.02, home[2] + 0.03, home[3] + 0.02, home[4] - 0.01]
    status, _, (beta, q, _) = solver.ik(near)
    assert status == OK
    status, found, _ = solver.fk(q)
    assert status == OK and max(abs(a - b) for a, b in zip(found, [*near[:3], near[3], beta, near[4]])) < 1e-9


def test_principal_ik_and_its_jacobian(solver):
    p5 = [1.0, 0.8, 0.9, 0.05, -0.05]
    status, _, (beta, q, mode) = solver.ik(p5)
    assert status == OK and mode == 0
    status, j5, _ = solver.jacobians(p5, beta, q)
    assert status == OK
    h = 1e-6
    for col in range(5):
        plus = solver.ik([v + h * (i == col) for i, v in enumerate(p5)])[2][1]
        minus = solver.ik([v - h * (i == col) for i, v in enumerate(p5)])[2][1]
        fd = (np.array(plus) - np.array(minus)) / (2 * h)
        assert np.allclose(np.array(j5)[:, col], fd, rtol=0, atol=1e-6)
    assert max(abs(np.array(j5)[:, 0] - [1, 1, 1, 0, 0])) > 1e-4  # tilted: not the ideal X column


def test_tracking_along_track_3(solver):
    p5 = [1.0, 0.8, 0.9, 0.05, -0.05]
    _, _, (beta, q, mode) = solver.ik(p5)
    for lam in (0.01, 0.1, 0.3):
        moved = [p5[0] + lam * D[3][0], p5[1] + lam * D[3][1], p5[2] + lam * D[3][2], p5[3], p5[4]]
        status, _, (beta2, q2, mode2) = solver.ik_track(moved, mode, beta)
        assert status == OK and mode2 == mode
        assert abs(beta2 - beta) < 1e-11 and abs(q2[2] - q[2] - lam) < 1e-11


def test_general_three_dof_with_locked_readings(modules):
    model = General3DoF(modules["kernels_3dof"])
    kernels = modules["kernels_3dof"]
    assert kernels.LOCKED_READING_C == pytest.approx(float(GEOMETRY.link("C").locked_length) - O[4])
    assert kernels.LOCKED_READING_F == pytest.approx(float(GEOMETRY.link("F").locked_length) - O[5])
    pose = (1.0, 0.8, 0.9)
    result = model.ik(pose)
    assert result.status == "ok"
    solution = result.solutions[0]
    full = model.solver.ik([*pose, 0.0, 0.0])[2]
    assert max(abs(phis([*pose, 0.0, solution.beta, 0.0], full[1]))) < 1e-12
    fk = model.fk(solution.q)
    assert fk.status == "ok" and max(abs(a - b) for a, b in zip(fk.pose, pose)) < 1e-9
    with pytest.raises(UserError, match="simplified 3-DoF model"):
        SimplifiedParameters.from_geometry(GEOMETRY)
    assert math.isfinite(solution.beta)


def test_the_model_checks_on_tilted_tracks(solver):
    """geometry_check's own model (numpy, and the CasADi derivation) finds the twin's home solution
    on the tilted machine, and check_geometry_model passes it (the refusal of a non-ideal machine is
    gone with design step 6)."""
    from gantrytau.derive import geometry_check

    geometry_check._check_distinct_joints(GEOMETRY)
    geometry_check._check_arm3_triangle(GEOMETRY)
    geometry_check._check_reach(GEOMETRY)
    home = geometry_check._solve_home(GEOMETRY)
    status, _, (beta, q, mode) = solver.ik(list(solver.kernels.HOME_POSE5))
    assert status == OK and mode == 0
    assert abs(home.beta - beta) < 1e-12 and np.allclose(home.q, q, rtol=0, atol=1e-12)
    assert max(abs(phis([*solver.kernels.HOME_POSE5[:4], beta, solver.kernels.HOME_POSE5[4]], home.q))) < 1e-12
    checked = geometry_check.check_geometry_model(GEOMETRY)
    assert abs(checked.beta - beta) < 1e-12 and np.allclose(checked.q, q, rtol=0, atol=1e-12)
