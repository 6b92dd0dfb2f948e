"""Pure-Python solvers of the Gantry-Tau kinematics: the same algorithm, step for step, as the C
(runtime/c/gantrytau.c), so the two can be held to each other; the readable reference, and the
backend that needs no compiler.

Statuses, links and numerical settings come from the interface table (gantrytau/core/abi.py), the
kernels and geometry constants from a generated kernels module: PythonSolver(kernels) solves the
machine of any one (another geometry's, from render_all or `gantrytau generate`); the module-level
functions are those of PythonSolver(gantrytau.generated.python.kernels), this geometry's.
Pose5 = (X, Y, Z, alpha, gamma); mode = ba1*4 + ba2*2 + ba3.

The C's parts have their own modules, each as the C, step for step: trig.py (the kernels' pose
argument, cosines and sines), roots.py (real polynomial roots on [-1, 1]), arm3.py (beta and q3
from links D and E), limit_margins.py (the limits); here are the IK's branches, the Jacobians,
velocities, constraints and the FK. Their names used by tests and callers are importable here too.
"""
import math

# the parts' settings and functions are importable from here as from their own modules
from gantrytau.core.abi import FK_MAX_ITERATIONS, LIMIT_COUNT, LINK, MAX_ANGLE, MAX_BETA_ROOTS, MAX_LENGTH, SETTING, STATUS
from gantrytau.kinematics.arm3 import (INVERSE_FLOOR, LENGTH_TOLERANCE, POLISH_FINAL_STEP, POLISH_MAX_ITERATIONS,
                                       POLISH_ROUNDING, ROOT_MERGE, Arm3, Root, arm3_at, arm3_residuals, arm3_side,
                                       deflate_w_poly, polish_arm3, polish_w_root, q3_estimate)
from gantrytau.kinematics.arm3 import arm3_roots as _arm3_roots
from gantrytau.kinematics.limit_margins import Marked, Refused, check_limits, limit_status
from gantrytau.kinematics.roots import (DOUBLE_MIN, EPSILON, ROOT_CLUSTER, ROOT_MAX_ITERATIONS, ROOT_TOUCH,
                                        SUBDIVISION_MAX_STEPS, SUBDIVISION_STACK, unit_interval_roots)
from gantrytau.kinematics.trig import (COS, POSE_CA, POSE_CB, POSE_CG, POSE_LAYOUT, POSE_SA, POSE_SB, POSE_SG, POSE_X,
                                       POSE_Y, POSE_Z, SIN, cos_sin, rotate_pair, trig_pose, trig_with_beta,
                                       wrap_angle)
from gantrytau.machine import default_kernels as kernels

_cos_sin = cos_sin  # the twin's name for it in the tests

OK, UNREACHABLE, NO_SOLUTION_FOR_MODE, SINGULAR, INVALID_INPUT, NOT_CONVERGED = (
    STATUS[name] for name in ("ok", "unreachable", "no_solution_for_mode", "singular", "invalid_input",
                              "not_converged"))
LINK_NONE, LINK_A, LINK_B, LINK_C, LINK_F, LINK_ARM3 = (LINK[name] for name in ("none", "a", "b", "c", "f", "arm3"))

TRACK_MAX_JUMP = SETTING["TRACK_MAX_JUMP"]
SINGULAR_PIVOT = SETTING["SINGULAR_PIVOT"]
SINGULAR_DETERMINANT = SETTING["SINGULAR_DETERMINANT"]
PRINCIPAL_TIE = SETTING["PRINCIPAL_TIE"]
PRINCIPAL_TIE_BETA = SETTING["PRINCIPAL_TIE_BETA"]
FK_RESIDUAL_TOLERANCE = SETTING["FK_RESIDUAL_TOLERANCE"]
FK_MAX_STEP = SETTING["FK_MAX_STEP"]
FK_FINAL_RATE = SETTING["FK_FINAL_RATE"]


def _preferred(a, b) -> bool:
    """Root a before root b as the principal solution: the smaller |beta|, and of two within
    PRINCIPAL_TIE_BETA the positive beta (as gt_preferred; docs/model.md#roots)."""
    size_a, size_b = abs(a.beta), abs(b.beta)
    if abs(size_a - size_b) < PRINCIPAL_TIE_BETA:
        return a.beta > b.beta
    return size_a < size_b


