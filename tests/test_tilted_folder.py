"""End to end on a machine with tilted tracks and encoder offsets (issue 27 item 1, step 6 of
design/general-geometry.md): one machine folder made by `gantrytau generate` from
geometry/tilted_example.toml, and everything run through it. Its C library against the Python
twin over its kernels (ik_all, ik, both Jacobians, fk), its plant and controller FMUs through
fmpy against the twin, `info --json`, the folder's format, the principal choice at
alpha = gamma = 0, the principal fast path against the full search (tests/c), and the default
workspace box. The direct numeric model (tests/tilted_reference.py) is the independent reference
where one is needed.

Each comparison is sharp: the tilts (~1 mrad) and the offsets (2-4 mm) move q by millimetres,
far beyond the tolerances here; test_the_comparisons_see_the_tilts_and_offsets checks that the
ideal machine's twin fails them."""
from __future__ import annotations

import json
import random
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gantrytau.kinematics.api import Kinematics
from gantrytau.machine.folder import load_machine
from gantrytau.machine.machine import FORMAT, FORMAT_IDEAL, RUNTIME_C, MachineFolderError
from test_principal import TIE_GRID, _agrees
from tilted_reference import D, GEOMETRY, TILTED_FILE, phis

ROOT = Path(__file__).resolve().parent.parent
GEOMETRY_HOME = [float(v) for v in GEOMETRY.home_pose]


def _cli(*args, check=True):
    return subprocess.run([sys.executable, "-m", "gantrytau.cli", *map(str, args)], capture_output=True, text=True,
                          check=check)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """The tilted example's machine folder with its four FMUs, made once by the command."""
    out = tmp_path_factory.mktemp("tilted_folder") / "machine"
    _cli("generate", "--geometry", TILTED_FILE, "--out", out)
    return out


@pytest.fixture(scope="module")
def c(folder):
    return Kinematics("c", machine=folder)


@pytest.fixture(scope="module")
def python(folder):
    return Kinematics("python", machine=folder)


def _poses(seed, count):
    rng = random.Random(seed)
    return [(rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10),
             rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25)) for _ in range(count)]


def _pose6(pose, beta):
    return [*pose[:3], pose[3], beta, pose[4]]


# --- the folder ---------------------------------------------------------------------------------

def test_the_folder_is_of_format_3_and_loads(folder):
    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["format"] == FORMAT == "gantrytau-machine 3"
    assert manifest["geometry_hash"] == GEOMETRY.content_hash()
    machine = load_machine(folder)
    assert not machine.geometry.ideal_tracks and "q3_at_s0" in machine.kernels.Arm3Coefficients._fields
    assert "GT_ARM3_COEFFICIENTS_Q3_AT_S0" in (folder / "src" / "gantrytau_kernels.h").read_text()


def test_a_tilted_folder_labelled_format_2_is_refused(folder, tmp_path):
    """A format-2 reader would shift q3 by X instead of q3_at_s0: the label must match the kernels."""
    out = tmp_path / "machine"
    shutil.copytree(folder, out)
    manifest = json.loads((out / "manifest.json").read_text())
    (out / "manifest.json").write_text(json.dumps({**manifest, "format": FORMAT_IDEAL}))
    with pytest.raises(MachineFolderError, match="kernels .* are of format 'gantrytau-machine 3'"):
        load_machine(out)


# --- C through the folder's library against the twin through its kernels ------------------------

def test_ik_all_c_against_the_twin(c, python):
    for pose in _poses(61, 6):
        ca, pa = c.ik(pose, all_solutions=True), python.ik(pose, all_solutions=True)
        assert ca.status == pa.status and len(ca.solutions) == len(pa.solutions) > 0
        for cs, ps in zip(ca.solutions, pa.solutions):
            assert cs.mode == ps.mode and cs.limit == ps.limit
            assert abs(cs.beta - ps.beta) < 1e-12 and np.allclose(cs.q, ps.q, rtol=0, atol=1e-12)
            assert max(abs(phis(_pose6(pose, cs.beta), cs.q))) < 1e-12   # the six tilted constraints


