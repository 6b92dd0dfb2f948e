"""Model-level checks of a geometry: what the kinematic model needs of the values together.

`gantrytau.model.geometry` checks each value on its own when it loads (a finite number in a sane
range). A geometry can pass that and still describe no working machine: joints on top of each
other, links too short to reach the platform, a triangle D, E that cannot fix beta, a home pose
that is unreachable or singular. `check_geometry_model` finds these before anything is derived
or written (`codegen.render.regenerate` runs it first), each failure a `ModelCheckError` (a
`GeometryError`, hence a `UserError`) that names the check and its numbers.

The checks, in order, with their bounds (metres, radians):

1. distinct platform joints: the six platform offsets pairwise at least MIN_JOINT_SEPARATION
   (10 mm) apart;
2. distinct base joints: the base offsets of the links of one cart (B, C on cart 2; D, E, F on
   cart 3) pairwise at least MIN_JOINT_SEPARATION apart;
3. arm-3 triangle: the x offsets of the D and E platform joints differ by at least
   MIN_ARM3_X_SEPARATION (10 mm). The q3 elimination (seed eq. 2.41) divides by 2 (x_D - x_E),
   and with equal x offsets (and the default's equal z) beta turns D and E alike: the pair then
   gives one equation where beta needs two;
4. link reach: each fixed link (A, B, D, E) is at least as long as the least distance its
   platform joint can have from its track at the home position, whatever the rotation:
   L_k >= dist(TCP, track line) - |p_k|, the track line b_k + t d_k along which the cart moves
   the base joint (for a track along X: L_k >= |(Y, Z) - (b_ky, b_kz)| - |p_k|);
5. home pose reachable: the principal mode-000 solution exists at the home pose (a real root of
   the W polynomial, seed eq. 2.42, with |beta| < pi/2 on the right-hand side of arm 3, and
   links A and B reaching their tracks there);
6. home link lengths: the telescopic links there, q4 = |C| and q5 = |F|, within the sane link
   range of `gantrytau.model.geometry` (10 mm to 20 m);
7. home conditioning: the condition number of the 5x5 Jacobian at the home solution, its angle
   columns divided by the platform radius (so that all five columns are m/m), at most
   MAX_HOME_CONDITION (100). The platform radius is half the largest side of the box around
   the platform joints: 0.125 m for the default geometry, which has 9.99 at home and at most
   10.0 along the SHORT PATH;
8. home within the limits (when the geometry has a [limits] table): every actuator within its
   range, every joint within its cone, no two links (but an exempt pair) and no link and the
   platform's hub overlapping at the home solution, so the machine can start there.

The model is evaluated here for the candidate geometry, not taken from generated code (which is
not written yet): the W polynomial and the D, E equations in numpy (the joint coordinates are
linear in (cos beta, sin beta), so every coefficient is a short product), the actuators, the
six constraints and the 5x5 Jacobian by the CasADi derivation (`gantrytau/derive/casadi_model.py`). The
roots of the W polynomial are found and polished by the solvers' own root finder
(`kinematics/arm3.py`, `kinematics/roots.py`), so the check and the generated IK agree on which
roots there are. The check is a small part of a regeneration, most of it importing and building
CasADi (`bench/geometry_check_time.py` measures it).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import NamedTuple

import numpy as np
from numpy.polynomial import polynomial as npoly

from gantrytau.kinematics.arm3 import Arm3, arm3_roots, arm3_side, deflate_w_poly
from gantrytau.model.geometry import (CART_OF_LINK, LINK_LENGTH_MAX, LINK_LENGTH_MIN, LINK_NAMES, TELESCOPIC_LINKS, Geometry,
                       GeometryError, track_frame)
from gantrytau.model.rotation import rotation_matrix

MIN_JOINT_SEPARATION = Fraction(1, 100)   # m, between platform joints, and between base joints of one cart
MIN_ARM3_X_SEPARATION = Fraction(1, 100)  # m, |x_D - x_E| of the platform offsets (eq. 2.41 divides by it)
MAX_HOME_CONDITION = 100.0                # 5x5 Jacobian at home, angle columns / platform radius

CHECK_PLATFORM_JOINTS = "distinct platform joints"
CHECK_BASE_JOINTS = "distinct base joints"
CHECK_ARM3 = "arm-3 triangle"
CHECK_REACH = "link reach"
CHECK_HOME = "home pose reachable"
CHECK_HOME_LENGTHS = "home link lengths"
CHECK_CONDITION = "home conditioning"
CHECK_HOME_LIMITS = "home within the limits"
CHECKS = (CHECK_PLATFORM_JOINTS, CHECK_BASE_JOINTS, CHECK_ARM3, CHECK_REACH, CHECK_HOME, CHECK_HOME_LENGTHS,
          CHECK_CONDITION, CHECK_HOME_LIMITS)

_RESIDUAL_TOLERANCE = 1e-9    # m of link length: the home solution must satisfy every link to this


class ModelCheckError(GeometryError):
    """A geometry the model cannot use; `check` is the name of the check that failed."""

    def __init__(self, message: str, check: str):
        super().__init__(message)
        self.check = check


@dataclass(frozen=True)
class HomeSolution:
    """The principal mode-000 solution at the home pose, as the check found it."""
    beta: float
    q: tuple[float, ...]
    condition: float            # of the scaled 5x5 Jacobian
    platform_radius: float      # m, the angle columns' scale


def _fail(geometry: Geometry, check: str, detail: str):
    raise ModelCheckError(f"{geometry.source_file}: {check} check failed: {detail}", check)


def _mm(value) -> str:
    return f"{float(value) * 1000.0:.6g} mm"


def _m(value) -> str:
    return f"{float(value):.6g} m"


def _distance(a, b) -> float:
    """Euclidean distance of exact vectors (compared exactly by their squares where it matters)."""
    return math.sqrt(float(sum((x - y) ** 2 for x, y in zip(a, b))))


def _apart(a, b, minimum: Fraction) -> bool:
    return sum((x - y) ** 2 for x, y in zip(a, b)) >= minimum ** 2


def _check_distinct_joints(geometry: Geometry) -> None:
    for first, second in itertools.combinations(LINK_NAMES, 2):
        a, b = geometry.link(first).platform_offset, geometry.link(second).platform_offset
        if not _apart(a, b, MIN_JOINT_SEPARATION):
            _fail(geometry, CHECK_PLATFORM_JOINTS,
                  f"the platform joints of links {first} and {second} (links.{first}.platform_offset, "
                  f"links.{second}.platform_offset) are {_mm(_distance(a, b))} apart, at least "
                  f"{_mm(MIN_JOINT_SEPARATION)} needed")
    for first, second in itertools.combinations(LINK_NAMES, 2):
        if CART_OF_LINK[first] != CART_OF_LINK[second]:
            continue
        a, b = geometry.link(first).base_offset, geometry.link(second).base_offset
        if not _apart(a, b, MIN_JOINT_SEPARATION):
            _fail(geometry, CHECK_BASE_JOINTS,
                  f"the base joints of links {first} and {second} on cart {CART_OF_LINK[first]} "
                  f"(links.{first}.base_offset, links.{second}.base_offset) are {_mm(_distance(a, b))} apart, "
                  f"at least {_mm(MIN_JOINT_SEPARATION)} needed")


def _check_arm3_triangle(geometry: Geometry) -> None:
    x_d, x_e = geometry.link("D").platform_offset[0], geometry.link("E").platform_offset[0]
    if abs(x_d - x_e) < MIN_ARM3_X_SEPARATION:
        _fail(geometry, CHECK_ARM3,
              f"the x offsets of the D and E platform joints (links.D.platform_offset[0] = {_m(x_d)}, "
              f"links.E.platform_offset[0] = {_m(x_e)}) differ by {_mm(abs(x_d - x_e))}, at least "
              f"{_mm(MIN_ARM3_X_SEPARATION)} needed: the q3 elimination (seed eq. 2.41) divides by "
              "2 (x_D - x_E), and D and E must fix beta")


def _vector(values) -> np.ndarray:
    return np.array([float(v) for v in values])


def _frame(geometry: Geometry, cart: int) -> np.ndarray:
    """The cart's track frame (d, e2, e3) as columns, floats of the exact rational frame (exactly
    the identity for the ideal track): frame.T @ v is v along the track and across it."""
    return np.array([[float(c) for c in column] for column in track_frame(geometry.direction(cart))]).T


def _base_joint(geometry: Geometry, name: str, q) -> np.ndarray:
    """Kb = b + (q_cart + o_cart) d_cart (b + [q_cart, 0, 0] for the ideal machine, exactly)."""
    cart = CART_OF_LINK[name]
    if geometry.ideal_tracks:
        return _vector(geometry.link(name).base_offset) + np.array([q[cart - 1], 0.0, 0.0])
    return (_vector(geometry.link(name).base_offset)
            + (q[cart - 1] + float(geometry.encoder_offset(cart))) * _vector(geometry.direction(cart)))


def _across_track(geometry: Geometry, name: str, point) -> float:
    """The distance of a point from the line of the link's track through its base offset."""
    across = _frame(geometry, geometry.link(name).cart).T @ (np.asarray(point) - _vector(geometry.link(name).base_offset))
    return math.hypot(across[1], across[2])


