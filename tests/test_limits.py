"""Joint limits and collisions (gantrytau.model.limits, C gt_limits, gantrytau.kinematics.limit_margins).

Each kind of limit is found at a constructed pose and not at home, in C and Python alike; a
solution within its limits has every margin positive; the margins are checked against an
independent computation from the drawing's joint positions; `--all` marks instead of dropping;
the pre-flight names the time, the move and the limit; a geometry without limits has none.
"""
import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from gantrytau.core import abi
from gantrytau.kinematics.api import Kinematics
from gantrytau.model.rotation import rotation_matrix as _rotation
from gantrytau.viz.drawing import joint_positions
from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, GeometryError, geometry_from_dict, load_geometry
from gantrytau.core.toml_files import read_toml

HOME = (0.6542, 0.7964, 1.0886, 0.0, 0.0)
LABEL = {label: code for code, label in abi.LIMIT_LABELS.items() if label}
# poses where the default geometry's first broken limit is the one named (found by a seeded
# random search over X -0.5..3, Y 0.3..1.3, Z 0.3..1.5, alpha, gamma -1.2..1.2)
PAST = {
    "q1": (2.997, 0.611, 0.498, 0.154, 0.331),
    "q2": (2.579, 0.766, 1.278, -0.528, 0.576),
    "q3": (0.321, 0.513, 0.536, -0.398, -0.97),
    "q4": (1.262, 0.342, 0.725, 1.104, 0.887),
    "q5": (0.696, 0.711, 1.129, -1.104, 0.188),
    "A_base": (1.023, 0.371, 0.403, 0.663, 0.4),
    "B_base": (0.842, 0.486, 0.465, -0.351, -1.124),
    "C_base": (1.338, 1.055, 1.037, -0.079, -1.142),
    "D_base": (1.022, 0.327, 0.845, -0.077, 0.414),
    "E_base": (1.334, 0.555, 0.641, 0.535, 0.735),
    "F_base": (1.293, 0.547, 0.698, -1.095, -0.632),
    "A_platform": (1.345, 0.758, 1.017, 0.612, -1.157),
    "B_platform": (0.818, 0.771, 0.821, 0.34, 0.806),
    "C_platform": (0.909, 0.541, 0.851, 0.604, -1.141),
    "D_platform": (1.07, 0.728, 0.8, -0.627, 0.494),
    "E_platform": (0.949, 0.696, 1.051, -0.177, 0.47),
    "F_platform": (0.703, 0.931, 1.172, 0.582, 0.219),
    "A-platform": (1.2, 0.48, 0.994, 0.552, -0.278),
}
BOX = ((0.6, 1.7), (0.70, 0.90), (0.74, 1.10), (-0.25, 0.25), (-0.25, 0.25))


@pytest.fixture(scope="module", params=["c", "python"])
def kinematics(request):
    return Kinematics(request.param)


def _box_poses(n, seed=3):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(lo, hi, n) for lo, hi in BOX])


def test_the_default_geometry_has_limits_with_sources():
    limits = load_geometry().limits
    assert limits is not None
    assert [lo < hi for lo, hi in limits.actuators] == [True] * 5
    assert {c.source for c in limits.cones} == {"assumed"}
    assert dict(limits.sources).keys() == {"actuators", "collision_exempt", "link_radius", "platform_radius"}
    assert limits.collision_exempt == ("A-C",)


@pytest.mark.parametrize("limit", sorted(PAST))
def test_each_limit_is_found_at_its_pose_and_not_at_home(kinematics, limit):
    assert kinematics.ik(HOME).status == "ok"
    result = kinematics.ik(PAST[limit])
    kind = "collision" if LABEL[limit] >= abi.FIRST_COLLISION_LIMIT else "joint_limit"
    assert (result.status, result.limit, result.solutions) == (kind, limit, [])
    assert result.excess > 0.0
    # the same verdict from every solution kept by --all, and from the margins of that solution
    everything = kinematics.ik(PAST[limit], all_solutions=True)
    principal = min((s for s in everything.solutions if s.mode == "000" and abs(s.beta) < math.pi / 2),
                    key=lambda s: abs(s.beta))
    assert principal.limit == limit and principal.excess == pytest.approx(result.excess, abs=1e-9)
    verdict, margins = kinematics.limit_margins(PAST[limit], principal.beta, principal.q)
    assert verdict == kind
    broken = [name for name, m in margins.items() if m < 0.0 and name != "A-C"]
    assert broken[0] == limit and margins[limit] == pytest.approx(-result.excess, abs=1e-9)


