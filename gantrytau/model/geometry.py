"""The machine's geometry: a TOML file read into a typed, validated, exact object.

Values are kept as exact rationals (Fraction of the decimal written in the file), so the
symbolic model folds them without floating-point noise and regenerated code depends only on
what the file says.

Loading checks each value on its own (cheap): a number, finite, and within a sane range for a
machine of this kind (the bounds below; the message names the field). What the kinematic model
needs of the values together (distinct joints, links that reach, a reachable and well
conditioned home pose) is checked by `gantrytau.derive.geometry_check`, which `gantrytau regenerate`
runs before it writes anything.

The optional joint table (`[joints.NAME]`, seed section 2.1) lists every joint of the machine:
its kind (which fixes its freedoms, `JOINT_FREEDOMS`), the two bodies it joins, the actuator
that drives it if any, and a source note per value ("seed", "seed, <where in the seed>" or
"assumed"). `gantrytau.mobility` counts the machine's degrees of freedom from it (seed eq.
2.1-2.2). Loading checks the table's structure: known kinds, two distinct named bodies, the
actuators q1..q5 at most once each and only on a one-freedom joint, and every body joined to
the ground (so "ground" and "platform" must appear). A geometry without the table loads as
before (`Geometry.joints` is None) and hashes as before.

The optional `[limits]` table (gantrytau.geometry_limits) holds the actuator ranges, the joint
cones and the collision radii; without it the machine has no limits (`Geometry.limits` is None).

The optional `[tracks]` table (issue 27, design/general-geometry.md) gives each cart's track its
own direction and each actuator an encoder offset: base joint k is
`Kb = base_offset + (q_cart + offset_cart) * direction_cart` and a telescopic link's length is
`q4 + offset_q4` (q5 likewise); q is what the encoders read. Without the table (or with the
ideal values written out) the machine is ideal: every direction exactly +X, every offset 0, and
it hashes as before. Each direction is normalised on load into an exactly unit rational vector
(`unit_direction`), and must be within `TRACK_TILT_LIMIT` of +X (q increases along +X).

The optional `[dynamics]` table (issue 28, gantrytau.model.mass_model, docs/model.md#mass-model)
holds the mass model: gravity, the carts', links' and telescopic tubes' masses and the platform's
mass, centre of mass and inertia; without it the machine has no masses (`Geometry.mass_model` is
None) and hashes as before. Each telescopic tube must fit in its link at the link's shortest
length when the [limits] table gives one.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import re
from dataclasses import dataclass, field
from fractions import Fraction
from pathlib import Path

from gantrytau.core import resources
from gantrytau.core.errors import UserError
from gantrytau.model.limits import Limits, Reader, parse_limits
from gantrytau.model.mass_model import MassModel, parse_mass_model
from gantrytau.core.toml_files import read_toml

# The machine's topology is fixed: which cart carries which link, and which links are the
# telescopic actuators (q4 = length of C, q5 = length of F).
LINK_NAMES = ("A", "B", "C", "D", "E", "F")
CART_OF_LINK = {"A": 1, "B": 2, "C": 2, "D": 3, "E": 3, "F": 3}
TELESCOPIC_LINKS = {"C": 4, "F": 5}
SOURCES = ("seed", "assumed")
# the [tracks] table: the three carts' tracks and the five encoders
TRACK_NAMES = ("q1", "q2", "q3")
IDEAL_DIRECTION = (Fraction(1), Fraction(0), Fraction(0))
IDEAL_DIRECTIONS = (IDEAL_DIRECTION,) * 3
IDEAL_ENCODER_OFFSETS = (Fraction(0),) * 5
TRACK_TILT_LIMIT = 0.2                    # rad: a track's largest angle to +X
ENCODER_OFFSET_LIMIT = Fraction(10)       # m: every encoder offset in [-10, 10] m

# The joint table: each kind and the freedoms (f_i of seed eq. 2.1) it allows.
JOINT_FREEDOMS = {"prismatic": 1, "revolute": 1, "universal": 2, "spherical": 3}
ACTUATORS = ("q1", "q2", "q3", "q4", "q5")
GROUND, PLATFORM = "ground", "platform"
MAX_JOINTS = 100                          # far more than the 17 of this machine
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,31}")
# a joint's source note: "seed", "assumed", or "seed, <where in the seed>" (section, equation)
_SEED_WHERE = re.compile(r"seed, [ -~]{1,80}")
# a value `gantrytau calibrate` estimated: the sha256 of the measurements it came from, and a note
CALIBRATED_SOURCE = re.compile(r"calibrated, sha256 [0-9a-f]{64}(, [ -~]{1,120})?")

DEFAULT_GEOMETRY_FILE = resources.folder("geometry") / "gantry_tau_default.toml"

Vector3 = tuple[Fraction, Fraction, Fraction]

# Sane ranges, checked at load (metres, radians). Far outside them the model is meaningless and
# its exact rationals overflow a double in the generated code (1e308 squared is inf).
OFFSET_LIMIT = Fraction(10)               # every platform and base offset component in [-10, 10] m
LINK_LENGTH_MIN = Fraction(1, 100)        # a link (length, locked_length) is at least 10 mm ...
LINK_LENGTH_MAX = Fraction(20)            # ... and at most 20 m
HOME_POSITION_LIMIT = Fraction(10)        # home X, Y, Z in [-10, 10] m
HOME_ANGLE_LIMIT = Fraction(math.pi)      # home alpha, gamma in [-pi, pi] rad


class GeometryError(UserError):
    """A geometry file that cannot describe this machine; the message names the field."""


@dataclass(frozen=True)
class Link:
    name: str
    cart: int
    platform_offset: Vector3
    base_offset: Vector3
    # Fixed links have a length; telescopic links have none (it is q4/q5) but a locked length.
    length: Fraction | None
    locked_length: Fraction | None
    sources: tuple[tuple[str, str], ...]

    @property
    def telescopic(self) -> bool:
        return self.length is None


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str                      # a key of JOINT_FREEDOMS
    bodies: tuple[str, str]        # the two bodies it joins
    actuator: str | None           # "q1".."q5" when the joint is driven
    sources: tuple[tuple[str, str], ...]

    @property
    def freedoms(self) -> int:
        return JOINT_FREEDOMS[self.kind]


@dataclass(frozen=True)
class Geometry:
    links: tuple[Link, ...]
    home_pose: tuple[Fraction, ...]  # X, Y, Z, alpha, gamma
    source_file: str
    source_text: str = field(default="", compare=False)  # the file as read, for the copy in generated/
    joints: tuple[Joint, ...] | None = None  # the joint table in file order, None when the file has none
    home_source: str | None = field(default=None, compare=False)  # the home pose's source note
    limits: Limits | None = None  # the [limits] table (gantrytau.geometry_limits), None when the file has none
    # the [tracks] table: each track's exactly unit direction (q1..q3) and each encoder's offset
    # (q1..q5, m); the ideal machine (no table) has +X and 0
    directions: tuple[Vector3, Vector3, Vector3] = IDEAL_DIRECTIONS
    encoder_offsets: tuple[Fraction, ...] = IDEAL_ENCODER_OFFSETS
    tracks_source: tuple[tuple[str, str], ...] | None = field(default=None, compare=False)
    mass_model: MassModel | None = None  # the [dynamics] table (gantrytau.model.mass_model), None when the file has none

    def link(self, name: str) -> Link:
        return self.links[LINK_NAMES.index(name)]

    def direction(self, cart: int) -> Vector3:
        """The exactly unit direction of cart `cart`'s track (1, 2, 3)."""
        return self.directions[cart - 1]

    def encoder_offset(self, actuator: int) -> Fraction:
        """The encoder offset of actuator q`actuator` (1..5), m: the modelled value is q + offset."""
        return self.encoder_offsets[actuator - 1]

    @property
    def tracks_along_x(self) -> bool:
        """Every track exactly along +X (the encoder offsets aside)."""
        return self.directions == IDEAL_DIRECTIONS

    @property
    def ideal_tracks(self) -> bool:
        """The ideal machine: every track exactly along +X and every encoder offset 0."""
        return self.tracks_along_x and self.encoder_offsets == IDEAL_ENCODER_OFFSETS

    def canonical_text(self) -> str:
        """The geometry's values in one fixed textual form (for content-derived identifiers)."""
        rows = []
        for link in self.links:
            rows.append(
                f"{link.name} cart={link.cart} p={list(map(str, link.platform_offset))} "
                f"b={list(map(str, link.base_offset))} L={link.length} locked={link.locked_length}"
            )
        rows.append(f"home={list(map(str, self.home_pose))}")
        # the joint table when there is one (a geometry without it keeps the hash it had before);
        # source notes, of links and joints alike, are not values and are not hashed
        for joint in self.joints or ():
            rows.append(f"joint {joint.name} kind={joint.kind} bodies={list(joint.bodies)} actuator={joint.actuator}")
        # the limits likewise (a geometry without them keeps its hash)
        if self.limits is not None:
            rows += self.limits.canonical_rows()
        # the tracks only when not ideal (an ideal machine, with or without the table, keeps its hash)
        if not self.ideal_tracks:
            rows.append(f"tracks d={[list(map(str, d)) for d in self.directions]} "
                        f"o={list(map(str, self.encoder_offsets))}")
        # the mass model likewise (a geometry without it keeps its hash)
        if self.mass_model is not None:
            rows += self.mass_model.canonical_rows()
        return "\n".join(rows) + "\n"

    def content_hash(self) -> str:
        """A hash of the values (not of comments or layout): generated code records it, and
        every consumer checks that it uses the geometry the code was generated from."""
        return hashlib.sha256(self.canonical_text().encode()).hexdigest()[:16]


