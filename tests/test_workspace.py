"""gantrytau workspace: the map against the IK and Jacobian pose by pose, its volume and bounds,
orientation ranges, the default box, the JSON and the PNG.

The machine is generated here from the packaged geometry with a [limits] table of this file's
own, so the tests do not depend on the limits the default geometry ships with.
"""
from __future__ import annotations

import json
import math
import tomllib
import types

import numpy as np
import pytest

from gantrytau.core import abi
from gantrytau.kinematics.api import Kinematics
from gantrytau.cli import main
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, geometry_from_dict
from gantrytau.studies.sweep import toml_text
from gantrytau.studies.workspace import (checked_bounds, default_bounds, evaluate_workspace, margins_in_metres,
                                 orientation_values)

# The provisional limits of the default geometry (written 2026-12-15), copied so the tests stay put.
LIMITS_TOML = """
[limits]
actuators = { q1 = [-0.40, 1.65], q2 = [-0.55, 1.05], q3 = [-0.50, 1.30], q4 = [1.00, 1.20], q5 = [1.15, 1.35] }
link_radius = { A = 0.0125, B = 0.0125, C = 0.0125, D = 0.0125, E = 0.0125, F = 0.0125 }
platform_radius = 0.04
collision_exempt = ["A-C"]
source = { actuators = "assumed", link_radius = "assumed", platform_radius = "assumed", collision_exempt = "assumed" }

[limits.cones]
A_base = { axis = [0.677752, 0.63712, -0.367057], max_angle = 0.785398, source = "assumed" }
B_base = { axis = [0.872566, 0.455413, -0.176715], max_angle = 0.523599, source = "assumed" }
C_base = { axis = [0.872566, 0.455413, -0.176715], max_angle = 0.610865, source = "assumed" }
D_base = { axis = [0.565957, 0.53712, 0.625456], max_angle = 0.523599, source = "assumed" }
E_base = { axis = [0.420224, 0.53712, 0.731378], max_angle = 0.610865, source = "assumed" }
F_base = { axis = [0.565957, 0.53712, 0.625456], max_angle = 0.610865, source = "assumed" }
A_platform = { axis = [-0.764044, -0.63712, -0.101559], max_angle = 0.785398, source = "assumed" }
B_platform = { axis = [-0.809723, -0.455413, -0.370066], max_angle = 0.698132, source = "assumed" }
C_platform = { axis = [-0.809723, -0.455413, -0.370066], max_angle = 0.698132, source = "assumed" }
D_platform = { axis = [-0.09008, -0.53712, -0.838682], max_angle = 0.610865, source = "assumed" }
E_platform = { axis = [0.09008, -0.53712, -0.838682], max_angle = 0.610865, source = "assumed" }
F_platform = { axis = [-0.09008, -0.53712, -0.838682], max_angle = 0.610865, source = "assumed" }
"""
SMALL_BOX = ((0.4, 1.8), (0.4, 1.1), (0.6, 1.4))   # around the shipped paths, m
COARSE = 0.1                                        # m


def geometry_data(with_limits: bool = True) -> dict:
    data = tomllib.loads(DEFAULT_GEOMETRY_FILE.read_text(encoding="utf-8"))
    data.pop("limits", None)
    if with_limits:
        data["limits"] = tomllib.loads(LIMITS_TOML)["limits"]
    return data


@pytest.fixture(scope="module")
def kinematics(tmp_path_factory):
    from gantrytau.machine.generate import generate_machine

    folder = tmp_path_factory.mktemp("limited")
    (folder / "limited.toml").write_text(toml_text(geometry_data()), encoding="utf-8")
    generate_machine(folder / "limited.toml", folder / "machine", fmus=False)  # the kinematics only
    return Kinematics("c", machine=folder / "machine")


@pytest.fixture(scope="module")
def small_map(kinematics):
    return evaluate_workspace(kinematics, resolution=COARSE, bounds=SMALL_BOX, threads=2)


def grid_poses(result, alpha=0.0, gamma=0.0):
    for i, x in enumerate(result.x):
        for j, y in enumerate(result.y):
            for k, z in enumerate(result.z):
                yield (i, j, k), (float(x), float(y), float(z), alpha, gamma)