def _check_reach(geometry: Geometry) -> None:
    home = [float(v) for v in geometry.home_pose]
    for name in LINK_NAMES:
        link = geometry.link(name)
        if link.telescopic:
            continue
        track = _across_track(geometry, name, home[:3])
        needed = track - float(np.linalg.norm(_vector(link.platform_offset)))
        if float(link.length) < needed:
            _fail(geometry, CHECK_REACH,
                  f"link {name} (links.{name}.length = {_m(link.length)}) cannot reach from its track "
                  f"(y, z) = ({_m(link.base_offset[1])}, {_m(link.base_offset[2])}) to its platform joint at the "
                  f"home pose: the TCP is {_m(track)} from the track and the joint within "
                  f"{_m(np.linalg.norm(_vector(link.platform_offset)))} of the TCP, so at least {_m(needed)} needed")


def _rotation(alpha: float, beta: float, gamma: float) -> np.ndarray:
    """R = Rx(alpha) Rz(gamma) Ry(beta) (model/rotation.py) as a numpy array."""
    return np.array(rotation_matrix(alpha, beta, gamma))


class _Arm3Equations(NamedTuple):
    """Links D and E at s' = q3 + o3 - TCP.d3 = 0 (q3 - X on the ideal machine) and one beta: the
    arm3_equations kernel's outputs."""
    phi_d: float
    phi_e: float
    dphi_d_dbeta: float
    dphi_e_dbeta: float
    x_d: float
    x_e: float
    dx_d_dbeta: float
    dx_e_dbeta: float