def test_c_and_python_give_the_same_verdicts_and_margins():
    c, py = Kinematics("c"), Kinematics("python")
    rng = np.random.default_rng(11)
    poses = np.column_stack([rng.uniform(-0.5, 3.0, 300), rng.uniform(0.3, 1.3, 300), rng.uniform(0.3, 1.5, 300),
                             rng.uniform(-1.2, 1.2, 300), rng.uniform(-1.2, 1.2, 300)])
    a, b = c.ik_batch(poses, threads=1), py.ik_batch(poses, threads=1)
    assert (a.status == b.status).all() and (a.limit == b.limit).all()
    assert np.array_equal(a.excess, b.excess)
    assert 7 in set(a.status.tolist())  # the sample reaches past the limits (collisions: A-platform below)
    every = c.ik_batch(poses, all_solutions=True, threads=2)
    for i in range(0, 300, 7):
        for j in range(every.count[i]):
            m_c = c.limit_margins(poses[i], every.beta[i, j], every.q[i, j])
            m_py = py.limit_margins(poses[i], every.beta[i, j], every.q[i, j])
            assert m_c[0] == m_py[0]
            assert all(abs(m_c[1][k] - m_py[1][k]) <= 1e-12 for k in m_c[1])


def test_ok_poses_keep_every_limit(kinematics):
    poses = _box_poses(400 if kinematics.backend == "c" else 60)
    batch = kinematics.ik_batch(poses, threads=2)
    assert batch.ok.all()  # the box is inside the default limits
    margins = kinematics.limit_margins_batch(poses, batch.beta, batch.q, threads=2)
    assert (margins.status == 0).all()
    checked = [code for code in range(abi.LIMIT_COUNT) if abi.LIMIT_LABELS[code] != "A-C"]
    assert (margins.margins[:, checked] > 0.0).all()
    assert (batch.limit == -1).all() and (batch.excess == 0.0).all()


def _segment_distance_by_search(p1, e1, p2, e2):
    """min over s of min over t of |P(s) - Q(t)|: golden-section search on s (the inner distance
    is convex in s), t in closed form. Independent of the library's closed-form algorithm."""
    p1, e1, p2, e2 = map(np.asarray, (p1, e1, p2, e2))

    def inner(s):
        point = p1 + s * (e1 - p1)
        d = e2 - p2
        t = np.clip(np.dot(point - p2, d) / np.dot(d, d), 0.0, 1.0)
        return np.linalg.norm(point - (p2 + t * d))

    lo, hi = 0.0, 1.0
    golden = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(200):
        a, b = hi - golden * (hi - lo), lo + golden * (hi - lo)
        if inner(a) < inner(b):
            hi = b
        else:
            lo = a
    return min(inner(0.5 * (lo + hi)), inner(0.0), inner(1.0))


def test_margins_match_an_independent_computation():
    kinematics = Kinematics("c")
    geometry = kinematics.machine.geometry
    limits = geometry.limits
    names = "ABCDEF"
    for pose in list(_box_poses(12, seed=5)) + [PAST["A_platform"], PAST["A-platform"]]:
        result = kinematics.ik(pose, all_solutions=True)
        solution = result.solutions[0]
        _, margins = kinematics.limit_margins(pose, solution.beta, solution.q)
        base, platform = joint_positions(kinematics.machine.kernels, pose, solution.beta, solution.q)
        rotation = np.array(_rotation(pose[3], solution.beta, pose[4]))
        for i, (lo, hi) in enumerate(limits.actuators):
            assert margins[f"q{i + 1}"] == pytest.approx(min(solution.q[i] - float(lo), float(hi) - solution.q[i]),
                                                         abs=1e-12)
        for cone in limits.cones:
            link, where = cone.joint.split("_")
            u = np.array(platform[link]) - np.array(base[link])
            axis = np.array([float(v) for v in cone.axis])
            if where == "platform":
                u, axis = -u, rotation @ axis
            angle = math.acos(np.clip(np.dot(u, axis) / np.linalg.norm(u) / np.linalg.norm(axis), -1.0, 1.0))
            assert margins[cone.joint] == pytest.approx(float(cone.max_angle) - angle, abs=1e-9)
        radius = [float(r) for r in limits.link_radius]
        for a, b in abi.LINK_PAIRS:
            distance = _segment_distance_by_search(base[a], platform[a], base[b], platform[b])
            reach = radius[names.index(a)] + radius[names.index(b)]
            assert margins[f"{a}-{b}"] == pytest.approx(distance - reach, abs=1e-9)
        for i, n in enumerate(names):
            d = np.array(platform[n]) - np.array(base[n])
            t = np.clip(np.dot(np.array(pose[:3]) - base[n], d) / np.dot(d, d), 0.0, 1.0)
            distance = np.linalg.norm(np.array(base[n]) + t * d - pose[:3])
            assert margins[f"{n}-platform"] == pytest.approx(distance - radius[i] - float(limits.platform_radius),
                                                             abs=1e-12)


