"""Hostile input to the kinematics and the planner, both backends: every output is finite or the
status is not ok, and ok means the answer satisfies its equations (the IK: all six link
equations to 1e-9 m, by the independent numpy model of conftest.py). Inputs beyond the
documented range (gantrytau/core/abi.py: MAX_LENGTH, MAX_ANGLE, PATH_MAX_RATE) are invalid_input,
inputs within it never are. The three reproduced defects are regression tests here; the
Hypothesis properties (marked `property`: short in the suite, long under `make property`) and the
C fuzz harness (tests/c/fuzz_kinematics.c: a short run here, `make fuzz` for a long one) search
for more."""
from __future__ import annotations

import ctypes
import math
import random
import os
import re
import shutil
import subprocess

import pytest
from hypothesis import assume, given, note
from hypothesis import strategies as st

from gantrytau.core import abi
from gantrytau.kinematics import c_backend
from gantrytau.kinematics import python_twin as solver
from gantrytau.kinematics.api import Kinematics
from gantrytau.path.c_planner import CTrajectory
from gantrytau.path.program import PathProgram, PathProgramError
from gantrytau.path.planner import SeedTrajectory, make_trajectory, plan

from conftest import HOME

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOLERANCE = 1e-9  # m, on every link equation of an ok answer
MAX_LENGTH, MAX_ANGLE, MAX_RATE = abi.MAX_LENGTH, abi.MAX_ANGLE, abi.PATH_MAX_RATE
# the mechanism's kinematics, nothing refused past the geometry's limits (conftest.py says why)
BACKENDS = {"c": c_backend.unlimited(), "python": solver.PythonSolver(solver.kernels, limits=False)}
OK, INVALID = abi.STATUS["ok"], abi.STATUS["invalid_input"]


# ---------------------------------------------------------------- shared checks

def _valid_pose5(pose):
    return all(abs(v) <= MAX_LENGTH for v in pose[:3]) and all(abs(v) <= MAX_ANGLE for v in pose[3:])


def _valid_q(q):
    return all(abs(v) <= MAX_LENGTH for v in q)


def _finite(values):
    return all(math.isfinite(v) for v in values)


def _flat(rows):
    return [v for row in rows for v in row]


def _check_solution(reference, pose, beta, q, mode=None, got_mode=None):
    """An ok IK answer: finite, beta in (-pi, pi], all six links to TOLERANCE."""
    assert _finite(q) and math.isfinite(beta), (pose, beta, q)
    assert -math.pi < beta <= math.pi, (pose, beta)
    if mode is not None:
        assert got_mode == mode
    errors = reference.length_errors((*pose[:4], beta, pose[4]), q)
    worst = max(abs(e) for e in errors.values())
    assert worst <= TOLERANCE, (pose, beta, q, errors)
    return worst


# ---------------------------------------------------------------- the three reproduced defects

@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("previous", [1e30, -1e30, 1e300, -1e300, 1.7976931348623157e308, 1e16, 2.0 ** 53 + 2,
                                      7.0, -7.0, 100 * math.pi, 5e-324, -0.0, math.pi, -math.pi])
def test_tracking_from_any_finite_previous_beta_is_consistent(backend, previous, reference):
    """Defect 1: `ik 0.6542 0.7964 1.0886 0 0 --near-beta 1e30` gave ok, beta 0.02784 with the q of
    the root beta = -2.728: the previous beta was used unwrapped, and Newton's steps vanished in
    the rounding of 1e30. It is wrapped first now; any finite previous beta gives a root whose
    beta and q belong together."""
    kinematics = Kinematics(backend, limits=False)
    result = kinematics.ik(HOME, "000", near_beta=previous)
    assert result.status == "ok"
    solution = result.solutions[0]
    _check_solution(reference, HOME, solution.beta, solution.q)
    roots = [s.beta for s in kinematics.ik(HOME, all_solutions=True).solutions if s.mode == "000"]
    assert min(abs(solution.beta - r) for r in roots) <= 1e-12
    wrapped = solver.wrap_angle(previous)
    nearest = min(roots, key=lambda r: abs(solver.wrap_angle(r - wrapped)))
    assert solution.beta == pytest.approx(nearest, abs=1e-12)


