"""Inverse dynamics of the closed chain by virtual work (issue 28; docs/model.md#dynamics).

The machine's configuration is z = (X, Y, Z, alpha, beta, gamma, q1..q5), tied by the six link
constraints Phi(z) = 0; x = (X, Y, Z, alpha, gamma) are independent, beta and q follow.

1. **Rates and accelerations.** Differentiating Phi(z(t)) = 0 once and twice gives, for the
   dependent (beta, q), the same triangular system as the Jacobians (links D and E fix beta and
   q3 by Cramer's rule; A, B, C, F then fix q1, q2, q4, q5 one at a time), with the velocity
   product terms of the second derivative on the right.
2. **Bodies as point masses.** A uniform slender rod of mass m is exactly the three point masses
   m/6, 2m/3, m/6 at its ends and its middle: the same mass, centre and inertia tensor (m L^2/12
   across, none about its axis). So links A, B, D, E are three points each between their joints;
   a telescopic link's outer tube (from the base joint along the link) and inner rod (from the
   platform joint back) are three points each; a cart is a point moving along its track. The
   platform is a rigid body with mass m, first moment m c and inertia I_O about the TCP.
3. **Virtual work.** Each point contributes m (P'' - g) . dP/dz to the generalized force Q_z of
   the unconstrained tree, the platform its Newton-Euler wrench at the TCP. The constraint forces
   do no work on admissible motions dz = S dx, S = dz/dx = [I; dbeta/dx; J], so the actuator
   forces f satisfy J^T f = S^T Q_z with the actuators' own rows taken out:

       f = Q_q + J^-T (Q_x + (dbeta/dx)^T Q_beta)

   (the 5x5 solve is the runtime's). Everything is linear in the 21 inertial parameters pi, so
   the regressor Y_z = dQ_z/dpi comes from the same expressions.

The mass values are inputs: the inertial parameters pi (gantrytau.model.mass_model order), the
four tube lengths and gravity, so a payload changes at run time without regenerating.
"""
from __future__ import annotations

import sympy as sp

from gantrytau.derive import symbolic_model as model
from gantrytau.derive.kernel_expressions import RATES5, TRIG_POSE_BETA, Kernel, safe_inverse, vector
from gantrytau.derive.symbolic_model import POSE6, X, Y, Z, alpha, beta, gamma, q1, q2, q3, q4, q5
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS, Geometry

Q = (q1, q2, q3, q4, q5)
Z_COORDINATES = POSE6 + Q                      # X, Y, Z, alpha, beta, gamma, q1..q5
ACCELS5 = sp.symbols("ax ay az aa ag", real=True)
# the dependent rates and accelerations, solved for and substituted
BETA_DOT, BETA_DDOT = sp.symbols("beta_dot beta_ddot", real=True)
Q_DOT = sp.symbols("q1_dot q2_dot q3_dot q4_dot q5_dot", real=True)
Q_DDOT = sp.symbols("q1_ddot q2_ddot q3_ddot q4_ddot q5_ddot", real=True)
RATE_OF = dict(zip(Z_COORDINATES, (RATES5[0], RATES5[1], RATES5[2], RATES5[3], BETA_DOT, RATES5[4], *Q_DOT)))
ACCEL_OF = dict(zip(RATE_OF.values(), (ACCELS5[0], ACCELS5[1], ACCELS5[2], ACCELS5[3], BETA_DDOT, ACCELS5[4],
                                        *Q_DDOT)))

FIXED = tuple(name for name in LINK_NAMES if name not in TELESCOPIC_LINKS)
# the inertial parameters, in gantrytau.model.mass_model's order
CART_MASS = sp.symbols("m_cart1 m_cart2 m_cart3", real=True)
LINK_MASS = dict(zip(FIXED, sp.symbols("m_A m_B m_D m_E", real=True)))
TUBE_MASS = dict(zip(("C_outer", "C_inner", "F_outer", "F_inner"),
                     sp.symbols("m_C_outer m_C_inner m_F_outer m_F_inner", real=True)))
