"""PythonSolver(kernels): the pure-Python solver over any generated kernels module. Over this
geometry's kernels it is the module-level API, bit for bit; over another geometry's (rendered into
a temporary folder) it solves that machine, not this one."""
import importlib.util
import itertools
import types

import pytest

import gantrytau.machine.default_kernels as default_kernels
from gantrytau.kinematics import python_twin as solver
from gantrytau.codegen.render import render_all
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry
from gantrytau.kinematics.python_twin import OK, PythonSolver

from conftest import HOME, ReferenceModel

POSES = [HOME, (1.2, 0.8, 1.0, 0.2, 0.6), (1.2, 0.8, 1.0, -0.2, -0.1), (1.2, 0.8, 1.0, 0.0, 0.0)]
LINK_D = "base_offset = [0.0, 0.125, 0.188]\nlength = 1.25"


@pytest.fixture(scope="module")
def longer_d(tmp_path_factory):
    """(geometry, kernels module) of the default geometry with link D 1 cm longer."""
    folder = tmp_path_factory.mktemp("longer_d")
    text = DEFAULT_GEOMETRY_FILE.read_text()
    assert text.count(LINK_D) == 1
    geometry_file = folder / "longer_d.toml"
    geometry_file.write_text(text.replace(LINK_D, LINK_D.replace("1.25", "1.26")))
    geometry = load_geometry(geometry_file)
    module_file = folder / "kernels.py"
    module_file.write_text(render_all(geometry)["python/kernels.py"])
    spec = importlib.util.spec_from_file_location(f"gantrytau_test_kernels_{geometry.content_hash()}", module_file)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return geometry, module


def test_the_default_solver_is_the_module_level_api():
    assert solver._DEFAULT.kernels is default_kernels
    for name in ("arm3_roots", "beta_roots", "ik_all", "ik", "ik_track", "jacobians", "link_velocities", "constraints",
                 "fk"):
        assert getattr(solver, name) == getattr(solver._DEFAULT, name), name


@pytest.mark.parametrize("pose", POSES)
def test_a_solver_over_the_default_kernels_is_bit_identical_to_the_module_functions(pose):
    mine = PythonSolver(default_kernels)
    assert mine.kernels is default_kernels
    assert mine.beta_roots(pose) == solver.beta_roots(pose)
    assert mine.ik_all(pose) == solver.ik_all(pose)
    for mode in range(8):
        assert mine.ik(pose, mode) == solver.ik(pose, mode)
    status, _, (beta, q, _) = solver.ik(pose)
    assert status == OK
    for mode, previous in itertools.product((0, 1), (beta, beta + 0.3, 3.0)):
        assert mine.ik_track(pose, mode, previous) == solver.ik_track(pose, mode, previous)
    assert mine.jacobians(pose, beta, q) == solver.jacobians(pose, beta, q)
    pose6 = (*pose[:4], beta, pose[4])
    assert mine.constraints(pose6, q) == solver.constraints(pose6, q)
    assert mine.fk(q) == solver.fk(q)
    assert mine.fk(q, pose6) == solver.fk(q, pose6)


def test_the_changed_geometry_renders_other_kernels(longer_d):
    geometry, module = longer_d
    assert module.GEOMETRY_HASH == geometry.content_hash() != default_kernels.GEOMETRY_HASH
    assert module.LINK_LENGTH_D == 1.26 and default_kernels.LINK_LENGTH_D == 1.25


@pytest.mark.parametrize("pose", POSES)
def test_a_solver_over_other_kernels_solves_that_machine(longer_d, pose):
    geometry, module = longer_d
    mine = PythonSolver(module)
    assert mine.kernels is module
    status, _, (beta, q, mode) = mine.ik(pose)
    assert (status, mode) == (OK, 0)
    _, _, (default_beta, default_q, _) = solver.ik(pose)
    assert max(abs(a - b) for a, b in zip([beta, *q], [default_beta, *default_q])) > 1e-4
    pose6 = (*pose[:4], beta, pose[4])
    status, phi, _, _ = mine.constraints(pose6, q)
    assert status == OK and max(abs(v) for v in phi) <= 1e-9
    status, phi, _, _ = solver.constraints(pose6, q)  # not a solution of the default machine
    assert status == OK and max(abs(v) for v in phi) > 1e-4
    # the changed machine's link lengths, measured by a model that uses no generated code
    errors = ReferenceModel(geometry).length_errors(pose6, q)
    assert max(abs(e) for e in errors.values()) <= 1e-9
    # every solution, tracking and forward kinematics use that machine too
    status, _, solutions = mine.ik_all(pose)
    assert status == OK and any(s[0] == beta and s[1] == q for s in solutions)
    for s_beta, s_q, _ in solutions:
        _, phi, _, _ = mine.constraints((*pose[:4], s_beta, pose[4]), s_q)
        assert max(abs(v) for v in phi) <= 1e-9
    status, _, (t_beta, t_q, _) = mine.ik_track(pose, 0, beta)
    assert status == OK and [t_beta, *t_q] == pytest.approx([beta, *q], abs=1e-12)
    status, found, _ = mine.fk(q, pose6)
    assert status == OK and max(abs(a - b) for a, b in zip(found, pose6)) <= 1e-9


def test_a_kernels_module_with_another_pose_layout_is_refused():
    shuffled = types.ModuleType("shuffled_kernels")
    shuffled.POSE_CB, shuffled.POSE_SB = 8, 7
    with pytest.raises(ValueError, match="shuffled_kernels"):
        PythonSolver(shuffled)