def _principal_candidate(root, mode) -> bool:
    return arm3_side(root) == (mode & 1) and abs(root.beta) < 0.5 * math.pi


class _PrincipalChoice:
    """The choice among candidates offered in any order (as gt_principal_choice): the best that
    finishes inside the limits, else the best complete one's refusal, else the best one's failure."""

    def __init__(self):
        self.ok = self.refused = self.failed = None
        self.answer = self.refused_answer = self.failed_answer = None

    def offer(self, solver, trig, root, mode):
        if self.ok is not None and not _preferred(root, self.ok):
            return
        answer = solver._finish(trig, root, mode)
        if answer[0] == OK:
            self.ok, self.answer = root, answer
        elif answer[0] != UNREACHABLE:
            if self.refused is None or _preferred(root, self.refused):
                self.refused, self.refused_answer = root, answer
        elif self.failed is None or _preferred(root, self.failed):
            self.failed, self.failed_answer = root, answer

    def chosen(self):
        if self.ok is not None:
            return self.answer
        return self.refused_answer if self.refused is not None else self.failed_answer


def _finite(values):
    return all(math.isfinite(v) for v in values)


def _in_range(values, limit):
    """The one range check of every input, as C's gt_in_range: |v| <= limit (False for NaN, inf)."""
    return all(abs(v) <= limit for v in values)


def _valid_pose5(pose5):
    return len(pose5) == 5 and _in_range(pose5[:3], MAX_LENGTH) and _in_range(pose5[3:], MAX_ANGLE)


def _valid_pose6(pose6):
    return len(pose6) == 6 and _in_range(pose6[:3], MAX_LENGTH) and _in_range(pose6[3:], MAX_ANGLE)


def _valid_q(q):
    return len(q) == 5 and _in_range(q, MAX_LENGTH)


def _solve6(a, b):
    """Gaussian elimination with partial pivoting, as C's gt_solve6: x or None if singular."""
    a = [row[:] for row in a]
    b = b[:]
    inverse = [0.0] * 6
    scale = max(abs(v) for row in a for v in row)
    for col in range(6):
        pivot = col
        for row in range(col + 1, 6):
            if abs(a[row][col]) > abs(a[pivot][col]):
                pivot = row
        if not abs(a[pivot][col]) > 1e-12 * scale:
            return None
        if pivot != col:
            a[col], a[pivot] = a[pivot], a[col]
            b[col], b[pivot] = b[pivot], b[col]
        inverse[col] = 1.0 / a[col][col]   # one division per pivot, as C's
        for row in range(col + 1, 6):
            factor = a[row][col] * inverse[col]
            for k in range(col, 6):
                a[row][k] -= factor * a[col][k]
            b[row] -= factor * b[col]
    x = [0.0] * 6
    for row in range(5, -1, -1):
        total = b[row]
        for k in range(row + 1, 6):
            total -= a[row][k] * x[k]
        x[row] = total * inverse[row]
    return x


def _inverse3(m):
    """The inverse of the 3x3 m (row-major, 9 values) by its adjugate, as C's gt_inverse3, or None
    unless |det| is above a hundredth of Hadamard's bound (the product of the rows' norms)."""
    c0, c1, c2 = m[4] * m[8] - m[5] * m[7], m[5] * m[6] - m[3] * m[8], m[3] * m[7] - m[4] * m[6]
    det = m[0] * c0 + m[1] * c1 + m[2] * c2
    n0 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2]
    n1 = m[3] * m[3] + m[4] * m[4] + m[5] * m[5]
    n2 = m[6] * m[6] + m[7] * m[7] + m[8] * m[8]
    if not det * det > 1e-4 * n0 * n1 * n2:
        return None
    f = 1.0 / det
    return [c0 * f, (m[2] * m[7] - m[1] * m[8]) * f, (m[1] * m[5] - m[2] * m[4]) * f,
            c1 * f, (m[0] * m[8] - m[2] * m[6]) * f, (m[2] * m[3] - m[0] * m[5]) * f,
            c2 * f, (m[1] * m[6] - m[0] * m[7]) * f, (m[0] * m[4] - m[1] * m[3]) * f]


