"""Symbolic model of the 5-DoF Gantry-Tau: joints and the six link-length constraints.

Seed eq. 2.36-2.39 (docs/model.md#frames): platform joint Kp = Rx(alpha) Rz(gamma) Ry(beta) p_k + TCP,
base joint Kb = b_k + (q_cart + o_cart) d_cart, with d_cart the exactly unit direction of the cart's
track and o the encoder offsets (q is what the encoders read; a telescopic link's length is
q4 + o4, q5 + o5). The ideal machine has d = (1, 0, 0) and o = 0, where these expressions are
structurally the seed's b_k + [q_cart, 0, 0] and q4, q5. Geometry enters as exact rationals.

Two symbol sets are used: angles as symbols (to differentiate), and their cosines and sines
as independent symbols (what the generated code takes, so each trig function is evaluated
once per pose). `to_trig_symbols` maps the first onto the second.
"""
from __future__ import annotations

import sympy as sp

from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS, Geometry
from gantrytau.model.geometry import track_frame as _track_frame_columns

X, Y, Z = sp.symbols("X Y Z", real=True)
alpha, beta, gamma = sp.symbols("alpha beta gamma", real=True)
q1, q2, q3, q4, q5 = sp.symbols("q1 q2 q3 q4 q5", real=True)
ca, sa, cb, sb, cg, sg = sp.symbols("ca sa cb sb cg sg", real=True)

POSE5 = (X, Y, Z, alpha, gamma)
POSE6 = (X, Y, Z, alpha, beta, gamma)
Q = (q1, q2, q3, q4, q5)
CART_POSITION = {1: q1, 2: q2, 3: q3}
TELESCOPIC_LENGTH = {"C": q4, "F": q5}

_TRIG = {sp.cos(alpha): ca, sp.sin(alpha): sa, sp.cos(beta): cb, sp.sin(beta): sb,
         sp.cos(gamma): cg, sp.sin(gamma): sg}


class DerivationError(Exception):
    """An identity the derivation relies on does not hold for this geometry (a bug, not bad input)."""


def require(condition, what: str) -> None:
    """Raise DerivationError(what) unless condition (an assert would vanish under python -O)."""
    if not condition:
        raise DerivationError(what)


def to_trig_symbols(expr):
    """Replace cos/sin of the angles by the symbols the generated code takes."""
    return expr.xreplace(_TRIG)


def rotation(a=alpha, b=beta, g=gamma) -> sp.Matrix:
    """R = Rx(alpha) Rz(gamma) Ry(beta), the seed's r_x - r_z - r_y sequence (eq. 2.37)."""
    rx = sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])
    rz = sp.Matrix([[sp.cos(g), -sp.sin(g), 0], [sp.sin(g), sp.cos(g), 0], [0, 0, 1]])
    ry = sp.Matrix([[sp.cos(b), 0, sp.sin(b)], [0, 1, 0], [-sp.sin(b), 0, sp.cos(b)]])
    return rx * rz * ry


def exact_vector(vector) -> sp.Matrix:
    """A vector of Fractions as an exact column."""
    return sp.Matrix([sp.Rational(v.numerator, v.denominator) for v in vector])



def platform_joint(geometry: Geometry, name: str) -> sp.Matrix:
    """Platform joint of link `name` in global coordinates (eq. 2.36), in angle symbols."""
    return rotation() * exact_vector(geometry.link(name).platform_offset) + sp.Matrix([X, Y, Z])


def _rational(value) -> sp.Rational:
    return sp.Rational(value.numerator, value.denominator)


def track_direction(geometry: Geometry, cart: int) -> sp.Matrix:
    """d_cart, the exactly unit direction of the cart's track (exactly (1, 0, 0) when ideal)."""
    return exact_vector(geometry.direction(cart))


def track_frame(geometry: Geometry, cart: int) -> sp.Matrix:
    """R_cart = (d, e2, e3) as columns: the track's rational orthonormal frame (det 1, exactly the
    identity for d = (1, 0, 0)); R^T v gives v's components along the track and across it."""
    return sp.Matrix.hstack(*(exact_vector(column) for column in _track_frame_columns(geometry.direction(cart))))


def encoder_offset(geometry: Geometry, actuator: int) -> sp.Rational:
    """o of actuator q`actuator` (1..5), m (0 when ideal)."""
    return _rational(geometry.encoder_offset(actuator))


def cart_position(geometry: Geometry, cart: int):
    """How far the cart's base joints are along its track from their offsets: q_cart + o_cart."""
    return CART_POSITION[cart] + encoder_offset(geometry, cart)


def base_joint(geometry: Geometry, name: str) -> sp.Matrix:
    cart = CART_OF_LINK[name]
    return exact_vector(geometry.link(name).base_offset) + cart_position(geometry, cart) * track_direction(geometry, cart)


def link_length(geometry: Geometry, name: str):
    link = geometry.link(name)
    if link.telescopic:
        return TELESCOPIC_LENGTH[name] + encoder_offset(geometry, TELESCOPIC_LINKS[name])
    return _rational(link.length)


def link_vector(geometry: Geometry, name: str) -> sp.Matrix:
    return platform_joint(geometry, name) - base_joint(geometry, name)


def constraint(geometry: Geometry, name: str):
    """Phi_k = |Kp - Kb|^2 - L_k^2 (seed eq. 2.17-2.19, 2.38-2.39)."""
    v = link_vector(geometry, name)
    return v.dot(v) - link_length(geometry, name) ** 2


def constraints(geometry: Geometry) -> sp.Matrix:
    """The six link-length constraints, in the order A, B, C, D, E, F."""
    return sp.Matrix([constraint(geometry, name) for name in LINK_NAMES])
