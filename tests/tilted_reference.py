"""The direct numeric model of a machine with tilted tracks and encoder offsets (issue 27), in numpy
from the geometry's floats, independent of the derivation: the reference of
tests/test_tilted_kernels.py and tests/test_tilted_twin.py.

    Kp = Rx(alpha) Rz(gamma) Ry(beta) p + TCP,  Kb = b + (q_cart + o_cart) d_cart,
    Phi = |Kp - Kb|^2 - L^2,  L_C = q4 + o4,  L_F = q5 + o5.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS, load_geometry

TILTED_FILE = Path(__file__).resolve().parent.parent / "geometry" / "tilted_example.toml"
GEOMETRY = load_geometry(TILTED_FILE)


def _f(vector):
    return np.array([float(c) for c in vector])


D = {k: _f(GEOMETRY.direction(k)) for k in (1, 2, 3)}
O = {k: float(GEOMETRY.encoder_offset(k)) for k in range(1, 6)}
P = {n: _f(GEOMETRY.link(n).platform_offset) for n in LINK_NAMES}
B = {n: _f(GEOMETRY.link(n).base_offset) for n in LINK_NAMES}


def rotation(a, b, g):
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    rz = np.array([[math.cos(g), -math.sin(g), 0], [math.sin(g), math.cos(g), 0], [0, 0, 1]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    return rx @ rz @ ry


def platform(pose6, name):
    x, y, z, a, b, g = pose6
    return rotation(a, b, g) @ P[name] + np.array([x, y, z])


def base(q, name):
    cart = CART_OF_LINK[name]
    return B[name] + (q[cart - 1] + O[cart]) * D[cart]


def length(q, name):
    if name in TELESCOPIC_LINKS:
        actuator = TELESCOPIC_LINKS[name]
        return q[actuator - 1] + O[actuator]
    return float(GEOMETRY.link(name).length)


def phi(pose6, q, name):
    u = platform(pose6, name) - base(q, name)
    return u @ u - length(q, name) ** 2


def phis(pose6, q):
    return np.array([phi(pose6, q, n) for n in LINK_NAMES])



def s_linear(p5, b):
    """s = q3 + o3 from Phi_D(s) = Phi_E(s), numerically (the difference is linear in s)."""
    def diff(s):
        q = [0.0, 0.0, s - O[3], 0.0, 0.0]
        return phi(p5[:3] + [p5[3], b, p5[4]], q, "D") - phi(p5[:3] + [p5[3], b, p5[4]], q, "E")
    f0, f1 = diff(0.0), diff(1.0)
    return -f0 / (f1 - f0)


def phi_d_along(p5, b):
    """Phi_D with q3 eliminated through D and E: its zeros in beta are the arm-3 solutions."""
    s = s_linear(p5, b)
    return phi(p5[:3] + [p5[3], b, p5[4]], [0.0, 0.0, s - O[3], 0.0, 0.0], "D")


def brute_force_betas(p5, points=20001):
    """Every beta of arm 3 at p5 by a scan of beta and bisection (no W polynomial)."""
    grid = np.linspace(-math.pi, math.pi, points)
    values = [phi_d_along(p5, b) for b in grid]
    roots = []
    for i in range(points - 1):
        if values[i] == 0.0 or values[i] * values[i + 1] < 0.0:
            lo, hi, flo = grid[i], grid[i + 1], values[i]
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                fm = phi_d_along(p5, mid)
                if (fm < 0) == (flo < 0):
                    lo, flo = mid, fm
                else:
                    hi = mid
                if hi - lo < 1e-15:
                    break
            roots.append(0.5 * (lo + hi))
    return roots


def brute_force_ik(p5):
    """Every (pose6, q) at p5 from the scan's betas, the carts by their quadratics."""
    out = []
    for b in brute_force_betas(p5):
        pose6 = p5[:3] + [p5[3], b, p5[4]]
        q3 = s_linear(p5, b) - O[3]
        carts = []
        for name in "AB":
            cart = CART_OF_LINK[name]
            u = platform(pose6, name) - B[name]
            ud = u @ D[cart]
            radicand = ud * ud - u @ u + length(None, name) ** 2
            carts.append(None if radicand < 0 else [ud - math.sqrt(radicand) - O[cart], ud + math.sqrt(radicand) - O[cart]])
        if None in carts:
            continue
        for q1 in carts[0]:
            for q2 in carts[1]:
                uc = platform(pose6, "C") - B["C"] - (q2 + O[2]) * D[2]
                uf = platform(pose6, "F") - B["F"] - (q3 + O[3]) * D[3]
                out.append((pose6, [q1, q2, q3, math.sqrt(uc @ uc) - O[4], math.sqrt(uf @ uf) - O[5]]))
    return out