_TRIPOD_ROWS, _OTHER_ROWS = (0, 2, 3), (1, 4, 5)   # links A, C, D (one per arm); B, E, F


def _newton_step6(a, b):
    """FK's Newton step a x = b (6x6 rows: links A..F; columns X, Y, Z, alpha, beta, gamma) in 3x3
    blocks, as C's gt_newton_step6: the tripod A, C, D's position block, then the angles from its
    Schur complement; _solve6 when either block is ill conditioned. x or None if singular."""
    p = [a[r][k] for r in _TRIPOD_ROWS for k in range(3)]
    q = [a[r][3 + k] for r in _TRIPOD_ROWS for k in range(3)]
    r_ = [a[r][k] for r in _OTHER_ROWS for k in range(3)]
    s = [a[r][3 + k] for r in _OTHER_ROWS for k in range(3)]
    pi = _inverse3(p)
    if pi is not None:
        bt = [b[r] for r in _TRIPOD_ROWS]
        t = [pi[3 * i] * q[k] + pi[3 * i + 1] * q[3 + k] + pi[3 * i + 2] * q[6 + k] for i in range(3) for k in range(3)]
        u = [pi[3 * i] * bt[0] + pi[3 * i + 1] * bt[1] + pi[3 * i + 2] * bt[2] for i in range(3)]
        s = [s[3 * i + k] - (r_[3 * i] * t[k] + r_[3 * i + 1] * t[3 + k] + r_[3 * i + 2] * t[6 + k])
             for i in range(3) for k in range(3)]
        b2 = [b[_OTHER_ROWS[i]] - (r_[3 * i] * u[0] + r_[3 * i + 1] * u[1] + r_[3 * i + 2] * u[2]) for i in range(3)]
        si = _inverse3(s)
        if si is not None:
            angles = [si[3 * i] * b2[0] + si[3 * i + 1] * b2[1] + si[3 * i + 2] * b2[2] for i in range(3)]
            position = [u[i] - (t[3 * i] * angles[0] + t[3 * i + 1] * angles[1] + t[3 * i + 2] * angles[2])
                        for i in range(3)]
            return position + angles
    return _solve6(a, b)


