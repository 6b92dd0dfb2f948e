"""The degree-8 polynomial in W = tan(beta/2) whose real roots are the platform rotations beta.

Seed eq. 2.38-2.42: links D and E share cart 3 (q3). Eliminating q3 between their length
equations (eq. 2.41 into 2.42) and multiplying by 4 (xE - xD)^2 gives

    P = (d^2 + v - u)^2 + 4 u d^2 = 0,    d = xE - xD,  u = U - L31^2,  v = V - L32^2,

with x, y, z the components of Kp - Kb (without the cart position q3 + o3) of D and E in track 3's
frame (x along d3; the world components for the ideal machine), U = yD^2 + zD^2 and
V = yE^2 + zE^2 as in the seed. Every joint coordinate is linear in (cos beta, sin beta), so
after the Weierstrass substitution (eq. 2.43-2.45) and multiplication by (1 + W^2) each one is a
quadratic in W. P is then built by multiplying short polynomials whose coefficients stay
factored: far cheaper than expanding into monomials of the pose, which is what the seed's
Maple `collect` did (Appendix A).

Normalisation: P(W) = (1 + W^2)^4 * 4 (xE - xD)^2 * LHS(eq. 2.42).
"""
from __future__ import annotations

import sympy as sp

from gantrytau.model.geometry import Geometry

from gantrytau.derive import symbolic_model as model
from gantrytau.derive.symbolic_model import cb, sb

Polynomial = list  # coefficients in ascending powers of W


def _poly_add(*polys: Polynomial) -> Polynomial:
    size = max(len(p) for p in polys)
    return [sp.Add(*[p[i] for p in polys if i < len(p)]) for i in range(size)]


def _poly_scale(p: Polynomial, factor) -> Polynomial:
    return [factor * c for c in p]


def _poly_mul(p: Polynomial, r: Polynomial) -> Polynomial:
    out = [[] for _ in range(len(p) + len(r) - 1)]
    for i, a in enumerate(p):
        for j, b in enumerate(r):
            out[i + j].append(a * b)
    return [sp.Add(*terms) for terms in out]


def homogenised_quadratic(linear_form) -> Polynomial:
    """f0 + f1 cos(beta) + f2 sin(beta), times (1 + W^2), as a quadratic in W."""
    expr = sp.expand(model.to_trig_symbols(linear_form))
    f1 = expr.coeff(cb)
    f2 = expr.coeff(sb)
    f0 = sp.expand(expr - f1 * cb - f2 * sb)
    model.require(not (f0.has(cb) or f0.has(sb) or f1.has(sb) or f2.has(cb)), "joint not linear in (cb, sb)")
    return [f0 + f1, 2 * f2, f0 - f1]


def _arm3_components(geometry: Geometry, name: str):
    """(x, y, z) of Kp - Kb for link D or E, with the cart position q3 + o3 left out, in track 3's
    frame (d3, e2, e3): x along the track, (y, z) across it. Kb moves along d3 only, so
    Phi_k = (x_k - s)^2 + y_k^2 + z_k^2 - L_k^2 with s = q3 + o3, exactly as the seed's with the
    world components for the ideal track (where the frame is the identity and these expressions
    are structurally today's). docs/model.md#one-plus-w-squared: the (1 + W^2) factor survives any d3."""
    frame = model.track_frame(geometry, 3)
    relative = model.platform_joint(geometry, name) - model.exact_vector(geometry.link(name).base_offset)
    vector = frame.T * relative
    return [homogenised_quadratic(component) for component in vector]


def w_poly_coefficients(geometry: Geometry) -> list:
    """c0..c8 of P(W) as expressions in (X, Y, Z, ca, sa, cg, sg)."""
    xd, yd, zd = _arm3_components(geometry, "D")
    xe, ye, ze = _arm3_components(geometry, "E")
    one_plus_w2_squared = [sp.Integer(1), sp.Integer(0), sp.Integer(2), sp.Integer(0), sp.Integer(1)]
    u = _poly_add(_poly_mul(yd, yd), _poly_mul(zd, zd),
                  _poly_scale(one_plus_w2_squared, -model.link_length(geometry, "D") ** 2))
    v = _poly_add(_poly_mul(ye, ye), _poly_mul(ze, ze),
                  _poly_scale(one_plus_w2_squared, -model.link_length(geometry, "E") ** 2))
    d = _poly_add(xe, _poly_scale(xd, -1))
    d2 = _poly_mul(d, d)
    inner = _poly_add(d2, v, _poly_scale(u, -1))
    p = _poly_add(_poly_mul(inner, inner), _poly_scale(_poly_mul(u, d2), 4))
    model.require(len(p) == 9, "the W polynomial must have degree 8")
    return p
