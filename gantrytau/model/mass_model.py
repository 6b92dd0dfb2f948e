"""The machine's masses, the optional `[dynamics]` table of a geometry file (issue 28, the inverse
dynamics; docs/model.md#mass-model), read into a typed, exact object.

- `gravity`: the acceleration of gravity, m/s^2, in the world frame.
- `cart_mass`: each cart and what rides on it (its carriage, guide blocks, ball nut, the base
  joints and what moves with a base joint's centre), kg, q1..q3.
- `link_mass`: the fixed links A, B, D, E, kg, each a uniform slender rod from joint centre to
  joint centre (no inertia about its own axis: a link between a universal and a spherical joint
  is not driven to spin).
- `[dynamics.telescopic.C]` and `.F`: a telescopic link is an outer tube from the base joint and
  an inner rod from the platform joint, each a uniform slender rod on the link's axis:
  `outer_mass`, `outer_length`, `inner_mass`, `inner_length` (kg, m). So the outer tube's centre
  of mass is `outer_length / 2` from the base joint and the inner rod's `inner_length / 2` from
  the platform joint, whatever the link's length.
- `[dynamics.platform]`: `mass` (kg, with the tool), `com` (m, platform frame, from the TCP) and
  `inertia` (kg m^2, 3x3, about the centre of mass, in the platform frame).

Every value carries a source note, as links do ("seed", "seed, <where>", "assumed" or
"calibrated, sha256 ..."). A geometry without the table has no mass model (`Geometry.mass_model`
is None) and hashes as before; with it, `canonical_rows` adds the values to the hash.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from gantrytau.model.limits import Reader

FIXED_LINKS = ("A", "B", "D", "E")
TELESCOPIC = ("C", "F")
TELESCOPIC_ACTUATOR = {"C": 3, "F": 4}     # index of q4, q5 among q1..q5
GRAVITY_LIMIT = Fraction(100)              # m/s^2: |g| at most 100
MASS_LIMIT = Fraction(10000)               # kg: every mass in [0, 10000] (the platform's above 0)
INERTIA_LIMIT = Fraction(1000)             # kg m^2: every element of the platform's inertia in [-1000, 1000]
COM_LIMIT = Fraction(10)                   # m: the platform's centre of mass within 10 m of the TCP
TUBE_LENGTH_MAX = Fraction(20)             # m: as a link's length (gantrytau.model.geometry.LINK_LENGTH_MAX)
SYMMETRY_TOLERANCE = 1e-12                 # relative to the inertia's largest element
PRINCIPAL_TOLERANCE = 1e-12                # relative to the inertia's trace

_DYNAMICS_KEYS = ("cart_mass", "gravity", "link_mass", "platform", "source", "telescopic")
_VALUE_KEYS = ("cart_mass", "gravity", "link_mass")
_TUBE_KEYS = ("inner_length", "inner_mass", "outer_length", "outer_mass")
_PLATFORM_KEYS = ("com", "inertia", "mass")

# the inertial parameters, in the order of MassModel.inertial_parameters
INERTIAL_PARAMETER_NAMES = (
    "m_cart1", "m_cart2", "m_cart3", "m_A", "m_B", "m_D", "m_E",
    "m_C_outer", "m_C_inner", "m_F_outer", "m_F_inner",
    "m_platform", "mx_platform", "my_platform", "mz_platform",
    "Ixx_platform", "Iyy_platform", "Izz_platform", "Ixy_platform", "Ixz_platform", "Iyz_platform")

Vector3 = tuple[Fraction, Fraction, Fraction]
Matrix3 = tuple[Vector3, Vector3, Vector3]


@dataclass(frozen=True)
class Telescopic:
    link: str                                    # "C" or "F"
    outer_mass: Fraction                         # kg, the tube from the base joint
    outer_length: Fraction                       # m
    inner_mass: Fraction                         # kg, the rod from the platform joint
    inner_length: Fraction                       # m
    sources: tuple[tuple[str, str], ...]         # one note per value of _TUBE_KEYS


@dataclass(frozen=True)
class Platform:
    mass: Fraction                               # kg, with the tool
    com: Vector3                                 # m, platform frame, from the TCP
    inertia: Matrix3                             # kg m^2 about the centre of mass, platform frame (symmetric)
    sources: tuple[tuple[str, str], ...]         # one note per value of _PLATFORM_KEYS

    def inertia_about_tcp(self) -> Matrix3:
        """The inertia about the TCP (the platform frame's origin), by the parallel-axis theorem:
        I_O = I_c + m (|c|^2 1 - c c^T). Exact."""
        m, c = self.mass, self.com
        square = sum(v * v for v in c)
        return tuple(tuple(self.inertia[i][j] + m * ((square if i == j else 0) - c[i] * c[j]) for j in range(3))
                     for i in range(3))


@dataclass(frozen=True)
class MassModel:
    gravity: Vector3                             # m/s^2, world frame
    cart_mass: Vector3                           # kg, carts 1..3 (q1..q3)
    link_mass: tuple[Fraction, ...]              # kg, A, B, D, E (FIXED_LINKS)
    telescopic: tuple[Telescopic, Telescopic]    # C, F
    platform: Platform
    sources: tuple[tuple[str, str], ...]         # one note per value of _VALUE_KEYS

    def tube(self, link: str) -> Telescopic:
        return self.telescopic[TELESCOPIC.index(link)]

    def tube_lengths(self) -> tuple[Fraction, Fraction, Fraction, Fraction]:
        """(C outer, C inner, F outer, F inner), m: the lengths of the telescopic links' tubes."""
        c, f = self.telescopic
        return (c.outer_length, c.inner_length, f.outer_length, f.inner_length)

    def inertial_parameters(self, exact: bool = False) -> tuple:
        """The 21 inertial parameters pi (floats; exact Fractions with exact=True), in this order
        (INERTIAL_PARAMETER_NAMES):

            0-2    cart masses m_cart1, m_cart2, m_cart3                  kg
            3-6    link masses m_A, m_B, m_D, m_E                         kg
            7-10   m_C_outer, m_C_inner, m_F_outer, m_F_inner             kg
            11     platform mass m                                        kg
            12-14  platform first moments m c_x, m c_y, m c_z             kg m (platform frame, about the TCP)
            15-20  platform inertia about the TCP, I_O = I_c + m (|c|^2 1 - c c^T), its tensor's elements
                   Ixx, Iyy, Izz, Ixy, Ixz, Iyz (Ixy is the element [0][1], not its negative)   kg m^2

        The mechanism's force is linear in them (force = Y pi)."""
        p = self.platform
        inertia = p.inertia_about_tcp()
        values = (*self.cart_mass, *self.link_mass,
                  *(v for t in self.telescopic for v in (t.outer_mass, t.inner_mass)),
                  p.mass, *(p.mass * c for c in p.com),
                  inertia[0][0], inertia[1][1], inertia[2][2], inertia[0][1], inertia[0][2], inertia[1][2])
        return tuple(values) if exact else tuple(float(v) for v in values)

    def canonical_rows(self) -> list[str]:
        """The values in one fixed textual form (the geometry's hash covers them; not the notes)."""
        strings = lambda values: str([str(v) for v in values])  # noqa: E731
        rows = [f"dynamics gravity={strings(self.gravity)} cart_mass={strings(self.cart_mass)} "
                f"link_mass={strings(self.link_mass)}"]
        rows += [f"dynamics telescopic {t.link} outer={t.outer_mass},{t.outer_length} inner={t.inner_mass},"
                 f"{t.inner_length}" for t in self.telescopic]
        p = self.platform
        rows.append(f"dynamics platform mass={p.mass} com={strings(p.com)} "
                    f"inertia={[[str(v) for v in row] for row in p.inertia]}")
        return rows

    def as_dict(self) -> dict:
        """The values as plain JSON-ready floats, with their source notes."""
        floats = lambda values: [float(v) for v in values]  # noqa: E731
        p = self.platform
        return {
            "gravity": floats(self.gravity),
            "cart_mass": floats(self.cart_mass),
            "link_mass": dict(zip(FIXED_LINKS, floats(self.link_mass))),
            "telescopic": {t.link: {"outer_mass": float(t.outer_mass), "outer_length": float(t.outer_length),
                                    "inner_mass": float(t.inner_mass), "inner_length": float(t.inner_length),
                                    "source": dict(t.sources)} for t in self.telescopic},
            "platform": {"mass": float(p.mass), "com": floats(p.com), "inertia": [floats(row) for row in p.inertia],
                         "source": dict(p.sources)},
            "source": dict(self.sources),
        }


def parse_mass_model(table, reader: Reader, shortest=None) -> MassModel:
    """The `[dynamics]` table as a MassModel; a reader.error naming the field for anything else.

    `shortest`: {"C": (length, where), "F": ...}, each telescopic link's shortest length (m) and
    what gives it, when the geometry's limits give one: each tube must fit in it."""
    table = _named_table(table, "dynamics", _DYNAMICS_KEYS, reader, "key")
    sources = reader.sources(table["source"], _VALUE_KEYS, "dynamics", "table", reader.source_note)
    gravity = _vector(table["gravity"], "dynamics.gravity", "m/s^2", reader)
    norm = math.sqrt(sum(float(v) ** 2 for v in gravity)) if all(abs(v) <= GRAVITY_LIMIT for v in gravity) else math.inf
    if norm > GRAVITY_LIMIT:
        raise reader.error(f"dynamics.gravity: |g| = {norm:.6g} m/s^2 is above {GRAVITY_LIMIT} m/s^2 "
                           f"(got {reader.shown(table['gravity'])})")
    carts = table["cart_mass"]
    if not isinstance(carts, list) or len(carts) != 3:
        raise reader.error(f"dynamics.cart_mass: expected the 3 carts' masses [q1, q2, q3] in kg, got "
                           f"{reader.shown(carts)}")
    cart_mass = tuple(_mass(v, f"dynamics.cart_mass[{i}]", reader, positive=True) for i, v in enumerate(carts))
    links = _link_masses(table["link_mass"], reader)
    tubes = _tubes(table["telescopic"], reader, shortest or {})
    platform = _platform(table["platform"], reader)
    return MassModel(gravity=gravity, cart_mass=cart_mass, link_mass=links, telescopic=tubes, platform=platform,
                     sources=tuple(sorted((k, sources[k]) for k in _VALUE_KEYS)))


def _named_table(value, field, names, reader: Reader, what):
    """value: a table of exactly `names` (string keys), each refusal naming the field."""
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


def _mass(value, field, reader: Reader, positive=False) -> Fraction:
    mass = reader.number(value, field)
    if positive and mass <= 0:
        raise reader.error(f"{field}: a mass must be positive, got {reader.shown(value)} kg")
    if mass < 0:
        raise reader.error(f"{field}: a mass must not be negative, got {reader.shown(value)} kg")
    if mass > MASS_LIMIT:
        raise reader.error(f"{field}: {reader.shown(value)} kg is above the sane limit {MASS_LIMIT} kg")
    return mass


def _vector(value, field, unit, reader: Reader) -> Vector3:
    if not isinstance(value, list) or len(value) != 3:
        raise reader.error(f"{field}: expected a list of 3 numbers [x, y, z] in {unit}, got {reader.shown(value)}")
    x, y, z = (reader.number(v, f"{field}[{i}]") for i, v in enumerate(value))
    return (x, y, z)


def _link_masses(value, reader: Reader) -> tuple[Fraction, ...]:
    if isinstance(value, dict):
        for name in TELESCOPIC:
            if name in value:
                raise reader.error(f"dynamics.link_mass.{name}: link {name} is telescopic; its masses are in "
                                   f"[dynamics.telescopic.{name}]")
    table = _named_table(value, "dynamics.link_mass", FIXED_LINKS, reader, "link (the fixed links are")
    return tuple(_mass(table[name], f"dynamics.link_mass.{name}", reader) for name in FIXED_LINKS)


def _tubes(value, reader: Reader, shortest) -> tuple[Telescopic, Telescopic]:
    table = _named_table(value, "dynamics.telescopic", TELESCOPIC, reader, "link (the telescopic links are")
    tubes = []
    for link in TELESCOPIC:
        field = f"dynamics.telescopic.{link}"
        tube = _named_table(table[link], field, (*_TUBE_KEYS, "source"), reader, "key")
        sources = reader.sources(tube["source"], _TUBE_KEYS, field, "table", reader.source_note)
        masses = {key: _mass(tube[key], f"{field}.{key}", reader) for key in ("outer_mass", "inner_mass")}
        lengths = {}
        for key in ("outer_length", "inner_length"):
            length = reader.number(tube[key], f"{field}.{key}")
            if not 0 < length <= TUBE_LENGTH_MAX:
                raise reader.error(f"{field}.{key}: a tube's length must be positive and at most {TUBE_LENGTH_MAX} m, "
                                   f"got {reader.shown(tube[key])} m")
            if link in shortest and length > shortest[link][0]:
                fit, where = shortest[link]
                raise reader.error(f"{field}.{key}: {reader.shown(tube[key])} m does not fit in link {link} at its "
                                   f"shortest, {float(fit):g} m ({where})")
            lengths[key] = length
        tubes.append(Telescopic(link=link, outer_mass=masses["outer_mass"], outer_length=lengths["outer_length"],
                                inner_mass=masses["inner_mass"], inner_length=lengths["inner_length"],
                                sources=tuple(sorted((k, sources[k]) for k in _TUBE_KEYS))))
    return tuple(tubes)


def _platform(value, reader: Reader) -> Platform:
    error, shown = reader.error, reader.shown
    field = "dynamics.platform"
    table = _named_table(value, field, (*_PLATFORM_KEYS, "source"), reader, "key")
    sources = reader.sources(table["source"], _PLATFORM_KEYS, field, "table", reader.source_note)
    mass = _mass(table["mass"], f"{field}.mass", reader, positive=True)
    com = _vector(table["com"], f"{field}.com", "m", reader)
    if any(abs(v) > COM_LIMIT for v in com) or sum(v * v for v in com) > COM_LIMIT ** 2:
        raise error(f"{field}.com: {shown(table['com'])} m is more than {COM_LIMIT} m from the TCP")
    inertia = _inertia(table["inertia"], f"{field}.inertia", reader)
    return Platform(mass=mass, com=com, inertia=inertia, sources=tuple(sorted((k, sources[k]) for k in _PLATFORM_KEYS)))


def _inertia(value, field, reader: Reader) -> Matrix3:
    """A rigid body's inertia: 3x3, symmetric (to SYMMETRY_TOLERANCE, then made exactly so),
    positive semi-definite, its principal moments each at most the sum of the other two."""
    error, shown = reader.error, reader.shown
    if not isinstance(value, list) or len(value) != 3 or not all(isinstance(r, list) and len(r) == 3 for r in value):
        raise error(f"{field}: expected a 3x3 matrix [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]] in kg m^2, "
                    f"got {shown(value)}")
    rows = [[reader.number(v, f"{field}[{i}][{j}]") for j, v in enumerate(row)] for i, row in enumerate(value)]
    for i in range(3):
        for j in range(3):
            if abs(rows[i][j]) > INERTIA_LIMIT:
                raise error(f"{field}[{i}][{j}]: {shown(value[i][j])} kg m^2 is outside the sane range "
                            f"[-{INERTIA_LIMIT}, {INERTIA_LIMIT}] kg m^2")
    largest = max(abs(v) for row in rows for v in row)
    for i, j in ((0, 1), (0, 2), (1, 2)):
        if abs(rows[i][j] - rows[j][i]) > Fraction(SYMMETRY_TOLERANCE) * largest:
            raise error(f"{field}: not symmetric: [{i}][{j}] = {shown(value[i][j])} but [{j}][{i}] = "
                        f"{shown(value[j][i])} kg m^2")
    exact = tuple(tuple(rows[i][j] if i == j else (rows[i][j] + rows[j][i]) / 2 for j in range(3)) for i in range(3))
    for i in range(3):
        if exact[i][i] < 0:
            raise error(f"{field}[{i}][{i}]: a moment of inertia must not be negative, got {shown(value[i][i])} kg m^2")
    moments = _principal_moments([[float(v) for v in row] for row in exact])
    tolerance = PRINCIPAL_TOLERANCE * max(float(sum(exact[i][i] for i in range(3))), 1e-300)
    text = ", ".join(f"{m:.6g}" for m in moments)
    if moments[0] < -tolerance:
        raise error(f"{field}: not positive semi-definite, its principal moments are {text} kg m^2")
    if moments[2] > moments[0] + moments[1] + tolerance:
        raise error(f"{field}: no rigid body has these principal moments ({text} kg m^2): the largest is more "
                    f"than the sum of the other two (the triangle inequality)")
    return exact


def _principal_moments(matrix) -> list[float]:
    """The eigenvalues of a symmetric 3x3 matrix, ascending."""
    import numpy as np

    return [float(v) for v in np.linalg.eigvalsh(np.array(matrix, dtype=float))]
