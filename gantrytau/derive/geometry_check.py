"""Model-level checks of a geometry: what the kinematic model needs of the values together.

`gantrytau.geometry` checks each value on its own when it loads (a finite number in a sane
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
   L_k >= |(Y, Z) - (b_ky, b_kz)| - |p_k| (a cart moves its base joint along X only);
5. home pose reachable: the principal mode-000 solution exists at the home pose (a real root of
   the W polynomial, seed eq. 2.42, with |beta| < pi/2 on the right-hand side of arm 3, and
   links A and B reaching their tracks there);
6. home link lengths: the telescopic links there, q4 = |C| and q5 = |F|, within the sane link
   range of `gantrytau.geometry` (10 mm to 20 m);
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
six constraints and the 5x5 Jacobian by the CasADi derivation (`derive/casadi_model.py`). The
whole check takes about 0.2 s (most of it importing and building CasADi), beside ~1.5 s of
rendering.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
from numpy.polynomial import polynomial as npoly

from gantrytau.model.geometry import (CART_OF_LINK, LINK_LENGTH_MAX, LINK_LENGTH_MIN, LINK_NAMES, TELESCOPIC_LINKS, Geometry,
                       GeometryError)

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

# Numerical settings of the home solve (not bounds on the geometry).
_IMAGINARY_TOLERANCE = 1e-6   # a root of the W polynomial with |Im W| <= this (1 + |W|) is a real candidate
_POLISH_ITERATIONS = 30       # Newton on the D, E equations in (beta, q3)
_POLISH_STEP = 1e-13          # rad or m: a Newton step this small has converged
_RESIDUAL_TOLERANCE = 1e-9    # m of link length: a solution must satisfy every link to this
_ROOT_MERGE = 1e-9            # rad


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


def _check_reach(geometry: Geometry) -> None:
    home = [float(v) for v in geometry.home_pose]
    for name in LINK_NAMES:
        link = geometry.link(name)
        if link.telescopic:
            continue
        track = math.hypot(home[1] - float(link.base_offset[1]), home[2] - float(link.base_offset[2]))
        needed = track - float(np.linalg.norm(_vector(link.platform_offset)))
        if float(link.length) < needed:
            _fail(geometry, CHECK_REACH,
                  f"link {name} (links.{name}.length = {_m(link.length)}) cannot reach from its track "
                  f"(y, z) = ({_m(link.base_offset[1])}, {_m(link.base_offset[2])}) to its platform joint at the "
                  f"home pose: the TCP is {_m(track)} from the track and the joint within "
                  f"{_m(np.linalg.norm(_vector(link.platform_offset)))} of the TCP, so at least {_m(needed)} needed")


def _rotation(alpha: float, beta: float, gamma: float) -> np.ndarray:
    """R = Rx(alpha) Rz(gamma) Ry(beta) (NOTES.md)."""
    ca, sa, cb, sb, cg, sg = (math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta),
                              math.cos(gamma), math.sin(gamma))
    rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
    rz = np.array([[cg, -sg, 0.0], [sg, cg, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])
    return rx @ rz @ ry


class _Arm3:
    """Links D and E at the home position and orientation (alpha, gamma), as functions of beta:
    Kp - Kb without q3 = f0 + f1 cos(beta) + f2 sin(beta) (each of f0, f1, f2 a 3-vector)."""

    def __init__(self, geometry: Geometry):
        x, y, z, alpha, gamma = (float(v) for v in geometry.home_pose)
        r_xz = _rotation(alpha, 0.0, gamma)
        self.terms = {}
        for name in "DE":
            link = geometry.link(name)
            px, py, pz = _vector(link.platform_offset)
            f0 = r_xz @ np.array([0.0, py, 0.0]) + np.array([x, y, z]) - _vector(link.base_offset)
            self.terms[name] = (f0, r_xz @ np.array([px, 0.0, pz]), r_xz @ np.array([pz, 0.0, -px]),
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

    def residuals(self, beta: float, q3: float):
        """Phi_D, Phi_E at (beta, q3), their derivatives in beta and q3, and x_D (without q3)."""
        cb, sb = math.cos(beta), math.sin(beta)
        out = []
        for name in "DE":
            f0, f1, f2, length = self.terms[name]
            vector = f0 + f1 * cb + f2 * sb
            d_vector = -f1 * sb + f2 * cb
            leg = vector - np.array([q3, 0.0, 0.0])
            out.append((float(leg @ leg - length * length), float(2.0 * leg @ d_vector), float(-2.0 * leg[0]),
                        float(vector[0])))
        return out

    def polish(self, beta: float):
        """Newton on Phi_D = Phi_E = 0 in (beta, q3) from a root estimate: (beta, q3, x_D) or None."""
        (phi_d, _, _, x_d), (phi_e, _, _, x_e) = self.residuals(beta, 0.0)
        if abs(x_d - x_e) > 1e-12:
            q3 = (phi_d - phi_e) / (2.0 * (x_d - x_e))   # eq. 2.41
        elif x_d * x_d - phi_d >= 0.0:
            q3 = x_d - math.sqrt(x_d * x_d - phi_d)      # eq. 2.49, right-hand
        else:
            return None
        for _ in range(_POLISH_ITERATIONS):
            (phi_d, dd_b, dd_q, x_d), (phi_e, de_b, de_q, _) = self.residuals(beta, q3)
            det = dd_b * de_q - dd_q * de_b
            if not (math.isfinite(det) and det != 0.0):
                return None
            step_beta = (-phi_d * de_q + phi_e * dd_q) / det
            step_q3 = (-dd_b * phi_e + de_b * phi_d) / det
            if not (math.isfinite(step_beta) and math.isfinite(step_q3)):
                return None
            step_beta = max(-0.5, min(0.5, step_beta))
            beta, q3 = beta + step_beta, q3 + step_q3
            if abs(step_beta) <= _POLISH_STEP and abs(step_q3) <= _POLISH_STEP * (1.0 + abs(q3)):
                break
        (phi_d, _, _, x_d), (phi_e, _, _, _) = self.residuals(beta, q3)
        lengths = self.terms["D"][3], self.terms["E"][3]
        if abs(phi_d) > 2.0 * lengths[0] * _RESIDUAL_TOLERANCE or abs(phi_e) > 2.0 * lengths[1] * _RESIDUAL_TOLERANCE:
            return None
        return math.remainder(beta, 2.0 * math.pi), q3, x_d


def _beta_roots(arm3: _Arm3):
    """Every real beta root at the home pose, polished: [(beta, q3, x_D)], sorted by beta."""
    coefficients = arm3.w_polynomial()
    scale = float(np.max(np.abs(coefficients)))
    if not (math.isfinite(scale) and scale > 0.0):
        return [], coefficients
    roots = []
    for w in np.roots((coefficients / scale)[::-1]):
        if abs(w.imag) > _IMAGINARY_TOLERANCE * (1.0 + abs(w)):
            continue
        root = arm3.polish(2.0 * math.atan(w.real))
        if root is not None and not any(abs(math.remainder(root[0] - r[0], 2.0 * math.pi)) < _ROOT_MERGE
                                        for r in roots):
            roots.append(root)
    return sorted(roots), coefficients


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
    principal = [r for r in roots if r[1] <= r[2] and abs(r[0]) < 0.5 * math.pi]
    if not principal:
        found = ", ".join(f"beta = {b:.6g} ({'right' if q3 <= x_d else 'left'}-hand)" for b, q3, x_d in roots)
        _fail(geometry, CHECK_HOME,
              f"no principal mode-000 solution at the home pose {shown_home}: no right-hand arm-3 root with "
              f"|beta| < pi/2 among the real roots {found}")
    beta = min(principal, key=lambda r: abs(r[0]))[0]

    rotation = _rotation(home[3], beta, home[4])
    for name in ("A", "B"):
        link = geometry.link(name)
        joint = rotation @ _vector(link.platform_offset) + np.array(home[:3])
        distance = math.hypot(joint[1] - float(link.base_offset[1]), joint[2] - float(link.base_offset[2]))
        if distance > float(link.length):
            _fail(geometry, CHECK_HOME,
                  f"link {name} (links.{name}.length = {_m(link.length)}) cannot reach at the home pose "
                  f"{shown_home}, beta = {beta:.6g}: its platform joint is {_m(distance)} from its track")

    f = casadi_functions(geometry)
    p5, signs = np.array(home), np.array([-1.0, -1.0, -1.0])
    q = np.array(f["actuators"](p5, beta, signs), dtype=float).ravel()
    pose6 = np.array([*home[:4], beta, home[4]])
    phi = np.array(f["phi"](pose6, q), dtype=float).ravel()
    lengths = [float(geometry.link(n).length) if not geometry.link(n).telescopic else q[TELESCOPIC_LINKS[n] - 1]
               for n in LINK_NAMES]
    bad = [n for n, value, length in zip(LINK_NAMES, phi, lengths)
           if not (math.isfinite(value) and abs(value) <= 2.0 * abs(length) * _RESIDUAL_TOLERANCE)]
    if bad or not np.all(np.isfinite(q)):
        _fail(geometry, CHECK_HOME,
              f"the home solution beta = {beta:.6g}, q = {np.round(q, 6).tolist()} does not satisfy link(s) "
              f"{', '.join(bad) or '?'} (residuals {np.round(phi, 12).tolist()})")

    for name, index in TELESCOPIC_LINKS.items():
        length = q[index - 1]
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
    base = {n: _vector(geometry.link(n).base_offset) + np.array([q[CART_OF_LINK[n] - 1], 0.0, 0.0])
            for n in LINK_NAMES}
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