def test_ik_jacobians_fk_c_against_the_twin(c, python):
    checked = 0
    for pose in _poses(62, 8) + [tuple(GEOMETRY_HOME)]:
        ci, pi = c.ik(pose), python.ik(pose)
        assert (ci.status, ci.limit) == (pi.status, pi.limit)
        if ci.status != "ok":
            continue
        checked += 1
        cs, ps = ci.solutions[0], pi.solutions[0]
        assert abs(cs.beta - ps.beta) < 1e-12 and np.allclose(cs.q, ps.q, rtol=0, atol=1e-12)
        cj, pj = c.jacobians_at(pose, cs.beta, cs.q), python.jacobians_at(pose, cs.beta, cs.q)
        assert cj[0] == pj[0] == "ok"
        assert np.allclose(cj[1], pj[1], rtol=1e-10, atol=1e-12) and np.allclose(cj[2], pj[2], rtol=1e-10, atol=1e-12)
        assert not np.allclose(np.array(cj[1])[:, 0], [1, 1, 1, 0, 0], atol=1e-4)   # the X column of a tilted machine
        pose6 = _pose6(pose, cs.beta)
        guess = list(np.array(pose6) + [2e-3, -1e-3, 1e-3, 5e-3, -5e-3, 5e-3])
        cf, pf = c.fk(cs.q, guess), python.fk(cs.q, guess)
        assert cf.status == pf.status == "ok"
        assert max(abs(a - b) for a, b in zip(cf.pose, pose6)) < 1e-9
        assert max(abs(a - b) for a, b in zip(cf.pose, pf.pose)) < 1e-12
    assert checked >= 5


def test_the_comparisons_see_the_tilts_and_offsets(c):
    """The ideal machine's twin (the default kernels) misses the tilted folder's IK by far more
    than the tolerances above: a comparison that ignored the tracks would fail."""
    ideal = Kinematics("python")
    pose = tuple(GEOMETRY_HOME)
    tilted_q, ideal_q = c.ik(pose).solutions[0].q, ideal.ik(pose).solutions[0].q
    assert max(abs(a - b) for a, b in zip(tilted_q, ideal_q)) > 1e-3


# --- the FMUs of the folder, through fmpy ---------------------------------------------------------

@pytest.mark.parametrize("model", ["GantryTauController", "GantryTauPlant"])
@pytest.mark.parametrize("fmi", [2, 3])
def test_the_folders_fmus_validate(folder, model, fmi):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(folder / "fmu" / f"{model}-fmi{fmi}.fmu")) == []


@pytest.fixture(scope="module")
def cosim(folder):
    from gantrytau.fmu.master import cosimulate

    return cosimulate(step=0.001, fmi=2, feedforward=1, folder=folder / "fmu", stop_time=0.3, machine=folder)


@pytest.mark.parametrize("fmi", [2, 3])
def test_the_plants_tcp_is_the_fk_of_its_q(folder, python, fmi, cosim):
    from gantrytau.fmu.master import cosimulate

    result = cosim if fmi == 2 else cosimulate(step=0.001, fmi=3, feedforward=1, folder=folder / "fmu",
                                               stop_time=0.3, machine=folder)
    assert result.final_status == (0, 0)
    tcp, q = result.data[:, 7:13], result.data[:, 18:23]
    assert np.max(np.abs(q - q[0])) > 1e-4   # the machine moved
    for row in range(0, len(tcp), 30):
        fk = python.fk(q[row], list(tcp[row] + [1e-4, -1e-4, 1e-4, 1e-4, -1e-4, 1e-4]))
        assert fk.status == "ok" and np.allclose(fk.pose, tcp[row], rtol=0, atol=1e-9), row
        assert max(abs(phis(list(tcp[row]), q[row]))) < 1e-12


def test_the_controllers_q_ref_is_the_ik_of_its_tcp_ref(python, cosim):
    tcp_ref, beta_ref, q_ref = cosim.data[:, 1:6], cosim.data[:, 6], cosim.data[:, 13:18]
    for row in range(0, len(tcp_ref), 30):
        ik = python.ik(tuple(tcp_ref[row]), near_beta=float(beta_ref[row]))
        assert ik.status == "ok"
        assert abs(ik.solutions[0].beta - beta_ref[row]) < 1e-9
        assert np.allclose(ik.solutions[0].q, q_ref[row], rtol=0, atol=1e-9), row


def test_the_fmus_start_at_the_home_solution_of_the_tilted_machine(python, cosim):
    home = python.ik(tuple(GEOMETRY_HOME)).solutions[0]
    assert np.allclose(cosim.data[0, 18:23], home.q, rtol=0, atol=1e-9)