class _Arm3:
    """Links D and E at the home position and orientation (alpha, gamma), as functions of beta:
    Kp - Kb without s' = q3 + o3 - TCP.d3 is f0 + f1 cos(beta) + f2 sin(beta) (each of f0, f1, f2
    a 3-vector), as the generated arm-3 kernels have them: in track 3's frame (the TCP's part
    along d3 left out), which for the ideal machine is the world frame, with s' = q3 - X;
    q3_at_s0 = TCP.d3 - o3 (None for the ideal machine, where it is X)."""

    def __init__(self, geometry: Geometry):
        x, y, z, alpha, gamma = (float(v) for v in geometry.home_pose)
        r_xz = _rotation(alpha, 0.0, gamma)
        self.pose_trig = [x, y, z, math.cos(alpha), math.sin(alpha), math.cos(gamma), math.sin(gamma)]
        frame = _frame(geometry, 3)
        tcp = np.array([x, y, z])
        if geometry.ideal_tracks:
            across, self.q3_at_s0 = np.array([0.0, y, z]), None
        else:
            xi = float(tcp @ frame[:, 0])
            across, self.q3_at_s0 = tcp - xi * frame[:, 0], xi - float(geometry.encoder_offset(3))
        self.terms = {}
        for name in "DE":
            link = geometry.link(name)
            px, py, pz = _vector(link.platform_offset)
            f0 = frame.T @ (r_xz @ np.array([0.0, py, 0.0]) + across - _vector(link.base_offset))
            self.terms[name] = (f0, frame.T @ (r_xz @ np.array([px, 0.0, pz])), frame.T @ (r_xz @ np.array([pz, 0.0, -px])),
                                float(link.length))

    def w_polynomial(self) -> np.ndarray:
        """P(W) = (d^2 + v - u)^2 + 4 u d^2 (seed eq. 2.42 times 4 (xE - xD)^2 (1 + W^2)^4), ascending."""
        quadratic = {}
        for name, (f0, f1, f2, _) in self.terms.items():
            # (1 + W^2) (f0 + f1 cos + f2 sin) with W = tan(beta/2): (f0 + f1) + 2 f2 W + (f0 - f1) W^2
            quadratic[name] = [np.array([f0[i] + f1[i], 2.0 * f2[i], f0[i] - f1[i]]) for i in range(3)]
        one_w2_squared = np.array([1.0, 0.0, 2.0, 0.0, 1.0])

        def squared_rest(name):
            _, y, z = quadratic[name]
            length = self.terms[name][3]
            return npoly.polysub(npoly.polyadd(npoly.polymul(y, y), npoly.polymul(z, z)),
                                 length * length * one_w2_squared)

        u, v = squared_rest("D"), squared_rest("E")
        d = npoly.polysub(quadratic["E"][0], quadratic["D"][0])
        d2 = npoly.polymul(d, d)
        inner = npoly.polysub(npoly.polyadd(d2, v), u)
        return npoly.polyadd(npoly.polymul(inner, inner), 4.0 * npoly.polymul(u, d2))

    def equations(self, beta) -> _Arm3Equations:
        """Links D and E at s = 0 and the beta of beta = (cos, sin), as the arm3_equations kernel."""
        cb, sb = beta
        out = []
        for name in "DE":
            f0, f1, f2, length = self.terms[name]
            vector = f0 + f1 * cb + f2 * sb
            d_vector = f2 * cb - f1 * sb
            out.append((float(vector @ vector - length * length), float(2.0 * vector @ d_vector),
                        float(vector[0]), float(d_vector[0])))
        (phi_d, dphi_d, x_d, dx_d), (phi_e, dphi_e, x_e, dx_e) = out
        return _Arm3Equations(phi_d, phi_e, dphi_d, dphi_e, x_d, x_e, dx_d, dx_e)

    def model(self) -> Arm3:
        return Arm3(_Arm3.equations, self, self.terms["D"][3], self.terms["E"][3], self.q3_at_s0)