_LINK_KEYS_FIXED = {"cart", "platform_offset", "base_offset", "length", "source"}
_LINK_KEYS_TELESCOPIC = {"cart", "telescopic", "platform_offset", "base_offset", "locked_length", "source"}


def _shown(value) -> str:
    """A value as the message shows it: a float by repr (as written), a huge integer shortened."""
    text = repr(value)
    return text if len(text) <= 24 else f"{text[:6]}...({len(text)} characters)"


def _check_keys(table: dict, prefix: str) -> None:
    for key in table:
        if not isinstance(key, str):
            raise GeometryError(f"{prefix}: key {_shown(key)} is not a name (expected a string)")


def _exact_number(value, field: str) -> Fraction:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise GeometryError(f"{field}: expected a number, got {value!r}")
    if isinstance(value, float) and not math.isfinite(value):
        raise GeometryError(f"{field}: must be finite, got {value!r}")
    # repr() gives the shortest decimal that reads back as the same double: the value as written.
    return Fraction(repr(value)) if isinstance(value, float) else Fraction(value)


def _in_range(value, field: str, limit: Fraction, unit: str, limit_text: str) -> Fraction:
    number = _exact_number(value, field)
    if not -limit <= number <= limit:
        raise GeometryError(f"{field}: {_shown(value)} {unit} is outside the sane range "
                            f"[-{limit_text}, {limit_text}] {unit}")
    return number