def test_map_matches_the_ik_and_jacobian_pose_by_pose(kinematics, small_map):
    assert small_map.ok.shape == (15, 8, 9)
    for index, pose in grid_poses(small_map):
        ik = kinematics.ik(pose, "000")
        assert small_map.ok[index] == (ik.status == "ok"), (pose, ik.status)
        if ik.status != "ok":
            assert math.isnan(small_map.condition[index]) and math.isnan(small_map.margin_m[index])
            continue
        jacobian = kinematics.jacobian(pose, "000")
        assert small_map.condition[index] == pytest.approx(np.linalg.cond(np.array(jacobian.j5x5)), rel=1e-12)
        solution = ik.solutions[0]
        _, margins = kinematics.limit_margins(pose, solution.beta, solution.q)
        expected, _ = margins_in_metres(kinematics.machine.geometry, np.array([list(margins.values())]),
                                        np.array([solution.q]))
        assert small_map.margin_m[index] == pytest.approx(expected[0], rel=1e-12)
    assert 0 < small_map.reachable_points < small_map.points   # the box holds both kinds
    assert small_map.volume_m3 == small_map.reachable_points * COARSE ** 3
    assert small_map.worst_condition == np.nanmax(small_map.condition) >= small_map.condition_p95


def test_bounds_are_the_cells_of_the_workspace(small_map):
    inside = np.argwhere(small_map.ok)
    for axis, values in enumerate((small_map.x, small_map.y, small_map.z)):
        low, high = small_map.bounds[axis]
        assert low == pytest.approx(values[inside[:, axis].min()] - COARSE / 2)
        assert high == pytest.approx(values[inside[:, axis].max()] + COARSE / 2)


def test_margin_is_the_nearest_limit_in_metres(kinematics):
    geometry = kinematics.machine.geometry
    margins = np.full((1, abi.LIMIT_COUNT), 1.0)
    cone_c_platform = next(c for c, label in abi.LIMIT_LABELS.items() if label == "C_platform")
    exempt_pair = next(c for c, label in abi.LIMIT_LABELS.items() if label == "A-C")
    margins[0, cone_c_platform] = 0.1           # rad, at the end of C, 1.1 m long here
    margins[0, exempt_pair] = 0.0001            # exempt: no limit
    metres, nearest = margins_in_metres(geometry, margins, np.array([[0.5, 0.5, 0.5, 1.1, 1.2]]))
    assert metres[0] == pytest.approx(0.11) and abi.LIMIT_LABELS[int(nearest[0])] == "C_platform"


def test_orientation_range_is_within_each_orientation(kinematics, small_map):
    alphas, gammas = (-0.2, 0.0, 0.2), (-0.2, 0.2)
    total = evaluate_workspace(kinematics, alphas, gammas, resolution=COARSE, bounds=SMALL_BOX)
    assert total.reachable_points > 0
    worst = np.zeros(total.ok.shape)
    for alpha in alphas:
        for gamma in gammas:
            single = evaluate_workspace(kinematics, (alpha,), (gamma,), resolution=COARSE, bounds=SMALL_BOX)
            assert not (total.ok & ~single.ok).any()
            worst = np.fmax(worst, np.where(total.ok, single.condition, 0.0))
    assert total.reachable_points < small_map.reachable_points
    np.testing.assert_array_equal(total.condition[total.ok], worst[total.ok])   # the worst of them


def test_default_box_holds_the_whole_workspace(kinematics):
    box = default_bounds(kinematics.machine.geometry)
    wider = tuple((low - 0.5, high + 0.5) for low, high in box)
    result = evaluate_workspace(kinematics, resolution=COARSE, bounds=wider)
    inside = np.argwhere(result.ok)
    assert len(inside) > 0
    for axis, values in enumerate((result.x, result.y, result.z)):
        assert box[axis][0] <= values[inside[:, axis]].min() and values[inside[:, axis]].max() <= box[axis][1]


def test_without_limits_bounds_are_required():
    geometry = geometry_from_dict(geometry_data(with_limits=False))
    with pytest.raises(UserError, match="no \\[limits\\].*--bounds"):
        default_bounds(geometry)
    stand_in = types.SimpleNamespace(machine=types.SimpleNamespace(geometry=geometry))
    with pytest.raises(UserError, match="--bounds"):
        evaluate_workspace(stand_in, resolution=COARSE)