def test_the_pre_tests_never_call_touching_segments_apart():
    """extents_apart, lines_apart and segment_line_apart only skip the exact distance: wherever one
    says apart, the segments (measured by search) must be farther apart than the reach.
    Near-parallel pairs, as the links of one arm, are what segment_line_apart is for; all are also
    asked of pairs closer than the reach (they must say no)."""
    from gantrytau.kinematics.limit_margins import extents_apart, lines_apart, segment_line_apart

    rng = np.random.default_rng(14)
    said_apart = {"extents": 0, "lines": 0, "segment-line": 0}
    for case in range(3000):
        p1, p2 = rng.uniform(-0.3, 0.3, 3), rng.uniform(-0.3, 0.3, 3)
        d1 = rng.uniform(-1.0, 1.0, 3)
        d2 = d1 * rng.uniform(0.5, 1.5) + rng.normal(0.0, [0.0, 1e-3, 0.05, 1.0][case % 4], 3)
        distance = _segment_distance_by_search(p1, p1 + d1, p2, p2 + d2)
        low1, high1 = np.minimum(p1, p1 + d1), np.maximum(p1, p1 + d1)
        low2, high2 = np.minimum(p2, p2 + d2), np.maximum(p2, p2 + d2)
        for reach in (0.5 * distance, 0.999 * distance, distance, 1.001 * distance, 2.0 * distance):
            for test, apart in (("extents", extents_apart(low1, high1, low2, high2, reach)),
                                ("lines", lines_apart(p1, d1, d1 @ d1, p2, d2, d2 @ d2, reach)),
                                ("segment-line", segment_line_apart(p1, d1, d1 @ d1, p2, d2, reach))):
                if apart:
                    said_apart[test] += 1
                    assert distance > reach * (1.0 - 1e-9), (test, case, distance, reach)
    assert sum(said_apart.values()) > 5000 and said_apart["extents"] > 300, said_apart  # they decide most


def test_all_solutions_are_marked_not_dropped(kinematics):
    everything = kinematics.ik(PAST["q1"], all_solutions=True)
    assert everything.status == "joint_limit" and everything.limit == "q1"
    assert everything.solutions and all(s.limit is not None for s in everything.solutions)
    # a pose where some branches keep their limits and others break them: ok, each marked
    mixed = kinematics.ik((1.2, 0.8, 0.9, 0.1, 0.0), all_solutions=True)
    marks = {s.limit for s in mixed.solutions}
    assert mixed.status == "ok" and None in marks and len(marks) > 1
    for s in mixed.solutions:
        assert ("limit" in s.as_dict()) == (s.limit is not None)


def test_tracking_refuses_past_a_limit_and_goes_on(kinematics):
    # along X past the end of tracks 1 and 2: ok, then joint_limit (q1, q2), then ok again on the way back
    xs = np.concatenate([np.linspace(1.5, 3.0, 16), np.linspace(3.0, 1.5, 16)])
    poses = np.column_stack([xs, np.full(32, 0.8), np.full(32, 0.9), np.zeros(32), np.zeros(32)])
    batch = kinematics.ik_batch(poses, near_beta=0.8)
    names = batch.status_names()
    assert names[0] == names[-1] == "ok" and "joint_limit" in names
    past = [i for i, n in enumerate(names) if n == "joint_limit"]
    assert {batch.limit_names()[i] for i in past} <= {"q1", "q2"}
    assert all(batch.beta[i] == 0.0 and not batch.q[i].any() for i in past)
    single = [kinematics.ik(p).status for p in poses]
    assert single == names


def test_cli_names_the_limit(tmp_path):
    out = subprocess.run([sys.executable, "-m", "gantrytau.cli", "ik", "50", "0.8", "1", "0", "0", "--json"],
                         capture_output=True, text=True)
    answer = json.loads(out.stdout)
    assert answer["status"] == "joint_limit" and answer["limit"] == "q1" and answer["excess"] > 47
    text = subprocess.run([sys.executable, "-m", "gantrytau.cli", "ik", *map(str, PAST["A-platform"])],
                          capture_output=True, text=True).stdout
    assert re.search(r"collision: past A-platform overlapping by [0-9.]+ mm", text)


