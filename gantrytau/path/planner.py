"""Cartesian path planner (seed chapter 3, Appendix C): straight moves joined by parabolic
blends, in X, Y, Z, alpha, gamma together.

Two planners share one interface (`evaluate(t) -> (pose, velocity, acceleration)`):

- `Trajectory` (the default) is a chain of straight pieces at constant velocity. Between two
  pieces a parabolic blend of half-width h around their meeting time tau replaces the corner
  (seed eq. 3.2 with erratum 6, written in velocities):
      r(t) = corner + V_a (t - tau) + (V_b - V_a) (t - tau + h)^2 / (4 h),
  so position and velocity are continuous and the acceleration is (V_b - V_a) / (2 h). Start,
  stop and fine points are stationary pieces, so the same blend ramps the speed from and to
  rest with the acceleration bounded by max_accel (and ori_accel). Zones are clipped to half the
  shorter neighbouring segment; orientation is blended in the same window as position; a move
  that only turns is timed by ori_speed.
- `SeedTrajectory` evaluates Appendix C literally (seed_compatible = true), flaws included:
  instant speed steps at start and stop, orientation linear per segment without blends,
  unclipped zones, and the blend starting one Tstep late.

The C planner (runtime/c/gantrytau_path.c) builds and evaluates `Trajectory` with the same
arithmetic; the tests hold the two to 1e-12.

Both planners hold a program to the range of gantrytau_path.h (`check_program`): X, Y, Z within
MAX_LENGTH m, alpha, gamma within MAX_ANGLE rad, vel, zone and the options 0 (where allowed) or
within [1 / PATH_MAX_RATE, PATH_MAX_RATE], and after planning every duration, velocity and blend
acceleration finite (a move a few ulps long passes the range and would still divide by about
zero). What C refuses with GT_INVALID_INPUT or GT_TOO_MANY_POINTS, they refuse with a
PathProgramError naming the move and the field; so no sample of an accepted plan is NaN or inf.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

from gantrytau.core.abi import MAX_ANGLE, MAX_LENGTH, PATH_MAX_POINTS, PATH_MAX_RATE
from gantrytau.path.program import COLUMNS, OPTIONS, PathProgram, PathProgramError, parse_number

Vector = tuple[float, float, float, float, float]
ZERO: Vector = (0.0, 0.0, 0.0, 0.0, 0.0)


def _sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def _scale(a, s):
    return tuple(x * s for x in a)


@dataclass(frozen=True)
class Piece:
    """A straight piece of the 5-D path at constant velocity (zero for a stop)."""
    start_time: float
    duration: float
    start: Vector
    velocity: Vector
    move: int  # index into the program's moves of the move this piece heads for


@dataclass
class Trajectory:
    pieces: list[Piece]
    blends: list[float]   # half-width of the blend at the knot between piece j and j + 1
    total_time: float
    warnings: list[str] = field(default_factory=list)

    def __post_init__(self):
        self._starts = [p.start_time for p in self.pieces]

    def piece_index(self, t: float) -> int:
        return max(0, min(len(self.pieces) - 1, bisect.bisect_right(self._starts, t) - 1))

    def move_at(self, t: float) -> int:
        return self.pieces[self.piece_index(t)].move

    def evaluate(self, t: float):
        """(pose, velocity, acceleration) at time t, each X, Y, Z, alpha, gamma (SI units); a
        ValueError for a t that is not finite (C: GT_INVALID_INPUT)."""
        if not math.isfinite(t):
            raise ValueError(f"evaluate: t must be finite, got {t!r}")
        first, last = self.pieces[0], self.pieces[-1]
        if t <= 0.0:
            return first.start, ZERO, ZERO
        if t >= self.total_time:
            return last.start, ZERO, ZERO
        j = self.piece_index(t)
        piece = self.pieces[j]
        if j > 0 and t < piece.start_time + self.blends[j - 1]:
            return self._blend(j - 1, t)
        if j + 1 < len(self.pieces) and t > self.pieces[j + 1].start_time - self.blends[j]:
            return self._blend(j, t)
        dt = t - piece.start_time
        return tuple(s + v * dt for s, v in zip(piece.start, piece.velocity)), piece.velocity, ZERO

    def _blend(self, knot: int, t: float):
        a, b = self.pieces[knot], self.pieces[knot + 1]
        h = self.blends[knot]
        tau = b.start_time
        u = t - tau + h
        change = _sub(b.velocity, a.velocity)
        position = tuple(c + va * (t - tau) + dv * u * u / (4.0 * h)
                         for c, va, dv in zip(b.start, a.velocity, change))
        velocity = tuple(va + dv * u / (2.0 * h) for va, dv in zip(a.velocity, change))
        return position, velocity, _scale(change, 1.0 / (2.0 * h))


MIN_RATE = 1.0 / PATH_MAX_RATE


def _rate_ok(value, zero_allowed: bool) -> bool:
    """As C's gt_path_rate: 0 when allowed, else within [1 / PATH_MAX_RATE, PATH_MAX_RATE]."""
    if value == 0.0:
        return zero_allowed
    return MIN_RATE <= value <= PATH_MAX_RATE


