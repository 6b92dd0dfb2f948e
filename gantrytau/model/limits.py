"""The machine's limits, the optional `[limits]` table of a geometry file (seed reference [6]:
collision-free workspace design of the 5-axis Gantry-Tau), read into a typed, exact object.

- `actuators`: [lowest, highest] of each actuator, m: the cart strokes (track ends) of q1..q3
  and the telescopic ranges of q4 (link C) and q5 (link F).
- `link_radius`: each link is a capsule of this radius about the segment between its joints, m.
- `platform_radius`: the platform's hub, a sphere of this radius about the TCP, m. Every link
  stays clear of it.
- `collision_exempt`: link pairs ("A-C", ...) left out of the collision verdict (their clearance
  is still reported), for a geometry whose assumed offsets let two links pass through each
  other where the real machine's do not; the source note says why.
- `[limits.cones]`: each of the 12 joints (A_base .. F_base, A_platform .. F_platform) lets its
  link deflect at most `max_angle` rad from `axis`. A base joint's axis is in the world frame
  and a platform joint's in the platform frame, each pointing from the joint along its link
  (towards the other end), so a link along its axes has deflection 0.

Every value carries a source note ("seed", "seed, <where>" or "assumed"), as links do.
A geometry without the table has no limits (`Geometry.limits` is None) and hashes as before.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

from gantrytau.core.abi import FIRST_COLLISION_LIMIT, LIMIT_LABELS

# the names of the limits, from the one table of them (gantrytau.core.abi.LIMITS)
ACTUATOR_NAMES = tuple(LIMIT_LABELS[code] for code in range(5))
LINK_LETTERS = ("A", "B", "C", "D", "E", "F")
CONE_JOINTS = tuple(LIMIT_LABELS[code] for code in range(5, FIRST_COLLISION_LIMIT))
ACTUATOR_RANGE_LIMIT = Fraction(100)   # m: every range within [-100, 100] (gantrytau.core.abi.MAX_LENGTH)
RADIUS_LIMIT = Fraction(1)             # m: a link or hub radius in [0, 1]
AXIS_MIN_NORM = Fraction(1, 1000)      # an axis needs a direction
LINK_PAIRS = tuple(LIMIT_LABELS[code] for code in range(FIRST_COLLISION_LIMIT, FIRST_COLLISION_LIMIT + 15))
_LIMITS_KEYS = {"actuators", "link_radius", "platform_radius", "collision_exempt", "source", "cones"}
_VALUE_KEYS = ("actuators", "collision_exempt", "link_radius", "platform_radius")
_CONE_KEYS = {"axis", "max_angle", "source"}


@dataclass(frozen=True)
class Cone:
    joint: str                                   # one of CONE_JOINTS
    axis: tuple[Fraction, Fraction, Fraction]    # any length; the direction counts
    max_angle: Fraction                          # rad, in (0, pi]
    source: str


@dataclass(frozen=True)
class Limits:
    actuators: tuple[tuple[Fraction, Fraction], ...]   # (lowest, highest) of q1..q5, m
    link_radius: tuple[Fraction, ...]                   # A..F, m
    platform_radius: Fraction                           # m
    collision_exempt: tuple[str, ...]                   # link pairs ("A-C") not checked, in LINK_PAIRS order
    cones: tuple[Cone, ...]                             # in CONE_JOINTS order
    sources: tuple[tuple[str, str], ...]                # one note per value of _VALUE_KEYS

    def canonical_rows(self) -> list[str]:
        """The values in one fixed textual form (the geometry's hash covers them)."""
        rows = ["limits actuators=" + str([[str(lo), str(hi)] for lo, hi in self.actuators]),
                "limits link_radius=" + str([str(r) for r in self.link_radius]),
                f"limits platform_radius={self.platform_radius}",
                f"limits collision_exempt={list(self.collision_exempt)}"]
        rows += [f"limits cone {c.joint} axis={[str(v) for v in c.axis]} max_angle={c.max_angle}" for c in self.cones]
        return rows

    def cone(self, joint: str) -> Cone:
        return self.cones[CONE_JOINTS.index(joint)]


@dataclass(frozen=True)
class Reader:
    """The geometry reader's own helpers (gantrytau.model.geometry), so that limits read as links do:
    `error` the exception to raise; `number(value, field)` an exact finite number; `check_keys`;
    `source_note(value, field)` a checked source note; `sources(table, value_keys, prefix, what,
    check_one)` a source table with one note per value; `shown(value)` a value as messages show it."""
    error: type
    number: object
    check_keys: object
    source_note: object
    sources: object
    shown: object


def parse_limits(table, reader: Reader) -> Limits:
    """The `[limits]` table as Limits; a reader.error naming the field for anything else."""
    table = _named_table(table, "limits", sorted(_LIMITS_KEYS), reader, "key")
    sources = reader.sources(table["source"], _VALUE_KEYS, "limits", "table", reader.source_note)
    actuators = _actuator_ranges(table["actuators"], reader)
    radii = _link_radii(table["link_radius"], reader)
    hub = _radius(table["platform_radius"], "limits.platform_radius", reader)
    exempt = _pairs(table["collision_exempt"], reader)
    cones = _cones(table["cones"], reader)
    return Limits(actuators=actuators, link_radius=radii, platform_radius=hub, collision_exempt=exempt, cones=cones,
                  sources=tuple(sorted((k, sources[k]) for k in _VALUE_KEYS)))


def _named_table(value, field, names, reader: Reader, what):
    error, shown = reader.error, reader.shown
    if not isinstance(value, dict):
        raise error(f"{field}: expected a table with {', '.join(names)}, got {shown(value)}")
    reader.check_keys(value, field)
    for key in sorted(value):
        if key not in names:
            raise error(f"{field}.{key}: unknown {what} (allowed: {', '.join(names)})")
    for key in names:
        if key not in value:
            raise error(f"{field}.{key}: missing")
    return value


def _actuator_ranges(value, reader: Reader):
    error, number, shown = reader.error, reader.number, reader.shown
    table = _named_table(value, "limits.actuators", ACTUATOR_NAMES, reader, "actuator")
    ranges = []
    for name in ACTUATOR_NAMES:
        field = f"limits.actuators.{name}"
        pair = table[name]
        if not isinstance(pair, list) or len(pair) != 2:
            raise error(f"{field}: expected [lowest, highest] in m, got {shown(pair)}")
        lo, hi = (number(v, f"{field}[{i}]") for i, v in enumerate(pair))
        for i, v in enumerate((lo, hi)):
            if abs(v) > ACTUATOR_RANGE_LIMIT:
                raise error(f"{field}[{i}]: {shown(pair[i])} m is outside [-{ACTUATOR_RANGE_LIMIT}, "
                            f"{ACTUATOR_RANGE_LIMIT}] m")
        if not lo < hi:
            raise error(f"{field}: the lowest ({shown(pair[0])} m) must be below the highest ({shown(pair[1])} m)")
        if name in ("q4", "q5") and lo <= 0:
            raise error(f"{field}[0]: a telescopic link's shortest length must be positive, got {shown(pair[0])} m")
        ranges.append((lo, hi))
    return tuple(ranges)


def _radius(value, field, reader: Reader):
    radius = reader.number(value, field)
    if not 0 <= radius <= RADIUS_LIMIT:
        raise reader.error(f"{field}: {reader.shown(value)} m is outside [0, {RADIUS_LIMIT}] m")
    return radius


def _link_radii(value, reader: Reader):
    table = _named_table(value, "limits.link_radius", LINK_LETTERS, reader, "link")
    return tuple(_radius(table[n], f"limits.link_radius.{n}", reader) for n in LINK_LETTERS)


def _pairs(value, reader: Reader):
    error, shown = reader.error, reader.shown
    field = "limits.collision_exempt"
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise error(f"{field}: expected a list of link pairs such as [\"A-C\"] (or []), got {shown(value)}")
    for pair in value:
        if pair not in LINK_PAIRS:
            raise error(f"{field}: {shown(pair)} is not a link pair (one of {', '.join(LINK_PAIRS)})")
    if len(set(value)) != len(value):
        raise error(f"{field}: a pair is listed twice in {shown(value)}")
    return tuple(p for p in LINK_PAIRS if p in value)


def _cones(value, reader: Reader):
    error, number, shown = reader.error, reader.number, reader.shown
    table = _named_table(value, "limits.cones", CONE_JOINTS, reader, "joint")
    cones = []
    for joint in CONE_JOINTS:
        field = f"limits.cones.{joint}"
        cone = _named_table(table[joint], field, sorted(_CONE_KEYS), reader, "key")
        axis = cone["axis"]
        if not isinstance(axis, list) or len(axis) != 3:
            raise error(f"{field}.axis: expected a direction [x, y, z], got {shown(axis)}")
        axis = tuple(number(v, f"{field}.axis[{i}]") for i, v in enumerate(axis))
        if any(abs(v) > 10 for v in axis):
            # as written: a component such as 10**400 has no float
            raise error(f"{field}.axis: components within [-10, 10], got {shown(cone['axis'])}")
        if sum(v * v for v in axis) < AXIS_MIN_NORM ** 2:
            raise error(f"{field}.axis: {[float(v) for v in axis]} has no direction (length below {float(AXIS_MIN_NORM)})")
        angle = number(cone["max_angle"], f"{field}.max_angle")
        if not 0 < angle <= Fraction(314159265358979, 10 ** 14):
            raise error(f"{field}.max_angle: {shown(cone['max_angle'])} rad is outside (0, pi]")
        source = cone["source"]
        reader.source_note(source, f"{field}.source")
        cones.append(Cone(joint=joint, axis=axis, max_angle=angle, source=source))
    return tuple(cones)