def test_tracking_from_1e30_is_the_same_in_c_and_python():
    a = Kinematics("c").ik(HOME, "000", near_beta=1e30)
    b = Kinematics("python").ik(HOME, "000", near_beta=1e30)
    assert a.solutions[0].beta == pytest.approx(b.solutions[0].beta, abs=1e-12)
    assert a.solutions[0].q == pytest.approx(b.solutions[0].q, abs=1e-12)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_constraints_and_jacobians_far_away_are_invalid_input(backend):
    """Defect 2: constraints at X = 1e200 gave ok with phi = inf, and gt_jacobians at X near
    -1e213 ok with NaN; beyond MAX_LENGTH they are invalid_input, outputs zero."""
    kinematics = Kinematics(backend)
    status, phi, dpose, dq = kinematics.constraints((1e200, 0.8, 1, 0, 0.6, 0), (0, 0, 0, 1.09, 1.25))
    assert status == "invalid_input"
    assert phi == [0.0] * 6 and set(_flat(dpose)) == {0.0} and set(_flat(dq)) == {0.0}
    solution = kinematics.ik(HOME).solutions[0]
    status, j5, j6 = kinematics.jacobians_at((-1e213, *HOME[1:]), solution.beta, solution.q)
    assert status == "invalid_input"
    assert set(_flat(j5)) == {0.0} and set(_flat(j6)) == {0.0}


REPRODUCER_MOVES = ((0.6542, 0.7964, 1.0886, 0.0, 0.0, 0.0, 0.0), (1e300, 0.7964, 1.0886, 0.0, 0.0, 50.0, 0.0))


def _program(moves, loops=1, seed=False, ori_speed=0.5, ori_accel=1.0, max_accel=0.5, name="hostile"):
    """A PathProgram as given, past the file checks of path_program.py: the planners' own."""
    return PathProgram(moves=tuple(tuple(m) for m in moves), loops=loops, seed_compatible=seed, ori_speed=ori_speed,
                       ori_accel=ori_accel, max_accel=max_accel, name=name)


def _c_plan(program, seed=None, tstep=0.01):
    """(status, gt_path) straight from gt_path_plan."""
    moves = ((ctypes.c_double * 7) * len(program.moves))(*[(ctypes.c_double * 7)(*m) for m in program.moves])
    use_seed = program.seed_compatible if seed is None else seed
    options = c_backend.STRUCTURES["gt_path_options"](program.ori_speed, program.ori_accel, program.max_accel, int(use_seed), tstep)
    path = c_backend.STRUCTURES["gt_path"]()
    status = c_backend.default().library.gt_path_plan(moves, len(program.moves), program.loops, ctypes.byref(options),
                                               ctypes.byref(path))
    return status, path


def _c_evaluate(path, t):
    out = [(ctypes.c_double * 5)(*[7.0] * 5) for _ in range(3)]
    move = ctypes.c_int(-1)
    status = c_backend.default().library.gt_path_evaluate(ctypes.byref(path), float(t), *out, ctypes.byref(move))
    return status, [list(o) for o in out]


@pytest.mark.parametrize("seed", [False, True])
def test_planner_refuses_a_move_beyond_range(seed):
    """Defect 3: a move at X = 1e300 was planned (GT_OK, total_time NaN, in C and Python) and
    evaluated to a non-finite pose and velocity. Both planners refuse it now: Python with a
    PathProgramError naming the move and field, C with GT_INVALID_INPUT, and the refused path
    cannot be evaluated."""
    program = _program(REPRODUCER_MOVES, seed=seed)
    with pytest.raises(PathProgramError, match=r"^hostile: moves\[1\]\.X: must be within \+-100 m"):
        make_trajectory(program)
    with pytest.raises(PathProgramError, match=r"moves\[1\]\.X"):
        (SeedTrajectory if seed else plan)(program)
    status, path = _c_plan(program)
    assert status == INVALID
    assert path.n_pieces == 0 and path.total_time == 0.0
    status, (pose, velocity, acceleration) = _c_evaluate(path, 1.0)
    assert status == INVALID and pose == velocity == acceleration == [0.0] * 5
    with pytest.raises(PathProgramError, match=r"refused the path \(invalid_input\): moves\[1\]\.X"):
        CTrajectory(program)