class PythonSolver:
    """The solvers over one kernels module (a generated kernels.py: gantrytau.generated.python.kernels, or
    another machine's, from `gantrytau generate` or codegen.render.render_all): every kernel and
    geometry constant comes from self.kernels, the algorithm and the numerical settings are shared."""

    def __init__(self, kernels, limits: bool = True):
        # the solver builds the kernels' pose argument itself (trig_pose): the layout must be its own
        names = tuple(f"POSE_{name.upper()}" for name in POSE_LAYOUT)
        theirs = tuple(getattr(kernels, name, None) for name in names)
        if theirs != tuple(range(len(POSE_LAYOUT))):
            raise ValueError(f"kernels module {kernels.__name__}: pose layout {dict(zip(names, theirs))}, "
                             f"the solver's (trig_pose) is {', '.join(POSE_LAYOUT)} = 0..8")
        self.kernels = kernels
        self.limits = limits  # False: the mechanism's kinematics alone (as C with -DGT_HAS_LIMITS=0)

    def __repr__(self):
        return f"PythonSolver({self.kernels.__name__}, geometry {self.kernels.GEOMETRY_HASH})"

    def _arm3(self, pose_trig):
        """Links D and E of this pose as functions of beta (the arm3_coefficients kernel; its
        arm3_equations at each beta)."""
        k = self.kernels
        out = k.arm3_coefficients(pose_trig[:POSE_CB])
        # q3_at_s0: only a non-ideal machine's kernels have it (else the shift is X)
        return Arm3(k.arm3_equations, list(out.coefficients), k.LINK_LENGTH_D, k.LINK_LENGTH_E,
                    getattr(out, "q3_at_s0", None))

    def _deflated_w_poly(self, pose_trig):
        """The W polynomial of this pose divided by (1 + W^2), as C's gt_deflated_w_poly."""
        return deflate_w_poly(self.kernels.w_poly_coefficients(pose_trig[:POSE_CB]).coefficients)

    def arm3_roots(self, pose_trig):
        """Polished real beta roots, sorted by beta (pose_trig: X, Y, Z, cos/sin alpha, gamma)."""
        deflated = self._deflated_w_poly(pose_trig)
        if deflated is None:
            return []
        return _arm3_roots(deflated, self._arm3(pose_trig), pose_trig)

    def _actuators_at(self, pose_trig, root, sign1, sign2):
        """The actuator kernel at a polished root for cart signs (sign1, sign2)."""
        return self.kernels.actuators(trig_with_beta(pose_trig, root.cb, root.sb), [sign1, sign2], [root.q3])

    @staticmethod
    def _solution_from(root, mode, out1, out2):
        """(solution, link) from the actuator kernel's outputs, as C's gt_solution_from: q1 from
        out1 (the mode's sign1), q2 and q4 from out2 (its sign2; each output depends on its own
        sign alone, q5 and the radicands on neither). solution = (beta, [q1..q5], mode) or None
        with the unreachable link."""
        if out2.radicand_a < 0.0:
            return None, LINK_A
        if out2.radicand_b < 0.0:
            return None, LINK_B
        q = [out1.q1, out2.q2, root.q3, out2.q4, out2.q5]
        # every output within the input range, so it can be passed back in (and so finite)
        for value, link in ((q[0], LINK_A), (q[1], LINK_B), (q[3], LINK_C), (q[4], LINK_F)):
            if not abs(value) <= MAX_LENGTH:
                return None, link
        return (root.beta, q, mode), LINK_NONE

    def _fill_solution(self, pose_trig, root, mode):
        """(solution, link): solution = (beta, [q1..q5], mode) or None with the unreachable link."""
        out = self._actuators_at(pose_trig, root, 1.0 if mode & 4 else -1.0, 1.0 if mode & 2 else -1.0)
        return self._solution_from(root, mode, out, out)

    def _check_limits(self, pose_trig, root, solution):
        """(limit, excess): the first limit the solution breaks (as C's gt_mark_limits)."""
        limit, excess, _ = check_limits(self.kernels, trig_with_beta(pose_trig, root.cb, root.sb), solution[1],
                                        enforce=self.limits)
        return limit, excess

    def beta_roots(self, pose5):
        """(status, [(beta, q3), ...])"""
        if not _valid_pose5(pose5):
            return INVALID_INPUT, []
        roots = self.arm3_roots(trig_pose(pose5, 0.0))
        return (OK if roots else UNREACHABLE), [(r.beta, r.q3) for r in roots]

    def ik_all(self, pose5):
        """(status, link, [solution, ...]) with every real solution."""
        if not _valid_pose5(pose5):
            return INVALID_INPUT, LINK_NONE, Marked()
        trig = trig_pose(pose5, 0.0)
        roots = self.arm3_roots(trig)
        if not roots:
            return UNREACHABLE, LINK_ARM3, Marked()
        solutions, failed_link = Marked(), LINK_NONE
        for root in roots:
            side = arm3_side(root)
            # the kernel with both signs -1, and both +1: every mode's outputs (as C)
            outs = [self._actuators_at(trig, root, sign, sign) for sign in (-1.0, 1.0)]
            first = len(solutions)  # this root's first solution (roots differ in beta)
            for cart1 in range(2):
                for cart2 in range(2):
                    solution, link = self._solution_from(root, cart1 * 4 + cart2 * 2 + side, outs[cart1], outs[cart2])
                    if solution is None:
                        if failed_link == LINK_NONE:
                            failed_link = link
                        continue
                    if any(s[0] == solution[0] and s[1][0] == solution[1][0] and s[1][1] == solution[1][1]
                           for s in solutions[first:]):
                        continue
                    solutions.marks.append(self._check_limits(trig, root, solution))
                    solutions.append(solution)
        if not solutions:
            return UNREACHABLE, failed_link, Marked()
        # ok when a solution keeps every limit, else the first solution's verdict (as C)
        if any(limit < 0 for limit, _ in solutions.marks):
            return OK, LINK_NONE, solutions
        return limit_status(solutions.marks[0][0]), LINK_NONE, solutions

    def _finish(self, trig, root, mode):
        solution, link = self._fill_solution(trig, root, mode)
        if solution is None:
            return UNREACHABLE, link, None
        limit, excess = self._check_limits(trig, root, solution)
        if limit >= 0:  # refused as any failure is, saying which limit and by how much (as C)
            return Refused(limit_status(limit), LINK_NONE, limit, excess)
        return OK, LINK_NONE, solution

    def _select(self, trig, mode, beta_previous):
        """Among every polished root: the principal solution when beta_previous is None, else the
        root nearest beta_previous (as gt_select)."""
        roots = self.arm3_roots(trig)
        if not roots:
            return UNREACHABLE, LINK_ARM3, None
        if beta_previous is None:
            choice = _PrincipalChoice()
            candidates = [root for root in roots if _principal_candidate(root, mode)]
            for root in candidates:
                choice.offer(self, trig, root, mode)
            return choice.chosen() if candidates else (NO_SOLUTION_FOR_MODE, LINK_NONE, None)
        best, best_distance = None, 0.0
        for root in roots:
            if arm3_side(root) != (mode & 1):
                continue
            distance = abs(wrap_angle(root.beta - beta_previous))
            if best is None or distance < best_distance:
                best, best_distance = root, distance
        if best is None:
            return NO_SOLUTION_FOR_MODE, LINK_NONE, None
        return self._finish(trig, best, mode)

    def _principal(self, trig, mode):
        """The principal solution from the roots of the deflated polynomial (|beta| < pi/2: |W| <
        1), polished nearest W = 0 first, until one inside the limits leaves no root within
        PRINCIPAL_TIE of it in |W|; the full search when there is no candidate (as gt_principal)."""
        deflated = self._deflated_w_poly(trig)
        ws = sorted(unit_interval_roots(deflated, 6) if deflated is not None else [], key=abs)
        arm3 = self._arm3(trig) if ws else None
        choice, offered, ok_w = _PrincipalChoice(), False, 0.0
        for w in ws:
            had_ok = choice.ok is not None
            if had_ok and abs(w) > ok_w + PRINCIPAL_TIE:
                break
            root = polish_w_root(arm3, trig, w, 0)
            if root is None or not _principal_candidate(root, mode):
                continue
            choice.offer(self, trig, root, mode)
            offered = True
            if choice.ok is not None and not had_ok:
                ok_w = abs(w)
        if offered:
            return choice.chosen()
        return self._select(trig, mode, None)

    def ik(self, pose5, mode=0):
        """Principal branch: (status, link, solution or None)."""
        if not _valid_pose5(pose5) or not 0 <= mode <= 7:
            return INVALID_INPUT, LINK_NONE, None
        return self._principal(trig_pose(pose5, 0.0), mode)

    def ik_track(self, pose5, mode, beta_previous):
        """Tracking: Newton from beta_previous, full solve (nearest root) if that fails."""
        if not _valid_pose5(pose5) or not math.isfinite(beta_previous) or not 0 <= mode <= 7:
            return INVALID_INPUT, LINK_NONE, None
        # Newton starts from the angle itself, in (-pi, pi]: far from 0 its steps would vanish in
        # its rounding, and beta would no longer be the angle of the cosine and sine used
        beta_previous = wrap_angle(beta_previous)
        trig = trig_pose(pose5, beta_previous)
        arm3 = self._arm3(trig)
        k = arm3_at(arm3, trig)
        s = q3_estimate(k, 1 if mode & 1 else -1)  # s' = q3 + o3 - TCP.d3, as the polish takes it
        if s is not None:
            root = Root(beta_previous, s)
            if (polish_arm3(arm3, trig, k, root) and arm3_side(root) == (mode & 1)
                    and abs(wrap_angle(root.beta - beta_previous)) <= TRACK_MAX_JUMP):
                return self._finish(trig, root, mode)
        return self._select(trig, mode, beta_previous)

    def limit_margins(self, pose5, beta, q):
        """(status, margins[LIMIT_COUNT]) at a solution, as C's gt_limit_margins: the verdict (ok,
        joint_limit or collision) and every limit's margin, positive inside."""
        if not _valid_pose5(pose5) or not abs(beta) <= MAX_ANGLE or not _valid_q(q):
            return INVALID_INPUT, [0.0] * LIMIT_COUNT
        first, _, margins = check_limits(self.kernels, trig_pose(pose5, beta), list(q), with_margins=True,
                                         enforce=self.limits)
        return limit_status(first), margins

    def jacobians(self, pose5, beta, q):
        """(status, J5x5 rows, J5x6 rows); zeros unless ok."""
        zeros5 = [[0.0] * 5 for _ in range(5)]
        zeros6 = [[0.0] * 6 for _ in range(5)]
        if not _valid_pose5(pose5) or not abs(beta) <= MAX_ANGLE or not _valid_q(q):
            return INVALID_INPUT, zeros5, zeros6
        out = self.kernels.jacobians(trig_pose(pose5, beta), list(q))
        j6, j5 = out.j5x6, out.j5x5
        pivots = (out.pivot_a, out.pivot_b, out.pivot_d, out.pivot_c, out.pivot_f)  # of q1..q5
        if any(abs(p) <= 2.0 * SINGULAR_PIVOT for p in pivots) or abs(out.arm3_determinant) <= SINGULAR_DETERMINANT:
            return SINGULAR, zeros5, zeros6
        # past these checks no entry can overflow within the input range (see the C)
        return OK, [j5[5 * r:5 * r + 5] for r in range(5)], [j6[6 * r:6 * r + 6] for r in range(5)]

    def link_velocities(self, pose5, beta, q, rates5):
        """(status, beta_dot, q_dot[5], platform_joint_velocity 6x3 rows, base_joint_velocity 6x3 rows,
        link_angular_velocity 6x3 rows, link_length_rate[6]) for links A..F; zeros unless ok.

        The angular velocity of a link is (u x u_dot) / |u|^2 for u = Kp - Kb: a link between two
        ball joints has no spin about its own axis, so that component is zero by definition."""
        def result(status, out=None):
            if out is None:
                return (status, 0.0, [0.0] * 5, *([[0.0] * 3 for _ in range(6)] for _ in range(3)), [0.0] * 6)
            rows = [[list(v[3 * r:3 * r + 3]) for r in range(6)] for v in
                    (out.platform_joint_velocity, out.base_joint_velocity, out.link_angular_velocity)]
            return (status, out.beta_dot, list(out.q_dot), *rows, list(out.link_length_rate))

        if (not _valid_pose5(pose5) or not abs(beta) <= MAX_ANGLE or not _valid_q(q)
                or not _valid_pose5(rates5)):
            return result(INVALID_INPUT)
        out = self.kernels.link_velocities(trig_pose(pose5, beta), list(q), list(rates5))
        pivots = (out.pivot_a, out.pivot_b, out.pivot_d, out.pivot_c, out.pivot_f)  # of q1..q5
        if any(abs(p) <= 2.0 * SINGULAR_PIVOT for p in pivots) or abs(out.arm3_determinant) <= SINGULAR_DETERMINANT:
            return result(SINGULAR)
        # a link of (near) zero length has no direction: its angular velocity is undefined
        if not all(uu > SINGULAR_PIVOT * SINGULAR_PIVOT for uu in out.link_length_squared):
            return result(SINGULAR)
        if not all(_finite(v) if isinstance(v, list) else math.isfinite(v) for v in out):  # bounded past these checks (as jacobians'); kept as the guarantee
            return result(SINGULAR)
        return result(OK, out)

    def constraints(self, pose6, q):
        """(status, phi[6], dphi_dpose 6x6 rows, dphi_dq 6x5 rows)."""
        zeros = [0.0] * 6, [[0.0] * 6 for _ in range(6)], [[0.0] * 5 for _ in range(6)]
        if not _valid_pose6(pose6) or not _valid_q(q):
            return (INVALID_INPUT, *zeros)
        pose5 = [pose6[0], pose6[1], pose6[2], pose6[3], pose6[5]]
        trig = trig_pose(pose5, pose6[4])
        out = self.kernels.constraints(trig, list(q))
        phi, dphi = out.phi, out.dphi_dpose
        dq = self.kernels.constraints_dq(trig, list(q)).dphi_dq
        if not _finite(phi) or not _finite(dphi) or not _finite(dq):  # bounded in range; the guarantee
            return (INVALID_INPUT, *zeros)
        return OK, list(phi), [dphi[6 * r:6 * r + 6] for r in range(6)], [dq[5 * r:5 * r + 5] for r in range(6)]

    def fk(self, q, guess6=None):
        """(status, pose6, iterations) by Newton on the six constraints."""
        zeros = [0.0] * 6
        if not _valid_q(q) or (guess6 is not None and not _valid_pose6(guess6)):
            return INVALID_INPUT, zeros, 0
        if guess6 is not None:
            x = list(guess6)
        else:
            home_pose5 = self.kernels.HOME_POSE5
            status, _, home = self.ik(home_pose5, 0)
            if home is None:  # a home past a limit still starts FK
                return NOT_CONVERGED, zeros, 0
            x = [home_pose5[0], home_pose5[1], home_pose5[2], home_pose5[3], home[0], home_pose5[4]]
        def answer(x, steps):
            if not _in_range(x[:3], MAX_LENGTH):  # beyond the model's range
                return NOT_CONVERGED, zeros, FK_MAX_ITERATIONS
            return OK, [v if i < 3 else wrap_angle(v) for i, v in enumerate(x)], steps

        trig, previous_residual = None, 0.0
        for it in range(FK_MAX_ITERATIONS + 1):
            if trig is None:
                trig = trig_pose([x[0], x[1], x[2], x[3], x[5]], x[4])
            out = self.kernels.constraints(trig, list(q))
            phi, dphi = out.phi, out.dphi_dpose
            residual = max(abs(v) for v in phi)
            if residual <= FK_RESIDUAL_TOLERANCE:
                return answer(x, it)
            if it == FK_MAX_ITERATIONS:
                break
            step = _newton_step6([dphi[6 * r:6 * r + 6] for r in range(6)], [-v for v in phi])
            if step is None:
                return SINGULAR, zeros, it
            largest = max(abs(s) for s in step)
            shrink = FK_MAX_STEP / largest if largest > FK_MAX_STEP else 1.0
            x = [xi + shrink * si for xi, si in zip(x, step)]
            if not _finite(x):
                break
            # the fewest steps the tolerance allows, as C's gt_fk: Newton's rate predicts the next residual
            if it > 0 and shrink == 1.0 and residual <= FK_FINAL_RATE * previous_residual:
                rate = residual / previous_residual
                if residual * rate * rate <= 1e-3 * FK_RESIDUAL_TOLERANCE:
                    return answer(x, it + 1)
            previous_residual = residual
            if max(abs(shrink * s) for s in step[3:]) < 1e-2:  # turn the cosines and sines
                trig[POSE_X], trig[POSE_Y], trig[POSE_Z] = x[0], x[1], x[2]
                rotate_pair(trig, POSE_CA, POSE_SA, shrink * step[3])
                rotate_pair(trig, POSE_CB, POSE_SB, shrink * step[4])
                rotate_pair(trig, POSE_CG, POSE_SG, shrink * step[5])
            else:
                trig = None
        return NOT_CONVERGED, zeros, FK_MAX_ITERATIONS


# the module-level API (gantrytau.kinematics.api's "python" backend): the solvers over this geometry's kernels
_DEFAULT = PythonSolver(kernels)
arm3_roots = _DEFAULT.arm3_roots
beta_roots = _DEFAULT.beta_roots
ik_all = _DEFAULT.ik_all
ik = _DEFAULT.ik
ik_track = _DEFAULT.ik_track
jacobians = _DEFAULT.jacobians
link_velocities = _DEFAULT.link_velocities
constraints = _DEFAULT.constraints
fk = _DEFAULT.fk
limit_margins = _DEFAULT.limit_margins
