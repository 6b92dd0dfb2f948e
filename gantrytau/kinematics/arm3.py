"""Arm 3's roots: beta and q3 where links D and E both reach cart 3, as C's gt_arm3_roots
(runtime/c/gantrytau.c: gt_deflated_w_poly, gt_polish_w_root, gt_q3_estimate, gt_polish_arm3),
operation for operation: the Python twin's, and the model check's for a geometry not generated
yet.

The real roots of the W polynomial (seed eq. 2.42, W = tan(beta/2)) with |W| <= 1 are those of
P itself on [-1, 1] (after dividing out 1 + W^2), the others those of its reverse in 1/W, so
beta near pi is an ordinary root near 0 (docs/model.md#erratum-10); each is polished by Newton on the
two length equations in (beta, q3). An Arm3 names where links D and E come from: a generated
kernels module's arm3_equations over its arm3_coefficients of the pose, or any function of the
same outputs (Phi_D, Phi_E, x_D, x_E and their d/dbeta at s' = 0, from beta's cosine and sine).

Here and below s is s' = q3 + o3 - TCP.d3: cart 3's position along its track d3 relative to the
TCP's (docs/model.md#q3-elimination); on the ideal machine (tracks along X, no encoder offsets)
it is q3 - X. With tilted tracks or encoder offsets (issue 27) the arm3_coefficients kernel also
gives the q3 at s' = 0, q3_at_s0 = TCP.d3 - o3 (Arm3.q3_at_s0); for the ideal machine that is X,
and the kernel has no such output (Arm3.q3_at_s0 is None: the shift is trig[POSE_X] as before).
"""
import math
from typing import Any, Callable, NamedTuple

from gantrytau.core.abi import MAX_BETA_ROOTS, MAX_LENGTH, SETTING
from gantrytau.kinematics.roots import unit_interval_roots
from gantrytau.kinematics.trig import POSE_CB, POSE_SB, POSE_X, rotate_beta, trig_with_beta, wrap_angle

POLISH_MAX_ITERATIONS = SETTING["POLISH_MAX_ITERATIONS"]
POLISH_FINAL_STEP = SETTING["POLISH_FINAL_STEP"]
POLISH_ROUNDING = SETTING["POLISH_ROUNDING"]
LENGTH_TOLERANCE = SETTING["LENGTH_TOLERANCE"]
INVERSE_FLOOR = SETTING["INVERSE_FLOOR"]
ROOT_MERGE = SETTING["ROOT_MERGE"]


class Arm3(NamedTuple):
    """Links D and E of one pose as functions of beta: equations(coefficients, (cb, sb)) gives
    them at s = 0 (as the arm3_equations kernel), with the lengths the roots must keep."""
    equations: Callable
    coefficients: Any
    length_d: float
    length_e: float
    q3_at_s0: float | None = None   # q3 at s = 0 when it is not X (tilted tracks, encoder offsets)


def arm3_at(arm3, trig):
    """Links D and E at the beta of trig (its cosine and sine)."""
    return arm3.equations(arm3.coefficients, trig[POSE_CB:POSE_SB + 1])


class Root:
    """A polished root: beta with its cosine and sine, q3, and x_D, the cart-3 reading at which
    link D is square to its track, (Dp - b_D).d3 - o3 (x of Dp - Db without q3 on the ideal
    machine)."""
    __slots__ = ("beta", "cb", "sb", "q3", "x_d")

    def __init__(self, beta, q3):
        self.beta, self.q3 = beta, q3
        self.cb = self.sb = self.x_d = 0.0


def arm3_side(root):
    """1 for the left-hand solution (q3 above x_D), 0 for the right-hand, as C's gt_arm3_side."""
    return 1 if root.q3 > root.x_d else 0


class Arm3Residual(NamedTuple):
    """Links D and E at some q3: Phi_D, Phi_E and their derivatives in beta and in q3."""
    phi_d: float
    phi_e: float
    dphi_d_dbeta: float
    dphi_e_dbeta: float
    dphi_d_dq3: float
    dphi_e_dq3: float


def arm3_residuals(k, s):
    """The residuals at s' = q3 + o3 - TCP.d3 from the arm-3 kernel's values at s' = 0 (k), in
    closed form (the arm-3 kernels see the TCP's part along d3 and q3 only as s': nothing of size
    X^2 cancels)."""
    return Arm3Residual(k.phi_d + s * (s - 2.0 * k.x_d), k.phi_e + s * (s - 2.0 * k.x_e),
                        k.dphi_d_dbeta - 2.0 * s * k.dx_d_dbeta, k.dphi_e_dbeta - 2.0 * s * k.dx_e_dbeta,
                        2.0 * (s - k.x_d), 2.0 * (s - k.x_e))


def q3_estimate(k, side):
    """q3 for a beta estimate, as s' = q3 + o3 - TCP.d3 (eq. 2.41, or eq. 2.49 on the given side):
    value or None."""
    if side == 0 and abs(2.0 * (k.x_d - k.x_e)) > 1e-9:
        return (k.phi_d - k.phi_e) / (2.0 * (k.x_d - k.x_e))
    radicand = k.x_d * k.x_d - k.phi_d
    if radicand < 0.0:
        return None
    candidates = [k.x_d - math.sqrt(radicand), k.x_d + math.sqrt(radicand)]
    if side != 0:
        return candidates[1 if side > 0 else 0]
    residual = [abs(arm3_residuals(k, c).phi_e) for c in candidates]
    return candidates[0] if residual[0] <= residual[1] else candidates[1]


