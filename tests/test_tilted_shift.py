"""The accuracy trick of arm 3 on a machine with tilted tracks and encoder offsets (issue 27,
design/general-geometry.md section 2): tests/test_roots.py's X shift, redone along d3 on
geometry/tilted_example.toml.

The arm-3 kernels see the TCP and q3 only through s' = q3 + o3 - TCP.d3, so at fixed s' a move
of the TCP by lambda d3 leaves links D and E as they are: beta does not change and q3 moves by
lambda. On the ideal machine d3 = X, and this is test_the_beta_roots_move_with_x_alone.

* Exactly, in the symbolic model and in the arm3_coefficients kernel (rational arithmetic).
* In floats, in C and in the Python twin: the beta roots and tracking's solution, shifted by up
  to 90 m along d3, as test_roots does along X.
* The negative control: the same shifts along X instead of d3 break the invariance, by far more
  than the tolerances (up to 1.1e-2 rad of beta per metre, on these poses).

The runtime is compiled against the tilted example's kernels without its limits
(-DGT_HAS_LIMITS=0, and the twin with limits=False), as in tests/test_tilted_c.py otherwise:
90 m along a track is far past its stroke, and the invariance is the mechanism's."""
from __future__ import annotations

import random

import numpy as np
import pytest
import sympy as sp

from gantrytau.codegen.render import render_all
from gantrytau.derive import symbolic_model as model
from gantrytau.derive.kernel_expressions import arm3_coefficients_kernel
from gantrytau.derive.symbolic_model import X, Y, Z, q3
from gantrytau.kinematics.c_backend import UNLIMITED, CLibrary, build_library
from gantrytau.kinematics.python_twin import OK, PythonSolver
from gantrytau.machine.folder import import_kernels
from gantrytau.machine.machine import DEFAULT_C_SOURCES, KERNELS_HEADERS, PUBLIC_HEADERS, RUNTIME_C, RUNTIME_INCLUDES
from tilted_reference import D, GEOMETRY