def _vector3(value, field: str) -> Vector3:
    if not isinstance(value, list) or len(value) != 3:
        raise GeometryError(f"{field}: expected a list of 3 numbers [x, y, z], got {value!r}")
    x, y, z = (_in_range(v, f"{field}[{i}]", OFFSET_LIMIT, "m", str(OFFSET_LIMIT)) for i, v in enumerate(value))
    return (x, y, z)


def _positive_length(value, field: str) -> Fraction:
    length = _exact_number(value, field)
    if length <= 0:
        raise GeometryError(f"{field}: a link length must be positive, got {value!r}")
    if length < LINK_LENGTH_MIN:
        raise GeometryError(f"{field}: {_shown(value)} m is below the minimum link length {float(LINK_LENGTH_MIN)} m")
    if length > LINK_LENGTH_MAX:
        raise GeometryError(f"{field}: {_shown(value)} m is above the maximum link length {float(LINK_LENGTH_MAX)} m")
    return length


def _parse_link(name: str, table, prefix: str) -> Link:
    if not isinstance(table, dict):
        raise GeometryError(f"{prefix}: expected a table, got {table!r}")
    _check_keys(table, prefix)
    telescopic = name in TELESCOPIC_LINKS
    flag = table.get("telescopic", False)
    if not isinstance(flag, bool):
        raise GeometryError(f"{prefix}.telescopic: expected true or false, got {flag!r}")
    if flag != telescopic:
        kind = "telescopic (actuated by q%d)" % TELESCOPIC_LINKS[name] if telescopic else "of fixed length"
        raise GeometryError(f"{prefix}.telescopic: link {name} is {kind} in this machine")
    if telescopic and "length" in table:
        raise GeometryError(
            f"{prefix}.length: link {name} is telescopic (its length is q{TELESCOPIC_LINKS[name]}); "
            "give locked_length instead of a fixed length"
        )
    allowed = _LINK_KEYS_TELESCOPIC if telescopic else _LINK_KEYS_FIXED
    for key in sorted(table):
        if key not in allowed:
            raise GeometryError(f"{prefix}.{key}: unknown key (allowed: {', '.join(sorted(allowed))})")
    required = sorted(allowed - {"telescopic"})
    for key in required:
        if key not in table:
            raise GeometryError(f"{prefix}.{key}: missing")

    cart = table["cart"]
    if type(cart) is not int or cart != CART_OF_LINK[name]:
        raise GeometryError(f"{prefix}.cart: link {name} sits on cart {CART_OF_LINK[name]}, got {cart!r}")

    value_keys = sorted(allowed - {"cart", "telescopic", "source"})
    source = _sources(table["source"], value_keys, prefix, "link", _link_source)

    return Link(
        name=name,
        cart=cart,
        platform_offset=_vector3(table["platform_offset"], f"{prefix}.platform_offset"),
        base_offset=_vector3(table["base_offset"], f"{prefix}.base_offset"),
        length=None if telescopic else _positive_length(table["length"], f"{prefix}.length"),
        locked_length=_positive_length(table["locked_length"], f"{prefix}.locked_length") if telescopic else None,
        sources=tuple(sorted(source.items())),
    )


