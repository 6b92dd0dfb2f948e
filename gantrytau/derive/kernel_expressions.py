"""The expression kernels the generated code is made of: name, inputs, outputs.

Each kernel is straight-line code (one CSE over all its outputs), and every output has a name
(an index macro in C, a field in Python). The solvers (runtime/c/gantrytau.c, gantrytau/kinematics/python_twin.py)
call them: the W polynomial (seed eq. 2.42), the arm-3 equations that polish each root
(eq. 2.38-2.41), the actuators (eq. 2.47-2.51), the Jacobians (eq. 2.55 and its 5x5
correction, docs/model.md#erratum-8) and the constraints forward kinematics solves.

Kernels never divide by zero or take the root of a negative number: divisions go through
`safe_inverse` and roots through `safe_sqrt`, and the kernel also returns the quantity that was
guarded (radicand, pivot, determinant), so the caller decides the status. Hence no NaN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import sympy as sp

from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, Geometry
from gantrytau.model.limits import LINK_PAIRS

from gantrytau.derive import symbolic_model as model
from gantrytau.derive import w_polynomial
from gantrytau.derive.symbolic_model import POSE5, POSE6, X, Y, Z, alpha, beta, ca, cb, cg, gamma, q1, q2, q3, q4, q5, sa, sb, sg


class safe_inverse(sp.Function):
    """1/x, or 0 where |x| is below the singularity threshold (the caller checks x)."""
    nargs = 1


class safe_sqrt(sp.Function):
    """sqrt(max(x, 0)) (the caller checks x >= 0)."""
    nargs = 1


sign1, sign2 = sp.symbols("sign1 sign2", real=True)  # -1 right-hand, +1 left-hand (eq. 2.47-2.48)
# the pose rates: dX/dt, dY/dt, dZ/dt (m/s), d(alpha)/dt, d(gamma)/dt (rad/s)
VX, VY, VZ, WA, WG = sp.symbols("vx vy vz wa wg", real=True)
RATES5 = (VX, VY, VZ, WA, WG)

TRIG_POSE = (X, Y, Z, ca, sa, cg, sg)
TRIG_POSE_BETA = TRIG_POSE + (cb, sb)


class Output(NamedTuple):
    """A named vector output: its values flattened (row-major for a matrix)."""
    name: str
    values: tuple[sp.Expr, ...]

    @property
    def is_scalar(self) -> bool:
        return False


class Scalar(Output):
    """A named output of one value."""

    @property
    def is_scalar(self) -> bool:
        return True


def scalar(name: str, value) -> Scalar:
    return Scalar(name, (value,))


def vector(name: str, values) -> Output:
    return Output(name, tuple(values))


@dataclass(frozen=True)
class Kernel:
    name: str
    doc: str
    inputs: tuple[tuple[str, tuple[sp.Symbol, ...]], ...]   # argument name -> symbols, in order
    outputs: tuple[Output, ...]                             # every output named; callers read them by name


@dataclass(frozen=True)
class GeometryConstant:
    """A value of the geometry the solvers need besides the kernels."""
    name: str
    values: tuple[float, ...]
    doc: str
    overridable: bool = False   # C: a -D on the command line may replace it (#ifndef)


def _d(expr, variable):
    """Partial derivative in the angle symbols (callers map angles to (cos, sin) symbols after)."""
    return sp.diff(expr, variable)


def _trig(exprs):
    return tuple(model.to_trig_symbols(e) for e in exprs)


def w_poly_kernel(geometry: Geometry) -> Kernel:
    return Kernel(
        name="w_poly_coefficients",
        doc="Coefficients c0..c8 (ascending) of the degree-8 polynomial in W = tan(beta/2), seed eq. 2.42.",
        inputs=(("pose", TRIG_POSE),),
        outputs=(vector("coefficients", w_polynomial.w_poly_coefficients(geometry)),),
    )


# The arm-3 kernels' coefficients: for links D and E, x (of Kp - Kb along d3, at s' = 0) and
# Phi(s' = 0) as c0 + c_cos cos(beta) + c_sin sin(beta), with s' = q3 + o3 - TCP . d3 (q3 - X
# on the ideal machine)
ARM3_COEFFICIENTS = tuple(sp.symbols(" ".join(f"{quantity}_{link}_{part}" for link in "de" for quantity in ("x", "phi")
                                              for part in ("0", "cos", "sin")), real=True))


# cos^2 + sin^2 = 1 for alpha and gamma: a Groebner basis (the leading terms sa^2 and sg^2 are
# coprime), so the remainder of a polynomial in the four is unique, and it is 0 exactly when the
# polynomial vanishes for every alpha and gamma
_PYTHAGORAS = (ca ** 2 + sa ** 2 - 1, cg ** 2 + sg ** 2 - 1)


def _on_the_circles(polynomial):
    """The normal form of a polynomial in (ca, sa, cg, sg) on cos^2 + sin^2 = 1 (exact; the
    geometry's numbers are rationals), where sp.simplify would search trig identities for seconds."""
    return sp.reduced(sp.expand(polynomial), _PYTHAGORAS, sa, sg, ca, cg)[1]


def _in_beta(link_vector: sp.Matrix, length) -> tuple[list, list]:
    """x and Phi = |u|^2 - L^2 of a link vector u as (c0, c_cos, c_sin) in beta.

    u = R p + TCP - Kb is affine in (cos beta, sin beta): u = a + cos(beta) b + sin(beta) c, with
    b = Rx Rz (p_x, 0, p_z) and c = Rx Rz (p_z, 0, -p_x) orthogonal and of one length. So
    |u|^2 = |a|^2 + |b|^2 + 2 a.b cos(beta) + 2 a.c sin(beta): the squares of cos and sin cancel.
    Both identities are checked here, in the angles, before they are used.
    """
    u = model.to_trig_symbols(link_vector)
    a, b, c = u.xreplace({cb: 0, sb: 0}), u.diff(cb), u.diff(sb)
    model.require(sp.expand(a + cb * b + sb * c - u) == sp.zeros(3, 1), "u is not affine in (cos beta, sin beta)")
    b_squared = _on_the_circles(b.dot(b))
    model.require(b_squared.free_symbols == set(), "|b| depends on the pose")
    model.require(_on_the_circles(c.dot(c) - b.dot(b)) == 0, "|c| != |b|")
    model.require(_on_the_circles(b.dot(c)) == 0, "b and c are not orthogonal")
    return [a[0], b[0], c[0]], [a.dot(a) + b_squared - length ** 2, 2 * a.dot(b), 2 * a.dot(c)]


def arm3_coefficients_kernel(geometry: Geometry) -> Kernel:
    """Links D and E as functions of beta, once per pose: x_k and Phi_k as c0 + c_cos cos(beta)
    + c_sin sin(beta) (_in_beta). Every Newton step on beta then costs the few operations of
    arm3_equations instead of the links' rotation again.

    Cart 3 moves D's and E's base joints along d3 (track 3's direction), and so does a move of
    the TCP along d3: split the TCP in track 3's frame (d3, e2, e3) into xi = TCP . d3,
    eta = TCP . e2, zeta = TCP . e3, and the link vectors depend on xi and q3 only through
    s' = q3 + o3 - xi. The coefficients are taken at s' = 0, in track 3's frame:
    u_k = R3^T (R p_k - b_k) + (0, eta, zeta), where xi drops out, and the solvers polish s';
    q3 = s' + q3_at_s0 with q3_at_s0 = xi - o3 (an output only for a non-ideal machine; for
    the ideal one it is X, and the frame is the identity: eta = Y, zeta = Z, s' = q3 - X).
    At q3 = 0 instead, Phi(0) ~ X^2 would cancel against q3 (q3 - 2 x), and far from the
    workspace (|X| up to 100 m is accepted) a root's residual would lose X^2 times the rounding.
    """
    frame = model.track_frame(geometry, 3)
    d3, e2, e3 = frame[:, 0], frame[:, 1], frame[:, 2]
    tcp = sp.Matrix([X, Y, Z])
    xi, eta, zeta = d3.dot(tcp), e2.dot(tcp), e3.dot(tcp)
    q3_at_s0 = xi - model.encoder_offset(geometry, 3)
    model.require(e2.dot(d3) == 0 and e3.dot(d3) == 0, "track 3's frame is not orthonormal")
    values = []
    for name in "DE":
        relative = model.rotation() * model.exact_vector(geometry.link(name).platform_offset) \
            - model.exact_vector(geometry.link(name).base_offset)
        link_vector = frame.T * relative + sp.Matrix([0, eta, zeta])
        # the same vector as the model's at s' = 0, only in track 3's frame; it depends on the TCP
        # through (eta, zeta) alone, which a move along d3 leaves (e2 . d3 = e3 . d3 = 0 above)
        world = model.link_vector(geometry, name).subs(q3, q3_at_s0)
        model.require(sp.expand(model.to_trig_symbols(frame.T * world - link_vector)) == sp.zeros(3, 1),
                      f"link {name} at s' = 0 is not R3^T (R p - b) + (0, eta, zeta)")
        if geometry.tracks_along_x:
            model.require(not link_vector.has(X), f"link {name} depends on X other than through X - q3")
        x, phi = _in_beta(link_vector, model.link_length(geometry, name))
        values += x + phi
    extra = () if geometry.ideal_tracks else (scalar("q3_at_s0", q3_at_s0),)
    return Kernel(
        name="arm3_coefficients",
        doc=("Links D, E at q3 = X in beta: x (of Kp - Kb without q3 - X) and Phi as c0 + c_cos cos(beta) + "
             "c_sin sin(beta); x_d_0, x_d_cos, x_d_sin, phi_d_0, ..., then E's." if geometry.ideal_tracks else
             "Links D, E at s' = q3 + o3 - TCP.d3 = 0 in beta, in track 3's frame: x (of Kp - Kb along d3, without "
             "s') and Phi as c0 + c_cos cos(beta) + c_sin sin(beta); x_d_0, x_d_cos, x_d_sin, phi_d_0, ..., then "
             "E's; q3_at_s0 = TCP.d3 - o3, the q3 at s' = 0."),
        inputs=(("pose", TRIG_POSE),),
        outputs=(vector("coefficients", values), *extra),
    )


def arm3_kernel(geometry: Geometry) -> Kernel:
    """Links D and E at s = s' = q3 + o3 - TCP . d3 = 0 (q3 - X on the ideal machine) and one
    beta, from arm3_coefficients, from which the solvers have them at any s.

    Phi_k = (x_k - s)^2 + (rest of k), so with x_k the component of Kp - Kb along d3 (track 3's
    frame) without s:
    Phi_k(s) = Phi_k(0) + s (s - 2 x_k) and dPhi_k/dbeta(s) = dPhi_k/dbeta(0) - 2 s dx_k/dbeta.
    One evaluation per beta then serves eq. 2.41 (s from Phi_D = Phi_E) and every Newton step.
    (The geometry is in the coefficients; this kernel is the same for every machine.)
    """
    del geometry
    coefficient = dict(zip((s.name for s in ARM3_COEFFICIENTS), ARM3_COEFFICIENTS))

    def in_beta(quantity: str, link: str):
        c0, c_cos, c_sin = (coefficient[f"{quantity}_{link}_{part}"] for part in ("0", "cos", "sin"))
        return c0 + c_cos * sp.cos(beta) + c_sin * sp.sin(beta)

    phi_d, phi_e, xd, xe = in_beta("phi", "d"), in_beta("phi", "e"), in_beta("x", "d"), in_beta("x", "e")
    values = {"phi_d": phi_d, "phi_e": phi_e, "dphi_d_dbeta": _d(phi_d, beta), "dphi_e_dbeta": _d(phi_e, beta),
              "x_d": xd, "x_e": xe, "dx_d_dbeta": _d(xd, beta), "dx_e_dbeta": _d(xe, beta)}
    return Kernel(
        name="arm3_equations",
        doc="Links D, E at q3 = X and one beta, from arm3_coefficients: Phi_D, Phi_E, their d/dbeta, x_D, x_E "
            "(x of Kp - Kb without q3 - X), their d/dbeta.",
        inputs=(("coefficients", ARM3_COEFFICIENTS), ("beta", (cb, sb))),
        outputs=tuple(scalar(name, model.to_trig_symbols(value)) for name, value in values.items()),
    )


def _cart_terms(geometry: Geometry, name: str):
    """x of Kp - b (without the cart position q + o) and the radicand of eq. 2.47-2.49, in the
    frame (d, e2, e3) of the link's track: |u - t d|^2 = L^2 with u = Kp - b gives
    t = u.d +- sqrt(L^2 - (u.e2)^2 - (u.e3)^2) (the radicand without the cancellation of
    (u.d)^2 - |u|^2). For the ideal track the frame is the identity: today's x and radicand."""
    frame = model.track_frame(geometry, geometry.link(name).cart)
    relative = model.platform_joint(geometry, name) - model.exact_vector(geometry.link(name).base_offset)
    link = frame.T * relative
    radicand = model.link_length(geometry, name) ** 2 - link[1] ** 2 - link[2] ** 2
    return link[0], radicand


def actuators_kernel(geometry: Geometry) -> Kernel:
    xa, rad_a = _cart_terms(geometry, "A")
    xb, rad_b = _cart_terms(geometry, "B")
    # the encoder readings: the cart positions along their tracks minus the encoder offsets
    cart1 = xa + sign1 * safe_sqrt(rad_a) - model.encoder_offset(geometry, 1)
    cart2 = xb + sign2 * safe_sqrt(rad_b) - model.encoder_offset(geometry, 2)
    # eq. 2.50-2.51 (Appendix B's radicand uses the base offsets: docs/model.md#erratum-1); q3 is
    # the reading, the telescopic readings are the lengths minus their offsets
    vc = model.link_vector(geometry, "C").subs(q2, cart2)
    vf = model.link_vector(geometry, "F")
    values = {"q1": cart1, "q2": cart2, "q4": safe_sqrt(vc.dot(vc)) - model.encoder_offset(geometry, 4),
              "q5": safe_sqrt(vf.dot(vf)) - model.encoder_offset(geometry, 5),
              "radicand_a": rad_a, "radicand_b": rad_b}
    return Kernel(
        name="actuators",
        doc="q1, q2, q4, q5 for given beta, q3 and cart signs; the radicands of q1 and q2.",
        inputs=(("pose", TRIG_POSE_BETA), ("signs", (sign1, sign2)), ("cart3", (q3,))),
        outputs=tuple(scalar(name, model.to_trig_symbols(value)) for name, value in values.items()),
    )


def _half_gradients(geometry: Geometry) -> dict[str, list]:
    """(1/2) dPhi_k/d(X, Y, Z, alpha, beta, gamma) of each link k, and (1/2) dPhi_k/dq of the cart
    that carries its base joint (key k + "_cart"), in trig symbols.

    With u = Kp - Kb and r = R p_k (so Kp = TCP + r), each turn moves Kp by omega x r, so
    (1/2) dPhi/dangle = u . (omega x r) = omega . (r x u): omega is x for alpha, Rx z for gamma and
    Rx Rz y for beta (R = Rx Rz Ry). The cart moves Kb along its track's d: (1/2) dPhi/dq_cart = -u . d
(-u_x for the ideal track). The same
    derivatives as sp.diff of Phi (tests/test_sympy_vs_casadi.py holds them to CasADi's), in
    fewer operations: one r x u per link serves all three angles.
    """
    rx, rz = model.to_trig_symbols(model.rotation(b=0, g=0)), model.to_trig_symbols(model.rotation(a=0, b=0))
    rotation = model.to_trig_symbols(model.rotation())
    tcp = sp.Matrix([X, Y, Z])
    axes = {alpha: sp.Matrix([1, 0, 0]), gamma: rx * sp.Matrix([0, 0, 1]), beta: rx * rz * sp.Matrix([0, 1, 0])}
    gradients = {}
    for name in LINK_NAMES:
        r = rotation * model.exact_vector(geometry.link(name).platform_offset)
        u = r + tcp - model.base_joint(geometry, name)
        moment = r.cross(u)
        gradients[name] = [u[0], u[1], u[2], *(axes[angle].dot(moment) for angle in (alpha, beta, gamma))]
        gradients[name + "_cart"] = -u.dot(model.track_direction(geometry, CART_OF_LINK[name]))
    return gradients


def jacobians_kernel(geometry: Geometry) -> Kernel:
    """dq/dpose by implicit differentiation of the constraints that define each actuator.

    q1, q2, q3 are fixed by links A, B, D; q4 by C (with q2); q5 by F (with q3). Implicit
    differentiation gives the seed's 5x6 matrix (eq. 2.55) without square roots. The true 5x5
    map adds d(beta)/d(pose) from links D and E (docs/model.md#erratum-8). The derivatives are
    _half_gradients' (the factor 2 of each cancels in the ratios).
    """
    g = _half_gradients(geometry)
    # (1/2) dPhi/d(the actuator it fixes): the carts' -u.d, the telescopic links' -(q + o). Each
    # derivative below is written with -1/pivot (the carts' 1/u.d, 1/(q4 + o4), 1/(q5 + o5)): no
    # negation left.
    half_pivots = {"A": g["A_cart"], "B": g["B_cart"], "C": -model.link_length(geometry, "C"), "D": g["D_cart"],
                   "F": -model.link_length(geometry, "F")}
    minus_inv = {name: safe_inverse(-p) for name, p in half_pivots.items()}
    # X moves the platform and every cart alike, so dq/dX = (1, 1, 1, 0, 0) and d(beta)/dX = 0
    # exactly where the pivots are regular (as the caller checks); implicit differentiation
    # would give them as u_x / u_x and its rounding, at the cost of 26 operations. Only when every
    # track is exactly along X: a tilted track makes them implicit like the other columns
    x_col = POSE6.index(X) if geometry.tracks_along_x else None
    j6 = []
    for col in range(len(POSE6)):
        if col == x_col:
            j6.append([sp.Integer(1)] * 3 + [sp.Integer(0)] * 2)
            continue
        dq1 = g["A"][col] * minus_inv["A"]
        dq2 = g["B"][col] * minus_inv["B"]
        dq3 = g["D"][col] * minus_inv["D"]
        dq4 = (g["C"][col] + g["C_cart"] * dq2) * minus_inv["C"]
        dq5 = (g["F"][col] + g["F_cart"] * dq3) * minus_inv["F"]
        j6.append([dq1, dq2, dq3, dq4, dq5])
    j5x6 = [[j6[col][row] for col in range(6)] for row in range(5)]

    # d(beta)/d(pose) from Phi_D = Phi_E = 0 in the unknowns (beta, q3), Cramer's rule.
    beta_col = POSE6.index(beta)
    half_det = g["D"][beta_col] * g["E_cart"] - g["D_cart"] * g["E"][beta_col]
    j5x5 = [[None] * 5 for _ in range(5)]
    for col, var in enumerate((X, Y, Z, alpha, gamma)):
        pose6_col = POSE6.index(var)
        dbeta = (0 if var == X and geometry.tracks_along_x else
                 (g["D_cart"] * g["E"][pose6_col] - g["D"][pose6_col] * g["E_cart"]) * safe_inverse(half_det))
        for row in range(5):
            j5x5[row][col] = j5x6[row][pose6_col] + j5x6[row][beta_col] * dbeta
    return Kernel(
        name="jacobians",
        doc="J5x6 = dq/d(X,Y,Z,alpha,beta,gamma) (eq. 2.55) and J5x5 = dq/d(X,Y,Z,alpha,gamma), row-major; "
            "the pivot of each actuator's constraint (pivot_a = dPhiA/dq1, pivot_b = dPhiB/dq2, pivot_c = dPhiC/dq4, "
            "pivot_d = dPhiD/dq3, pivot_f = dPhiF/dq5) and the arm-3 (beta, q3) determinant.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3, q4, q5))),
        outputs=(vector("j5x6", (e for row in j5x6 for e in row)),
                 vector("j5x5", (e for row in j5x5 for e in row)),
                 *(scalar(f"pivot_{n.lower()}", 2 * half_pivots[n]) for n in "ABCDF"),
                 scalar("arm3_determinant", 4 * half_det)),
    )


def link_velocities_kernel(geometry: Geometry) -> Kernel:
    """The inverse velocity kinematics of every link, at an IK solution (pose, beta, q) and the pose rates.

    beta_dot = d(beta)/d(pose5) . rate, with d(beta)/d(pose5) from links D and E as in
    jacobians_kernel (Cramer's rule on Phi_D = Phi_E = 0 in (beta, q3)); the pose6 rate is then
    (VX, VY, VZ, alpha_dot, beta_dot, gamma_dot), and q_dot = J5x6 . pose6_dot (= J5x5 . rate).
    Platform joint velocity: dKp/dpose6 . pose6_dot; base joint velocity: q_cart_dot d_cart (the
    track's direction; (q_cart_dot, 0, 0) for the ideal machine).
    Each link vector u = Kp - Kb has u_dot = dKp/dt - dKb/dt; its length rate is u . u_dot / |u|
    (0 for A, B, D, E by construction, q4_dot, q5_dot for C, F) and its angular velocity
    omega = (u x u_dot) / |u|^2: the component perpendicular to the link, as a link between two
    ball joints has no defined spin about its own axis (taken as zero; omega . u = 0).
    Also the pivots and the arm-3 determinant of jacobians_kernel and |u|^2 of each link (for
    the caller's singularity checks).
    """
    phi = {name: model.constraint(geometry, name) for name in "ABCDEF"}
    pivots = {"A": _d(phi["A"], q1), "B": _d(phi["B"], q2), "C": _d(phi["C"], q4),
              "D": _d(phi["D"], q3), "F": _d(phi["F"], q5)}
    inv = {name: safe_inverse(model.to_trig_symbols(p)) for name, p in pivots.items()}
    dd_b, de_b = _d(phi["D"], beta), _d(phi["E"], beta)
    dd_q, de_q = _d(phi["D"], q3), _d(phi["E"], q3)
    det = model.to_trig_symbols(dd_b * de_q - dd_q * de_b)
    # d(beta)/dt from the D and E constraints (jacobians_kernel's dbeta, contracted with the rate)
    dbeta_rate = sum(-(_d(phi["D"], var) * de_q - dd_q * _d(phi["E"], var)) * rate
                     for var, rate in zip(POSE5, RATES5))
    beta_dot = model.to_trig_symbols(dbeta_rate) * safe_inverse(det)
    pose6_dot = dict(zip(POSE6, (VX, VY, VZ, WA, beta_dot, WG)))

    def rate_of(expr):
        """d(expr)/dt along pose6_dot at fixed q (trig symbols)."""
        return sum(model.to_trig_symbols(_d(expr, var)) * pose6_dot[var] for var in POSE6)

    # q_dot: each actuator from the constraint that fixes it (jacobians_kernel's order)
    q1_dot = -rate_of(phi["A"]) * inv["A"]
    q2_dot = -rate_of(phi["B"]) * inv["B"]
    q3_dot = -rate_of(phi["D"]) * inv["D"]
    q4_dot = -(rate_of(phi["C"]) + model.to_trig_symbols(_d(phi["C"], q2)) * q2_dot) * inv["C"]
    q5_dot = -(rate_of(phi["F"]) + model.to_trig_symbols(_d(phi["F"], q3)) * q3_dot) * inv["F"]
    q_dot = (q1_dot, q2_dot, q3_dot, q4_dot, q5_dot)
    cart_dot = {1: q1_dot, 2: q2_dot, 3: q3_dot}

    platform, base, angular, length_rate, length_squared = [], [], [], [], []
    for name in LINK_NAMES:
        kp = model.platform_joint(geometry, name)
        kp_dot = [rate_of(c) for c in kp]
        kb_dot = list(cart_dot[CART_OF_LINK[name]] * model.track_direction(geometry, CART_OF_LINK[name]))
        u = [model.to_trig_symbols(c) for c in model.link_vector(geometry, name)]
        u_dot = [a - b for a, b in zip(kp_dot, kb_dot)]
        uu = sum(c * c for c in u)
        inverse_uu = safe_inverse(uu)
        cross = (u[1] * u_dot[2] - u[2] * u_dot[1], u[2] * u_dot[0] - u[0] * u_dot[2],
                 u[0] * u_dot[1] - u[1] * u_dot[0])
        platform += kp_dot
        base += kb_dot
        angular += [c * inverse_uu for c in cross]
        length_rate.append(sum(a * b for a, b in zip(u, u_dot)) * safe_inverse(safe_sqrt(uu)))
        length_squared.append(uu)
    return Kernel(
        name="link_velocities",
        doc="At an IK solution and the pose rates (VX, VY, VZ, alpha-dot, gamma-dot): beta_dot, q_dot (q1..q5), "
            "for links A..F the platform and base joint velocities, the angular velocity "
            "(u x u_dot) / |u|^2 of u = Kp - Kb (no spin about the link's own axis) and the length rate "
            "u . u_dot / |u|, each 6x3 row-major; the pivots and arm-3 determinant of jacobians, and |u|^2 "
            "of each link.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3, q4, q5)), ("rates", RATES5)),
        outputs=(scalar("beta_dot", beta_dot), vector("q_dot", q_dot),
                 vector("platform_joint_velocity", platform), vector("base_joint_velocity", base),
                 vector("link_angular_velocity", angular), vector("link_length_rate", length_rate),
                 *(scalar(f"pivot_{n.lower()}", model.to_trig_symbols(pivots[n])) for n in "ABCDF"),
                 scalar("arm3_determinant", det), vector("link_length_squared", length_squared)),
    )


def constraints_kernel(geometry: Geometry) -> Kernel:
    phi = model.constraints(geometry)
    dphi_dpose = [_d(phi[row], var) for row in range(6) for var in POSE6]
    return Kernel(
        name="constraints",
        doc="Phi (A..F) and dPhi/d(X,Y,Z,alpha,beta,gamma) (6x6, row-major) for forward kinematics.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3, q4, q5))),
        outputs=(vector("phi", _trig(phi)), vector("dphi_dpose", _trig(dphi_dpose))),
    )


def constraints_dq_kernel(geometry: Geometry) -> Kernel:
    phi = model.constraints(geometry)
    dphi_dq = [_d(phi[row], var) for row in range(6) for var in (q1, q2, q3, q4, q5)]
    return Kernel(
        name="constraints_dq",
        doc="dPhi/dq (6x5, row-major): with dPhi/dpose it maps actuator rates to platform rates.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3, q4, q5))),
        outputs=(vector("dphi_dq", _trig(dphi_dq)),),
    )


def joints_kernel(geometry: Geometry) -> Kernel:
    """Where every joint is at an IK solution, and the platform's rotation R = Rx Rz Ry: what the
    limit checks need besides the q themselves (the cones turn their platform axes by R, the
    collision model measures the segments between the joints; runtime/c/gantrytau.c gt_limits).
    """
    platform, base = [], []
    for name in LINK_NAMES:
        platform += [model.to_trig_symbols(c) for c in model.platform_joint(geometry, name)]
        base += list(model.base_joint(geometry, name))
    rotation = [model.to_trig_symbols(c) for c in model.rotation()]
    return Kernel(
        name="joints",
        doc="At an IK solution: the platform and base joints of A..F (6x3 row-major, world frame) and the "
            "platform's rotation R = Rx(alpha) Rz(gamma) Ry(beta) (3x3 row-major).",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3, q4, q5))),
        outputs=(vector("platform_joints", platform), vector("base_joints", base), vector("rotation", rotation)),
    )