def check_program(program: PathProgram) -> None:
    """The planner's range (gantrytau_path.h's gt_path_plan), as C checks it: a PathProgramError
    naming the move and the field for what C refuses before planning."""
    def fail(message):
        raise PathProgramError(f"{program.name}: {message}")

    rate_range = f"[{MIN_RATE!r}, {PATH_MAX_RATE}]"
    loops = program.loops
    if isinstance(loops, bool) or not isinstance(loops, int) or loops < 1:
        fail(f"loops: expected a whole number >= 1, got {loops!r}")
    if len(program.moves) < 2:
        fail("moves: expected a list of at least 2 moves [X, Y, Z, alpha, gamma, vel, zone]")
    for key in OPTIONS:
        value = parse_number(getattr(program, key), f"{program.name}: {key}")
        if not _rate_ok(value, False):
            fail(f"{key}: must be within {rate_range}, got {value!r}")
    count = len(program.moves) * loops + (1 if loops >= 2 else 0)
    if len(program.moves) > PATH_MAX_POINTS or count > PATH_MAX_POINTS:
        fail(f"moves: {len(program.moves)} moves x {loops} loops make {count} points, "
             f"more than the planner's {PATH_MAX_POINTS}")
    for index, move in enumerate(program.moves):
        where = f"moves[{index}]"
        if len(move) != len(COLUMNS):
            fail(f"{where}: expected 7 values [X, Y, Z, alpha, gamma, vel, zone], got {len(move)}")
        values = [parse_number(v, f"{program.name}: {where}.{column}") for v, column in zip(move, COLUMNS)]
        for column, value, limit, unit in zip(COLUMNS[:5], values, (MAX_LENGTH,) * 3 + (MAX_ANGLE,) * 2,
                                              ("m",) * 3 + ("rad",) * 2):
            if not abs(value) <= limit:
                fail(f"{where}.{column}: must be within +-{limit} {unit} (the planner's range), got {value!r}")
        vel, zone = values[5], values[6]
        needs_speed = index > 0 or loops >= 2
        if needs_speed and vel == 0.0:
            fail(f"{where}.vel: the speed into this move must be positive (mm/s), got {vel!r}")
        if not _rate_ok(vel, not needs_speed):
            fail(f"{where}.vel: must be {'' if needs_speed else '0 or '}within {rate_range} mm/s, got {vel!r}")
        if not _rate_ok(zone, True):
            fail(f"{where}.zone: must be 0 or within {rate_range} mm, got {zone!r}")


def _finite(values) -> bool:
    return all(math.isfinite(v) for v in values)


def _quotient(a: float, b: float) -> float:
    """a / b as C divides: inf or NaN where b is 0 (then the checks refuse the plan), not a
    ZeroDivisionError; otherwise exactly a / b."""
    if b == 0.0:
        return math.nan if a == 0.0 or math.isnan(a) else math.copysign(math.inf, a) * math.copysign(1.0, b)
    return a / b


def _check_trajectory(program: PathProgram, pieces, blends, total_time) -> None:
    """As C's gt_path_check: every piece lasts, and every velocity and blend acceleration is
    finite, computed as evaluate computes them."""
    for j, piece in enumerate(pieces):
        if not (piece.duration > 0.0 and math.isfinite(piece.duration)) or not _finite(piece.velocity):
            # the start's ramp is timed by the first move; every other piece by the move it heads for
            move = pieces[1].move if j == 0 and len(pieces) > 1 else piece.move
            raise PathProgramError(f"{program.name}: moves[{move}]: too short a move to time (duration "
                                   f"{piece.duration!r} s, speed {max(map(abs, piece.velocity))!r})")
        if j + 1 < len(pieces) and blends[j] > 0.0:
            b = pieces[j + 1]
            if not _finite((vb - va) * (1.0 / (2.0 * blends[j])) for va, vb in zip(piece.velocity, b.velocity)):
                raise PathProgramError(f"{program.name}: moves[{piece.move}]: the blend there is too short for its "
                                       f"change of velocity (acceleration not finite; blend {blends[j]!r} s)")
    if not math.isfinite(total_time):
        raise PathProgramError(f"{program.name}: moves: the path's total time is not finite")


