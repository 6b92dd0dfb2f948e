"""Second, independent derivation of the Gantry-Tau 5-DoF kinematics with CasADi (SX + AD).

It follows the seed's equations directly (section 2.2.3 and 2.3): platform joints by
eq. 2.36-2.37, the beta equation by eq. 2.41-2.42 with the Weierstrass substitution
(eq. 2.43-2.45), actuators by eq. 2.47-2.51 (base offsets inside the square root: Appendix B
erratum), and every derivative by CasADi's algorithmic differentiation, so that it can be
compared against the SymPy derivation without sharing any code with it.

Tilted tracks and encoder offsets (issue 27): cart k moves its base joints along the unit d_k,
Kb = b + (q_k + o_k) d_k, and the telescopic lengths are q4 + o4, q5 + o5. Written here in world
coordinates with dot and cross products (x = u . d, the distance to the track |u x d|), not in
the track frames of the SymPy derivation; for the ideal machine (d = X, o = 0) these are the
seed's formulas.
"""
from __future__ import annotations

import math

import casadi as ca

from gantrytau.model.geometry import Geometry, Link, LINK_NAMES, TELESCOPIC_LINKS

W_DEGREE = 8  # of N(W) (eq. 2.42 after the Weierstrass substitution)


def _column(values) -> ca.DM:
    return ca.DM([float(v) for v in values])


def rotation(cos_a, sin_a, cos_b, sin_b, cos_g, sin_g) -> ca.SX:
    """R = Rx(alpha) Rz(gamma) Ry(beta) (eq. 2.37), from cosines and sines so that beta's
    can be replaced by their Weierstrass forms (eq. 2.44-2.45)."""
    rx = ca.blockcat([[1, 0, 0], [0, cos_a, -sin_a], [0, sin_a, cos_a]])
    rz = ca.blockcat([[cos_g, -sin_g, 0], [sin_g, cos_g, 0], [0, 0, 1]])
    ry = ca.blockcat([[cos_b, 0, sin_b], [0, 1, 0], [-sin_b, 0, cos_b]])
    return rx @ rz @ ry


def rotation_from_angles(alpha, beta, gamma) -> ca.SX:
    return rotation(ca.cos(alpha), ca.sin(alpha), ca.cos(beta), ca.sin(beta), ca.cos(gamma), ca.sin(gamma))


def platform_joint(link: Link, tcp, rot) -> ca.SX:
    """Kp = R * platform_offset + TCP (eq. 2.36)."""
    return rot @ _column(link.platform_offset) + tcp


def _direction(geometry: Geometry, link: Link) -> ca.DM:
    """d of the link's cart's track (a float unit vector)."""
    return _column(geometry.direction(link.cart))


def _offset(geometry: Geometry, actuator: int) -> float:
    return float(geometry.encoder_offset(actuator))


def base_joint(geometry: Geometry, link: Link, q_cart) -> ca.SX:
    """Kb = base_offset + (q_cart + o_cart) d_cart: the cart slides the base joint along its track."""
    return _column(link.base_offset) + (q_cart + _offset(geometry, link.cart)) * _direction(geometry, link)


def cart_of(link: Link, q) -> ca.SX:
    return q[link.cart - 1]


def link_length(geometry: Geometry, link: Link, q) -> ca.SX:
    """Fixed length, or q4 + o4 / q5 + o5 for the telescopic links C / F."""
    if link.telescopic:
        actuator = TELESCOPIC_LINKS[link.name]
        return q[actuator - 1] + _offset(geometry, actuator)
    return float(link.length)


def constraints(geometry: Geometry, tcp, rot, q) -> ca.SX:
    """Phi_k = ||Kp - Kb||^2 - L_k^2 for k = A..F: zero on every consistent (pose, q)."""
    phi = []
    for name in LINK_NAMES:
        link = geometry.link(name)
        leg = platform_joint(link, tcp, rot) - base_joint(geometry, link, cart_of(link, q))
        phi.append(ca.sumsqr(leg) - link_length(geometry, link, q) ** 2)
    return ca.vertcat(*phi)


def _arm3_terms(geometry: Geometry, link: Link, tcp, rot):
    """x = (Kp - b) . d3 (the distance along track 3, q3 + o3 still to subtract) and the squared
    distance from track 3's line |(Kp - b) x d3|^2 (U for D, V for E) of eq. 2.41; for the ideal
    track X_Kp - bx and the Y-Z distance."""
    a = platform_joint(link, tcp, rot) - _column(link.base_offset)
    d = _direction(geometry, link)
    return ca.dot(a, d), ca.sumsqr(ca.cross(a, d))


def beta_equation(geometry: Geometry, tcp, rot):
    """(LHS of eq. 2.42, xE - xD). q3 is eliminated by eq. 2.41 (difference of the D and E
    length equations), leaving one equation in beta."""
    d, e = geometry.link("D"), geometry.link("E")
    x_d, u = _arm3_terms(geometry, d, tcp, rot)
    x_e, v = _arm3_terms(geometry, e, tcp, rot)
    l_d2, l_e2 = float(d.length) ** 2, float(e.length) ** 2
    s = (l_d2 - l_e2 - x_d**2 + x_e**2 - u + v) / (2 * (x_e - x_d))  # s = q3 + o3
    return (x_d - s) ** 2 + u - l_d2, x_e - x_d


