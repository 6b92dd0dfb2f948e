"""The C runtime on a machine with tilted tracks and encoder offsets (issue 27 item 1, step 4 of
design/general-geometry.md): the runtime compiled against the kernels generated for
geometry/tilted_example.toml (rendered into a temporary folder), against the Python twin over
the same geometry's kernels, and against the direct numeric model (tests/tilted_reference.py).

(The library is built here directly, without a machine folder.)"""
from __future__ import annotations

import random

import numpy as np
import pytest

from gantrytau.codegen.render import render_all
from gantrytau.kinematics.c_backend import CLibrary, build_library
from gantrytau.kinematics.python_twin import OK, PythonSolver
from gantrytau.machine.folder import import_kernels
from gantrytau.machine.machine import DEFAULT_C_SOURCES, KERNELS_HEADERS, PUBLIC_HEADERS, RUNTIME_C, RUNTIME_INCLUDES
from tilted_reference import D, GEOMETRY, brute_force_ik, phis


@pytest.fixture(scope="module")
def backends(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tilted_c")
    rendered = render_all(GEOMETRY)
    (folder / "include").mkdir()
    for name in (*PUBLIC_HEADERS, *KERNELS_HEADERS):
        (folder / "include" / name).write_text(rendered[f"c/{name}"], encoding="utf-8")
    (folder / "kernels.py").write_text(rendered["python/kernels.py"], encoding="utf-8")
    headers = (*(folder / "include" / name for name in (*PUBLIC_HEADERS, *KERNELS_HEADERS)),
               *(RUNTIME_C / name for name in RUNTIME_INCLUDES))
    library = build_library(folder / "lib", sources=DEFAULT_C_SOURCES, headers=headers)
    c = CLibrary(library, GEOMETRY.content_hash(), "the tilted example's library")
    kernels = import_kernels(folder / "kernels.py", f"{GEOMETRY.content_hash()}_c_test")
    assert "GT_ARM3_COEFFICIENTS_Q3_AT_S0" in rendered["c/gantrytau_kernels.h"]
    return c, PythonSolver(kernels)


def _poses(seed, count):
    rng = random.Random(seed)
    return [[rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10),
             rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25)] for _ in range(count)]


def test_ik_all_c_against_python_and_brute_force(backends):
    c, python = backends
    for p5 in _poses(21, 5):
        c_status, _, c_solutions = c.ik_all(p5)
        p_status, _, p_solutions = python.ik_all(p5)
        assert c_status == p_status and len(c_solutions) == len(p_solutions) == len(brute_force_ik(p5)) > 0
        for (cb, cq, cm), (pb, pq, pm) in zip(c_solutions, p_solutions):
            assert cm == pm and abs(cb - pb) < 1e-12 and np.allclose(cq, pq, rtol=0, atol=1e-12)
            assert max(abs(phis([*p5[:3], p5[3], cb, p5[4]], cq))) < 1e-12


def test_principal_track_fk_jacobians_c_against_python(backends):
    c, python = backends
    for p5 in _poses(22, 5) + [list(python.kernels.HOME_POSE5)]:
        c_status, _, c_solution = c.ik(p5)
        p_status, _, p_solution = python.ik(p5)
        assert c_status == p_status
        if c_solution is None:
            continue
        beta, q, mode = c_solution
        assert abs(beta - p_solution[0]) < 1e-12 and np.allclose(q, p_solution[1], rtol=0, atol=1e-12)
        moved = [p5[0] + 0.05 * D[3][0], p5[1] + 0.05 * D[3][1], p5[2] + 0.05 * D[3][2], p5[3], p5[4]]
        ct, pt = c.ik_track(moved, mode, beta), python.ik_track(moved, mode, beta)
        assert ct[0] == pt[0]
        if ct[2] is not None:
            assert abs(ct[2][0] - pt[2][0]) < 1e-12 and np.allclose(ct[2][1], pt[2][1], rtol=0, atol=1e-12)
        cj, pj = c.jacobians(p5, beta, q), python.jacobians(p5, beta, q)
        assert cj[0] == pj[0] and np.allclose(cj[1], pj[1], rtol=1e-10, atol=1e-12)
        assert np.allclose(cj[2], pj[2], rtol=1e-10, atol=1e-12)
        pose6 = [*p5[:3], p5[3], beta, p5[4]]
        guess = list(np.array(pose6) + [2e-3, -1e-3, 1e-3, 5e-3, -5e-3, 5e-3])
        cf, pf = c.fk(q, guess), python.fk(q, guess)
        assert cf[0] == pf[0] == OK
        assert max(abs(a - b) for a, b in zip(cf[1], pose6)) < 1e-9
        assert max(abs(a - b) for a, b in zip(cf[1], pf[1])) < 1e-12