# ---------------------------------------------------------------- the range, exactly

@pytest.mark.parametrize("backend", ["c", "python"])
@pytest.mark.parametrize("index", range(5))
def test_the_range_limit_is_inclusive(backend, index):
    impl = BACKENDS[backend]
    limit = MAX_LENGTH if index < 3 else MAX_ANGLE
    for value, valid in ((limit, True), (-limit, True), (math.nextafter(limit, math.inf), False),
                         (-math.nextafter(limit, math.inf), False)):
        pose = list(HOME)
        pose[index] = value
        for status in (impl.ik(pose, 0)[0], impl.ik_all(pose)[0], impl.beta_roots(pose)[0],
                       impl.ik_track(pose, 0, 0.6)[0]):
            assert (status != INVALID) == valid, (pose, status)


@pytest.mark.parametrize("backend", ["c", "python"])
def test_an_answer_beyond_the_range_is_that_links_failure(backend, reference):
    """At X = MAX_LENGTH a cart would sit beyond MAX_LENGTH: no solution puts it there (every
    output of an ok answer is a valid input again)."""
    impl = BACKENDS[backend]
    for x in (MAX_LENGTH, MAX_LENGTH - 0.5, -MAX_LENGTH):
        pose = (x, *HOME[1:])
        status, link, solutions = impl.ik_all(pose)
        for beta, q, _ in solutions:
            assert _valid_q(q)
            _check_solution(reference, pose, beta, q)
        if status != OK:
            assert abi.LINK_LABELS[link] is not None


@pytest.mark.parametrize("backend", ["c", "python"])
def test_fk_far_guess_angles(backend, reference):
    """A guess many turns away is wrapped on return, and the wrapped pose still satisfies the
    equations to TOLERANCE (the wrap's error grows with the turns: hence MAX_ANGLE)."""
    impl = BACKENDS[backend]
    _, _, (beta, q, _) = impl.ik(HOME, 0)
    turns = 2 * math.pi * 15
    status, pose6, _ = impl.fk(q, (*HOME[:3], HOME[3] + turns, beta - turns, HOME[4] + turns))
    assert status == OK
    errors = reference.length_errors(pose6, q)
    assert max(abs(e) for e in errors.values()) <= TOLERANCE
    assert impl.fk(q, (*HOME[:3], 0.0, math.nextafter(MAX_ANGLE, math.inf), 0.0))[0] == INVALID


def test_a_move_too_short_to_time_is_refused_by_both():
    """A turn of 5e-324 rad passes the range but its velocity (the turn over a subnormal time)
    overflows: refused after planning, naming the move, in C and Python alike."""
    program = _program([(0.6, 0.8, 1.0, 0.0, 0.0, 0.0, 0.0), (0.6, 0.8, 1.0, 5e-324, 0.0, 50.0, 0.0)],
                       ori_speed=1e-6)
    with pytest.raises(PathProgramError, match=r"moves\[1\]: too short a move to time"):
        plan(program)
    assert _c_plan(program)[0] == INVALID


@pytest.mark.parametrize("moves,options,message", [
    # a turn of 5e-324 rad timed in 0 s (its time and ramp underflow): C divides by zero
    ([(0.6, 0.8, 1.0, 0.0, 0.0, 0.0, 0.0), (0.6, 0.8, 1.0, 5e-324, 0.0, 50.0, 0.0)],
     dict(ori_speed=1e6, ori_accel=1e6), r"moves\[1\]: too short a move to time"),
    # Appendix C: a move of 2^-40 m after 1e9 s of travel adds nothing to Tpoint (0 s long)
    ([(0.6, 0.8, 1.0, 0.0, 0.0, 0.0, 0.0), (1.6, 0.8, 1.0, 0.0, 0.0, 1e-6, 60.0),
      (1.6 + 2.0 ** -40, 0.8, 1.0, 0.0, 0.0, 1e6, 0.0)], dict(seed=True), r"moves\[1\]: the zone's blend is too short"),
])
def test_moves_that_divide_by_zero_are_refused_by_both(moves, options, message):
    """Where C divides by zero (inf or NaN, then refused), Python neither raises
    ZeroDivisionError nor accepts: a PathProgramError naming the move."""
    program = _program(moves, **options)
    with pytest.raises(PathProgramError, match=message):
        make_trajectory(program)
    assert _c_plan(program)[0] == INVALID


