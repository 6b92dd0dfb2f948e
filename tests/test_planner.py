"""The path planner: continuity, corner cut, timing, zone clipping, seed compatibility, bad files."""
import math

import numpy as np
import pytest

from gantrytau.path.program import MAX_POINTS, PATHS, PathProgramError, load_path_program, path_program_from_dict
from gantrytau.path.planner import SeedTrajectory, plan

SHORT = PATHS / "short_path.toml"
LONG = PATHS / "long_path.toml"


def _program(moves, **options):
    return path_program_from_dict({"moves": moves, **options}, "test.toml")


@pytest.fixture(scope="module", params=["short", "long"])
def trajectory(request):
    return plan(load_path_program(SHORT if request.param == "short" else LONG))


def _knot_times(trajectory):
    out = []
    for j, h in enumerate(trajectory.blends):
        tau = trajectory.pieces[j + 1].start_time
        out += [tau - h, tau + h]
    return out


def test_position_and_velocity_continuous_at_every_blend_boundary(trajectory):
    """Either side of each blend boundary, position and velocity differ only by what the
    velocity and acceleration carry them over 2 eps (no jump)."""
    eps = 1e-9
    worst_position = worst_velocity = 0.0
    for t in _knot_times(trajectory):
        (p0, v0, a0), (p1, v1, a1) = trajectory.evaluate(t - eps), trajectory.evaluate(t + eps)
        for i in range(5):
            worst_position = max(worst_position, abs(p1[i] - p0[i]) - eps * (abs(v0[i]) + abs(v1[i])))
            worst_velocity = max(worst_velocity, abs(v1[i] - v0[i]) - eps * (abs(a0[i]) + abs(a1[i])))
    assert worst_position <= 1e-12
    assert worst_velocity <= 1e-12


def test_pieces_meet_exactly(trajectory):
    """Each straight piece ends where the next begins (the blends' corner), to rounding."""
    for a, b in zip(trajectory.pieces, trajectory.pieces[1:]):
        end = [s + v * a.duration for s, v in zip(a.start, a.velocity)]
        assert max(abs(x - y) for x, y in zip(end, b.start)) <= 1e-12
        assert abs(a.start_time + a.duration - b.start_time) <= 1e-12


def test_starts_and_ends_at_rest_with_bounded_acceleration(trajectory):
    assert trajectory.evaluate(0.0)[1] == (0.0,) * 5
    assert max(map(abs, trajectory.evaluate(trajectory.total_time - 1e-12)[1])) <= 1e-9
    for j, piece in enumerate(trajectory.pieces):
        if piece.velocity == (0.0,) * 5:  # a stop: its blends obey max_accel
            for knot in (j - 1, j):
                if 0 <= knot < len(trajectory.blends):
                    a, b = trajectory.pieces[knot], trajectory.pieces[knot + 1]
                    change = [y - x for x, y in zip(a.velocity, b.velocity)]
                    acceleration = math.sqrt(sum(c * c for c in change[:3])) / (2 * trajectory.blends[knot])
                    assert acceleration <= 0.5 * (1 + 1e-12)


def test_corner_is_cut_by_the_expected_distance():
    """A 90-degree corner at speed v with zone z: the blend starts z before the corner and at its
    middle passes z * sqrt(2) / 4 from it (V changes by v sqrt 2 over 2 t', t' = z / v)."""
    moves = [[0.6, 0.8, 1.0, 0, 0, 0, 0], [1.0, 0.8, 1.0, 0, 0, 50, 60], [1.0, 0.8, 0.6, 0, 0, 50, 0]]
    trajectory = plan(_program(moves))
    tau = trajectory.pieces[2].start_time
    middle, _, _ = trajectory.evaluate(tau)
    corner = np.array([1.0, 0.8, 1.0])
    assert np.linalg.norm(np.array(middle[:3]) - corner) == pytest.approx(0.060 * math.sqrt(2) / 4, rel=1e-12)
    start, _, _ = trajectory.evaluate(tau - trajectory.blends[1])
    assert np.linalg.norm(np.array(start[:3]) - corner) == pytest.approx(0.060, rel=1e-12)


def test_total_time_is_the_sum_of_segment_times():
    program = load_path_program(SHORT)
    trajectory = plan(program)
    segments = sum(math.dist(a[:3], b[:3]) / (b[5] * 1e-3) for a, b in zip(program.moves, program.moves[1:]))
    ramps = 2 * 0.05 / (2 * 0.5)  # start and stop: v / (2 a) each
    assert trajectory.total_time == pytest.approx(segments + ramps, rel=1e-12)
    assert sum(p.duration for p in trajectory.pieces) == pytest.approx(trajectory.total_time, rel=1e-12)