# --- info on the folder ----------------------------------------------------------------------------

def test_info_json_on_the_folder_gives_the_tracks(folder):
    info = json.loads(_cli("--machine", folder, "info", "--json").stdout)
    tracks = info["tracks"]
    assert tracks["ideal"] is False and tracks["source"] == {"direction": "assumed", "encoder_offset": "assumed"}
    assert tracks["encoder_offset"] == {"q1": 0.003, "q2": -0.004, "q3": 0.0025, "q4": 0.002, "q5": -0.0035}
    for k in (1, 2, 3):
        assert np.allclose(tracks["direction"][f"q{k}"], D[k], rtol=0, atol=0)
        assert info["carts"][str(k)]["axis"] == tracks["direction"][f"q{k}"]
    assert info["simplified_3dof"] is None and info["geometry"]["hash"] == GEOMETRY.content_hash()
    text = _cli("--machine", folder, "info").stdout
    assert "carts, along their tracks" in text and "q5 -3.5" in text


# --- the principal choice at alpha = gamma = 0 ---------------------------------------------------

@pytest.mark.parametrize("backend", ["c", "python"])
def test_the_principal_choice_at_alpha_gamma_zero_is_the_definitions(folder, backend):
    """The tilt breaks the default's +-beta symmetry there (no ties); the choice is still the
    definition's, applied to every solution, with and without the limits."""
    x, y, z = np.meshgrid(*TIE_GRID, indexing="ij")
    cells = np.column_stack([x.ravel(), y.ravel(), z.ravel()])[::(7 if backend == "c" else 53)]
    for limits in (True, False):
        kinematics = Kinematics(backend, machine=folder, limits=limits)
        for cell in cells:
            _agrees(kinematics, (*cell, 0.0, 0.0), "000")


def test_python_gives_cs_principal_solution_at_alpha_gamma_zero(c, python):
    x, y, z = np.meshgrid(*TIE_GRID, indexing="ij")
    for cell in np.column_stack([x.ravel(), y.ravel(), z.ravel()])[::41]:
        pose = (*cell, 0.0, 0.0)
        a, b = c.ik(pose), python.ik(pose)
        assert (a.status, a.limit) == (b.status, b.limit), pose
        if a.status == "ok":
            assert abs(a.solutions[0].beta - b.solutions[0].beta) < 1e-12, pose


# --- tests/c/principal_equals_full_search.c on the folder ---------------------------------------

def test_the_principal_fast_path_equals_the_full_search_on_the_folder(folder, tmp_path):
    """As test_batch's, against the folder's headers. The C file includes the runtime's
    gantrytau.c (and it its parts) from runtime/c, whose bytes the folder's src/ copies."""
    for name in ("gantrytau.c", "gantrytau_arm3.inc", "gantrytau_ik.inc", "gantrytau_internal.h"):
        assert (folder / "src" / name).read_bytes() == (RUNTIME_C / name).read_bytes()
    binary = tmp_path / "principal"
    subprocess.run(["gcc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-DGT_HAS_LIMITS=0",
                    "-I", str(folder / "include"), "-I", str(folder / "src"),
                    str(ROOT / "tests" / "c" / "principal_equals_full_search.c"), "-lm", "-o", str(binary)], check=True)
    result = subprocess.run([str(binary), "20000", "20261224"], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout
    assert "160000 cases, 0 differ" in result.stdout
    counts = dict(part.rsplit(" ", 1) for part in result.stdout.split("; ")[1].strip().split(", "))
    assert all(int(counts[name]) > 2000 for name in ("ok", "unreachable", "no_solution_for_mode")), counts


# --- the workspace's default box on the folder -----------------------------------------------------

def test_the_default_box_holds_the_tilted_workspace(c):
    from gantrytau.studies.workspace import default_bounds, evaluate_workspace

    box = default_bounds(c.machine.geometry)
    wider = tuple((low - 0.5, high + 0.5) for low, high in box)
    result = evaluate_workspace(c, resolution=0.1, bounds=wider, threads=2)
    inside = np.argwhere(result.ok)
    assert len(inside) > 0
    for axis, values in enumerate((result.x, result.y, result.z)):
        assert box[axis][0] <= values[inside[:, axis]].min() and values[inside[:, axis]].max() <= box[axis][1]