def _check_arm3_triangle(links: dict[str, Link], d3: Vector3 = IDEAL_DIRECTION) -> None:
    # D and E together fix beta (seed eq. 2.38-2.42): they must be distinct links.
    d, e = links["D"], links["E"]
    if d.platform_offset == e.platform_offset:
        raise GeometryError("links.E.platform_offset: equals links.D.platform_offset; D and E cannot fix beta")
    # their base joints must not lie on one line along track 3 (exact: (b_D - b_E) x d3 = 0);
    # for the ideal track this is "the same (y, z)"
    w = [a - b for a, b in zip(d.base_offset, e.base_offset)]
    cross = (w[1] * d3[2] - w[2] * d3[1], w[2] * d3[0] - w[0] * d3[2], w[0] * d3[1] - w[1] * d3[0])
    # (with a tilted track, within rounding of the file's decimals: 1e-12 of |b_D - b_E|)
    if not any(cross) or (any(w) and math.sqrt(sum(float(c) ** 2 for c in cross))
                          <= 1e-12 * math.sqrt(sum(float(c) ** 2 for c in w))):
        where = "(y, z)" if d3 == IDEAL_DIRECTION else "position across track 3"
        raise GeometryError(f"links.E.base_offset: same {where} as links.D.base_offset; D and E cannot fix beta")


def unit_direction(value: tuple[float, float, float]) -> Vector3:
    """An exactly unit rational vector within about 1e-16 of value / |value| (value near +X).

    u = v / |v| in floats; a = u_y / (1 + u_x), b = u_z / (1 + u_x) as the exact Fractions of the
    doubles; d = (1 - a^2 - b^2, 2a, 2b) / (1 + a^2 + b^2) (the inverse stereographic map from -X).
    [1, 0, 0] and [2, 0, 0] give exactly (1, 0, 0). `track_frame` recovers (a, b) from d exactly.
    """
    norm = math.sqrt(sum(float(c) ** 2 for c in value))
    u = [float(c) / norm for c in value]
    a, b = Fraction(u[1] / (1 + u[0])), Fraction(u[2] / (1 + u[0]))
    n = 1 + a * a + b * b
    return ((1 - a * a - b * b) / n, 2 * a / n, 2 * b / n)