def test_evaluate_refuses_a_non_finite_time():
    program = _program([(0.6, 0.8, 1.0, 0.0, 0.0, 0.0, 0.0), (1.0, 0.8, 1.0, 0.0, 0.0, 50.0, 0.0)])
    for trajectory in (plan(program), SeedTrajectory(program), CTrajectory(program)):
        for t in (math.nan, math.inf, -math.inf):
            with pytest.raises(ValueError):
                trajectory.evaluate(t)


def test_null_arguments_are_invalid_input():
    library = c_backend.default().library
    pose = (ctypes.c_double * 5)(*HOME)
    assert library.gt_ik(pose, 0, None, None) == INVALID
    assert library.gt_ik_track(pose, 0, 0.5, None, None) == INVALID
    assert library.gt_ik_all(pose, None, None, None) == INVALID
    assert library.gt_ik(None, 0, ctypes.byref(c_backend._Solution()), None) == INVALID
    assert library.gt_fk((ctypes.c_double * 5)(0, 0, 0, 1, 1), None, None, None) == INVALID
    assert library.gt_constraints(None, None, None, None, None) == INVALID
    assert library.gt_path_evaluate(None, 0.0, None, None, None, None) == INVALID


# ---------------------------------------------------------------- property tests (Hypothesis)

SPECIALS = [math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-310, 1e-300,
            1e300, -1e300, 1.7976931348623157e308, -1.7976931348623157e308, 1e30, -1e30, 1e200, -1e213, 1e16,
            float(MAX_LENGTH), -float(MAX_LENGTH), math.nextafter(MAX_LENGTH, math.inf), float(MAX_ANGLE),
            math.nextafter(MAX_ANGLE, math.inf), math.pi, -math.pi, 1e-9]
hostile = st.one_of(st.sampled_from(SPECIALS), st.floats(), st.floats(allow_subnormal=True, min_value=-1e-300,
                                                                      max_value=1e-300))
workspace = st.tuples(st.floats(0.3, 1.9), st.floats(0.6, 1.0), st.floats(0.65, 1.2), st.floats(-0.3, 0.3),
                      st.floats(-0.3, 0.3))


def _nudge(draw, value):
    how = draw(st.sampled_from(["ulps", "relative", "absolute"]))
    if how == "ulps":
        for _ in range(draw(st.integers(1, 4))):
            value = math.nextafter(value, draw(st.sampled_from([math.inf, -math.inf])))
        return value
    step = draw(st.sampled_from([-1.0, 1.0])) * 10.0 ** -draw(st.floats(2.0, 15.0))
    return value * (1.0 + step) if how == "relative" else value + step


@st.composite
def poses(draw):
    """Reachable poses, the box around them, far ones within range, perturbations and hostile
    components (NaN, inf, huge, tiny, subnormal, -0.0, the range limits)."""
    pose = list(draw(workspace))
    kind = draw(st.sampled_from(["workspace", "mutated", "perturbed", "box", "far", "hostile"]))
    if kind == "box":
        pose = list(draw(st.tuples(st.floats(-3, 5), st.floats(-1, 3), st.floats(-1, 3), st.floats(-4, 4),
                                   st.floats(-4, 4))))
    elif kind == "far":
        pose[0] = draw(st.floats(-MAX_LENGTH, MAX_LENGTH))
        pose[3] = draw(st.floats(-MAX_ANGLE, MAX_ANGLE))
        pose[4] = draw(st.floats(-MAX_ANGLE, MAX_ANGLE))
    elif kind == "perturbed":
        for i in draw(st.sets(st.integers(0, 4), min_size=1)):
            pose[i] = _nudge(draw, pose[i])
    elif kind == "mutated":
        for i in draw(st.sets(st.integers(0, 4), min_size=1)):
            pose[i] = draw(hostile)
    elif kind == "hostile":
        pose = [draw(hostile) for _ in range(5)]
    return tuple(pose)


previous_betas = st.one_of(st.floats(-math.pi, math.pi), st.floats(-50, 50), hostile,
                           st.floats(1e10, 1.7976931348623157e308), st.floats(-1.7976931348623157e308, -1e10))
