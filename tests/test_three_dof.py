"""The 3-DoF configuration (issue 11 parts 2-4): the simplified model of seed 2.2.1 and the
general model (C and F locked) over its own generated kernels, against the 5-DoF model, forward
kinematics, finite differences and the simplified model's own equations."""
from __future__ import annotations

import json
import math
import types

import numpy as np
import pytest

from gantrytau.cli import main
from gantrytau.core.errors import UserError
from gantrytau.machine import default_kernels as kernels
from gantrytau.machine import default_kernels_3dof as kernels_3dof
from gantrytau.kinematics.three_dof import General3DoF, SimplifiedParameters, simplified_ik

MODES = [f"{m:03b}" for m in range(8)]


@pytest.fixture(scope="module")
def general():
    # the mechanism, as conftest's c_kinematics: the limits refuse the left-hand modes' cones
    return General3DoF(limits=False)


@pytest.fixture(scope="module")
def poses3(c_kinematics):
    """200 positions (alpha = gamma = 0) the 5-DoF IK solves on its principal branch."""
    rng = np.random.default_rng(11)
    found = []
    while len(found) < 200:
        pose = [rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10)]
        if c_kinematics.ik([*pose, 0.0, 0.0]).status == "ok":
            found.append(pose)
    return found


def run(capsys, *argv):
    code = main(list(argv))
    return code, capsys.readouterr()


# ---------------------------------------------------------------- general model

def test_the_3dof_kernels_are_specialised_and_smaller():
    for name in ("w_poly_coefficients", "arm3_coefficients", "actuators"):
        assert kernels_3dof.OP_COUNTS[name] < kernels.OP_COUNTS[name] / 1.5
    # links D and E in beta from their coefficients: the same few operations for any machine
    assert kernels_3dof.OP_COUNTS["arm3_equations"] == kernels.OP_COUNTS["arm3_equations"]
    assert kernels_3dof.GEOMETRY_HASH == kernels.GEOMETRY_HASH
    assert (kernels_3dof.LOCKED_LENGTH_C, kernels_3dof.LOCKED_LENGTH_F) == (1.09, 1.25)


@pytest.mark.parametrize("mode", ["000", "011", "101", "110"])
def test_general_ik_is_the_5dof_ik_at_alpha_gamma_zero(general, c_kinematics, poses3, mode):
    compared = 0
    for pose in poses3:
        three, five = general.ik(pose, mode), c_kinematics.ik([*pose, 0.0, 0.0], mode)
        assert three.status == five.status
        if five.status != "ok":
            continue
        (s3,), (s5,) = three.solutions, five.solutions
        assert s3.mode == s5.mode and len(s3.q) == 3
        assert abs(s3.beta - s5.beta) < 1e-12
        assert np.max(np.abs(np.subtract(s3.q, s5.q[:3]))) < 1e-12
        # C and F come out at their locked lengths: the 5-DoF q4, q5 there
        assert abs(s5.q[3] - 1.09) < 1e-12 and abs(s5.q[4] - 1.25) < 1e-12
        compared += 1
    assert compared > 20


def test_general_all_solutions_are_the_5dof_ones(general, c_kinematics, poses3):
    for pose in poses3[:40]:
        three = general.ik(pose, all_solutions=True)
        five = c_kinematics.ik([*pose, 0.0, 0.0], all_solutions=True)
        assert [s.mode for s in three.solutions] == [s.mode for s in five.solutions]
        for s3, s5 in zip(three.solutions, five.solutions):
            assert abs(s3.beta - s5.beta) < 1e-12 and np.allclose(s3.q, s5.q[:3], atol=1e-12, rtol=0)


def test_general_tracking_follows_the_branch(general, poses3):
    pose = poses3[0]
    principal = general.ik(pose).solutions[0]
    tracked = general.ik([pose[0] + 1e-4, pose[1], pose[2]], near_beta=principal.beta)
    # the same branch, moved by the step: beta changes by about the step, not by a jump to another root
    assert tracked.status == "ok" and abs(tracked.solutions[0].beta - principal.beta) < 1e-3
    assert tracked.solutions[0].beta == pytest.approx(general.ik([pose[0] + 1e-4, pose[1], pose[2]]).solutions[0].beta,
                                                      abs=1e-12)