def test_zones_are_clipped_with_a_warning():
    moves = [[0.6, 0.8, 1.0, 0, 0, 0, 0], [0.7, 0.8, 1.0, 0, 0, 50, 80], [0.7, 0.8, 0.6, 0, 0, 50, 0]]
    trajectory = plan(_program(moves))
    assert trajectory.blends[1] == pytest.approx(0.5 * 0.1 / 0.05)  # half of the 100 mm segment
    assert any("moves[1]: zone 80.0 mm clipped to 50.0 mm" in w for w in trajectory.warnings)


def test_pure_turn_is_timed_by_ori_speed():
    moves = [[0.6, 0.8, 1.0, 0, 0, 0, 0], [0.6, 0.8, 1.0, 0.2, -0.1, 50, 0], [0.9, 0.8, 1.0, 0.2, -0.1, 50, 0]]
    trajectory = plan(_program(moves, ori_speed=0.25))
    turn = trajectory.pieces[1]
    assert turn.duration == pytest.approx(0.2 / 0.25)
    assert turn.velocity[:3] == (0.0, 0.0, 0.0)
    for t in np.linspace(0, trajectory.total_time, 1001):
        assert all(map(math.isfinite, trajectory.evaluate(t)[0]))


def test_orientation_is_blended_with_position():
    trajectory = plan(load_path_program(SHORT))
    tau = trajectory.pieces[2].start_time
    inside = trajectory.evaluate(tau)
    assert inside[2][3] != 0.0 and inside[2][0] != 0.0  # alpha accelerates in the same window as X


def _seed_equations(program, t):
    """Seed eq. 3.1-3.3 (with erratum 6), written out again from the thesis, position only."""
    p = [np.array(m[:3]) for m in program.points()]
    times, zones = [0.0], [0.0]
    for a, b in zip(program.points(), program.points()[1:]):
        times.append(times[-1] + math.dist(a[:3], b[:3]) / (b[5] * 1e-3))
        zones.append(b[6] / b[5])
    zones[-1] = 0.0
    for k in range(len(p) - 1):
        t0, t1 = times[k], times[k + 1]
        if t0 + zones[k] < t <= t1 - zones[k + 1]:
            return p[k + 1] - (t1 - t) / (t1 - t0) * (p[k + 1] - p[k])            # eq. 3.1
        if k + 2 < len(p) and t1 - zones[k + 1] < t <= t1 + zones[k + 1]:
            tp, t2 = zones[k + 1], times[k + 2]
            return (p[k + 1] - (t - tp - t1) ** 2 / (4 * tp * (t1 - t0)) * (p[k + 1] - p[k])
                    + (t + tp - t1) ** 2 / (4 * tp * (t2 - t1)) * (p[k + 2] - p[k + 1]))  # eq. 3.2
    return p[-1] if t > 0 else p[0]


def test_seed_compatible_matches_equations_3_1_to_3_3():
    program = load_path_program(SHORT)
    seed = SeedTrajectory(program, tstep=0.01)
    assert seed.total_time == pytest.approx(85.0, abs=1e-9)
    checked = 0
    for t in np.arange(0.005, seed.total_time, 0.01):
        # Appendix C starts each blend one Tstep late (its "+ Tstep"): skip that step
        if any(tb - z < t <= tb - z + 0.01 for tb, z in zip(seed.tpoint, seed.tzone) if z > 0):
            continue
        position, _, _ = seed.evaluate(t)
        assert np.max(np.abs(np.array(position[:3]) - _seed_equations(program, t))) <= 1e-12, t
        checked += 1
    assert checked > 8000


def test_seed_compatible_keeps_its_flaws():
    program = load_path_program(SHORT)
    seed = SeedTrajectory(program, tstep=0.01)
    # an instant speed step at the start, and orientation velocity jumping at a corner
    assert seed.evaluate(1e-6)[1][0] == pytest.approx(0.05)
    corner = seed.tpoint[2]
    assert seed.evaluate(corner - 1e-6)[1][3] != seed.evaluate(corner + 1e-6)[1][3]