modes = st.one_of(st.integers(0, 7), st.integers(-3, 12))


def _same_solutions(a, b):
    """C and Python agree on the solutions to 1e-12 (relative for long carts)."""
    assert len(a) == len(b)
    for (beta_a, q_a, mode_a), (beta_b, q_b, mode_b) in zip(a, b):
        assert mode_a == mode_b
        assert abs(beta_a - beta_b) <= 1e-12
        assert all(abs(x - y) <= 1e-12 * max(1.0, abs(x)) for x, y in zip(q_a, q_b))


@pytest.mark.property
@given(pose=poses(), mode=modes, previous=st.one_of(st.none(), previous_betas))
def test_property_ik_contract(pose, mode, previous, reference):
    """gt_ik / gt_ik_track: invalid_input exactly beyond the range; ok answers satisfy all six
    link equations; C and Python give the same status and answer."""
    answers = {}
    for name, impl in BACKENDS.items():
        status, link, solution = impl.ik(pose, mode) if previous is None else impl.ik_track(pose, mode, previous)
        valid = _valid_pose5(pose) and 0 <= mode <= 7 and (previous is None or math.isfinite(previous))
        assert (status == INVALID) == (not valid), (name, status)
        assert link in abi.LINK_LABELS
        if status == OK:
            beta, q, got_mode = solution
            _check_solution(reference, pose, beta, q, mode, got_mode)
            assert _valid_q(q)
        else:
            assert solution is None
        answers[name] = (status, link, solution)
    note(f"answers: {answers}")
    assert answers["c"][:2] == answers["python"][:2]
    if answers["c"][0] == OK:
        _same_solutions([answers["c"][2]], [answers["python"][2]])


@pytest.mark.property
@given(pose=poses())
def test_property_ik_all_and_beta_roots_contract(pose, reference):
    results = {}
    for name, impl in BACKENDS.items():
        status, link, solutions = impl.ik_all(pose)
        root_status, roots = impl.beta_roots(pose)
        assert (status == INVALID) == (not _valid_pose5(pose)) == (root_status == INVALID)
        assert (status == OK) == bool(solutions)
        for beta, q, _ in solutions:
            _check_solution(reference, pose, beta, q)
        for beta, q3 in roots:
            assert math.isfinite(beta) and math.isfinite(q3) and -math.pi < beta <= math.pi
            errors = reference.length_errors((*pose[:4], beta, pose[4]), (0.0, 0.0, q3, 1.0, 1.0))
            assert abs(errors["D"]) <= TOLERANCE and abs(errors["E"]) <= TOLERANCE, (pose, beta, errors)
        results[name] = (status, link, solutions, root_status, roots)
    c, py = results["c"], results["python"]
    assert c[0] == py[0] and c[1] == py[1] and c[3] == py[3]
    _same_solutions(c[2], py[2])
    assert len(c[4]) == len(py[4])


@st.composite
def jacobian_inputs(draw):
    """(pose, beta, q): mostly an IK answer (possibly disturbed), else anything."""
    pose = draw(poses())
    status, _, solution = c_backend.ik(pose, draw(st.integers(0, 7)))
    if status == OK and draw(st.booleans()):
        beta, q, _ = solution
        q = list(q)
        if draw(st.booleans()):
            i = draw(st.integers(0, 4))
            q[i] = draw(st.one_of(hostile, st.just(_nudge(draw, q[i]))))
        if draw(st.integers(0, 4)) == 0:
            beta = draw(st.one_of(hostile, st.floats(-MAX_ANGLE, MAX_ANGLE)))
        return pose, beta, tuple(q)
    beta = draw(st.one_of(st.floats(-math.pi, math.pi), hostile))
    q = tuple(draw(st.one_of(st.floats(-1.0, 2.0), st.floats(-1.0, 2.0), hostile)) for _ in range(5))
    return pose, beta, q