def test_preflight_names_time_move_and_limit(tmp_path):
    from gantrytau.model.drive_train import load_drive_train
    from gantrytau.path.program import load_path_program
    from gantrytau.path.planner import make_trajectory
    from gantrytau.path.preflight import preflight

    path = tmp_path / "off_the_track.toml"
    path.write_text(
        "# home, then along X past the end of track 3\n"
        "moves = [\n"
        "  [0.6542, 0.7964, 1.0886, 0.0, 0.0, 200, 0],\n"
        "  [2.8, 0.7964, 1.0886, 0.0, 0.0, 200, 0],\n"
        "]\n", encoding="utf-8")
    program = load_path_program(path)
    report = preflight(make_trajectory(program), Kinematics("c"), load_drive_train(), dt=0.01)
    assert not report.ok
    assert re.match(r"t = [0-9.]+ s \(moves\[1\]\), pose .*: IK joint_limit: the range of q3 by [0-9.e-]+ m",
                    report.failure), report.failure


def _limits_text():
    return DEFAULT_GEOMETRY_FILE.read_text(encoding="utf-8")


def _data():
    return read_toml(DEFAULT_GEOMETRY_FILE, GeometryError, "geometry file")


@pytest.mark.parametrize("change, message", [
    (lambda d: d["limits"].pop("actuators"), r"limits\.actuators: missing"),
    (lambda d: d["limits"]["actuators"].update(q1=[1.0, 0.5]), r"limits\.actuators\.q1: the lowest"),
    (lambda d: d["limits"]["actuators"].update(q4=[0.0, 1.2]), r"limits\.actuators\.q4\[0\]: a telescopic"),
    (lambda d: d["limits"]["actuators"].update(q9=[0.0, 1.2]), r"limits\.actuators\.q9: unknown actuator"),
    (lambda d: d["limits"].update(platform_radius=-0.1), r"limits\.platform_radius: -0\.1 m is outside"),
    (lambda d: d["limits"]["link_radius"].pop("E"), r"limits\.link_radius\.E: missing"),
    (lambda d: d["limits"].update(collision_exempt=["A-G"]), r"limits\.collision_exempt: 'A-G' is not a link pair"),
    (lambda d: d["limits"]["cones"]["A_base"].update(axis=[0, 0, 0]), r"limits\.cones\.A_base\.axis: .* no direction"),
    (lambda d: d["limits"]["cones"]["B_platform"].update(max_angle=4.0), r"limits\.cones\.B_platform\.max_angle"),
    (lambda d: d["limits"]["cones"]["B_platform"].update(source="guess"), r"limits\.cones\.B_platform\.source"),
    (lambda d: d["limits"]["source"].pop("link_radius"), r"limits\.source\.link_radius: missing"),
])
def test_a_malformed_limits_table_names_the_field(change, message):
    data = _data()
    change(data)
    with pytest.raises(GeometryError, match=message):
        geometry_from_dict(data, "test.toml")


def test_a_geometry_without_limits_has_none_and_keeps_its_hash():
    data = _data()
    data.pop("limits")
    bare = geometry_from_dict(data, "bare.toml")
    assert bare.limits is None
    assert "limits" not in bare.canonical_text()
    assert bare.content_hash() != load_geometry().content_hash()


def test_regenerate_refuses_a_home_outside_the_limits():
    from gantrytau.derive.geometry_check import CHECK_HOME_LIMITS, ModelCheckError, check_geometry_model

    for change, message in [
        (lambda d: d["limits"]["actuators"].update(q1=[0.0, 1.65]), r"q1 = -0\.154774 m at the home pose"),
        (lambda d: d["limits"]["cones"]["E_base"].update(axis=[0, 1, 0]), r"deflects .* of joint E_base"),
        (lambda d: d["limits"].update(collision_exempt=[], link_radius=dict(d["limits"]["link_radius"], A=0.02, C=0.02)),
         r"links A and C overlap by"),  # 27 mm apart at home
        (lambda d: d["limits"].update(platform_radius=0.06), r"link A overlaps the platform's hub"),
    ]:
        data = _data()
        change(data)
        with pytest.raises(ModelCheckError, match=message) as raised:
            check_geometry_model(geometry_from_dict(data, "test.toml"))
        assert raised.value.check == CHECK_HOME_LIMITS


@pytest.fixture(scope="module")
def thick_links(tmp_path_factory):
    """A machine whose links are 50 mm thick (and its hub 5 mm): pairs overlap inside the box."""
    from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE
    from gantrytau.machine.generate import generate_machine

    text = _limits_text()
    text = re.sub(r"link_radius = \{[^}]*\}", "link_radius = { A = 0.05, B = 0.05, C = 0.05, D = 0.05, E = 0.05, "
                  "F = 0.05 }", text)
    text = text.replace("platform_radius = 0.04", "platform_radius = 0.005")
    folder = tmp_path_factory.mktemp("thick")
    (folder / "thick.toml").write_text(text, encoding="utf-8")
    generate_machine(folder / "thick.toml", folder / "machine", DEFAULT_DRIVE_TRAIN_FILE, fmus=False)
    return folder / "machine"