def _beta_roots(arm3: _Arm3):
    """Every real beta root at the home pose, found and polished as the solvers find them
    (kinematics/arm3.py): [Root], sorted by beta; and P's coefficients."""
    coefficients = arm3.w_polynomial()
    if not np.all(np.isfinite(coefficients)):
        return [], coefficients
    deflated = deflate_w_poly([float(c) for c in coefficients])
    if deflated is None:
        return [], coefficients
    return arm3_roots(deflated, arm3.model(), arm3.pose_trig), coefficients


def platform_radius(geometry: Geometry) -> float:
    """Half the largest side of the box around the platform joints (0.125 m for the default)."""
    offsets = np.array([_vector(geometry.link(n).platform_offset) for n in LINK_NAMES])
    return float(np.max(offsets.max(axis=0) - offsets.min(axis=0))) / 2.0


def _solve_home(geometry: Geometry) -> HomeSolution:
    from gantrytau.derive.casadi_model import casadi_functions  # CasADi only when a geometry is checked

    home = [float(v) for v in geometry.home_pose]
    shown_home = "(" + ", ".join(f"{v:.6g}" for v in home) + ")"
    arm3 = _Arm3(geometry)
    roots, coefficients = _beta_roots(arm3)
    if not roots:
        _fail(geometry, CHECK_HOME,
              f"links D and E cannot reach the home pose {shown_home} at any beta: the W polynomial "
              f"(seed eq. 2.42) has no real root (largest coefficient {float(np.max(np.abs(coefficients))):.3g})")
    principal = [r for r in roots if arm3_side(r) == 0 and abs(r.beta) < 0.5 * math.pi]
    if not principal:
        found = ", ".join(f"beta = {r.beta:.6g} ({'left' if arm3_side(r) else 'right'}-hand)" for r in roots)
        _fail(geometry, CHECK_HOME,
              f"no principal mode-000 solution at the home pose {shown_home}: no right-hand arm-3 root with "
              f"|beta| < pi/2 among the real roots {found}")
    beta = min(principal, key=lambda r: abs(r.beta)).beta

    rotation = _rotation(home[3], beta, home[4])
    for name in ("A", "B"):
        link = geometry.link(name)
        joint = rotation @ _vector(link.platform_offset) + np.array(home[:3])
        distance = _across_track(geometry, name, joint)
        if distance > float(link.length):
            _fail(geometry, CHECK_HOME,
                  f"link {name} (links.{name}.length = {_m(link.length)}) cannot reach at the home pose "
                  f"{shown_home}, beta = {beta:.6g}: its platform joint is {_m(distance)} from its track")

    f = casadi_functions(geometry)
    p5, signs = np.array(home), np.array([-1.0, -1.0, -1.0])
    q = np.array(f["actuators"](p5, beta, signs), dtype=float).ravel()
    pose6 = np.array([*home[:4], beta, home[4]])
    phi = np.array(f["phi"](pose6, q), dtype=float).ravel()
    lengths = [float(geometry.link(n).length) if not geometry.link(n).telescopic
               else q[TELESCOPIC_LINKS[n] - 1] + float(geometry.encoder_offset(TELESCOPIC_LINKS[n])) for n in LINK_NAMES]
    bad = [n for n, value, length in zip(LINK_NAMES, phi, lengths)
           if not (math.isfinite(value) and abs(value) <= 2.0 * abs(length) * _RESIDUAL_TOLERANCE)]
    if bad or not np.all(np.isfinite(q)):
        _fail(geometry, CHECK_HOME,
              f"the home solution beta = {beta:.6g}, q = {np.round(q, 6).tolist()} does not satisfy link(s) "
              f"{', '.join(bad) or '?'} (residuals {np.round(phi, 12).tolist()})")

    for name, index in TELESCOPIC_LINKS.items():
        length = q[index - 1] + float(geometry.encoder_offset(index))  # the length, not the reading
        if not float(LINK_LENGTH_MIN) <= length <= float(LINK_LENGTH_MAX):
            _fail(geometry, CHECK_HOME_LENGTHS,
                  f"telescopic link {name} would be {_m(length)} long at the home pose (q{index}), outside "
                  f"[{_m(LINK_LENGTH_MIN)}, {_m(LINK_LENGTH_MAX)}]")

    radius = platform_radius(geometry)
    jacobian = np.array(f["jacobian_5x5"](p5, beta, signs), dtype=float)
    scaled = jacobian.copy()
    scaled[:, 3:] /= radius
    condition = float(np.linalg.cond(scaled)) if np.all(np.isfinite(scaled)) else math.inf
    if not condition <= MAX_HOME_CONDITION:
        _fail(geometry, CHECK_CONDITION,
              f"the 5x5 Jacobian at the home pose {shown_home} (beta = {beta:.6g}) has condition number "
              f"{condition:.4g} with its angle columns divided by the platform radius {_m(radius)}; at most "
              f"{MAX_HOME_CONDITION:g} allowed (the default geometry has 10)")
    if geometry.limits is not None:
        _check_home_limits(geometry, home, beta, q, shown_home)
    return HomeSolution(beta=beta, q=tuple(float(v) for v in q), condition=condition, platform_radius=radius)