BAD = [
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 50]]}, "moves[1]: expected 7 values"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0, 5]]}, "moves[1].vel: the speed into this move must be positive"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, -5, 5]]}, "moves[1].vel"),
    ({"loops": 2, "moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 50, 5]]}, "moves[0].vel"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, float("nan"), 0, 0, 0, 50, 5]]}, "moves[1].Y: must be finite"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 50, -1]]}, "moves[1].zone: must not be negative"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0]] * 2, "speed": 3}, "speed: unknown key"),
    ({"moves": [[i, 0, 0, 0, 0, 50, 0] for i in range(MAX_POINTS + 44)]}, f"more than the planner's {MAX_POINTS}"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 50, 5]], "max_accel": 0}, "max_accel: must be positive"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, "fast", 5]]}, "moves[1].vel: expected a number"),
    ({"moves": [[0, 0, 0, 0, 0, 0, 0]]}, "at least 2 moves"),
    ({"loops": 0, "moves": [[0, 0, 0, 0, 0, 0, 0], [1, 0, 0, 0, 0, 50, 5]]}, "loops: expected a whole number"),
]


@pytest.mark.parametrize("data,message", BAD)
def test_bad_path_programs_name_the_move_and_field(data, message):
    with pytest.raises(PathProgramError) as error:
        path_program_from_dict(data, "bad.toml")
    assert message in str(error.value) and "bad.toml" in str(error.value)


def test_loops_return_to_the_first_point():
    moves = [[0.6, 0.8, 1.0, 0, 0, 50, 20], [0.9, 0.8, 1.0, 0, 0, 50, 20], [0.9, 0.8, 0.8, 0, 0, 50, 20]]
    program = _program(moves, loops=2)
    assert len(program.points()) == 7 and program.points()[-1] == program.moves[0]
    trajectory = plan(program)
    assert trajectory.evaluate(trajectory.total_time)[0] == tuple(moves[0][:5])


@pytest.mark.parametrize("name,seed", [("short", False), ("short", True), ("long", False)])
def test_c_planner_equals_python(name, seed):
    from gantrytau.path.c_planner import CTrajectory

    program = load_path_program(SHORT if name == "short" else LONG)
    python = SeedTrajectory(program, 0.01) if seed else plan(program)
    c = CTrajectory(program, seed, 0.01)
    assert c.total_time == pytest.approx(python.total_time, abs=1e-12)
    worst = 0.0
    for t in np.concatenate([np.linspace(-1.0, python.total_time + 1.0, 20001),
                             [] if seed else _knot_times(python)]):
        for a, b in zip(python.evaluate(t), c.evaluate(t)):
            worst = max(worst, max(abs(x - y) for x, y in zip(a, b)))
        assert python.move_at(t) == c.move_at(t) or seed
    assert worst <= 1e-12
    if not seed:
        assert c.clipped_zones == sum("clipped" in w for w in python.warnings)


def test_c_planner_refuses_what_python_refuses():
    from gantrytau.path.c_planner import CTrajectory

    program = load_path_program(LONG)
    with pytest.raises(PathProgramError, match="moves.10. does not move the tool point"):
        SeedTrajectory(program)
    with pytest.raises(ValueError, match="refused the path"):
        CTrajectory(program, True)


def test_c_planner_equals_python_at_full_capacity():
    """As many points as the planner holds (the capacity of gantrytau/core/abi.py), every other one a
    corner with a zone: the C's fixed arrays hold them all, and C and Python agree."""
    from gantrytau.path.c_planner import CTrajectory

    moves = [[0.6 + 0.001 * i, 0.8 + 0.01 * (i % 2), 1.0, 0.0, 0.0, 50, 2 * (i % 2)] for i in range(MAX_POINTS)]
    program = _program(moves)
    python, c = plan(program), CTrajectory(program)
    assert len(python.pieces) <= 2 * MAX_POINTS + 1
    assert c.total_time == pytest.approx(python.total_time, abs=1e-12)
    for t in np.linspace(0.0, python.total_time, 5001):
        for a, b in zip(python.evaluate(t), c.evaluate(t)):
            assert max(abs(x - y) for x, y in zip(a, b)) <= 1e-12


def test_path_file_bounds_lie_within_the_planners_range():
    """A path file accepted by path_program is inside what both planners take (gantrytau/core/abi.py),
    so the file's messages come first and the planners' range checks are a second line."""
    from gantrytau.core import abi
    from gantrytau.path.program import BOUNDS

    for column in ("X", "Y", "Z"):
        assert -abi.MAX_LENGTH <= BOUNDS[column][0] and BOUNDS[column][1] <= abi.MAX_LENGTH
    for column in ("alpha", "gamma"):
        assert -abi.MAX_ANGLE <= BOUNDS[column][0] and BOUNDS[column][1] <= abi.MAX_ANGLE
    for key in ("vel", "max_accel", "ori_speed", "ori_accel"):
        assert 1.0 / abi.PATH_MAX_RATE <= BOUNDS[key][0] and BOUNDS[key][1] <= abi.PATH_MAX_RATE
    assert BOUNDS["zone"][1] <= abi.PATH_MAX_RATE