def w_polynomial(geometry: Geometry, p5, w, about_pi: bool = False) -> ca.SX:
    """N(W) = (1+W^2)^4 * 4 (xE-xD)^2 * LHS(beta(W)): eq. 2.42 with the Weierstrass
    substitution W = tan(beta/2) (eq. 2.43-2.45), denominators cleared so that N is a
    degree-8 polynomial in W.

    about_pi=True gives the reversed polynomial W^8 N(1/W) instead: the same formula with
    W = cot(beta/2), where cos(beta) = -(1-W^2)/(1+W^2) and sin(beta) = 2W/(1+W^2). Its low
    coefficients are N's high ones.
    """
    x, y, z, alpha, gamma = ca.vertsplit(p5)
    one_w2 = 1 + w**2
    cos_b, sin_b = (1 - w**2) / one_w2, 2 * w / one_w2
    if about_pi:
        cos_b = -cos_b
    rot = rotation(ca.cos(alpha), ca.sin(alpha), cos_b, sin_b, ca.cos(gamma), ca.sin(gamma))
    lhs, dx = beta_equation(geometry, ca.vertcat(x, y, z), rot)
    return one_w2**4 * 4 * dx**2 * lhs


def taylor_coefficients(expr, w, degree: int) -> list:
    """Coefficients c_k = expr^(k)(0) / k!, k = 0..degree, by repeated AD in w (no fitting or
    sampling: exact for a polynomial, up to rounding)."""
    coefficients, derivative = [], expr
    for k in range(degree + 1):
        coefficients.append(ca.substitute(derivative, w, 0) / math.factorial(k))
        derivative = ca.jacobian(derivative, w)
    return coefficients


def w_poly_coefficients(geometry: Geometry, p5) -> ca.SX:
    """c0..c8 of N(W). c0..c4 are expanded about W = 0 (beta = 0) and c5..c8 about W = oo
    (beta = pi, from the reversed polynomial): four AD levels instead of eight, which keeps
    the rounding of the top coefficient at ~1e-15 instead of ~1e-14 and the graph small."""
    w = ca.SX.sym("W")
    half = W_DEGREE // 2
    low = taylor_coefficients(w_polynomial(geometry, p5, w), w, half)
    high = taylor_coefficients(w_polynomial(geometry, p5, w, about_pi=True), w, W_DEGREE - half - 1)
    return ca.cse(ca.vertcat(*low, *reversed(high)))


def cart_displacement(geometry: Geometry, link: Link, tcp, rot, sign) -> ca.SX:
    """q1, q2, q3 (eq. 2.47-2.49): the cart reading that puts the fixed-length link's base
    joint on the platform joint's sphere; sign -1 right-hand, +1 left-hand. With u = Kp - b:
    q + o = u . d +- sqrt(L^2 - |u x d|^2)."""
    u = platform_joint(link, tcp, rot) - _column(link.base_offset)
    d = _direction(geometry, link)
    return (ca.dot(u, d) + sign * ca.sqrt(float(link.length) ** 2 - ca.sumsqr(ca.cross(u, d)))
            - _offset(geometry, link.cart))


def telescopic_length(geometry: Geometry, link: Link, tcp, rot, q_cart) -> ca.SX:
    """q4, q5 (eq. 2.50-2.51): distance between the joints once the cart is placed, less the
    encoder offset."""
    return (ca.norm_2(platform_joint(link, tcp, rot) - base_joint(geometry, link, q_cart))
            - _offset(geometry, TELESCOPIC_LINKS[link.name]))


def actuators(geometry: Geometry, tcp, rot, signs) -> ca.SX:
    q1 = cart_displacement(geometry, geometry.link("A"), tcp, rot, signs[0])
    q2 = cart_displacement(geometry, geometry.link("B"), tcp, rot, signs[1])
    q3 = cart_displacement(geometry, geometry.link("D"), tcp, rot, signs[2])
    q4 = telescopic_length(geometry, geometry.link("C"), tcp, rot, q2)
    q5 = telescopic_length(geometry, geometry.link("F"), tcp, rot, q3)
    return ca.vertcat(q1, q2, q3, q4, q5)