def _check_home_limits(geometry: Geometry, home, beta: float, q, shown_home: str) -> None:
    from gantrytau.kinematics.limit_margins import point_segment_distance_squared, segment_distance_squared

    limits = geometry.limits
    where = f"at the home pose {shown_home} (beta = {beta:.6g})"
    for i, (lo, hi) in enumerate(limits.actuators):
        if not float(lo) <= q[i] <= float(hi):
            _fail(geometry, CHECK_HOME_LIMITS, f"q{i + 1} = {_m(q[i])} {where} is outside limits.actuators.q{i + 1} "
                                               f"[{_m(lo)}, {_m(hi)}]")
    rotation = _rotation(home[3], beta, home[4])
    tcp = np.array(home[:3])
    platform = {n: rotation @ _vector(geometry.link(n).platform_offset) + tcp for n in LINK_NAMES}
    base = {n: _base_joint(geometry, n, q) for n in LINK_NAMES}
    for cone in limits.cones:
        name, end = cone.joint.split("_")
        u = platform[name] - base[name]
        axis = _vector(cone.axis)
        if end == "platform":
            u, axis = -u, rotation @ axis
        angle = math.acos(max(-1.0, min(1.0, float(u @ axis / np.linalg.norm(u) / np.linalg.norm(axis)))))
        if angle > float(cone.max_angle):
            _fail(geometry, CHECK_HOME_LIMITS, f"link {name} deflects {math.degrees(angle):.2f} deg from the cone axis "
                                               f"of joint {cone.joint} {where}: more than its max_angle "
                                               f"{math.degrees(float(cone.max_angle)):.2f} deg")
    radius = dict(zip(LINK_NAMES, (float(r) for r in limits.link_radius)))
    for a, b in itertools.combinations(LINK_NAMES, 2):
        gap = math.sqrt(segment_distance_squared(base[a], platform[a], base[b], platform[b])) - radius[a] - radius[b]
        if gap < 0.0 and f"{a}-{b}" not in limits.collision_exempt:
            _fail(geometry, CHECK_HOME_LIMITS, f"links {a} and {b} overlap by {_mm(-gap)} {where} (link radii "
                                               f"{_mm(radius[a])}, {_mm(radius[b])}); exempt the pair in "
                                               f"limits.collision_exempt if the real machine keeps them apart")
    for name in LINK_NAMES:
        gap = (math.sqrt(point_segment_distance_squared(tcp, base[name], platform[name])) - radius[name]
               - float(limits.platform_radius))
        if gap < 0.0:
            _fail(geometry, CHECK_HOME_LIMITS, f"link {name} overlaps the platform's hub by {_mm(-gap)} {where} "
                                               f"(limits.platform_radius = {_mm(limits.platform_radius)})")


def check_geometry_model(geometry: Geometry) -> HomeSolution:
    """Run every model-level check (module docstring), in order; the first that fails raises
    ModelCheckError naming it. Returns the home solution the checks found."""
    _check_distinct_joints(geometry)
    _check_arm3_triangle(geometry)
    _check_reach(geometry)
    return _solve_home(geometry)