@pytest.mark.property
@given(inputs=jacobian_inputs())
def test_property_jacobians_contract(inputs):
    pose, beta, q = inputs
    results = {}
    for name, impl in BACKENDS.items():
        status, j5, j6 = impl.jacobians(pose, beta, q)
        valid = _valid_pose5(pose) and abs(beta) <= MAX_ANGLE and _valid_q(q)
        assert (status == INVALID) == (not valid)
        assert _finite(_flat(j5)) and _finite(_flat(j6))
        if status != OK:
            assert set(_flat(j5)) == {0.0} and set(_flat(j6)) == {0.0}
        results[name] = (status, _flat(j5) + _flat(j6))
    assert results["c"][0] == results["python"][0]
    scale = max(1.0, max(abs(v) for v in results["c"][1]))
    assert all(abs(a - b) <= 1e-12 * scale for a, b in zip(results["c"][1], results["python"][1]))


@pytest.mark.property
@given(pose=poses(), beta=st.one_of(st.floats(-math.pi, math.pi), hostile),
       q=st.tuples(*[st.one_of(st.floats(-1.0, 2.0), st.floats(-MAX_LENGTH, MAX_LENGTH), hostile)] * 5))
def test_property_constraints_contract(pose, beta, q):
    pose6 = (*pose[:4], beta, pose[4])
    valid = _valid_pose5(pose) and abs(beta) <= MAX_ANGLE and _valid_q(q)
    results = {}
    for name, impl in BACKENDS.items():
        status, phi, dpose, dq = impl.constraints(pose6, q)
        assert (status == OK) == valid and (status == INVALID) == (not valid)
        values = list(phi) + _flat(dpose) + _flat(dq)
        assert _finite(values)
        results[name] = values
    scale = max(1.0, max(abs(v) for v in results["c"]))
    assert all(abs(a - b) <= 1e-12 * scale for a, b in zip(results["c"], results["python"]))


@st.composite
def fk_inputs(draw):
    pose = draw(poses())
    status, _, solution = c_backend.ik(pose, draw(st.integers(0, 7)))
    if status == OK and draw(st.integers(0, 3)) > 0:
        beta, q, _ = solution
        truth = (*pose[:4], beta, pose[4])
        scale = 10.0 ** -draw(st.floats(1.0, 9.0))
        guess = draw(st.one_of(st.none(), st.just(tuple(v + draw(st.floats(-scale, scale)) for v in truth))))
        q = list(q)
        if draw(st.integers(0, 5)) == 0:
            q[draw(st.integers(0, 4))] = draw(hostile)
        return tuple(q), guess
    q = tuple(draw(st.one_of(st.floats(-1.0, 2.0), hostile)) for _ in range(5))
    guess = draw(st.one_of(st.none(), st.tuples(*[st.one_of(st.floats(-2.0, 2.0), hostile)] * 6)))
    return q, guess


@pytest.mark.property
@given(inputs=fk_inputs())
def test_property_fk_contract(inputs, reference):
    q, guess = inputs
    for name, impl in BACKENDS.items():
        status, pose6, iterations = impl.fk(q, guess)
        valid = _valid_q(q) and (guess is None or (_valid_pose5((*guess[:4], guess[5])) and abs(guess[4]) <= MAX_ANGLE))
        assert (status == INVALID) == (not valid)
        assert _finite(pose6) and 0 <= iterations <= abi.FK_MAX_ITERATIONS
        if status == OK:
            assert all(-math.pi < a <= math.pi for a in pose6[3:]) and _valid_pose5(pose6[:4] + pose6[5:])
            errors = reference.length_errors(pose6, q)
            assert max(abs(e) for e in errors.values()) <= TOLERANCE, (name, pose6, errors)
        else:
            assert pose6 == [0.0] * 6


rates = st.one_of(st.floats(1e-6, 1e6), st.floats(1e-3, 1e3), hostile, st.sampled_from(
    [1.0 / MAX_RATE, float(MAX_RATE), math.nextafter(1.0 / MAX_RATE, 0.0), math.nextafter(MAX_RATE, math.inf)]))