def _norm3(d) -> float:
    return math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])


def _turn(d) -> float:
    return max(abs(d[3]), abs(d[4]))


def plan(program: PathProgram) -> Trajectory:
    """The improved planner (see the module docstring)."""
    check_program(program)
    n_moves = len(program.moves)
    warnings = []
    points, vel, zone, move_of = [], [], [], []
    for i, p in enumerate(program.points()):
        move = i % n_moves
        if points and _norm3(_sub(p[:5], points[-1])) == 0.0 and _turn(_sub(p[:5], points[-1])) == 0.0:
            warnings.append(f"moves[{move}]: same pose as the move before it; skipped")
            continue
        points.append(tuple(p[:5]))
        vel.append(p[5] * 0.001)   # mm/s -> m/s
        zone.append(p[6] * 0.001)  # mm -> m
        move_of.append(move)
    if len(points) < 2:
        raise PathProgramError(f"{program.name}: the path does not move")
    n = len(points)
    stop = [k == 0 or k == n - 1 or zone[k] == 0.0 for k in range(n)]
    if zone[-1] > 0.0:
        warnings.append(f"moves[{move_of[-1]}]: the last point is always reached at rest; its zone is ignored")

    # segment k runs from point k to k + 1 at the speed of point k + 1 (seed Appendix C)
    duration, velocity, stop_blend = [], [], []
    for k in range(n - 1):
        d = _sub(points[k + 1], points[k])
        length, turn = _norm3(d), _turn(d)
        time = max(length / vel[k + 1], turn / program.ori_speed)
        # a stop blend of half-width c / time must fit in half the segment: time^2 >= 2 c
        c = max(length / (2.0 * program.max_accel), turn / (2.0 * program.ori_accel))
        if (stop[k] or stop[k + 1]) and time * time < 2.0 * c:
            time = math.sqrt(2.0 * c)
            warnings.append(f"moves[{move_of[k + 1]}]: slowed to {time:.3f} s for the move, to start or stop "
                            "within max_accel and ori_accel")
        duration.append(time)
        velocity.append(_scale(d, _quotient(1.0, time)))   # time 0: a turn of ~1e-320 rad
        stop_blend.append(_quotient(c, time))

    pieces, blends = [], []
    t = 0.0

    def add(duration_, start, velocity_, move):
        nonlocal t
        pieces.append(Piece(t, duration_, start, velocity_, move))
        t += duration_

    for k in range(n - 1):
        if k == 0:
            add(stop_blend[0], points[0], ZERO, move_of[0])
            blends.append(stop_blend[0])
        elif stop[k]:
            blends.append(stop_blend[k - 1])
            add(stop_blend[k - 1] + stop_blend[k], points[k], ZERO, move_of[k])
            blends.append(stop_blend[k])
        else:
            h = zone[k] / vel[k]   # the seed's t' = zone / vel of the point
            limit = 0.5 * min(duration[k - 1], duration[k])
            if h > limit:
                warnings.append(f"moves[{move_of[k]}]: zone {1000.0 * zone[k]:.1f} mm clipped to "
                                f"{1000.0 * limit * vel[k]:.1f} mm (half the shorter neighbouring segment)")
                h = limit
            blends.append(h)
        add(duration[k], points[k], velocity[k], move_of[k + 1])
    blends.append(stop_blend[-1])
    add(stop_blend[-1], points[-1], ZERO, move_of[-1])
    _check_trajectory(program, pieces, blends, t)
    return Trajectory(pieces=pieces, blends=blends, total_time=t, warnings=warnings)


