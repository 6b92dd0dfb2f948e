"""The limit checks of an IK solution, in Python: the same algorithm, step for step, as C's
gt_limits (runtime/c/gantrytau.c), over a generated kernels module's `joints` kernel and limit
constants (gantrytau/derive/kernel_expressions.py).

Limits in gantrytau.core.abi.LIMITS order: the actuator ranges q1..q5, the 12 joint cones, the 15
link pairs and the 6 links against the platform's hub. The first broken one is the solution's
(status joint_limit before FIRST_COLLISION_LIMIT, collision from there); margins are positive
inside, in m (ranges, clearances) or rad (cones).
"""
import math

from gantrytau.core.abi import FIRST_COLLISION_LIMIT, LIMIT_COUNT, LIMITS, STATUS

DOUBLE_MIN = 2.2250738585072014e-308
NONE = -1


class Marked(list):
    """Every solution of a pose as the solvers return it (gt_ik_all's): a list of the tuples
    (beta, q, mode) as before, and `marks`, the limit check's verdict on each: (limit, excess),
    limit the first broken (a gantrytau.core.abi.LIMITS code; -1 none), excess by how much (0.0 when
    none). One list per call: the marks cost no object per solution."""

    def __init__(self, solutions=(), marks=()):
        super().__init__(solutions)
        self.marks = list(marks)


class Refused(tuple):
    """A single-solution IK's answer for a solution past a limit: the tuple (status, link, None)
    as for any failure, with the limit check's verdict as attributes `limit` and `excess`."""

    def __new__(cls, status, link, limit, excess):
        self = super().__new__(cls, (status, link, None))
        self.limit, self.excess = limit, excess
        return self


def limit_status(limit: int) -> int:
    """The status of a solution that breaks `limit` (-1: ok)."""
    if limit < 0:
        return STATUS["ok"]
    return STATUS["joint_limit"] if limit < FIRST_COLLISION_LIMIT else STATUS["collision"]


def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def segment_distance_squared(p1, e1, p2, e2):
    """The squared distance between segments p1-e1 and p2-e2 (Ericson 5.1.9; s = 0 when parallel)."""
    d1 = [e1[k] - p1[k] for k in range(3)]
    d2 = [e2[k] - p2[k] for k in range(3)]
    r = [p1[k] - p2[k] for k in range(3)]
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    if a <= DOUBLE_MIN and e <= DOUBLE_MIN:
        s = t = 0.0
    elif a <= DOUBLE_MIN:
        s, t = 0.0, _clamp01(f / e)
    else:
        c = _dot(d1, r)
        if e <= DOUBLE_MIN:
            s, t = _clamp01(-c / a), 0.0
        else:
            b = _dot(d1, d2)
            denominator = a * e - b * b
            s = _clamp01((b * f - c * e) / denominator) if denominator > 1e-12 * a * e else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t, s = 0.0, _clamp01(-c / a)
            elif t > 1.0:
                t, s = 1.0, _clamp01((b - c) / a)
    gap = [r[k] + s * d1[k] - t * d2[k] for k in range(3)]
    return _dot(gap, gap)


def extents_apart(low1, high1, low2, high2, reach):
    """Whether two segments' extents along a world axis (low, high: per axis the smaller and larger
    coordinate of its ends) are farther apart than reach on some axis, so the segments are (a
    projection is never longer), as C's gt_extents_apart: z first, then x, y."""
    gap = (1.0 + 1e-8) * reach
    return any(low1[k] - high2[k] > gap or low2[k] - high1[k] > gap for k in (2, 0, 1))


def lines_apart(p1, d1, dd1, p2, d2, dd2, reach):
    """Whether the lines through p1 along d1 and p2 along d2 (dd1, dd2: their squares) are farther
    apart than reach (so the segments are): |r . n|^2 against reach^2 |n|^2 for n = d1 x d2, no
    division. False for (near-)parallel lines, sin^2 of their angle below 1e-12, where n is mostly
    rounding; above it the distance is good to ~1e-9 relative, hence the factor on reach."""
    n = [d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]]
    along = n[0] * (p1[0] - p2[0]) + n[1] * (p1[1] - p2[1]) + n[2] * (p1[2] - p2[2])
    nn = _dot(n, n)
    return nn > 1e-12 * dd1 * dd2 and along * along > (1.0 + 1e-8) * reach * reach * nn