def casadi_functions(geometry: Geometry) -> dict[str, ca.Function]:
    """The model as CasADi Functions (column-vector inputs, dense outputs):

    w_poly_coefficients(p5) -> c[9]          c0..c8 of N(W), ascending powers
    phi(pose6, q) -> Phi[6]                  constraints A..F; pose6 = (X, Y, Z, alpha, beta, gamma)
    dphi_dpose(pose6, q) -> 6x6, dphi_dq(pose6, q) -> 6x5
    actuators(p5, beta, signs[3]) -> q[5]    eq. 2.47-2.51; signs = (sol1, sol2, sol3), -1 right-hand
    jacobian_5x6(p5, beta, signs) -> 5x6     dq/d(pose6), beta free (eq. 2.55)
    jacobian_5x5(p5, beta, signs) -> 5x5     total dq/d(p5) with beta = beta(p5); valid only where
                                             beta is a real root of N on the branch signs[2]
                                             (so that Phi_D = Phi_E = 0)
    link_velocities(p5, beta, signs, rates5) -> beta_dot, q_dot[5], platform joint velocities (6x3),
                                             base joint velocities (6x3), link angular velocities
                                             (u x u_dot) / |u|^2 (6x3), link length rates [6]; u_dot
                                             and the length rates by AD of u(pose6) = Kp - Kb(q(pose6))
                                             along pose6_dot = (rates, beta_dot from D and E)
    """
    x, y, z, alpha, beta, gamma = (ca.SX.sym(n) for n in ("X", "Y", "Z", "alpha", "beta", "gamma"))
    tcp = ca.vertcat(x, y, z)
    p5 = ca.vertcat(x, y, z, alpha, gamma)
    pose6 = ca.vertcat(x, y, z, alpha, beta, gamma)
    q = ca.SX.sym("q", 5)
    signs = ca.SX.sym("signs", 3)
    rot = rotation_from_angles(alpha, beta, gamma)

    coefficients = w_poly_coefficients(geometry, p5)

    phi = constraints(geometry, tcp, rot, q)
    q_of_pose = actuators(geometry, tcp, rot, signs)
    jac6 = ca.jacobian(q_of_pose, pose6)  # eq. 2.55, beta as a free input

    # beta(p5) is fixed by links D, E: Phi_D = Phi_E = 0 in the unknowns (beta, q3).
    # Implicit differentiation: [dPhi/dbeta dPhi/dq3] [dbeta/dp; dq3/dp] = -dPhi/dp.
    phi_de = phi[3:5]
    unknowns = ca.vertcat(beta, q[2])
    d_unknowns = -ca.solve(ca.jacobian(phi_de, unknowns), ca.jacobian(phi_de, p5))
    dbeta_dp5 = ca.substitute(d_unknowns[0, :], q, q_of_pose)  # evaluated on the IK solution
    free_columns = [0, 1, 2, 3, 5]  # X, Y, Z, alpha, gamma within pose6
    jac5 = jac6[:, free_columns] + jac6[:, 4] @ dbeta_dp5

    rates = ca.SX.sym("rates", 5)
    beta_dot = ca.substitute(dbeta_dp5 @ rates, q, q_of_pose)
    pose6_dot = ca.vertcat(rates[0], rates[1], rates[2], rates[3], beta_dot, rates[4])
    q_dot = jac6 @ pose6_dot
    platform_v, base_v, omega, length_rate = [], [], [], []
    for name in LINK_NAMES:
        link = geometry.link(name)
        kp = platform_joint(link, tcp, rot)
        kb = base_joint(geometry, link, cart_of(link, q_of_pose))
        u = kp - kb
        u_dot = ca.jacobian(u, pose6) @ pose6_dot
        platform_v.append(ca.jacobian(kp, pose6) @ pose6_dot)
        base_v.append(ca.jacobian(kb, pose6) @ pose6_dot)
        omega.append(ca.cross(u, u_dot) / ca.sumsqr(u))
        length_rate.append(ca.jacobian(ca.norm_2(u), pose6) @ pose6_dot)
    velocity_outputs = [beta_dot, q_dot, ca.horzcat(*platform_v).T, ca.horzcat(*base_v).T, ca.horzcat(*omega).T,
                        ca.vertcat(*length_rate)]

    return {
        "link_velocities": ca.Function("link_velocities", [p5, beta, signs, rates],
                                       [ca.densify(v) for v in velocity_outputs], ["p5", "beta", "signs", "rates"],
                                       ["beta_dot", "q_dot", "platform_joint_velocity", "base_joint_velocity",
                                        "link_angular_velocity", "link_length_rate"]),
        "w_poly_coefficients": ca.Function("w_poly_coefficients", [p5], [ca.densify(coefficients)], ["p5"], ["c"]),
        "phi": ca.Function("phi", [pose6, q], [ca.densify(phi)], ["pose6", "q"], ["phi"]),
        "dphi_dpose": ca.Function("dphi_dpose", [pose6, q], [ca.densify(ca.jacobian(phi, pose6))], ["pose6", "q"], ["dphi_dpose"]),
        "dphi_dq": ca.Function("dphi_dq", [pose6, q], [ca.densify(ca.jacobian(phi, q))], ["pose6", "q"], ["dphi_dq"]),
        "actuators": ca.Function("actuators", [p5, beta, signs], [ca.densify(q_of_pose)], ["p5", "beta", "signs"], ["q"]),
        "jacobian_5x6": ca.Function("jacobian_5x6", [p5, beta, signs], [ca.densify(jac6)], ["p5", "beta", "signs"], ["J"]),
        "jacobian_5x5": ca.Function("jacobian_5x5", [p5, beta, signs], [ca.densify(jac5)], ["p5", "beta", "signs"], ["J"]),
    }