PLATFORM_MASS = sp.Symbol("m_platform", real=True)
PLATFORM_MOMENT = sp.symbols("mc_x mc_y mc_z", real=True)
PLATFORM_INERTIA = sp.symbols("I_xx I_yy I_zz I_xy I_xz I_yz", real=True)
INERTIAL = (*CART_MASS, *LINK_MASS.values(), *TUBE_MASS.values(), PLATFORM_MASS, *PLATFORM_MOMENT, *PLATFORM_INERTIA)
TUBE_LENGTH = dict(zip(("C_outer", "C_inner", "F_outer", "F_inner"),
                       sp.symbols("l_C_outer l_C_inner l_F_outer l_F_inner", real=True)))
GRAVITY = sp.Matrix(sp.symbols("g_x g_y g_z", real=True))


# trig symbols: d(cos a)/dt = -sin a * a_dot, d(sin a)/dt = cos a * a_dot
_ca, _sa, _cg, _sg, _cb, _sb = model.ca, model.sa, model.cg, model.sg, model.cb, model.sb
TRIG_RATE = {X: RATES5[0], Y: RATES5[1], Z: RATES5[2], **dict(zip(Q, Q_DOT)),
             _ca: -_sa * RATES5[3], _sa: _ca * RATES5[3], _cg: -_sg * RATES5[4], _sg: _cg * RATES5[4],
             _cb: -_sb * BETA_DOT, _sb: _cb * BETA_DOT}


def ddt(expr):
    """The time derivative along z(t) of an expression in X, Y, Z, q, the angles' cosines and sines
    and the rates: coordinates move at their rates, rates at their accelerations."""
    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(ddt)
    out = sum(sp.diff(expr, s) * rate for s, rate in TRIG_RATE.items())
    return out + sum(sp.diff(expr, rate) * accel for rate, accel in ACCEL_OF.items())


def _cross(a: sp.Matrix, b: sp.Matrix) -> sp.Matrix:
    return a.cross(b)


class _Platform:
    """The platform's rotation and its motion, built from the rotation's structure rather than by
    differentiating R: R = Rx(alpha) Rz(gamma) Ry(beta) turns about the world axes a_alpha = x,
    a_gamma = Rx z and a_beta = Rx Rz y, so omega = sum a_theta theta_dot and dR/dtheta r = a_theta x r."""

    def __init__(self):
        rx = sp.Matrix([[1, 0, 0], [0, _ca, -_sa], [0, _sa, _ca]])
        rz = sp.Matrix([[_cg, -_sg, 0], [_sg, _cg, 0], [0, 0, 1]])
        ry = sp.Matrix([[_cb, 0, _sb], [0, 1, 0], [-_sb, 0, _cb]])
        self.rotation = rx * rz * ry
        self.axes = {alpha: sp.Matrix([1, 0, 0]), gamma: rx * sp.Matrix([0, 0, 1]), beta: rx * rz * sp.Matrix([0, 1, 0])}
        self.omega = sum((self.axes[a] * RATE_OF[a] for a in (alpha, gamma, beta)), sp.zeros(3, 1))
        self.omega_dot = ddt(self.omega)
        self.origin = sp.Matrix([X, Y, Z])
        self.velocity = sp.Matrix([RATES5[0], RATES5[1], RATES5[2]])
        self.acceleration = sp.Matrix([ACCELS5[0], ACCELS5[1], ACCELS5[2]])

    def point(self, offset: sp.Matrix):
        """A point fixed to the platform at `offset` (platform frame): position, velocity,
        acceleration and d(position)/dz for each z."""
        r = self.rotation * offset
        w = self.omega
        velocity = self.velocity + _cross(w, r)
        acceleration = self.acceleration + _cross(self.omega_dot, r) + _cross(w, _cross(w, r))
        return self.origin + r, velocity, acceleration, self._virtual(r)

    def _virtual(self, r):
        out = []
        for z in Z_COORDINATES:
            if z in (X, Y, Z):
                out.append(sp.Matrix([1 if z == c else 0 for c in (X, Y, Z)]))
            elif z in self.axes:
                out.append(_cross(self.axes[z], r))
            else:
                out.append(sp.zeros(3, 1))
        return out