def all_kernels(geometry: Geometry) -> list[Kernel]:
    return [w_poly_kernel(geometry), arm3_coefficients_kernel(geometry), arm3_kernel(geometry),
            actuators_kernel(geometry), jacobians_kernel(geometry), constraints_kernel(geometry),
            constraints_dq_kernel(geometry), link_velocities_kernel(geometry), joints_kernel(geometry)]


def geometry_constants(geometry: Geometry) -> list[GeometryConstant]:
    """What the solvers take from the geometry directly (the rest is in the kernels)."""
    return [
        GeometryConstant("link_length_d", (float(geometry.link("D").length),), "m, link D (scales the polish tolerance)"),
        GeometryConstant("link_length_e", (float(geometry.link("E").length),), "m, link E"),
        GeometryConstant("home_pose5", tuple(float(v) for v in geometry.home_pose),
                         "X, Y, Z, alpha, gamma: forward kinematics starts here by default"),
        *limit_constants(geometry),
    ]


def _unit(vector) -> tuple[float, float, float]:
    norm = math.sqrt(sum(float(v) ** 2 for v in vector))
    return tuple(float(v) / norm for v in vector)


def limit_constants(geometry: Geometry) -> list[GeometryConstant]:
    """The limits the IK checks (gantrytau.geometry_limits). A geometry without limits gets ones
    that never bind: ranges of the whole input range, cones of pi, radii of 0 (has_limits 0)."""
    from gantrytau.core.abi import MAX_LENGTH

    limits = geometry.limits
    if limits is None:
        lower, upper = (-float(MAX_LENGTH),) * 5, (float(MAX_LENGTH),) * 5
        angles, radii, hub, exempt = (math.pi,) * 12, (0.0,) * 6, 0.0, ()
    else:
        lower = tuple(float(lo) for lo, _ in limits.actuators)
        upper = tuple(float(hi) for _, hi in limits.actuators)
        angles = tuple(float(c.max_angle) for c in limits.cones)
        radii, hub = tuple(float(r) for r in limits.link_radius), float(limits.platform_radius)
        exempt = limits.collision_exempt
    # a cone binds where the deflection's cosine is below this; -2 never (rounding can give -1 - eps)
    cosines = tuple(-2.0 if a >= math.pi else math.cos(a) for a in angles)
    axes = ((1.0, 0.0, 0.0),) * 12 if limits is None else tuple(_unit(c.axis) for c in limits.cones)
    return [
        GeometryConstant("has_limits", (0.0 if limits is None else 1.0,),
                         "1 when the geometry has a [limits] table and the IK enforces it; -DGT_HAS_LIMITS=0 "
                         "builds the mechanism's kinematics alone (the margins are still measured)", overridable=True),
        GeometryConstant("actuator_lower", lower, "m: lowest q1..q5 (cart strokes, telescopic ranges)"),
        GeometryConstant("actuator_upper", upper, "m: highest q1..q5"),
        GeometryConstant("cone_max_angle", angles, "rad: largest deflection at the joints A..F base, A..F platform"),
        GeometryConstant("cone_min_cosine", cosines, "cos(cone_max_angle); -2 for a cone of pi (never binds)"),
        GeometryConstant("cone_axes", tuple(v for axis in axes for v in axis),
                         "unit axes of the cones (12x3): base joints in the world frame, platform joints in the "
                         "platform frame, each from the joint along its link"),
        GeometryConstant("link_radius", radii, "m: links A..F as capsules"),
        GeometryConstant("platform_radius", (hub,), "m: the platform's hub, a sphere about the TCP"),
        GeometryConstant("pair_checked", tuple(0.0 if p in exempt else 1.0 for p in LINK_PAIRS),
                         "1 for each link pair A-B .. E-F the collision verdict checks (0: exempt)"),
    ]
