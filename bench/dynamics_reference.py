"""The bench's independent inverse dynamics (issue 28 item 8): Lagrange's equations of the bodies'
energies by CasADi's automatic differentiation, as tests/dynamics_reference.py derives them, with
the inertial parameters, tube lengths and gravity as inputs (as the generated kernels take them,
so that both sides can change a payload at run time). Nothing here uses the SymPy derivation or
the generated kernels; only the geometry (joint offsets, track directions, encoder offsets, link
lengths) is read.

In z = (X, Y, Z, alpha, beta, gamma, q1..q5), with L = T - V:
    tau_z = d/dt(dL/dz') - dL/dz = (d2L/dz' dz) z' + (d2L/dz'2) z'' - dL/dz
The bodies: a cart a point mass on its track; a uniform slender rod between points a and b
(links A, B, D, E; each telescopic link's outer tube from its base joint and inner rod from its
platform joint, along the link), T = m/6 (|a'|^2 + a'.b' + |b'|^2), V = -m g . (a + b)/2; the
platform, with mass m, first moment h = R (m c) and inertia I_O about the TCP (platform frame),
T = m/2 |t'|^2 + t' . (w x h) + 1/2 w . R I_O R^T w, V = -g . (m t + h), w from R' R^T.

CasADi generates three functions with its CSE: the constraint Jacobian dPhi/dz (6 x 11), the
curvature gamma = (d2Phi/dz2 z') z' (6) and tau_z (11). The C harness does dense LU around them, the
linear algebra the library did around its kernels before it took Phi_dep's sparsity and Lagrange's
multipliers (bench/peers/dynamics_harness.c).
"""
from __future__ import annotations

import casadi as ca
import numpy as np

NAMES = "ABCDEF"
CART = {"A": 1, "B": 2, "C": 2, "D": 3, "E": 3, "F": 3}
TELESCOPIC = {"C": 4, "F": 5}
FIXED = "ABDE"
# the 21 inertial parameters, in the kernels' order (gantrytau/derive/dynamics_expressions.py INERTIAL)
N_INERTIAL, N_TUBES = 21, 4


def _floats(v):
    return np.array([float(x) for x in v])


class Geometry:
    """What the energies need of a geometry: joint offsets, track directions, encoder offsets, link lengths."""

    def __init__(self, geometry):
        self.p = {n: _floats(geometry.link(n).platform_offset) for n in NAMES}
        self.b = {n: _floats(geometry.link(n).base_offset) for n in NAMES}
        self.length = {n: float(geometry.link(n).length) for n in FIXED}
        self.d = {c: _floats(geometry.direction(c)) for c in (1, 2, 3)}
        self.o = [float(geometry.encoder_offset(j)) for j in range(1, 6)]


def _rotation(a, b, g):
    """Rx(a) Rz(g) Ry(b)."""
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(a), -ca.sin(a)), ca.horzcat(0, ca.sin(a), ca.cos(a)))
    rz = ca.vertcat(ca.horzcat(ca.cos(g), -ca.sin(g), 0), ca.horzcat(ca.sin(g), ca.cos(g), 0), ca.horzcat(0, 0, 1))
    ry = ca.vertcat(ca.horzcat(ca.cos(b), 0, ca.sin(b)), ca.horzcat(0, 1, 0), ca.horzcat(-ca.sin(b), 0, ca.cos(b)))
    return rx @ rz @ ry


def _joints(geometry: Geometry, z):
    t = z[0:3]
    r = _rotation(z[3], z[4], z[5])
    q = z[6:11]
    kp = {n: r @ ca.DM(geometry.p[n]) + t for n in NAMES}
    kb = {n: ca.DM(geometry.b[n]) + (q[CART[n] - 1] + geometry.o[CART[n] - 1]) * ca.DM(geometry.d[CART[n]])
          for n in NAMES}
    return r, t, q, kp, kb