SHIFTS = (-60.0, 45.0, 90.0)          # m, test_roots' shifts
CONTROL_SHIFTS = (0.05, 45.0)         # m, along X on the tilted machine
TOLERANCE = 1e-13                     # test_roots' bound; the worst seen is 3.4e-14 (q3, 90 m)
X_AXIS = np.array([1.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def backends(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tilted_shift")
    rendered = render_all(GEOMETRY)
    (folder / "include").mkdir()
    for name in (*PUBLIC_HEADERS, *KERNELS_HEADERS):
        (folder / "include" / name).write_text(rendered[f"c/{name}"], encoding="utf-8")
    (folder / "kernels.py").write_text(rendered["python/kernels.py"], encoding="utf-8")
    headers = (*(folder / "include" / name for name in (*PUBLIC_HEADERS, *KERNELS_HEADERS)),
               *(RUNTIME_C / name for name in RUNTIME_INCLUDES))
    library = build_library(folder / "lib", defines=UNLIMITED, sources=DEFAULT_C_SOURCES, headers=headers)
    c = CLibrary(library, GEOMETRY.content_hash(), "the tilted example's library without limits")
    kernels = import_kernels(folder / "kernels.py", f"{GEOMETRY.content_hash()}_shift_test")
    assert "GT_ARM3_COEFFICIENTS_Q3_AT_S0" in rendered["c/gantrytau_kernels.h"]
    return {"c": c, "python": PythonSolver(kernels, limits=False)}


def _poses(seed, count):
    rng = random.Random(seed)
    return [[rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10),
             rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25)] for _ in range(count)]


def _moved(pose, shift, direction):
    return [*(np.array(pose[:3]) + shift * direction).tolist(), pose[3], pose[4]]


def _worst_changes(solver, poses, shift, direction):
    """(worst |beta change|, worst |q3 change - shift|, poses compared, roots and tracked
    solutions compared) over the beta roots and tracking's mode-0 solution from just past the
    first root, at each pose and at it moved by shift along direction."""
    worst_beta = worst_q3 = 0.0
    compared = pairs_compared = 0
    for pose in poses:
        moved = _moved(pose, shift, direction)
        status, roots = solver.beta_roots(pose)
        moved_status, moved_roots = solver.beta_roots(moved)
        if (moved_status, len(moved_roots)) != (status, len(roots)):
            continue  # only along X (the control): the roots appear or vanish
        compared += 1
        pairs = list(zip(roots, moved_roots))
        if roots:
            near = solver.ik_track(pose, 0, roots[0][0] + 1e-3)
            moved_near = solver.ik_track(moved, 0, roots[0][0] + 1e-3)
            # far along d3, links A and B can fail to reach (tracks 1 and 2 run apart from track 3)
            if near[0] == moved_near[0] == OK:
                pairs.append(((near[2][0], near[2][1][2]), (moved_near[2][0], moved_near[2][1][2])))
        for (beta, q3_value), (moved_beta, moved_q3) in pairs:
            worst_beta = max(worst_beta, abs(moved_beta - beta))
            worst_q3 = max(worst_q3, abs(moved_q3 - shift - q3_value))
        pairs_compared += len(pairs)
    return worst_beta, worst_q3, compared, pairs_compared


def test_links_d_and_e_at_fixed_s_do_not_see_a_move_along_d3_exactly():
    """The symbolic model's links D and E with q3 = s' + TCP.d3 - o3: a move of the TCP by
    lambda d3 changes them by exactly 0; one by lambda X changes them by lambda times X's part
    across d3, whose length is the sine of track 3's tilt (1.118 mrad)."""
    s, lam = sp.symbols("s lam", real=True)
    d3 = model.track_direction(GEOMETRY, 3)
    tcp = sp.Matrix([X, Y, Z])
    at_s = {q3: s + d3.dot(tcp) - model.encoder_offset(GEOMETRY, 3)}
    x_axis = sp.Matrix([1, 0, 0])
    for name in "DE":
        link = model.link_vector(GEOMETRY, name).subs(at_s)
        along_d3 = link.subs({X: X + lam * d3[0], Y: Y + lam * d3[1], Z: Z + lam * d3[2]}, simultaneous=True)
        assert sp.expand(along_d3 - link) == sp.zeros(3, 1), name
        along_x = link.subs(X, X + lam)
        change = sp.expand(along_x - link)
        assert change == sp.expand(lam * (x_axis - x_axis.dot(d3) * d3)), name
        across = sp.expand(change.dot(change) / lam ** 2)
        assert across == 1 - d3[0] ** 2  # exactly: |X - (X.d3) d3|^2 = 1 - d3x^2
        assert float(sp.sqrt(across)) == pytest.approx(1.118e-3, rel=1e-3)


def test_arm3_coefficients_do_not_see_a_move_along_d3_exactly():
    """The generated kernel's coefficients (exact rationals): unchanged by TCP + lambda d3, and
    q3_at_s0 = TCP.d3 - o3 moves by exactly lambda; along X the Phi coefficients change and
    q3_at_s0 moves by lambda d3x only."""
    lam = sp.symbols("lam", real=True)
    kernel = arm3_coefficients_kernel(GEOMETRY)
    outputs = {output.name: output.values for output in kernel.outputs}
    coefficients, (q3_at_s0,) = outputs["coefficients"], outputs["q3_at_s0"]
    d3 = model.track_direction(GEOMETRY, 3)
    along_d3 = {X: X + lam * d3[0], Y: Y + lam * d3[1], Z: Z + lam * d3[2]}
    for value in coefficients:
        assert sp.expand(value.subs(along_d3, simultaneous=True) - value) == 0
    assert sp.expand(q3_at_s0.subs(along_d3, simultaneous=True) - q3_at_s0) == lam
    # the control: 6 x and 6 Phi coefficients (x_d_0, .., phi_d_0, .., then E's); x is the link
    # along d3 without s' and never sees the TCP, Phi sees it across d3
    changed = [sp.expand(value.subs(X, X + lam) - value) != 0 for value in coefficients]
    assert changed == [False, False, False, True, True, True] * 2
    assert sp.expand(q3_at_s0.subs(X, X + lam) - q3_at_s0) == lam * d3[0] != lam


@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("shift", SHIFTS)
def test_the_beta_roots_move_with_a_shift_along_d3_alone(backends, backend, shift):
    """TCP + shift d3 on the tilted machine: every beta root keeps its beta and its q3 moves by the
    shift; so does tracking's solution (test_roots' X shift, along track 3)."""
    poses = _poses(31, 200 if backend == "c" else 60)
    worst_beta, worst_q3, compared, pairs = _worst_changes(backends[backend], poses, shift, D[3])
    assert compared == len(poses) and pairs >= 3 * len(poses)
    assert worst_beta <= TOLERANCE and worst_q3 <= TOLERANCE, (worst_beta, worst_q3)


@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("shift", CONTROL_SHIFTS)
def test_a_shift_along_x_breaks_it_on_the_tilted_machine(backends, backend, shift):
    """The negative control: the same comparison along X instead of d3. Track 3 is tilted by
    1.118 mrad, so links D and E see the move across their track and beta follows. On the 200
    poses (C) beta moves by up to 5.3e-4 rad and q3 by up to 4.1e-4 m off the shift for 50 mm,
    0.27 rad and 0.21 m for 45 m (the Python twin's 60 poses: 3.5e-4 and 2.9e-4, 0.21 and 0.18),
    nine to twelve orders above the tolerance along d3; asserted: above 1e-3 times the shift.
    Along d3 the worst is 2.2e-15 rad and 3.4e-14 m (90 m)."""
    poses = _poses(31, 200 if backend == "c" else 60)
    worst_beta, worst_q3, compared, _ = _worst_changes(backends[backend], poses, shift, X_AXIS)
    assert compared == len(poses)
    assert worst_beta > 1e-3 * shift and worst_q3 > 1e-3 * shift, (worst_beta, worst_q3)