@st.composite
def programs(draw):
    """A walk of 2..8 moves from a reachable point: ordinary steps, repeats, steps of an ulp or
    of 2^-k, pure turns, far or hostile values; speeds, zones and options ordinary or not."""
    n = draw(st.integers(2, 8))
    p = list(draw(workspace))
    moves = []
    for k in range(n):
        if k > 0:
            kind = draw(st.sampled_from(["step", "step", "step", "repeat", "ulp", "tiny", "tiny turn", "turn", "slide"]))
            if kind == "tiny turn":   # a turn of a few subnormals, nothing else: times that underflow
                p[draw(st.integers(3, 4))] += draw(st.sampled_from([5e-324, 1e-320, 1e-310]))
                kind = "repeat"
            for c in range(5):
                if kind == "repeat" or (kind == "turn" and c < 3) or (kind == "slide" and c >= 3):
                    continue
                if kind == "ulp":
                    p[c] = math.nextafter(p[c], math.inf) if draw(st.booleans()) else p[c]
                elif kind == "tiny":
                    p[c] += draw(st.sampled_from([0.0, 5e-324, 1e-320, 2.0 ** -1000, 1e-160, 1e-15]))
                else:
                    p[c] += draw(st.floats(-0.3, 0.3))
        vel = draw(st.one_of(st.floats(10.0, 200.0), rates, st.sampled_from([1e-6, 1e6]))) \
            if (k > 0 or draw(st.booleans())) else 0.0
        zone = draw(st.one_of(st.just(0.0), st.floats(0.0, 80.0), rates))
        move = [*p, vel, zone]
        if draw(st.integers(0, 9)) == 0:
            move[draw(st.integers(0, 6))] = draw(st.one_of(hostile, st.floats(-1.2 * MAX_LENGTH, 1.2 * MAX_LENGTH)))
        moves.append(tuple(move))
    options = {key: draw(st.one_of(st.just(default), rates, st.sampled_from([1e-6, 1e6])))
               for key, default in (("ori_speed", 0.5), ("ori_accel", 1.0), ("max_accel", 0.5))}
    loops = draw(st.one_of(st.just(1), st.integers(1, 3), st.integers(-1, 40)))
    return _program(moves, loops=loops, seed=draw(st.booleans()), **options)


@pytest.mark.property
@given(program=programs(), tstep=st.one_of(st.just(0.01), st.just(0.0), rates),
       times=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=20))
def test_property_planners_contract(program, tstep, times):
    """Python refuses (PathProgramError) exactly what C refuses (not GT_OK); an accepted plan has
    a finite total time and finite samples everywhere, equal in C and Python."""
    try:
        python = make_trajectory(program, None, tstep)
    except PathProgramError as error:
        python = None
        note(f"Python: {error}")
    status, path = _c_plan(program, None, tstep)
    note(f"C: {abi.STATUS_NAMES[status]}")
    assert (python is not None) == (status == OK)
    if python is None:
        return
    assert math.isfinite(python.total_time) and python.total_time == pytest.approx(path.total_time, rel=1e-12)
    for u in [*times, 0.0, 1.0]:
        t = -0.5 + u * (python.total_time + 1.0)
        c_status, c_values = _c_evaluate(path, t)
        assert c_status == OK
        py_values = python.evaluate(t)
        for a, b in zip(c_values, py_values):
            assert _finite(a) and _finite(b), (t, a, b)
            scale = max(1.0, max(map(abs, a)))
            assert max(abs(x - y) for x, y in zip(a, b)) <= 1e-12 * scale, (t, a, b)


ORDINARY_PROGRAMS = 200
ORDINARY_ACCEPTED = 0.9  # of them at least; the hostile ones above are mostly refused by design


def _ordinary_program(rng: random.Random) -> PathProgram:
    """A program a user would write: 2..8 moves of up to 0.3 m and 0.3 rad within the box, 10 to
    200 mm/s, zones of 0 to 60 mm, the default options or ordinary ones, 1 to 3 loops."""
    p = [rng.uniform(0.3, 1.9), rng.uniform(0.6, 1.0), rng.uniform(0.65, 1.2), rng.uniform(-0.3, 0.3),
         rng.uniform(-0.3, 0.3)]
    moves = []
    for k in range(rng.randint(2, 8)):
        if k > 0:
            p = [v + rng.uniform(-0.3, 0.3) for v in p]
        moves.append((*p, rng.uniform(10.0, 200.0), rng.choice([0.0, rng.uniform(0.0, 60.0)])))
    options = {} if rng.random() < 0.5 else {"ori_speed": rng.uniform(0.1, 2.0), "ori_accel": rng.uniform(0.2, 5.0),
                                              "max_accel": rng.uniform(0.1, 3.0)}
    return _program(moves, loops=rng.randint(1, 3), seed=rng.random() < 0.3, name="ordinary", **options)