def segment_line_apart(p1, d1, dd1, p2, d2, reach):
    """Whether the segment p2 + t d2 (t in [0, 1]) is farther than reach from the line through p1
    along d1 (dd1 = d1 . d1), so from the segment too: what lines_apart cannot tell for
    (near-)parallel links. |a + t b|^2 with a = (p2 - p1) x d1, b = d2 x d1 is the squared
    distance times dd1, least at an end or, where -(a . b) / (b . b) is inside, there."""
    r = [p2[k] - p1[k] for k in range(3)]
    a = [r[1] * d1[2] - r[2] * d1[1], r[2] * d1[0] - r[0] * d1[2], r[0] * d1[1] - r[1] * d1[0]]
    b = [d2[1] * d1[2] - d2[2] * d1[1], d2[2] * d1[0] - d2[0] * d1[2], d2[0] * d1[1] - d2[1] * d1[0]]
    aa, ab, bb, bound = _dot(a, a), _dot(a, b), _dot(b, b), reach * reach * dd1
    at_end = aa + 2.0 * ab + bb
    inside = ab < 0.0 and ab + bb > 0.0
    return min(aa, at_end) > bound and (not inside or aa * bb - ab * ab > bound * bb)


def point_apart(c, p, d, dd, reach):
    """Whether the point c is farther than reach from the line through p along d (dd = d . d)."""
    w = [c[k] - p[k] for k in range(3)]
    wd = _dot(w, d)
    return _dot(w, w) * dd - wd * wd > reach * reach * dd


def point_segment_distance_squared(c, p, e):
    d = [e[k] - p[k] for k in range(3)]
    w = [c[k] - p[k] for k in range(3)]
    dd = _dot(d, d)
    t = _clamp01(_dot(w, d) / dd) if dd > DOUBLE_MIN else 0.0
    gap = [w[k] - t * d[k] for k in range(3)]
    return _dot(gap, gap)


def outside_cone(along, uu, min_cosine):
    """Whether a link (u . u = uu, `along` its component on the cone's unit axis) deflects by more
    than the angle of cosine min_cosine: along < min_cosine |u|, compared in squares."""
    bound = min_cosine * min_cosine * uu
    if min_cosine >= 0.0:
        return along < 0.0 or along * along < bound
    return along < 0.0 and along * along > bound


def check_limits(kernels, trig, q, with_margins=False, enforce=True):
    """(first broken limit or -1, its excess, margins or None) at a solution: trig the pose's
    kernel argument with the solution's beta, q its q1..q5. Without margins it stops at the first
    broken limit, as C does. enforce=False (as C's -DGT_HAS_LIMITS=0) checks nothing, but still
    measures the margins when asked. In C's steps (gt_limits): the actuator ranges, the joints'
    cones, the link pairs, the links against the platform's hub."""
    margins = [0.0] * LIMIT_COUNT if with_margins else None
    first, excess = NONE, 0.0
    enforce = enforce and kernels.HAS_LIMITS > 0.0
    if not enforce and not with_margins:
        return first, excess, margins
    first, excess = _range_limits(kernels, q, margins, first, excess)
    if first >= 0 and margins is None:
        return first, excess, margins
    links = _Links(kernels.joints(trig, list(q)))
    for step in (_cone_limits, _pair_limits):
        first, excess = step(kernels, links, margins, first, excess)
        if first >= 0 and margins is None:
            return first, excess, margins
    first, excess = _hub_limits(kernels, trig[:3], links, margins, first, excess)
    if not enforce:  # measured, not enforced
        return NONE, 0.0, margins
    return first, excess, margins


_FIRST_HUB_LIMIT = next(m.value for m in LIMITS if m.name == "collision_a_platform")  # after the 15 link pairs


