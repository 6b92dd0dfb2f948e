"""The identification model: the six link constraints with every geometric parameter a run-time
input, and their derivatives, for kinematic calibration (gantrytau/calibration; docs/guides/calibration.md).

The solvers' kernels (kernel_expressions.py) have the geometry folded in as exact rationals; a
calibration varies the geometry, so here it is an argument: each link's platform offset p_k and
base offset b_k, the fixed lengths L_A, L_B, L_D, L_E, each track's direction d_c (a unit vector,
not normalised here) and the five encoder offsets o_j. With u_k = R p_k + TCP - b_k - (q_c + o_c) d_c
(docs/model.md#links), the constraint of link k is

    Phi_k = |u_k|^2 - L_k^2,   L_k = q4 + o4 for C and q5 + o5 for F.

One kernel gives Phi and its partial derivatives in the pose (X, Y, Z, alpha, gamma, beta) and in
each parameter; each Phi_k depends only on its own link's p_k, b_k, L_k and its cart's d_c, o_c, so
those derivatives are stored per link (3, 3, 1, 3, 1 values), and callers assemble the sparse
Jacobian. The kernel does not depend on the geometry file: it is the same for every machine.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from gantrytau.derive import symbolic_model as model
from gantrytau.derive.kernel_expressions import TRIG_POSE_BETA, Kernel, vector
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS

FIXED_LINKS = tuple(name for name in LINK_NAMES if name not in TELESCOPIC_LINKS)
AXES = "xyz"
PLATFORM = tuple(sp.Symbol(f"p{name}{axis}", real=True) for name in LINK_NAMES for axis in AXES)
BASE = tuple(sp.Symbol(f"b{name}{axis}", real=True) for name in LINK_NAMES for axis in AXES)
LENGTHS = tuple(sp.Symbol(f"L{name}", real=True) for name in FIXED_LINKS)
DIRECTIONS = tuple(sp.Symbol(f"d{cart}{axis}", real=True) for cart in (1, 2, 3) for axis in AXES)
OFFSETS = tuple(sp.Symbol(f"o{j}", real=True) for j in range(1, 6))
# the pose's six coordinates, in the order of the d_pose output's columns
POSE_COORDINATES = (model.X, model.Y, model.Z, model.alpha, model.gamma, model.beta)


def _triple(symbols, index: int) -> sp.Matrix:
    return sp.Matrix(symbols[3 * index:3 * index + 3])


def _link_terms(name: str):
    """u_k (the link vector) and L_k for link `name`, in angle symbols."""
    k = LINK_NAMES.index(name)
    cart = CART_OF_LINK[name]
    reading = model.CART_POSITION[cart] + OFFSETS[cart - 1]
    tcp = sp.Matrix([model.X, model.Y, model.Z])
    u = model.rotation() * _triple(PLATFORM, k) + tcp - _triple(BASE, k) - reading * _triple(DIRECTIONS, cart - 1)
    if name in TELESCOPIC_LINKS:
        actuator = TELESCOPIC_LINKS[name]
        length = model.Q[actuator - 1] + OFFSETS[actuator - 1]
    else:
        length = LENGTHS[FIXED_LINKS.index(name)]
    return u, length


def _derivatives(phi, symbols):
    return [model.to_trig_symbols(sp.diff(phi, s)) for s in symbols]


@lru_cache(maxsize=1)
def identification_kernel() -> Kernel:
    residual, d_pose, d_platform, d_base, d_direction, d_offset, d_length = [], [], [], [], [], [], []
    for name in LINK_NAMES:
        k = LINK_NAMES.index(name)
        cart = CART_OF_LINK[name]
        u, length = _link_terms(name)
        phi = (u.T * u)[0, 0] - length ** 2
        residual.append(model.to_trig_symbols(phi))
        d_pose += _derivatives(phi, POSE_COORDINATES)
        d_platform += _derivatives(phi, PLATFORM[3 * k:3 * k + 3])
        d_base += _derivatives(phi, BASE[3 * k:3 * k + 3])
        d_direction += _derivatives(phi, DIRECTIONS[3 * (cart - 1):3 * cart])
        d_offset += _derivatives(phi, (OFFSETS[cart - 1],))
        # a fixed link's length, or a telescopic link's encoder offset
        own = OFFSETS[TELESCOPIC_LINKS[name] - 1] if name in TELESCOPIC_LINKS else LENGTHS[FIXED_LINKS.index(name)]
        d_length += _derivatives(phi, (own,))
    return Kernel(
        name="identification",
        doc="The six link constraints Phi_k = |u_k|^2 - L_k^2 (m^2) with the geometry as inputs, and their "
            "derivatives: d_pose (6x6, columns X, Y, Z, alpha, gamma, beta), and per link k its own "
            "d_platform (dPhi_k/dp_k), d_base (dPhi_k/db_k), d_direction (dPhi_k/dd_cart), d_offset "
            "(dPhi_k/do_cart) and d_length (dPhi_k/dL_k, or dPhi_k/do4, do5 for C and F).",
        inputs=(("pose", TRIG_POSE_BETA), ("q", model.Q), ("platform", PLATFORM), ("base", BASE),
                ("lengths", LENGTHS), ("directions", DIRECTIONS), ("offsets", OFFSETS)),
        outputs=(vector("residual", residual), vector("d_pose", d_pose), vector("d_platform", d_platform),
                 vector("d_base", d_base), vector("d_direction", d_direction), vector("d_offset", d_offset),
                 vector("d_length", d_length)),
    )