def test_fk_3dof_inverts_the_ik(general, poses3):
    for pose in poses3[:60]:
        solution = general.ik(pose).solutions[0]
        # from 1 cm and 0.01 rad away (far away Newton may find another assembly of the same q)
        fk = general.fk(solution.q, [pose[0] + 0.01, pose[1] - 0.01, pose[2] + 0.01, solution.beta + 0.01])
        assert fk.status == "ok", pose
        assert np.max(np.abs(np.subtract(fk.pose, pose))) < 1e-9
        assert abs(fk.beta - solution.beta) < 1e-9


def test_fk_3dof_from_home(general):
    near_home = [0.7, 0.8, 1.05]
    solution = general.ik(near_home).solutions[0]
    fk = general.fk(solution.q)
    assert fk.status == "ok" and np.allclose(fk.pose, near_home, atol=1e-9, rtol=0)


def test_fk_3dof_refuses_bad_input(general):
    assert general.fk([math.nan, 0.0, 0.0]).status == "invalid_input"
    with pytest.raises(UserError, match="q1, q2, q3"):
        general.fk([0.0, 0.0])


def test_jacobian3_matches_finite_differences_and_the_5x5(general, c_kinematics, poses3):
    h = 1e-6
    for pose in poses3[:30]:
        result = general.jacobian(pose)
        assert result.status == "ok"
        j = np.array(result.j3x3)
        beta = result.beta
        numeric = np.zeros((3, 3))
        for col in range(3):
            up, down = list(pose), list(pose)
            up[col] += h
            down[col] -= h
            q_up = general.ik(up, near_beta=beta).solutions[0].q
            q_down = general.ik(down, near_beta=beta).solutions[0].q
            numeric[:, col] = (np.array(q_up) - np.array(q_down)) / (2 * h)
        assert np.max(np.abs(j - numeric)) < 1e-6 * max(1.0, np.max(np.abs(j)))
        # at alpha = gamma = 0 it is the 5x5's q1..q3 rows, X, Y, Z columns (the C backend's)
        j5 = np.array(c_kinematics.jacobian([*pose, 0.0, 0.0]).j5x5)
        assert np.max(np.abs(j - j5[:3, :3])) < 1e-9 * max(1.0, np.max(np.abs(j)))


def test_unreachable_3dof_pose_names_its_link(general):
    result = general.ik([0.9, 0.8, 5.0])
    assert result.status == "unreachable" and result.link
    assert general.jacobian([0.9, 0.8, 5.0]).status == "unreachable"


def test_a_geometry_whose_locked_links_tilt_the_platform_is_refused():
    # kernels of a geometry where C, locked at another length, is not parallel to B
    tilted = types.ModuleType("tilted_kernels_3dof")
    tilted.__dict__.update({k: v for k, v in vars(kernels_3dof).items() if not k.startswith("__")})
    tilted.LOCKED_LENGTH_C = 1.2
    with pytest.raises(UserError, match="not parallel"):
        General3DoF(tilted)


# ---------------------------------------------------------------- simplified model

def test_simplified_parameters_are_the_seed_lengths(geometry):
    parameters = SimplifiedParameters.from_geometry(geometry)
    assert parameters.lengths == (1.25, 1.09, 1.25)  # seed L1, L21, L31
    assert parameters.base_yz == ((0.0, 1.6), (0.3625, 1.4), (0.125, 0.188))
    assert parameters.y_offset == 0.0
    assert set(parameters.as_dict()["sources"]) >= {"L1", "L2", "L3", "y_offset"}


@pytest.mark.parametrize("y_offset", [0.0, 0.05])
def test_simplified_ik_satisfies_its_equations(geometry, y_offset):
    parameters = SimplifiedParameters.from_geometry(geometry, y_offset)
    pose = (0.9, 0.8, 1.0)
    result = simplified_ik(parameters, pose, all_solutions=True)
    assert result.status == "ok" and [s.mode for s in result.solutions] == MODES
    point = np.array([pose[0], pose[1] - y_offset, pose[2]])  # eq. 2.16
    for solution in result.solutions:
        m = int(solution.mode, 2)
        for i, (length, (y_i, z_i)) in enumerate(zip(parameters.lengths, parameters.base_yz)):
            base = np.array([solution.q[i], y_i, z_i])
            assert abs(np.linalg.norm(point - base) - length) < 1e-12  # eq. 2.3-2.5
            left = bool(m & (4 >> i))
            assert (solution.q[i] > point[0]) == left  # + left-hand, - right-hand (eq. 2.6-2.8)
        # eq. 2.9-2.11: the angle of link 3's XZ projection from Z; + for a right-hand cart 3
        y_3, z_3 = parameters.base_yz[2]
        projection = math.sqrt(parameters.lengths[2] ** 2 - (point[1] - y_3) ** 2)
        assert abs(math.cos(solution.beta) - (point[2] - z_3) / projection) < 1e-12
        assert (solution.beta > 0) == (not m & 1)
        base_3 = np.array([solution.q[2], z_3])
        direction = np.array([point[0], point[2]]) - base_3
        assert abs(math.atan2(direction[0], direction[1]) - solution.beta) < 1e-12