def track_frame(direction: Vector3) -> tuple[Vector3, Vector3, Vector3]:
    """The rows of R^T for the rational orthonormal frame (d, e2, e3) of a track (det 1): R is the
    rotation of the quaternion (1, 0, -b, a) / (1 + a^2 + b^2) with (a, b) the stereographic
    coordinates of d (so R's first column is d). Exactly the identity for d = (1, 0, 0).
    Returned as the three columns d, e2, e3."""
    dx, dy, dz = direction
    a, b = dy / (1 + dx), dz / (1 + dx)
    w, x, y, z = Fraction(1), Fraction(0), -b, a
    n = w * w + x * x + y * y + z * z
    rows = ((w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)),
            (2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)),
            (2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z))
    return tuple(tuple(rows[i][j] / n for i in range(3)) for j in range(3))


_TRACKS_KEYS = ("direction", "encoder_offset", "source")


def _tracks_subtable(table, key: str, shape: str, names, unknown: str) -> dict:
    """tracks.<key>: a table whose keys are among `names`; each refusal names the field."""
    given = table[key]
    if not isinstance(given, dict):
        raise GeometryError(f"tracks.{key}: expected a table {shape}, got {_shown(given)}")
    _check_keys(given, f"tracks.{key}")
    for name in sorted(given):
        if name not in names:
            raise GeometryError(f"tracks.{key}.{name}: unknown {unknown} {', '.join(names)})")
    return given


def _parse_tracks(table) -> tuple[tuple[Vector3, ...], tuple[Fraction, ...], tuple[tuple[str, str], ...]]:
    if not isinstance(table, dict):
        raise GeometryError("tracks: expected a table with direction, encoder_offset and source")
    _check_keys(table, "tracks")
    for key in sorted(table):
        if key not in _TRACKS_KEYS:
            raise GeometryError(f"tracks.{key}: unknown key (allowed: {', '.join(_TRACKS_KEYS)})")
    directions, offsets = IDEAL_DIRECTIONS, IDEAL_ENCODER_OFFSETS
    if "direction" in table:
        given = _tracks_subtable(table, "direction", "{ q1 = [x, y, z], q2 = ..., q3 = ... }", TRACK_NAMES,
                                 "track (the carts' tracks are")
        directions = tuple(_track_direction(given.get(name), f"tracks.direction.{name}") for name in TRACK_NAMES)
    if "encoder_offset" in table:
        given = _tracks_subtable(table, "encoder_offset", "{ q1 = m, ..., q5 = m }", ACTUATORS,
                                 "actuator (the encoders are")
        for name in ACTUATORS:
            if name not in given:
                raise GeometryError(f"tracks.encoder_offset.{name}: missing")
        offsets = tuple(_in_range(given[name], f"tracks.encoder_offset.{name}", ENCODER_OFFSET_LIMIT, "m",
                                  str(ENCODER_OFFSET_LIMIT)) for name in ACTUATORS)
    value_keys = [key for key in ("direction", "encoder_offset") if key in table]
    if "source" not in table:
        raise GeometryError("tracks.source: missing (every value needs its source)")
    source = _sources(table["source"], value_keys, "tracks", "table", _link_source)
    return directions, offsets, tuple(sorted(source.items()))