def test_both_planners_take_ordinary_programs_alike():
    """The contract property above draws hostile programs, which the planners mostly refuse, so
    its C-against-Python comparison of accepted plans runs on few: here the programs a user writes,
    most of them accepted, each accepted one compared at 20 times to 1e-12."""
    rng, accepted = random.Random(25), 0
    for _ in range(ORDINARY_PROGRAMS):
        program = _ordinary_program(rng)
        tstep = rng.choice([0.01, 0.001, 0.05])
        try:
            python = make_trajectory(program, None, tstep)
        except PathProgramError:
            python = None
        status, path = _c_plan(program, None, tstep)
        assert (python is not None) == (status == OK), program
        if python is None:
            continue
        accepted += 1
        assert python.total_time == pytest.approx(path.total_time, rel=1e-12)
        for u in [rng.random() for _ in range(18)] + [0.0, 1.0]:
            t = u * python.total_time
            c_status, c_values = _c_evaluate(path, t)
            assert c_status == OK
            for a, b in zip(c_values, python.evaluate(t)):
                assert max(abs(x - y) for x, y in zip(a, b)) <= 1e-12 * max(1.0, max(map(abs, a))), (t, a, b)
    assert accepted >= ORDINARY_ACCEPTED * ORDINARY_PROGRAMS, accepted


# ---------------------------------------------------------------- the C fuzz harness, short

FUZZ_SOURCE = os.path.join(ROOT, "tests", "c", "fuzz_kinematics.c")
FUZZ_FLAGS = ["-std=c99", "-g", "-O1", "-Wall", "-Wextra", "-Werror", "-fsanitize=address,undefined",
              "-fno-sanitize-recover=all", "-fno-omit-frame-pointer"]


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_fuzz_harness_short_run(tmp_path):
    """A few seconds of tests/c/fuzz_kinematics.c under ASan and UBSan (`make fuzz` runs it
    long): no failure, and every public function exercised, ok and not."""
    binary = tmp_path / "fuzz_kinematics"
    subprocess.run(["gcc", *FUZZ_FLAGS, *c_backend.UNLIMITED, "-I", str(c_backend.GENERATED_C), FUZZ_SOURCE,
                    *map(str, c_backend.C_SOURCES), "-lm", "-pthread", "-o", str(binary)], check=True)
    result = subprocess.run([str(binary), "50000", "20261212"], capture_output=True, text=True, timeout=300,
                            env=dict(os.environ, ASAN_OPTIONS="detect_leaks=1", UBSAN_OPTIONS="print_stacktrace=1"))
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-4000:]
    assert "no failure" in result.stdout and "runtime error" not in result.stderr
    counts = {m.group(1).strip(): (int(m.group(2)), int(m.group(3)))
              for m in re.finditer(r"^  (.+?)\s+(\d+) calls\s+(\d+) ok$", result.stdout, re.M)}
    # for the batch functions "ok" is a call that returned ok with at least one row ok (rows solved
    # and compared bit for bit with the single-pose function); not ok, a refused bad argument, n = 0
    # or no row solved (tests/c/fuzz_kinematics.c)
    for function in ("gt_ik", "gt_ik_all", "gt_ik_track", "gt_beta_roots", "gt_jacobians", "gt_fk", "gt_constraints",
                     "gt_path_plan", "gt_path_evaluate", "gt_ik_batch", "gt_ik_all_batch", "gt_ik_track_batch",
                     "gt_jacobians_batch", "gt_fk_track_batch", "gt_constraints_batch"):
        calls, oks = counts[function]
        assert 0 < oks < calls, (function, calls, oks)
    batch = re.search(r"^batch functions: (\d+) rows compared .*?, (\d+) calls on more than one thread, (\d+) bad "
                      r"arguments refused$", result.stdout, re.M)
    assert batch and all(int(v) > 0 for v in batch.groups()), result.stdout[-2000:]
    assert counts["gt_status_name/gt_link_name"][0] > 0
    assert counts["gt_path_evaluate (corrupted path)"][0] > 0