def polish_arm3(arm3, trig, k, root):
    """Newton on D and E in (beta, q3) from root (the cosine and sine of root.beta in trig, k
    links D and E there; root.q3 given as s' and left as the reading q3), stopping at the fewest
    steps the precision allows, as C's gt_polish_arm3: whether the result keeps both lengths."""
    converged, previous_step, shrink = False, 0.0, 1.0
    for it in range(POLISH_MAX_ITERATIONS):
        r = arm3_residuals(k, root.q3)
        det = r.dphi_d_dbeta * r.dphi_e_dq3 - r.dphi_d_dq3 * r.dphi_e_dbeta
        if abs(det) <= INVERSE_FLOOR:
            break
        inverse = 1.0 / det
        step_beta = (-r.phi_d * r.dphi_e_dq3 + r.phi_e * r.dphi_d_dq3) * inverse
        step_q3 = (-r.dphi_d_dbeta * r.phi_e + r.dphi_e_dbeta * r.phi_d) * inverse
        if abs(step_beta) > 0.5:
            break
        root.beta += step_beta
        root.q3 += step_q3
        rotate_beta(trig, step_beta)
        step = max(abs(step_beta), abs(step_q3))
        if step <= 1e-12:
            converged = True
            break
        if it > 0 and step <= POLISH_FINAL_STEP:
            rate = step / previous_step
            if step * rate * rate <= POLISH_ROUNDING:
                shrink, converged = rate * rate, True  # the residuals this step leaves
                break
        previous_step = step
        k = arm3_at(arm3, trig)
    if not converged:
        r = arm3_residuals(k, root.q3)
    # s' = q3 + o3 - TCP.d3 back to the cart's reading, and x_D with it: the shift is the q3 at
    # s' = 0, TCP.d3 - o3 (X on the ideal machine)
    shift = trig[POSE_X] if arm3.q3_at_s0 is None else arm3.q3_at_s0
    root.q3 += shift
    root.x_d = k.x_d + shift
    root.beta = wrap_angle(root.beta)
    root.cb, root.sb = trig[POSE_CB], trig[POSE_SB]
    # a cart beyond MAX_LENGTH is outside the model's range: no root
    return (shrink * abs(r.phi_d) <= 2.0 * arm3.length_d * LENGTH_TOLERANCE
            and shrink * abs(r.phi_e) <= 2.0 * arm3.length_e * LENGTH_TOLERANCE
            and abs(root.q3) <= MAX_LENGTH)


def deflate_w_poly(coefficients):
    """P(W) (c0..c8, ascending) scaled and divided by (1 + W^2) (the quartic terms of eq. 2.42
    cancel, so 1 + W^2 divides P; the remainder is rounding): the sextic quotient, ascending;
    None when P vanishes identically."""
    c = list(coefficients)
    scale = max(abs(v) for v in c)
    if not scale > 0.0:
        return None
    inverse = 1.0 / scale  # as the C: one division, not nine
    c = [v * inverse for v in c]
    deflated = [0.0] * 7
    deflated[6], deflated[5] = c[8], c[7]
    for k in range(4, -1, -1):
        deflated[k] = c[k + 2] - deflated[k + 2]
    return deflated


def polish_w_root(arm3, pose_trig, w, half):
    """The root w in [-1, 1] of the deflated polynomial (half 0: W = w) or its reverse
    (half 1: W = 1/w), polished on D and E: a Root, or None."""
    w2 = w * w
    trig = trig_with_beta(pose_trig, ((1.0 - w2) if half == 0 else (w2 - 1.0)) / (1.0 + w2), 2.0 * w / (1.0 + w2))
    beta = 2.0 * math.atan(w) if half == 0 else (math.pi if w >= 0.0 else -math.pi) - 2.0 * math.atan(w)
    k = arm3_at(arm3, trig)
    s = q3_estimate(k, 0)  # s' = q3 + o3 - TCP.d3: the polish's start, and q3 when it is done
    if s is None:
        return None
    root = Root(beta, s)
    return root if polish_arm3(arm3, trig, k, root) else None


def arm3_roots(deflated, arm3, pose_trig):
    """Every real beta root, polished, each once, sorted by beta: [Root] (deflated: deflate_w_poly's,
    pose_trig: X, Y, Z, cos/sin alpha, gamma)."""
    roots = []
    for half, poly in ((0, deflated), (1, deflated[::-1])):
        for w in unit_interval_roots(poly, 6):
            root = polish_w_root(arm3, pose_trig, w, half)
            if root is None:
                continue
            if any(abs(wrap_angle(root.beta - r.beta)) < ROOT_MERGE for r in roots) or len(roots) == MAX_BETA_ROOTS:
                continue
            roots.append(root)
    roots.sort(key=lambda r: r.beta)
    return roots