def _track_direction(value, field: str) -> Vector3:
    if value is None:
        raise GeometryError(f"{field}: missing")
    if not isinstance(value, list) or len(value) != 3:
        raise GeometryError(f"{field}: expected a list of 3 numbers [x, y, z], got {_shown(value)}")
    numbers = [_exact_number(v, f"{field}[{i}]") for i, v in enumerate(value)]
    largest = max(abs(c) for c in numbers)
    if largest == 0:
        raise GeometryError(f"{field}: a direction must not be zero, got {_shown(value)}")
    numbers = [c / largest for c in numbers]  # exact; the length no longer matters
    floats = [float(c) for c in numbers]
    tilt = math.atan2(math.hypot(floats[1], floats[2]), floats[0])
    if tilt > TRACK_TILT_LIMIT:
        raise GeometryError(f"{field}: {_shown(value)} is {tilt:.3g} rad from +X; a track must be within "
                            f"{TRACK_TILT_LIMIT} rad of +X (the carts move along X)")
    return unit_direction(tuple(numbers))


def _parse_home(table) -> tuple[tuple[Fraction, ...], str]:
    if not isinstance(table, dict):
        raise GeometryError("home: missing (expected a table with pose = [X, Y, Z, alpha, gamma])")
    _check_keys(table, "home")
    for key in sorted(table):
        if key not in ("pose", "source"):
            raise GeometryError(f"home.{key}: unknown key (allowed: pose, source)")
    pose = table.get("pose")
    if not isinstance(pose, list) or len(pose) != 5:
        raise GeometryError(f"home.pose: expected [X, Y, Z, alpha, gamma], got {pose!r}")
    source = table.get("source")
    if not isinstance(source, str) or source not in SOURCES:
        raise GeometryError(f"home.source: must be one of {SOURCES}, got {source!r}")
    position = tuple(_in_range(v, f"home.pose[{i}]", HOME_POSITION_LIMIT, "m", str(HOME_POSITION_LIMIT))
                     for i, v in enumerate(pose[:3]))
    angles = tuple(_in_range(v, f"home.pose[{i}]", HOME_ANGLE_LIMIT, "rad", "pi")
                   for i, v in enumerate(pose[3:], start=3))
    return position + angles, source


_JOINT_KEYS = {"kind", "bodies", "actuator", "source"}
_JOINT_VALUE_KEYS = ("actuator", "bodies", "kind")


def _sources(source, value_keys, prefix: str, what: str, check_one) -> dict:
    """A link's or joint's source table: one note per value (check_one checks each), no other."""
    if not isinstance(source, dict):
        raise GeometryError(f"{prefix}.source: expected a table naming the source of each value")
    _check_keys(source, f"{prefix}.source")
    for key in sorted(source):
        if key not in value_keys:
            raise GeometryError(f"{prefix}.source.{key}: names no value of this {what}")
        check_one(source[key], f"{prefix}.source.{key}")
    for key in value_keys:
        if key not in source:
            raise GeometryError(f"{prefix}.source.{key}: missing (every value needs its source)")
    return source


def _link_source(value, field: str) -> str:
    if not isinstance(value, str) or not (value in SOURCES or CALIBRATED_SOURCE.fullmatch(value)):
        raise GeometryError(f"{field}: must be one of {SOURCES} or \"calibrated, sha256 <64 hex digits of the "
                            f"measurements> ...\", got {value!r}")
    return value


def is_value_source(value) -> bool:
    """A value's source note: "seed", "assumed", "seed, <where in the seed>" (at most 80 printable
    ASCII characters) or "calibrated, sha256 <64 hex digits> ..." (what links and joints take)."""
    return isinstance(value, str) and bool(value in SOURCES or _SEED_WHERE.fullmatch(value)
                                           or CALIBRATED_SOURCE.fullmatch(value))


VALUE_SOURCES_TEXT = ('"seed", "seed, <where in the seed>", "assumed" or "calibrated, sha256 <64 hex digits of the '
                      'measurements> ..."')


def _value_source(value, field: str) -> str:
    if not is_value_source(value):
        raise GeometryError(f"{field}: must be {VALUE_SOURCES_TEXT}, got {_shown(value)}")
    return value


def _joint_source(value, field: str) -> str:
    if not isinstance(value, str) or not (value in SOURCES or _SEED_WHERE.fullmatch(value)):
        raise GeometryError(f'{field}: must be "seed", "seed, <where in the seed>" (at most 80 printable ASCII '
                            f'characters) or "assumed", got {_shown(value)}')
    return value