def _cart_point(geometry: Geometry, name: str):
    """Link `name`'s base joint: position, velocity, acceleration, d/dz (it moves with its cart)."""
    cart = CART_OF_LINK[name]
    d = model.track_direction(geometry, cart)
    virtual = [d if z == Q[cart - 1] else sp.zeros(3, 1) for z in Z_COORDINATES]
    return model.base_joint(geometry, name), d * Q_DOT[cart - 1], d * Q_DDOT[cart - 1], virtual


def _rod_forces(mass, start, end) -> list:
    """A uniform slender rod between two moving points (each position, velocity, acceleration,
    d/dz): the points m/6, 2m/3, m/6 at its ends and middle, summed in closed form:
    (m/3 A_s + m/6 A_e - m g/2) . dS/dz + (m/6 A_s + m/3 A_e - m g/2) . dE/dz."""
    _, _, a_s, v_s = start
    _, _, a_e, v_e = end
    on_start = mass * (a_s / 3 + a_e / 6 - GRAVITY / 2)
    on_end = mass * (a_s / 6 + a_e / 3 - GRAVITY / 2)
    return [on_start.dot(ds) + on_end.dot(dq) for ds, dq in zip(v_s, v_e)]


def _tube_point(base, platform, actuator: int, offset, distance, from_base: bool):
    """A point `distance` along a telescopic link from one of its joints, as a moving point."""
    inverse = safe_inverse(Q[actuator - 1] + offset)   # 1 / L: the kernels never divide
    rate, accel = Q_DOT[actuator - 1], Q_DDOT[actuator - 1]
    w = platform[0] - base[0]
    w_dot, w_ddot = platform[1] - base[1], platform[2] - base[2]
    u = w * inverse
    u_dot = (w_dot - u * rate) * inverse
    u_ddot = (w_ddot - 2 * u_dot * rate - u * accel) * inverse
    sign = distance if from_base else -distance
    anchor = base if from_base else platform
    virtual = []
    for z, d_base, d_platform in zip(Z_COORDINATES, base[3], platform[3]):
        d_u = (d_platform - d_base - u * (1 if z == Q[actuator - 1] else 0)) * inverse
        virtual.append(anchor[3][Z_COORDINATES.index(z)] + sign * d_u)
    return anchor[0] + sign * u, anchor[1] + sign * u_dot, anchor[2] + sign * u_ddot, virtual


def tree_forces(geometry: Geometry) -> list:
    """Q_z: what the unconstrained bodies need along each z (trig symbols; the rates and
    accelerations of z as symbols)."""
    body = _Platform()
    total = [sp.Integer(0)] * len(Z_COORDINATES)

    def add(values):
        for i, v in enumerate(values):
            total[i] += v

    for cart, name in ((1, "A"), (2, "B"), (3, "D")):
        d = model.track_direction(geometry, cart)
        # a point mass on the track: m (q'' d - g) . d along q_cart
        add([CART_MASS[cart - 1] * (Q_DDOT[cart - 1] * d - GRAVITY).dot(d) if z == Q[cart - 1] else 0
             for z in Z_COORDINATES])
    for name in LINK_NAMES:
        base = _cart_point(geometry, name)
        platform = body.point(model.exact_vector(geometry.link(name).platform_offset))
        if name in LINK_MASS:
            add(_rod_forces(LINK_MASS[name], base, platform))
            continue
        actuator = TELESCOPIC_LINKS[name]
        offset = model.encoder_offset(geometry, actuator)
        outer = _tube_point(base, platform, actuator, offset, TUBE_LENGTH[f"{name}_outer"], True)
        inner = _tube_point(base, platform, actuator, offset, TUBE_LENGTH[f"{name}_inner"], False)
        add(_rod_forces(TUBE_MASS[f"{name}_outer"], base, outer))
        add(_rod_forces(TUBE_MASS[f"{name}_inner"], platform, inner))
    add(_platform_forces(body))
    return total