@pytest.mark.parametrize("backend", ["c", "python"])
def test_a_collision_of_two_links_is_found_and_not_at_home(thick_links, backend):
    kinematics = Kinematics(backend, machine=thick_links)
    assert kinematics.ik(HOME).status == "ok"
    # the box's closest pairs (B-C 70 mm, D-F 65 mm apart there) overlap with 50 mm links
    result = kinematics.ik((1.4, 0.9, 0.74, -0.25, -0.25))
    assert result.status == "collision" and result.limit in {"A-B", "B-C", "D-E", "D-F"}
    everything = kinematics.ik((1.4, 0.9, 0.74, -0.25, -0.25), all_solutions=True)
    solution = next(s for s in everything.solutions if s.mode == "000" and s.limit == result.limit)
    _, margins = kinematics.limit_margins((1.4, 0.9, 0.74, -0.25, -0.25), solution.beta, solution.q)
    assert margins[result.limit] == pytest.approx(-result.excess, abs=1e-12) and result.excess > 0.0
    # the exempt pair A-C is measured (and overlaps) but never the verdict
    assert margins["A-C"] < 0.0 and result.limit != "A-C"


def test_the_controller_fmu_stops_at_the_limit(tmp_path):
    from fmpy import simulate_fmu

    from gantrytau.cli import main

    path = tmp_path / "off_track.toml"
    path.write_text("moves = [\n  [0.6542, 0.7964, 1.0886, 0.0, 0.0, 200, 0],\n"
                    "  [2.8, 0.7964, 1.0886, 0.0, 0.0, 200, 0],\n]\n", encoding="utf-8")
    assert main(["fmu", "--path", str(path), "--out", str(tmp_path / "out")]) == 0
    # no logger of our own: fmpy's FMI 2 logger proxy would keep it in a global past this test
    result = simulate_fmu(str(tmp_path / "out" / "GantryTauController-fmi2.fmu"), step_size=0.001,
                          output=["status", "done"])
    assert result["status"][0] == 0
    assert result["status"][-1] == abi.STATUS["joint_limit"] and not result["done"][-1]


def test_the_plant_fmu_reports_a_cart_past_its_track(tmp_path):
    from fmpy import simulate_fmu

    from gantrytau.fmu.build import build_all

    built = build_all(tmp_path)
    plant = next(str(p) for p in built if "Plant-fmi2" in str(p))
    inside = simulate_fmu(plant, stop_time=0.01, step_size=0.001, output=["status"])
    assert inside["status"][-1] == 0
    # cart 1 started 50 mm before the end of its track (-0.40 m; home has -0.155 m)
    past = simulate_fmu(plant, stop_time=0.01, step_size=0.001, output=["status", "tcp[1]"],
                        start_values={"q_start[1]": -0.45})
    assert past["status"][-1] == abi.STATUS["joint_limit"]


@pytest.mark.property
def test_property_c_and_python_agree_past_the_limits():
    from hypothesis import given, settings
    from hypothesis import strategies as st

    c, py = Kinematics("c"), Kinematics("python")
    coordinate = st.floats(-0.5, 3.0, allow_nan=False)
    angle = st.floats(-1.6, 1.6, allow_nan=False)

    @settings(deadline=None)
    @given(st.tuples(coordinate, st.floats(0.0, 1.6), st.floats(0.0, 1.8), angle, angle),
           st.sampled_from(["000", "001", "010", "100", "111"]))
    def check(pose, mode):
        a, b = c.ik(pose, mode), py.ik(pose, mode)
        assert (a.status, a.limit) == (b.status, b.limit)
        assert a.excess == pytest.approx(b.excess, abs=1e-12)
        if a.status in ("joint_limit", "collision"):
            assert a.excess > 0.0 and not a.solutions
            assert (LABEL[a.limit] >= abi.FIRST_COLLISION_LIMIT) == (a.status == "collision")
        for s in c.ik(pose, all_solutions=True).solutions:
            verdict, margins = c.limit_margins(pose, s.beta, s.q)
            assert all(math.isfinite(m) for m in margins.values())
            broken = [n for n, m in margins.items() if m < 0.0 and n != "A-C"]
            assert (verdict == "ok") == (not broken) and (s.limit is None) == (not broken)
            if broken:
                assert s.limit == broken[0]

    check()
