"""The platform's rotation, in numbers: the one place outside the derivations where it is written.

The seed's r_x - r_z - r_y sequence (eq. 2.37; docs/model.md#frames), about the base frame's axes:

    R(alpha, beta, gamma) = Rx(alpha) Rz(gamma) Ry(beta),   Kp = R p_k + TCP,

with Rx(a) = [[1, 0, 0], [0, ca, -sa], [0, sa, ca]], Rz(g) = [[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]]
and Ry(b) = [[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]]. Pose5 = (X, Y, Z, alpha, gamma) fixes alpha
and gamma; beta is the angle links D and E allow (the W polynomial's roots). The SymPy model
(`derive/symbolic_model.rotation`) and the generated kernels are the same product, and CasADi's
(`gantrytau/derive/casadi_model.py`) is written apart on purpose, to be compared with them.
"""
from __future__ import annotations

import math

Matrix3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]


def rotation_matrix(alpha: float, beta: float, gamma: float) -> Matrix3:
    """R = Rx(alpha) Rz(gamma) Ry(beta), rows of floats.

    Each entry is the product (Rx Rz) Ry summed in order, its zero terms left out: the same
    roundings as multiplying the three matrices out."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    cg, sg = math.cos(gamma), math.sin(gamma)
    ca_sg, sa_sg = ca * sg, sa * sg  # row 1 and 2 of Rx Rz, column 0
    return ((cg * cb, -sg, cg * sb),
            (ca_sg * cb + sa * sb, ca * cg, ca_sg * sb - sa * cb),
            (sa_sg * cb - ca * sb, sa * cg, sa_sg * sb + ca * cb))