def _platform_forces(body: _Platform) -> list:
    """The platform's Newton-Euler wrench at the TCP (linear in m, m c, I_O), as generalized forces."""
    rotation, omega, omega_dot = body.rotation, body.omega, body.omega_dot
    moment = rotation * sp.Matrix(PLATFORM_MOMENT)            # m c, world frame
    ixx, iyy, izz, ixy, ixz, iyz = PLATFORM_INERTIA
    inertia = rotation * sp.Matrix([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]) * rotation.T
    origin_accel = body.acceleration - GRAVITY
    force = PLATFORM_MASS * origin_accel + _cross(omega_dot, moment) + _cross(omega, _cross(omega, moment))
    torque = inertia * omega_dot + _cross(omega, inertia * omega) + _cross(moment, origin_accel)
    out = []
    for z in Z_COORDINATES:
        if z in (X, Y, Z):
            out.append(force[(X, Y, Z).index(z)])
        elif z in body.axes:
            out.append(torque.dot(body.axes[z]))
        else:
            out.append(0)
    return out


Z_RATES = tuple(RATE_OF.values())
Z_ACCELS = tuple(ACCEL_OF.values())


def curvature_kernel(geometry: Geometry) -> Kernel:
    """gamma_k: what Phi_k'' = dPhi_k/dz . z_ddot + gamma_k = 0 adds to the velocity system, so the
    runtime solves the dependent accelerations with the Jacobians' matrix. With w = Kp - Kb and
    Phi = |w|^2 - L^2: Phi'' = 2 (|w'|^2 + w . w'') - 2 (L'^2 + L L''), whose part without
    accelerations is gamma (w'' there: the platform point's omega' x r + omega x (omega x r) with
    omega' of the rates alone)."""
    body = _Platform()
    no_accels = {a: 0 for a in Z_ACCELS}
    gamma = []
    for name in LINK_NAMES:
        base = _cart_point(geometry, name)
        platform = body.point(model.exact_vector(geometry.link(name).platform_offset))
        w = platform[0] - base[0]
        w_dot = platform[1] - base[1]
        w_ddot = (platform[2] - base[2]).xreplace(no_accels)
        value = 2 * (w_dot.dot(w_dot) + w.dot(w_ddot))
        if name in TELESCOPIC_LINKS:
            value -= 2 * Q_DOT[TELESCOPIC_LINKS[name] - 1] ** 2
        gamma.append(value)
    return Kernel(
        name="constraint_curvature",
        doc="gamma (A..F) = d/dt(dPhi/dz) . z_dot at an IK solution and the rates of z = (X, Y, Z, alpha, beta, "
            "gamma, q1..q5): Phi'' = dPhi/dz . z_ddot + gamma.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", Q), ("z_dot", Z_RATES)),
        outputs=(vector("gamma", gamma),),
    )


def tree_forces_kernels(geometry: Geometry) -> list[Kernel]:
    forces = tree_forces(geometry)
    inputs = (("pose", TRIG_POSE_BETA), ("q", Q), ("z_dot", Z_RATES), ("z_ddot", Z_ACCELS))
    mass = (("inertial", INERTIAL), ("tubes", tuple(TUBE_LENGTH.values())), ("gravity", tuple(GRAVITY)))
    regressor = [sp.diff(f, p) for f in forces for p in INERTIAL]
    return [
        Kernel(name="tree_forces",
               doc="Q_z (X, Y, Z, alpha, beta, gamma, q1..q5): the generalized forces the bodies need along each "
                   "coordinate of z at its rates and accelerations (inertia and gravity); the actuator forces "
                   "are f = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta).",
               inputs=inputs + mass, outputs=(vector("forces", forces),)),
        Kernel(name="tree_regressor",
               doc="dQ_z/dpi (11 x 21, row-major): Q_z = Y_z pi, linear in the inertial parameters pi.",
               inputs=inputs + mass[1:], outputs=(vector("regressor", regressor),)),
    ]


def dynamics_kernels(geometry: Geometry) -> list[Kernel]:
    return [curvature_kernel(geometry), *tree_forces_kernels(geometry)]