class _Links:
    """The joints kernel's output as the checks read it (gt_links_from): each link's ends, its
    vector u = Kp - Kb (the direction of its segment), u . u, and its bounding box."""

    def __init__(self, out):
        platform, base = out.platform_joints, out.base_joints
        self.rotation = out.rotation
        self.vectors = [[platform[3 * k + c] - base[3 * k + c] for c in range(3)] for k in range(6)]
        self.lengths_squared = [_dot(u, u) for u in self.vectors]
        self.low = [[min(platform[3 * k + c], base[3 * k + c]) for c in range(3)] for k in range(6)]
        self.high = [[max(platform[3 * k + c], base[3 * k + c]) for c in range(3)] for k in range(6)]
        self.ends = [(base[3 * k:3 * k + 3], platform[3 * k:3 * k + 3]) for k in range(6)]


def _range_limits(kernels, q, margins, first, excess):
    for i in range(5):
        below, above = kernels.ACTUATOR_LOWER[i] - q[i], q[i] - kernels.ACTUATOR_UPPER[i]
        if margins is not None:
            margins[i] = -max(below, above)
        if first < 0 and (below > 0.0 or above > 0.0):
            first, excess = i, max(below, above)
            if margins is None:
                return first, excess
    return first, excess


def _cone_limits(kernels, links, margins, first, excess):
    r = links.rotation
    for i in range(12):
        axis = kernels.CONE_AXES[3 * i:3 * i + 3]
        u, uu = links.vectors[i % 6], links.lengths_squared[i % 6]
        if i < 6:
            along = _dot(u, axis)
        else:  # the platform's axis turned with it, and the link seen from the platform joint: -u
            turned = [r[3 * row] * axis[0] + r[3 * row + 1] * axis[1] + r[3 * row + 2] * axis[2] for row in range(3)]
            along = -_dot(u, turned)
        broken = outside_cone(along, uu, kernels.CONE_MIN_COSINE[i])
        if margins is not None or (first < 0 and broken):
            cosine = along / math.sqrt(uu) if uu > DOUBLE_MIN else 1.0
            angle = math.acos(1.0 if cosine > 1.0 else (-1.0 if cosine < -1.0 else cosine))
            if margins is not None:
                margins[5 + i] = kernels.CONE_MAX_ANGLE[i] - angle
            if first < 0 and broken:
                first, excess = 5 + i, max(angle - kernels.CONE_MAX_ANGLE[i], 0.0)
                if margins is None:
                    return first, excess
    return first, excess


def _pair_limits(kernels, links, margins, first, excess):
    item, ends, vectors, squares = FIRST_COLLISION_LIMIT, links.ends, links.vectors, links.lengths_squared
    for i in range(6):
        for j in range(i + 1, 6):
            reach = kernels.LINK_RADIUS[i] + kernels.LINK_RADIUS[j]
            checked = kernels.PAIR_CHECKED[item - FIRST_COLLISION_LIMIT] > 0.0  # exempt pairs are only measured
            (b_i, _), (b_j, _) = ends[i], ends[j]
            if margins is None and (not checked
                                    or extents_apart(links.low[i], links.high[i], links.low[j], links.high[j], reach)
                                    or lines_apart(b_i, vectors[i], squares[i], b_j, vectors[j], squares[j], reach)
                                    or segment_line_apart(b_i, vectors[i], squares[i], b_j, vectors[j], reach)):
                item += 1
                continue
            d2 = segment_distance_squared(*ends[i], *ends[j])
            if margins is not None:
                margins[item] = math.sqrt(d2) - reach
            if first < 0 and checked and d2 < reach * reach:
                first, excess = item, reach - math.sqrt(d2)
                if margins is None:
                    return first, excess
            item += 1
    return first, excess


def _hub_limits(kernels, tcp, links, margins, first, excess):
    item = _FIRST_HUB_LIMIT
    for i in range(6):
        reach = kernels.LINK_RADIUS[i] + kernels.PLATFORM_RADIUS
        if margins is None and point_apart(tcp, links.ends[i][0], links.vectors[i], links.lengths_squared[i], reach):
            item += 1
            continue
        d2 = point_segment_distance_squared(tcp, *links.ends[i])
        if margins is not None:
            margins[item] = math.sqrt(d2) - reach
        if first < 0 and d2 < reach * reach:
            first, excess = item, reach - math.sqrt(d2)
            if margins is None:
                return first, excess
        item += 1
    return first, excess