def _body_name(value, field: str) -> str:
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise GeometryError(f"{field}: a body is named by a letter then letters, digits or _ (at most 32), "
                            f"got {_shown(value)}")
    return value


def _parse_joint(name: str, table, prefix: str) -> Joint:
    if not isinstance(table, dict):
        raise GeometryError(f"{prefix}: expected a table with kind, bodies, source (and actuator), got {_shown(table)}")
    _check_keys(table, prefix)
    for key in sorted(table):
        if key not in _JOINT_KEYS:
            raise GeometryError(f"{prefix}.{key}: unknown key (allowed: {', '.join(sorted(_JOINT_KEYS))})")
    for key in ("bodies", "kind", "source"):
        if key not in table:
            raise GeometryError(f"{prefix}.{key}: missing")

    kind = table["kind"]
    if not isinstance(kind, str) or kind not in JOINT_FREEDOMS:
        kinds = ", ".join(f"{k} ({f} DoF)" for k, f in JOINT_FREEDOMS.items())
        raise GeometryError(f"{prefix}.kind: must be one of {kinds}, got {_shown(kind)}")
    bodies = table["bodies"]
    if not isinstance(bodies, list) or len(bodies) != 2:
        raise GeometryError(f"{prefix}.bodies: expected the two bodies it joins, [\"body\", \"body\"], "
                            f"got {_shown(bodies)}")
    first, second = (_body_name(b, f"{prefix}.bodies[{i}]") for i, b in enumerate(bodies))
    if first == second:
        raise GeometryError(f"{prefix}.bodies: a joint joins two different bodies, got {first!r} twice")
    actuator = table.get("actuator")
    if actuator is not None:
        if not isinstance(actuator, str) or actuator not in ACTUATORS:
            raise GeometryError(f"{prefix}.actuator: must be one of {', '.join(ACTUATORS)}, got {_shown(actuator)}")
        if JOINT_FREEDOMS[kind] != 1:
            raise GeometryError(f"{prefix}.actuator: {actuator} drives one freedom, and a {kind} joint has "
                                f"{JOINT_FREEDOMS[kind]}")

    value_keys = [key for key in _JOINT_VALUE_KEYS if key in table]
    source = _sources(table["source"], value_keys, prefix, "joint", _joint_source)
    return Joint(name=name, kind=kind, bodies=(first, second), actuator=actuator,
                 sources=tuple(sorted(source.items())))


def _parse_joints(table) -> tuple[Joint, ...]:
    if not isinstance(table, dict) or not table:
        raise GeometryError(f"joints: expected tables joints.NAME (kind, bodies, source), got {_shown(table)}")
    _check_keys(table, "joints")
    if len(table) > MAX_JOINTS:
        raise GeometryError(f"joints: {len(table)} joints, at most {MAX_JOINTS}")
    joints = []
    driven: dict[str, str] = {}
    for name, value in table.items():
        if not _NAME.fullmatch(name):
            shown = name if len(name) <= 40 else _shown(name)
            raise GeometryError(f"joints.{shown}: a joint is named by a letter then letters, digits or _ "
                                "(at most 32)")
        joint = _parse_joint(name, value, f"joints.{name}")
        if joint.actuator is not None:
            if joint.actuator in driven:
                raise GeometryError(f"joints.{name}.actuator: {joint.actuator} already drives "
                                    f"joints.{driven[joint.actuator]}")
            driven[joint.actuator] = name
        joints.append(joint)
    # every body joined to the ground, through the joints (one rigid machine, not loose parts)
    neighbours: dict[str, set[str]] = {}
    for joint in joints:
        a, b = joint.bodies
        neighbours.setdefault(a, set()).add(b)
        neighbours.setdefault(b, set()).add(a)
    for needed in (GROUND, PLATFORM):
        if needed not in neighbours:
            raise GeometryError(f"joints: no joint touches the body {needed!r} (every machine has a {needed})")
    reached, todo = {GROUND}, [GROUND]
    while todo:
        for other in neighbours[todo.pop()] - reached:
            reached.add(other)
            todo.append(other)
    for joint in joints:
        if joint.bodies[0] not in reached:
            loose = sorted(set(neighbours) - reached)
            raise GeometryError(f"joints.{joint.name}.bodies: not joined to the ground through the joints "
                                f"(bodies {', '.join(loose)})")
    return tuple(joints)