def test_json_and_png(kinematics, tmp_path, capsys):
    out = tmp_path / "map.png"
    flat_box = [str(v) for pair in SMALL_BOX for v in pair]
    status = main(["--machine", str(kinematics.machine.folder), "workspace", "--resolution", str(COARSE),
                   "--bounds", *flat_box, "--alpha=-0.1:0.1:2", "--out", str(out), "--json", "--quiet"])
    assert status == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["volume_m3"] == summary["reachable_points"] * COARSE ** 3 > 0
    assert len(summary["bounds"]) == 3 and all(low < high for low, high in summary["bounds"])
    assert summary["alpha"] == [-0.1, 0.1] and summary["orientations"] == 2
    assert {"resolution", "points", "worst_condition", "condition_p95", "gamma", "seconds"} <= set(summary)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_arguments_are_named(kinematics, tmp_path, capsys):
    for text in ("1:0", "x", "0:1:1", "0:1:2:3"):
        with pytest.raises(UserError, match="--alpha"):
            orientation_values(text, "alpha")
    assert orientation_values("-0.3:0.3", "alpha") == (-0.3, 0.0, 0.3)
    with pytest.raises(UserError, match="YMIN"):
        checked_bounds([0, 1, 1, 0, 0, 1])
    status = main(["--machine", str(kinematics.machine.folder), "workspace", "--gamma", "a:b",
                   "--out", str(tmp_path / "never.png"), "--quiet"])
    assert status == 2 and "--gamma" in capsys.readouterr().err
    status = main(["--machine", str(kinematics.machine.folder), "workspace", "--slice-y", "5",
                   "--resolution", str(COARSE), "--out", str(tmp_path / "never.png"), "--quiet"])
    assert status == 2 and "--slice-y" in capsys.readouterr().err
    assert not (tmp_path / "never.png").exists()


def test_the_cli_command_on_the_default_machine(tmp_path, capsys):
    """`gantrytau workspace` as a user types it: a negative range needs no `=`."""
    out = tmp_path / "map.png"
    assert main(["workspace", "--alpha", "-0.05:0.05:2", "--resolution", "0.1", "--out", str(out), "--json",
                 "--quiet"]) == 0
    figures = json.loads(capsys.readouterr().out)
    assert figures["volume_m3"] > 0.3 and len(figures["bounds"]) == 3 and figures["alpha"] == [-0.05, 0.05]
    assert out.stat().st_size > 10_000


def _ideal_box(geometry):
    """The default box as it was computed for tracks along X (the stroke plus b_x in X)."""
    boxes = []
    for link in geometry.links:
        reach = (float(geometry.limits.actuators[TELESCOPIC[link.name]][1]) if link.telescopic
                 else float(link.length)) + math.hypot(*map(float, link.platform_offset))
        low, high = (float(v) for v in geometry.limits.actuators[link.cart - 1])
        bx, by, bz = map(float, link.base_offset)
        boxes.append(((low + bx - reach, high + bx + reach), (by - reach, by + reach), (bz - reach, bz + reach)))
    return tuple((max(b[axis][0] for b in boxes), min(b[axis][1] for b in boxes)) for axis in range(3))


TELESCOPIC = {"C": 3, "F": 4}


def test_default_box_of_tracks_along_x_is_the_strokes_plus_the_offsets():
    geometry = geometry_from_dict(geometry_data())
    assert default_bounds(geometry) == _ideal_box(geometry)   # exactly, float for float


def test_default_box_of_tilted_tracks_follows_each_track_and_offset():
    """Tilted tracks (about 1 mrad) and encoder offsets (mm) move the box: by the offsets in X and by
    the tilt times the stroke (~2 mm) in Y and Z. Each link's box holds its base joint at both ends
    of its stroke, b + (q + o) d, widened by its reach; the default box is their intersection."""
    data = geometry_data()
    data["tracks"] = tomllib.loads((DEFAULT_GEOMETRY_FILE.parent / "tilted_example.toml").read_text())["tracks"]
    tilted = geometry_from_dict(data)
    box, ideal = default_bounds(tilted), _ideal_box(tilted)
    assert box != ideal and max(abs(a - b) for pa, pb in zip(box, ideal) for a, b in zip(pa, pb)) < 0.01
    expected = [[-math.inf, math.inf] for _ in range(3)]
    for link in tilted.links:
        reach = (float(tilted.limits.actuators[TELESCOPIC[link.name]][1]) if link.telescopic
                 else float(link.length)) + math.hypot(*map(float, link.platform_offset))
        d = np.array([float(v) for v in tilted.direction(link.cart)])
        ends = [np.array([float(v) for v in link.base_offset]) + (float(q) + float(tilted.encoder_offset(link.cart))) * d
                for q in tilted.limits.actuators[link.cart - 1]]
        for axis in range(3):
            expected[axis][0] = max(expected[axis][0], min(e[axis] for e in ends) - reach)
            expected[axis][1] = min(expected[axis][1], max(e[axis] for e in ends) + reach)
    assert np.allclose(box, expected, rtol=0, atol=1e-15)
