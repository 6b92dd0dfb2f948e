"""Independent models of the machine's dynamics for the tests (nothing here uses the SymPy
derivation or the generated kernels):

- energies(): the kinetic and potential energy of every body, from the joint positions alone
  (numpy), for power balance and virtual-displacement checks;
- casadi_forces(): the actuator forces by Lagrange's equations in z = (X, Y, Z, alpha, beta,
  gamma, q1..q5) from the bodies' energies, by CasADi's automatic differentiation, projected on
  the admissible motions with CasADi's own constraint Jacobian.

A uniform slender rod between points a and b (velocities va, vb) has T = m/6 (|va|^2 + va.vb + |vb|^2)
and V = -m g . (a + b)/2; the platform T = m/2 |v_c|^2 + 1/2 w . I_c w.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

NAMES = "ABCDEF"
CART = {"A": 1, "B": 2, "C": 2, "D": 3, "E": 3, "F": 3}
TELESCOPIC = {"C": 4, "F": 5}


def _floats(v):
    return np.array([float(x) for x in v])


class Machine:
    def __init__(self, geometry):
        self.p = {n: _floats(geometry.link(n).platform_offset) for n in NAMES}
        self.b = {n: _floats(geometry.link(n).base_offset) for n in NAMES}
        self.length = {n: float(geometry.link(n).length) for n in "ABDE"}
        self.d = {c: _floats(geometry.direction(c)) for c in (1, 2, 3)}
        self.o = [float(geometry.encoder_offset(j)) for j in range(1, 6)]
        m = geometry.mass_model
        self.g = _floats(m.gravity)
        self.cart_mass = _floats(m.cart_mass)
        self.link_mass = dict(zip("ABDE", _floats(m.link_mass)))
        self.tubes = {n: (float(t.outer_mass), float(t.outer_length), float(t.inner_mass), float(t.inner_length))
                      for n, t in zip("CF", m.telescopic)}
        self.platform_mass = float(m.platform.mass)
        self.com = _floats(m.platform.com)
        self.inertia = np.array([[float(v) for v in row] for row in m.platform.inertia])


def rotation(lib, a, b, g):
    """Rx(a) Rz(g) Ry(b), in numpy or CasADi."""
    if lib is np:
        rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
        rz = np.array([[np.cos(g), -np.sin(g), 0], [np.sin(g), np.cos(g), 0], [0, 0, 1]])
        ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
        return rx @ rz @ ry
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(a), -ca.sin(a)), ca.horzcat(0, ca.sin(a), ca.cos(a)))
    rz = ca.vertcat(ca.horzcat(ca.cos(g), -ca.sin(g), 0), ca.horzcat(ca.sin(g), ca.cos(g), 0), ca.horzcat(0, 0, 1))
    ry = ca.vertcat(ca.horzcat(ca.cos(b), 0, ca.sin(b)), ca.horzcat(0, 1, 0), ca.horzcat(-ca.sin(b), 0, ca.cos(b)))
    return rx @ rz @ ry


def _bodies(machine: Machine, lib, z):
    """Every body as (kind, data) from z = (X, Y, Z, alpha, beta, gamma, q1..q5)."""
    t = z[0:3] if lib is np else z[0:3]
    r = rotation(lib, z[3], z[4], z[5])
    q = z[6:11]
    kp = {n: r @ machine.p[n] + t for n in NAMES}
    kb = {n: machine.b[n] + (q[CART[n] - 1] + machine.o[CART[n] - 1]) * machine.d[CART[n]] for n in NAMES}
    return r, t, q, kp, kb


def energy_function(machine: Machine):
    """CasADi E(z, z_dot) = (T, V)."""
    z = ca.SX.sym("z", 11)
    zd = ca.SX.sym("zd", 11)
    r, t, q, kp, kb = _bodies(machine, ca, z)

    def rate(expr):
        return ca.jtimes(expr, z, zd)

    g = ca.DM(machine.g)
    kinetic, potential = 0, 0

    def rod(m, a, b):
        va, vb = rate(a), rate(b)
        return m / 6 * (ca.dot(va, va) + ca.dot(va, vb) + ca.dot(vb, vb)), -m * ca.dot(g, (a + b) / 2)

    for c in (1, 2, 3):
        kinetic += 0.5 * machine.cart_mass[c - 1] * zd[5 + c] ** 2
        potential += -machine.cart_mass[c - 1] * ca.dot(g, (q[c - 1] + machine.o[c - 1]) * ca.DM(machine.d[c]))
    for n in NAMES:
        if n in machine.link_mass:
            k_, v_ = rod(machine.link_mass[n], kb[n], kp[n])
        else:
            w = kp[n] - kb[n]
            u = w / ca.norm_2(w)
            mo, lo, mi, li = machine.tubes[n]
            k1, v1 = rod(mo, kb[n], kb[n] + lo * u)
            k2, v2 = rod(mi, kp[n], kp[n] - li * u)
            k_, v_ = k1 + k2, v1 + v2
        kinetic += k_
        potential += v_
    c = r @ ca.DM(machine.com) + t
    vc = rate(c)
    rdot = ca.reshape(rate(ca.reshape(r, 9, 1)), 3, 3)
    skew = rdot @ r.T
    w = ca.vertcat(skew[2, 1], skew[0, 2], skew[1, 0])
    inertia = r @ ca.DM(machine.inertia) @ r.T
    kinetic += 0.5 * machine.platform_mass * ca.dot(vc, vc) + 0.5 * ca.dot(w, inertia @ w)
    potential += -machine.platform_mass * ca.dot(g, c)
    return z, zd, kinetic, potential


def constraints_function(machine: Machine):
    z = ca.SX.sym("z", 11)
    _, _, q, kp, kb = _bodies(machine, ca, z)
    phi = []
    for n in NAMES:
        w = kp[n] - kb[n]
        length = (q[TELESCOPIC[n] - 1] + machine.o[TELESCOPIC[n] - 1]) if n in TELESCOPIC else machine.length[n]
        phi.append(ca.dot(w, w) - length ** 2)
    return z, ca.vertcat(*phi)


class CasadiDynamics:
    """Lagrange's equations by AD, projected: f = J^-T S^T tau_z restricted as the kernels' are."""

    def __init__(self, machine: Machine):
        z, zd, kinetic, potential = energy_function(machine)
        zdd = ca.SX.sym("zdd", 11)
        lagrangian = kinetic - potential
        dl_dzd = ca.gradient(lagrangian, zd)
        tau = ca.jtimes(dl_dzd, z, zd) + ca.jtimes(dl_dzd, zd, zdd) - ca.gradient(lagrangian, z)
        self.tau = ca.Function("tau", [z, zd, zdd], [tau])
        self.energy = ca.Function("energy", [z, zd], [kinetic, potential])
        zc, phi = constraints_function(machine)
        self.phi_z = ca.Function("phi_z", [zc], [ca.jacobian(phi, zc)])
        zdot_c = ca.SX.sym("zdc", 11)
        self.curvature = ca.Function("curvature", [zc, zdot_c],
                                     [ca.jtimes(ca.jtimes(phi, zc, zdot_c), zc, zdot_c)])

    def forces(self, z, x_dot, x_ddot):
        """z at an IK solution (pose6 as X, Y, Z, alpha, beta, gamma; q); the x rates and accelerations."""
        jac = np.array(self.phi_z(z))
        ind, dep = [0, 1, 2, 3, 5], [4, 6, 7, 8, 9, 10]
        s_dep = -np.linalg.solve(jac[:, dep], jac[:, ind])
        zd = np.zeros(11)
        zd[ind] = x_dot
        zd[dep] = s_dep @ x_dot
        gamma = np.array(self.curvature(z, zd)).ravel()
        zdd = np.zeros(11)
        zdd[ind] = x_ddot
        zdd[dep] = -np.linalg.solve(jac[:, dep], jac[:, ind] @ x_ddot + gamma)
        tau = np.array(self.tau(z, zd, zdd)).ravel()
        j = s_dep[1:]
        dbeta = s_dep[0]
        return tau[6:] + np.linalg.solve(j.T, tau[ind] + dbeta * tau[4]), zd, zdd