def test_simplified_unreachable_names_the_link(geometry):
    parameters = SimplifiedParameters.from_geometry(geometry)
    result = simplified_ik(parameters, (0.9, 0.8, 3.5))
    assert result.status == "unreachable" and result.link in ("A", "B", "D") and not result.solutions
    assert simplified_ik(parameters, (math.inf, 0.8, 1.0)).status == "invalid_input"


# ---------------------------------------------------------------- command line

def test_cli_ik_dof3_json_shape(capsys, general):
    code, out = run(capsys, "ik", "0.9", "0.8", "1.0", "--dof", "3", "--json")
    assert code == 0
    answer = json.loads(out.out)
    assert answer["pose"] == [0.9, 0.8, 1.0] and answer["status"] == "ok"
    (solution,) = answer["solutions"]
    assert solution["mode"] == "000" and len(solution["q"]) == 3
    expected = general.ik([0.9, 0.8, 1.0]).solutions[0]
    assert solution["beta"] == expected.beta and solution["q"] == list(expected.q)


def test_cli_ik_dof3_all_and_models(capsys):
    code, out = run(capsys, "ik", "0.9", "0.8", "1.0", "--dof", "3", "--all", "--json")
    assert code == 0 and all(len(s["q"]) == 3 for s in json.loads(out.out)["solutions"])
    code, out = run(capsys, "ik", "0.9", "0.8", "1.0", "--dof", "3", "--model", "simplified", "--mode", "101",
                    "--json")
    answer = json.loads(out.out)
    assert code == 0 and answer["solutions"][0]["mode"] == "101" and len(answer["solutions"][0]["q"]) == 3


def test_cli_fk_and_jacobian_dof3(capsys, general):
    q = general.ik([0.9, 0.8, 1.0]).solutions[0].q
    code, out = run(capsys, "fk", *map(repr, q), "--dof", "3", "--guess", "0.91", "0.79", "1.01", "0.76", "--json")
    answer = json.loads(out.out)
    assert code == 0 and answer["status"] == "ok" and np.allclose(answer["pose"], [0.9, 0.8, 1.0], atol=1e-9)
    code, out = run(capsys, "jacobian", "0.9", "0.8", "1.0", "--dof", "3", "--json")
    answer = json.loads(out.out)
    assert code == 0 and np.array(answer["J3x3"]).shape == (3, 3) and len(answer["q"]) == 3


@pytest.mark.parametrize("argv, message", [
    (["ik", "0.9", "0.8", "1.0", "0", "0", "--model", "simplified"], "give --dof 3"),
    (["ik", "0.9", "0.8", "1.0", "0", "0", "--dof", "3"], "X Y Z"),
    (["fk", "0.1", "0.2", "--dof", "3"], "Q1 Q2 Q3"),
    (["fk", "0.1", "0.2", "0.3", "--dof", "3", "--guess", "1", "2"], "X Y Z BETA"),
    (["fk", "0.1", "0.2", "0.3", "1.0", "1.2", "--guess", "1", "2"], "X Y Z ALPHA BETA GAMMA"),
    (["jacobian", "0.9", "0.8", "--dof", "3"], "X Y Z"),
    (["draw", "0.9", "0.8", "1.0", "0.1", "0", "--dof", "3", "--json"], "alpha = gamma = 0"),
    (["ik", "0.9", "0.8", "1.0", "--dof", "3", "--backend", "c"], "no 3-DoF entry points"),
])
def test_cli_dof3_refuses_what_it_cannot_do(capsys, argv, message):
    code, out = run(capsys, *argv)
    assert code != 0 and message in out.err


def test_cli_draw_dof3_marks_c_and_f_locked(capsys):
    code, out = run(capsys, "draw", "0.9", "0.8", "1.0", "--dof", "3", "--json")
    scene = json.loads(out.out)
    assert code == 0 and scene["dof"] == 3 and len(scene["q"]) == 3
    assert scene["locked"] == pytest.approx({"C": 1.09, "F": 1.25}, abs=1e-12)
    links = {s["link"]: s for s in scene["segments"] if s["kind"] == "link"}
    assert links["C"]["locked"] and links["F"]["locked"] and "locked" not in links["B"]