def lagrange_functions(geometry: Geometry) -> dict[str, ca.Function]:
    """The three CasADi functions, each with CasADi's CSE."""
    z, zd, zdd = ca.SX.sym("z", 11), ca.SX.sym("zd", 11), ca.SX.sym("zdd", 11)
    pi, tubes, g = ca.SX.sym("inertial", N_INERTIAL), ca.SX.sym("tubes", N_TUBES), ca.SX.sym("gravity", 3)
    r, t, q, kp, kb = _joints(geometry, z)

    def rate(expr):
        return ca.jtimes(expr, z, zd)

    def rod(m, a, b):
        va, vb = rate(a), rate(b)
        return m / 6 * (ca.dot(va, va) + ca.dot(va, vb) + ca.dot(vb, vb)), -m * ca.dot(g, (a + b) / 2)

    cart_mass, link_mass = pi[0:3], dict(zip(FIXED, ca.vertsplit(pi[3:7])))
    tube_mass = {"C": (pi[7], pi[8]), "F": (pi[9], pi[10])}
    tube_length = {"C": (tubes[0], tubes[1]), "F": (tubes[2], tubes[3])}
    platform_mass, moment, inertia_o = pi[11], pi[12:15], pi[15:21]
    kinetic, potential = 0, 0
    for c in (1, 2, 3):
        kinetic += 0.5 * cart_mass[c - 1] * zd[5 + c] ** 2
        potential += -cart_mass[c - 1] * ca.dot(g, (q[c - 1] + geometry.o[c - 1]) * ca.DM(geometry.d[c]))
    for n in NAMES:
        if n in link_mass:
            k_, v_ = rod(link_mass[n], kb[n], kp[n])
        else:
            w = kp[n] - kb[n]
            u = w / ca.norm_2(w)
            (mo, mi), (lo, li) = tube_mass[n], tube_length[n]
            k1, v1 = rod(mo, kb[n], kb[n] + lo * u)
            k2, v2 = rod(mi, kp[n], kp[n] - li * u)
            k_, v_ = k1 + k2, v1 + v2
        kinetic += k_
        potential += v_
    h = r @ moment                                         # m c in the world frame
    rdot = ca.reshape(rate(ca.reshape(r, 9, 1)), 3, 3)
    skew = rdot @ r.T
    omega = ca.vertcat(skew[2, 1], skew[0, 2], skew[1, 0])
    ixx, iyy, izz, ixy, ixz, iyz = ca.vertsplit(inertia_o)
    body = ca.vertcat(ca.horzcat(ixx, ixy, ixz), ca.horzcat(ixy, iyy, iyz), ca.horzcat(ixz, iyz, izz))
    v = zd[0:3]
    kinetic += 0.5 * platform_mass * ca.dot(v, v) + ca.dot(v, ca.cross(omega, h)) \
        + 0.5 * ca.dot(omega, r @ body @ r.T @ omega)
    potential += -ca.dot(g, platform_mass * t + h)
    lagrangian = kinetic - potential
    dl_dzd = ca.gradient(lagrangian, zd)
    tau = ca.jtimes(dl_dzd, z, zd) + ca.jtimes(dl_dzd, zd, zdd) - ca.gradient(lagrangian, z)

    phi = []
    for n in NAMES:
        w = kp[n] - kb[n]
        length = (q[TELESCOPIC[n] - 1] + geometry.o[TELESCOPIC[n] - 1]) if n in TELESCOPIC else geometry.length[n]
        phi.append(ca.dot(w, w) - length ** 2)
    phi = ca.vertcat(*phi)
    phi_z = ca.jacobian(phi, z)
    options = {"cse": True}
    # dense outputs (column-major), as the C harness reads them: a Jacobian's structural zeros
    # would otherwise be left out of its generated output
    return {
        "casadi_phi_z": ca.Function("casadi_phi_z", [z], [ca.densify(phi_z)], options),
        "casadi_curvature": ca.Function("casadi_curvature", [z, zd], [ca.densify(ca.jtimes(ca.jtimes(phi, z, zd), z, zd))],
                                        options),
        "casadi_tau": ca.Function("casadi_tau", [z, zd, zdd, pi, tubes, g], [ca.densify(tau)], options),
    }


INDEPENDENT, DEPENDENT = [0, 1, 2, 3, 5], [4, 6, 7, 8, 9, 10]


def forces(functions: dict[str, ca.Function], z, x_dot, x_ddot, inertial, tubes, gravity):
    """f (5), z' and z'' at z (an IK solution) by the CasADi functions and numpy's solves."""
    jac = np.array(functions["casadi_phi_z"](z))
    s = -np.linalg.solve(jac[:, DEPENDENT], jac[:, INDEPENDENT])
    zd = np.zeros(11)
    zd[INDEPENDENT], zd[DEPENDENT] = x_dot, s @ x_dot
    gamma = np.array(functions["casadi_curvature"](z, zd)).ravel()
    zdd = np.zeros(11)
    zdd[INDEPENDENT] = x_ddot
    zdd[DEPENDENT] = s @ x_ddot - np.linalg.solve(jac[:, DEPENDENT], gamma)
    tau = np.array(functions["casadi_tau"](z, zd, zdd, inertial, tubes, gravity)).ravel()
    return tau[6:] + np.linalg.solve(s[1:].T, tau[INDEPENDENT] + s[0] * tau[4]), zd, zdd


def operations(function: ca.Function) -> int:
    """Arithmetic instructions (inputs, outputs and constants aside)."""
    bookkeeping = {ca.OP_INPUT, ca.OP_OUTPUT, ca.OP_CONST, ca.OP_PARAMETER}
    return sum(function.instruction_id(k) not in bookkeeping for k in range(function.n_instructions()))