# the [limits] table is read with the same helpers as the links and joints (gantrytau.geometry_limits)
_LIMITS_READER = Reader(error=GeometryError, number=_exact_number, check_keys=_check_keys, source_note=_joint_source,
                        sources=_sources, shown=_shown)
# the [dynamics] table likewise (gantrytau.model.mass_model); its notes are any a link or joint takes
_DYNAMICS_READER = dataclasses.replace(_LIMITS_READER, source_note=_value_source)


def _shortest_lengths(limits: Limits | None, offsets) -> dict:
    """Each telescopic link's shortest length (m) and what gives it, when the limits give one."""
    if limits is None:
        return {}
    shortest = {}
    for name, actuator in TELESCOPIC_LINKS.items():
        where = f"limits.actuators.q{actuator}[0]"
        if offsets[actuator - 1]:
            where += f" + tracks.encoder_offset.q{actuator}"
        shortest[name] = (limits.actuators[actuator - 1][0] + offsets[actuator - 1], where)
    return shortest


def geometry_from_dict(data, source_file: str = "<dict>") -> Geometry:
    where = f"{source_file}: "
    try:
        if not isinstance(data, dict):
            raise GeometryError("top level: expected a table")
        _check_keys(data, "top level")
        for key in sorted(data):
            if key not in ("dynamics", "links", "home", "joints", "limits", "tracks"):
                raise GeometryError(f"{key}: unknown key (allowed: dynamics, home, joints, limits, links, tracks)")
        if "links" not in data or not isinstance(data["links"], dict):
            raise GeometryError("links: missing (expected tables links.A .. links.F)")
        table = data["links"]
        _check_keys(table, "links")
        for key in sorted(table):
            if key not in LINK_NAMES:
                raise GeometryError(f"links.{key}: unknown joint (the machine has {', '.join(LINK_NAMES)})")
        for name in LINK_NAMES:
            if name not in table:
                raise GeometryError(f"links.{name}: missing joint")
        links = {name: _parse_link(name, table[name], f"links.{name}") for name in LINK_NAMES}
        if "tracks" in data:
            directions, offsets, tracks_source = _parse_tracks(data["tracks"])
        else:
            directions, offsets, tracks_source = IDEAL_DIRECTIONS, IDEAL_ENCODER_OFFSETS, None
        _check_arm3_triangle(links, directions[2])
        home, home_source = _parse_home(data.get("home"))
        joints = _parse_joints(data["joints"]) if "joints" in data else None
        limits = parse_limits(data["limits"], _LIMITS_READER) if "limits" in data else None
        mass_model = (parse_mass_model(data["dynamics"], _DYNAMICS_READER, _shortest_lengths(limits, offsets))
                      if "dynamics" in data else None)
    except GeometryError as error:
        raise GeometryError(where + str(error)) from None
    return Geometry(links=tuple(links[n] for n in LINK_NAMES), home_pose=home, source_file=source_file,
                    joints=joints, home_source=home_source, limits=limits, directions=directions,
                    encoder_offsets=offsets, tracks_source=tracks_source, mass_model=mass_model)


# the shipped geometry by name, wherever a geometry file is taken
SHIPPED_GEOMETRIES = {"default": DEFAULT_GEOMETRY_FILE, DEFAULT_GEOMETRY_FILE.stem: DEFAULT_GEOMETRY_FILE}


def load_geometry(path: str | Path = DEFAULT_GEOMETRY_FILE) -> Geometry:
    """The geometry in a TOML file, or the shipped one by name (`default`, `gantry_tau_default`)."""
    path = resources.file_or_shipped(path, SHIPPED_GEOMETRIES)
    data = read_toml(path, GeometryError, "geometry file")
    geometry = geometry_from_dict(data, source_file=path.name)
    return dataclasses.replace(geometry, source_text=path.read_text(encoding="utf-8"))