class SeedTrajectory:
    """Appendix C as written (seed_compatible = true). Tstep is the seed's time step, which its
    conditions use (it must equal the sampling period)."""

    def __init__(self, program: PathProgram, tstep: float = 0.01):
        check_program(program)
        if not 0.0 <= tstep <= PATH_MAX_RATE:
            raise PathProgramError(f"{program.name}: tstep: must be within [0, {PATH_MAX_RATE}] s, got {tstep!r}")
        pts = program.points()
        self.tcp = [tuple(p[:5]) for p in pts]
        self.tstep = tstep
        n = len(pts)
        self.tpoint = [0.0] * n
        self.tzone = [0.0] * n
        for m in range(n - 1):
            length = _norm3(_sub(self.tcp[m + 1], self.tcp[m]))
            if length == 0.0:
                raise PathProgramError(f"{program.name}: moves[{(m + 1) % len(program.moves)}] does not move the "
                                       "tool point, and seed_compatible times moves by their length alone "
                                       "(Appendix C divides by zero); leave seed_compatible off")
            self.tpoint[m + 1] = self.tpoint[m] + length / (pts[m + 1][5] * 0.001)
            self.tzone[m + 1] = pts[m + 1][6] / pts[m + 1][5] if m + 1 < n - 1 else 0.0
        self.total_time = self.tpoint[-1]
        self.warnings: list[str] = []
        self._move_count = len(program.moves)
        self._check(program)

    def _check(self, program: PathProgram) -> None:
        """As C's gt_path_check: each segment lasts, its velocity and each blend's acceleration
        are finite, computed as evaluate computes them."""
        tp, tz, tcp = self.tpoint, self.tzone, self.tcp
        n = len(tcp)
        for k in range(n - 1):
            where = f"{program.name}: moves[{(k + 1) % self._move_count}]"
            span = tp[k + 1] - tp[k]
            if not span > 0.0 or not _finite((tcp[k + 1][i] - tcp[k][i]) / span for i in range(5)):
                raise PathProgramError(f"{where}: too short a move to time (duration {span!r} s)")
            if k < n - 2 and tz[k + 1] > 0.0:
                z, s0, s1 = tz[k + 1], span, tp[k + 2] - tp[k + 1]
                if not _finite(_quotient(-(tcp[k + 1][i] - tcp[k][i]), 2 * z * s0)
                               + _quotient(tcp[k + 2][i] - tcp[k + 1][i], 2 * z * s1) for i in range(3)):
                    raise PathProgramError(f"{where}: the zone's blend is too short for its change of velocity "
                                           f"(acceleration not finite; zone {z!r} s)")
        if not math.isfinite(self.total_time):
            raise PathProgramError(f"{program.name}: moves: the path's total time is not finite")

    def move_at(self, t: float) -> int:
        k = max(1, min(len(self.tpoint) - 1, bisect.bisect_left(self.tpoint, t)))
        return k % self._move_count

    def evaluate(self, t: float):
        if not math.isfinite(t):
            raise ValueError(f"evaluate: t must be finite, got {t!r}")
        tp, tz, tcp, step = self.tpoint, self.tzone, self.tcp, self.tstep
        n = len(tcp)
        if t >= tp[-1]:
            return tcp[-1], ZERO, ZERO
        trans = (tcp[0][:3], (0.0,) * 3, (0.0,) * 3)
        for k in range(n - 1):  # the seed's "for k = 1:t", 0-based; a later match overwrites
            if tp[k] + tz[k] < t <= tp[k + 1] - tz[k + 1] + step:
                span = tp[k + 1] - tp[k]
                v = tuple((tcp[k + 1][i] - tcp[k][i]) / span for i in range(3))
                trans = (tuple(tcp[k + 1][i] - v[i] * (tp[k + 1] - t) for i in range(3)), v, (0.0,) * 3)
            if tp[k + 1] - tz[k + 1] + step < t <= tp[k + 1] + tz[k + 1] and k < n - 2:
                z = tz[k + 1]
                s0, s1 = tp[k + 1] - tp[k], tp[k + 2] - tp[k + 1]
                u0, u1 = t - z - tp[k + 1], t + z - tp[k + 1]
                d0 = [tcp[k + 1][i] - tcp[k][i] for i in range(3)]
                d1 = [tcp[k + 2][i] - tcp[k + 1][i] for i in range(3)]
                trans = (tuple(tcp[k + 1][i] - d0[i] * u0 * u0 / (4 * z * s0) + d1[i] * u1 * u1 / (4 * z * s1)
                               for i in range(3)),
                         tuple(-d0[i] * u0 / (2 * z * s0) + d1[i] * u1 / (2 * z * s1) for i in range(3)),
                         tuple(-d0[i] / (2 * z * s0) + d1[i] / (2 * z * s1) for i in range(3)))
        rot = (tcp[0][3:], (0.0, 0.0))
        for i in range(n - 1):
            if tp[i] < t <= tp[i + 1]:
                span = tp[i + 1] - tp[i]
                w = tuple((tcp[i + 1][j] - tcp[i][j]) / span for j in (3, 4))
                rot = (tuple((t - tp[i]) * w[j] + tcp[i][3 + j] for j in range(2)), w)
        return trans[0] + rot[0], trans[1] + rot[1], trans[2] + (0.0, 0.0)


def make_trajectory(program: PathProgram, seed_compatible: bool | None = None, tstep: float = 0.01):
    """The planner the program asks for (or the one `seed_compatible` overrides it with)."""
    use_seed = program.seed_compatible if seed_compatible is None else seed_compatible
    return SeedTrajectory(program, tstep) if use_seed else plan(program)
