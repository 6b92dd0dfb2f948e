"""The C library's interface, declared once: capacities, statuses, links, struct layouts,
functions, and the numerical settings both solvers share.

`gantrytau regenerate` prints the C headers (generated/c/gantrytau.h, gantrytau_path.h) from
this table, and the ctypes binding (gantrytau/kinematics/c_backend.py) builds its structures and
signatures from it, so the two cannot drift apart. The pure-Python solver reads its statuses
and settings from here too. Change a capacity here, regenerate, and everything follows.
"""
from __future__ import annotations

from dataclasses import dataclass

# ---------------------------------------------------------------- capacities

MAX_BETA_ROOTS = 8               # real roots of the W polynomial (degree 8)
MAX_SOLUTIONS = 4 * MAX_BETA_ROOTS  # each root x 2 choices for cart 1 x 2 for cart 2
FK_MAX_ITERATIONS = 30
PATH_MAX_POINTS = 256            # the planner's points, after expanding the loops
PATH_MAX_PIECES = 2 * PATH_MAX_POINTS + 1
BATCH_MAX_THREADS = 64           # threads of one batch call, at most

# ---------------------------------------------------------------- input range
# The one range every input is held to, in C and Python alike: beyond it (or NaN, inf) an input
# is GT_INVALID_INPUT, and no answer lies beyond it (a cart that would have to is that link's
# failure), so every output can be passed back in. The machine spans about 2 m and its angles
# stay within a turn, so the bounds are generous; within them no kernel can overflow, and the
# IK's link equations hold to about 1e-12 m (rounding grows with X^2: 4e-13 m at X = 100 m,
# 4e-11 at 1e3, 4e-9 at 1e4). An angle is wrapped with an error of ~2.4e-16 rad per turn.
MAX_LENGTH = 100      # m: |X|, |Y|, |Z| of a pose, |q1..q5|, a path's X, Y, Z
MAX_ANGLE = 100       # rad: |alpha|, |gamma| of a pose, |beta| given as an input, a path's alpha, gamma
PATH_MAX_RATE = 1000000  # a path's vel (mm/s), zone (mm), options, seed_tstep: at most this;
                         # where positive, at least 1 / PATH_MAX_RATE (tstep may be 0)


@dataclass(frozen=True)
class Constant:
    name: str      # without the GT_ prefix
    value: int
    doc: str


CAPACITIES = {
    "gantrytau.h": (
        Constant("MAX_BETA_ROOTS", MAX_BETA_ROOTS, "real roots of the W polynomial"),
        Constant("MAX_SOLUTIONS", MAX_SOLUTIONS, "each beta root x 2 choices for cart 1 x 2 for cart 2"),
        Constant("FK_MAX_ITERATIONS", FK_MAX_ITERATIONS, "Newton iterations of forward kinematics"),
        Constant("MAX_LENGTH", MAX_LENGTH, "m: |X|, |Y|, |Z| and |q_i| beyond this are GT_INVALID_INPUT"),
        Constant("MAX_ANGLE", MAX_ANGLE, "rad: |alpha|, |gamma| and an input |beta| beyond this are "
                 "GT_INVALID_INPUT (beta_previous: any finite value)"),
        Constant("LIMIT_COUNT", 38, "limits of a solution: 5 actuator ranges, 12 joint cones, 15 link pairs, "
                 "6 links against the platform (gt_limit)"),
        Constant("FIRST_COLLISION_LIMIT", 17, "gt_limit values from here on are overlaps (GT_COLLISION)"),
    ),
    "gantrytau_path.h": (
        Constant("PATH_MAX_POINTS", PATH_MAX_POINTS, "points of a path, after expanding the loops"),
        Constant("PATH_MAX_PIECES", PATH_MAX_PIECES, "2 * GT_PATH_MAX_POINTS + 1"),
        Constant("PATH_MAX_RATE", PATH_MAX_RATE, "vel (mm/s), zone (mm), the options, seed_tstep: at most this, "
                 "and where positive at least 1 / GT_PATH_MAX_RATE (seed_tstep: any in [0, this])"),
    ),
    "gantrytau_batch.h": (
        Constant("BATCH_MAX_THREADS", BATCH_MAX_THREADS, "threads of one batch call, at most (more are this many)"),
    ),
}

# ---------------------------------------------------------------- statuses and links


@dataclass(frozen=True)
class Member:
    name: str      # lower case; the C enumerator is GT_<PREFIX><NAME upper>
    value: int
    doc: str
    label: str = ""  # what gt_link_name prints (links only)


STATUSES = (
    Member("ok", 0, ""),
    Member("unreachable", 1, "a link cannot reach the pose; see *link"),
    Member("no_solution_for_mode", 2, "solutions exist, none on the requested branch"),
    Member("singular", 3, "Jacobian or constraint matrix singular at the pose"),
    Member("invalid_input", 4, "NaN, inf, or an out-of-range argument"),
    Member("not_converged", 5, "forward kinematics did not converge"),
    Member("too_many_points", 6, "a path longer than the planner's fixed capacity"),
    Member("joint_limit", 7, "the solution breaks an actuator range or a joint cone: solution->limit, ->excess"),
    Member("collision", 8, "two links, or a link and the platform, overlap: solution->limit, ->excess"),
)
LINKS = (
    Member("none", -1, "", ""),
    *(Member(name.lower(), code, "", name) for code, name in enumerate("ABCDEF")),
    Member("arm3", 6, "D and E together admit no platform rotation", "D/E"),
)

# The limits a solution is checked against (gantrytau.geometry_limits), in the order they are
# checked: the first one broken names the solution's status (actuator ranges and cones:
# joint_limit; overlaps: collision). Labels are what gt_limit_name prints.
_LETTERS = "ABCDEF"
_PAIRS = tuple((a, b) for i, a in enumerate(_LETTERS) for b in _LETTERS[i + 1:])
LIMITS = (
    Member("none", -1, "", ""),
    *(Member(f"range_q{i + 1}", i, "", f"q{i + 1}") for i in range(5)),
    *(Member(f"cone_{n.lower()}_base", 5 + i, "", f"{n}_base") for i, n in enumerate(_LETTERS)),
    *(Member(f"cone_{n.lower()}_platform", 11 + i, "", f"{n}_platform") for i, n in enumerate(_LETTERS)),
    *(Member(f"collision_{a.lower()}_{b.lower()}", 17 + i, "", f"{a}-{b}") for i, (a, b) in enumerate(_PAIRS)),
    *(Member(f"collision_{n.lower()}_platform", 32 + i, "", f"{n}-platform") for i, n in enumerate(_LETTERS)),
)
LIMIT_COUNT = len(LIMITS) - 1
FIRST_COLLISION_LIMIT = 17         # limits from here on are overlaps (status collision)
assert (LIMIT_COUNT, FIRST_COLLISION_LIMIT) == (38, LIMITS[1 + 17].value) and LIMITS[18].name == "collision_a_b"
LIMIT_LABELS = {m.value: (m.label or None) for m in LIMITS}
LINK_PAIRS = _PAIRS

STATUS = {m.name: m.value for m in STATUSES}
LINK = {m.name: m.value for m in LINKS}
STATUS_NAMES = tuple(m.name for m in sorted(STATUSES, key=lambda m: m.value))
LINK_LABELS = {m.value: (m.label or None) for m in LINKS}

# ---------------------------------------------------------------- structs and functions


@dataclass(frozen=True)
class Field:
    name: str
    type: str                          # double, int, or a struct of this table
    shape: tuple[int | str, ...] = ()  # sizes, or names of capacities (without GT_)
    doc: str = ""


@dataclass(frozen=True)
class Struct:
    name: str
    fields: tuple[Field, ...]
    doc: str = ""


@dataclass(frozen=True)
class Opaque:
    """A type the caller holds pointers to only: its layout is the library's own."""
    name: str
    doc: str


@dataclass(frozen=True)
class Param:
    name: str
    type: str                          # double, int, gt_status, or a struct or opaque type of this table
    shape: tuple[int | str, ...] = ()  # an array argument; "" for an open first dimension
    pointer: bool = False              # a pointer to one value (output or struct)
    const: bool = False


@dataclass(frozen=True)
class Function:
    name: str
    returns: str                       # gt_status or "const char *"
    params: tuple[Param, ...]
    doc: str


def _pose(name="pose5", size=5):
    return Param(name, "double", (size,), const=True)


SOLUTION = Struct("gt_solution", (
    Field("beta", "double", (), "rad, in (-pi, pi]"),
    Field("q", "double", (5,), "q1, q2, q3 (cart positions), q4, q5 (telescopic lengths), m"),
    Field("mode", "int", (), "ba1*4 + ba2*2 + ba3"),
    Field("limit", "int", (), "the first limit it breaks (gt_limit), GT_LIMIT_NONE when it keeps them all"),
    Field("excess", "double", (), "by how much: m past an actuator's range or of overlap, rad past a cone; "
          "0 when it keeps them all"),
    Field("trig", "double", (6,), "the IK's cos and sin of alpha, gamma and beta, at trig_angles: gt_jacobians, "
          "gt_limit_margins and gt_link_velocities use them instead of computing them again"),
    Field("trig_angles", "double", (3,), "alpha, gamma, beta of trig. Where they are not the pose's alpha, gamma "
          "and this beta exactly (a solution changed after the IK, another pose), or trig is zero (a solution "
          "made by hand: zero it first), trig is computed afresh"),
))
PATH_OPTIONS = Struct("gt_path_options", (
    Field("ori_speed", "double", (), "rad/s, times moves that only turn"),
    Field("ori_accel", "double", (), "rad/s^2, at start, stop and fine points"),
    Field("max_accel", "double", (), "m/s^2, at start, stop and fine points"),
    Field("seed_compatible", "int"),
    Field("seed_tstep", "double", (), "s: Appendix C's Tstep, the sampling period (its blends start one step late)"),
))
PATH = Struct("gt_path", (
    Field("n_pieces", "int"),
    Field("total_time", "double"),
    Field("clipped_zones", "int", (), "zones cut to half the shorter neighbouring segment"),
    Field("slowed_moves", "int", (), "moves slowed to start or stop within the accelerations"),
    Field("skipped_moves", "int", (), "moves repeating the pose before them"),
    Field("start_time", "double", ("PATH_MAX_PIECES",)),
    Field("duration", "double", ("PATH_MAX_PIECES",)),
    Field("start", "double", ("PATH_MAX_PIECES", 5)),
    Field("velocity", "double", ("PATH_MAX_PIECES", 5)),
    Field("move", "int", ("PATH_MAX_PIECES",), "index of the move each piece heads for"),
    Field("blend", "double", ("PATH_MAX_PIECES",), "half-width of the blend between piece j and j + 1"),
    Field("seed_compatible", "int", (), "then Appendix C's tables below"),
    Field("seed_tstep", "double"),
    Field("n_points", "int"),
    Field("n_moves", "int"),
    Field("tpoint", "double", ("PATH_MAX_POINTS",)),
    Field("tzone", "double", ("PATH_MAX_POINTS",)),
    Field("tcp", "double", ("PATH_MAX_POINTS", 5)),
), "A planned path, owned by the caller (no allocation).")
DYNAMICS = Struct("gt_dynamics", (
    Field("beta", "double", (), "rad: the IK's beta at the pose"),
    Field("q", "double", (5,), "q1..q5, m"),
    Field("beta_dot", "double", (), "rad/s"),
    Field("q_dot", "double", (5,), "m/s"),
    Field("beta_ddot", "double", (), "rad/s^2"),
    Field("q_ddot", "double", (5,), "m/s^2"),
    Field("force", "double", (5,), "N at each actuator q1..q5: what the mechanism (carts, links, platform, gravity) "
          "needs, without the drive"),
), "The inverse dynamics at a pose (gt_inverse_dynamics): the IK solution, the dependent rates and "
   "accelerations, and the actuator forces.")
STRUCTS = {"gantrytau.h": (SOLUTION, DYNAMICS), "gantrytau_path.h": (PATH_OPTIONS, PATH), "gantrytau_batch.h": ()}
POOL = Opaque("gt_pool", "Worker threads kept between batch calls, in memory the caller owns (gt_pool_size, "
                         "gt_pool_start).")
OPAQUES = {"gantrytau.h": (), "gantrytau_path.h": (), "gantrytau_batch.h": (POOL,)}

_LINK_OUT = Param("link", "int", pointer=True)


def _rows(name, size, const=False, type_="double"):
    """An array of n rows (the batch functions' poses and outputs)."""
    return Param(name, type_, ("", size) if size else ("",), const=const)


_N = Param("n", "int")
_POOL = Param("pool", "gt_pool", pointer=True)
_THREADS = Param("threads", "int")
_STATUS_ROWS = _rows("status", 0, type_="gt_status")
_LINK_ROWS = _rows("link", 0, type_="int")
FUNCTIONS = {
    "gantrytau.h": (
        Function("gt_ik_all", "gt_status", (_pose(), Param("solutions", "gt_solution", ("MAX_SOLUTIONS",)),
                                             Param("count", "int", pointer=True), _LINK_OUT),
                 "Every real solution: each real beta root with both cart-1 and cart-2 choices where they "
                 "exist, sorted by beta, then mode."),
        Function("gt_ik", "gt_status", (_pose(), Param("mode", "int"), Param("solution", "gt_solution", pointer=True),
                                         _LINK_OUT),
                 "Principal solution of the mode: of its complete solutions with |beta| < pi/2, one inside the limits "
                 "first, then the smallest |beta|, a tie within GT_PRINCIPAL_TIE_BETA to beta > 0 (docs/model.md#roots)."),
        Function("gt_ik_track", "gt_status",
                 (_pose(), Param("mode", "int"), Param("beta_previous", "double"),
                  Param("solution", "gt_solution", pointer=True), _LINK_OUT),
                 "Tracking: the root nearest to beta_previous, by Newton from it; full solve if that fails. "
                 "beta_previous may be any finite angle (it is wrapped into (-pi, pi] first)."),
        Function("gt_beta_roots", "gt_status",
                 (_pose(), Param("beta", "double", ("MAX_BETA_ROOTS",)), Param("q3", "double", ("MAX_BETA_ROOTS",)),
                  Param("count", "int", pointer=True)),
                 "The real beta roots (rad, sorted) with q3 of each, polished on the D and E equations."),
        Function("gt_jacobians", "gt_status",
                 (_pose(), Param("solution", "gt_solution", pointer=True, const=True), Param("j5x5", "double", (25,)),
                  Param("j5x6", "double", (30,))),
                 "Jacobians at an IK solution of pose5: J5x5 = dq/d(X,Y,Z,alpha,gamma) and the seed's "
                 "J5x6 = dq/d(X,Y,Z,alpha,beta,gamma), row-major, rows q1..q5. Either output may be NULL."),
        Function("gt_link_velocities", "gt_status",
                 (_pose(), Param("solution", "gt_solution", pointer=True, const=True), _pose("rates5"),
                  Param("beta_dot", "double", pointer=True), Param("q_dot", "double", (5,)),
                  Param("platform_joint_velocity", "double", (18,)), Param("base_joint_velocity", "double", (18,)),
                  Param("link_angular_velocity", "double", (18,)), Param("link_length_rate", "double", (6,))),
                 "Inverse velocity kinematics at an IK solution of pose5 for the pose rates rates5 = (dX/dt, "
                 "dY/dt, dZ/dt in m/s, d(alpha)/dt, d(gamma)/dt in rad/s; held to GT_MAX_LENGTH and GT_MAX_ANGLE "
                 "as a pose): d(beta)/dt (from links D and E), q_dot (q1..q5), and for links A..F (row-major 6x3) "
                 "the platform and base joint velocities, the angular velocity (u x du/dt) / |u|^2 of the link "
                 "vector u = Kp - Kb (no spin about the link's own axis) and the length rate (6; 0 for A, B, D, E, "
                 "q4_dot, q5_dot for C, F). GT_SINGULAR as gt_jacobians. Any output may be NULL."),
        Function("gt_fk", "gt_status",
                 (Param("q", "double", (5,), const=True), Param("guess6", "double", (6,), const=True),
                  Param("pose6", "double", (6,)), Param("iterations", "int", pointer=True)),
                 "Forward kinematics: pose6 from q by Newton on the six constraints. guess6 may be NULL "
                 "(then the home pose). iterations may be NULL."),
        Function("gt_constraints", "gt_status",
                 (_pose("pose6", 6), Param("q", "double", (5,), const=True), Param("phi", "double", (6,)),
                  Param("dphi_dpose", "double", (36,)), Param("dphi_dq", "double", (30,))),
                 "Constraint residuals and Jacobians at (pose6, q): Phi (A..F), dPhi/dpose6 (6x6), dPhi/dq "
                 "(6x5), row-major. Any output may be NULL."),
        Function("gt_limit_margins", "gt_status",
                 (_pose(), Param("solution", "gt_solution", pointer=True, const=True),
                  Param("margins", "double", ("LIMIT_COUNT",)), Param("limit", "int", pointer=True)),
                 "The margin of every limit (gt_limit order) at an IK solution of pose5: positive inside, "
                 "negative past it. m for actuator ranges (to the nearer end) and overlaps (the clearance: "
                 "distance minus radii), rad for cones (max_angle minus the deflection). Returns the verdict, "
                 "as gt_ik would: GT_OK, GT_JOINT_LIMIT or GT_COLLISION, and in *limit (may be NULL) the first "
                 "limit broken in gt_limit order (an exempt pair's overlap is measured, never broken), "
                 "GT_LIMIT_NONE when none."),
        Function("gt_inverse_dynamics", "gt_status",
                 (_pose(), _pose("rates5"), _pose("accels5"), Param("mode", "int"),
                  Param("inertial", "double", (21,), const=True), Param("tubes", "double", (4,), const=True),
                  Param("gravity", "double", (3,), const=True), Param("result", "gt_dynamics", pointer=True),
                  _LINK_OUT),
                 "Inverse dynamics at pose5 (docs/model.md#dynamics): gt_ik's principal solution of the mode (its "
                 "status and *link when it fails), then as gt_inverse_dynamics_at. rates5 and accels5 are the "
                 "time derivatives of (X, Y, Z, alpha, gamma), m/s and rad/s (|.| <= GT_MAX_RATE), m/s^2 and "
                 "rad/s^2 (|.| <= GT_MAX_ACCEL). inertial: the 21 inertial parameters (cart masses 1..3, link "
                 "masses A, B, D, E, tube masses C outer, C inner, F outer, F inner, platform mass, first moment "
                 "m c (3, platform frame, from the TCP) and inertia about the TCP Ixx, Iyy, Izz, Ixy, Ixz, Iyz), "
                 "|.| <= GT_MAX_INERTIAL; tubes: the lengths of C's outer tube, C's inner rod, F's (m, |.| <= "
                 "GT_MAX_LENGTH); gravity (m/s^2, world frame, |.| <= GT_MAX_GRAVITY): arguments, so a payload "
                 "changes at run time. link may be NULL. On failure *result is zeroed."),
        Function("gt_inverse_dynamics_at", "gt_status",
                 (_pose(), Param("solution", "gt_solution", pointer=True, const=True), _pose("rates5"),
                  _pose("accels5"), Param("inertial", "double", (21,), const=True),
                  Param("tubes", "double", (4,), const=True), Param("gravity", "double", (3,), const=True),
                  Param("result", "gt_dynamics", pointer=True)),
                 "Inverse dynamics at an IK solution of pose5 (no IK): GT_SINGULAR where gt_jacobians is, and "
                 "where a pivot of the 6x6 constraint system in (beta, q) or of J5x5^T falls to "
                 "GT_SINGULAR_DETERMINANT; the dependent rates and accelerations z_dep' = -Phi_dep^-1 Phi_x x', "
                 "z_dep'' = -Phi_dep^-1 (Phi_x x'' + gamma); the force f = Q_q + J5x5^-T (Q_x + dbeta/dx^T "
                 "Q_beta) from the bodies' generalized forces Q_z. Arguments as gt_inverse_dynamics'; the "
                 "solution's beta and q are copied into *result."),
        Function("gt_inverse_dynamics_regressor_at", "gt_status",
                 (_pose(), Param("solution", "gt_solution", pointer=True, const=True), _pose("rates5"),
                  _pose("accels5"), Param("tubes", "double", (4,), const=True),
                  Param("gravity", "double", (3,), const=True), Param("regressor", "double", (105,))),
                 "The regressor Y (5 x 21, row-major: rows q1..q5, columns the inertial parameters in "
                 "gt_inverse_dynamics' order) at an IK solution of pose5, force = Y inertial: linear in the "
                 "masses, for their identification. Statuses and the other arguments as "
                 "gt_inverse_dynamics_at's; zeroed on failure."),
        Function("gt_forward_dynamics", "gt_status",
                 (Param("guess6", "double", (6,), const=True), Param("q", "double", (5,), const=True),
                  Param("q_dot", "double", (5,), const=True), Param("tau", "double", (5,), const=True),
                  Param("inertial", "double", (21,), const=True), Param("tubes", "double", (4,), const=True),
                  Param("gravity", "double", (3,), const=True), Param("rotor_inertia", "double", (5,), const=True),
                  Param("viscous", "double", (5,), const=True), Param("coulomb", "double", (5,), const=True),
                  Param("v_band", "double"), Param("gain", "double", (5,), const=True),
                  Param("pose6", "double", (6,)), Param("q_ddot", "double", (5,)), Param("m_q", "double", (25,)),
                  Param("b_q", "double", (5,))),
                 "Forward dynamics in actuator space with the drive (docs/model.md#dynamics; "
                 "gantrytau/dynamics/forward.py): pose6 by gt_fk from guess6 (NULL: the home pose; its status "
                 "when FK fails), its angles continuous with the guess's; x_dot = J5x5^-1 q_dot (GT_SINGULAR "
                 "where gt_jacobians is); f = A x_ddot + c and q_ddot = J5x5 x_ddot + a0 from six "
                 "gt_inverse_dynamics_at calls (c, a0 at x_ddot = 0; A's columns at zero rates and gravity); "
                 "M_q = A J5x5^-1 (kg), b_q = c - M_q a0 (N); then the drive's law (M_q + diag(rotor_inertia "
                 "gain^2)) q_ddot = gain tau - viscous q_dot - coulomb tanh(q_dot / v_band) - b_q. q (m), q_dot "
                 "(m/s, |.| <= GT_MAX_RATE), tau (N m at the motors), inertial, tubes, gravity as "
                 "gt_inverse_dynamics'; the drive per actuator: rotor_inertia (kg m^2), viscous (N s/m), "
                 "coulomb (N), all >= 0, gain n = 2 pi belt_ratio / lead (rad/m, > 0), v_band (m/s, > 0), all "
                 "at most GT_MAX_INERTIAL (else GT_INVALID_INPUT, as |tau| beyond it). Out: pose6, q_ddot "
                 "(m/s^2), and M_q (5x5 row-major, the mechanism's, without the rotors) and b_q, which may be "
                 "NULL. On failure every output is zeroed."),
        Function("gt_geometry_hash", "const char *", (),
                 "GT_GEOMETRY_HASH: the hash of the geometry compiled in, to check it against the one in use."),
        Function("gt_status_name", "const char *", (Param("status", "gt_status"),), "The status's name, e.g. \"ok\"."),
        Function("gt_link_name", "const char *", (Param("link", "int"),), "\"A\"..\"F\", \"D/E\", or \"\"."),
        Function("gt_limit_name", "const char *", (Param("limit", "int"),),
                 "\"q1\"..\"q5\", \"A_base\"..\"F_platform\" (cones), \"A-B\"..\"E-F\", \"A-platform\"..\"F-platform\" "
                 "(overlaps), or \"\"."),
    ),
    "gantrytau_path.h": (
        Function("gt_path_plan", "gt_status",
                 (Param("moves", "double", ("", 7), const=True), Param("n_moves", "int"), Param("loops", "int"),
                  Param("options", "gt_path_options", pointer=True, const=True),
                  Param("path", "gt_path", pointer=True)),
                 "Plan moves[n_moves][7] repeated `loops` times (then back to the first move when loops >= 2). "
                 "GT_INVALID_INPUT for a NULL argument, fewer than 2 moves, loops < 1, a value out of range "
                 "(X, Y, Z beyond GT_MAX_LENGTH, alpha, gamma beyond GT_MAX_ANGLE, vel, zone, options, "
                 "seed_tstep outside GT_PATH_MAX_RATE's range, NaN, inf), a speed of 0 where one is needed, "
                 "or a move too short to time (its duration, velocity or blend acceleration not finite and "
                 "positive); GT_TOO_MANY_POINTS past GT_PATH_MAX_POINTS. On GT_OK every time, velocity and "
                 "acceleration of the plan is finite."),
        Function("gt_path_evaluate", "gt_status",
                 (Param("path", "gt_path", pointer=True, const=True), Param("t", "double"),
                  Param("pose", "double", (5,)), Param("velocity", "double", (5,)),
                  Param("acceleration", "double", (5,)), Param("move", "int", pointer=True)),
                 "pose, velocity, acceleration (X, Y, Z, alpha, gamma; SI) at time t; any output may be NULL. "
                 "*move (may be NULL) gets the index of the move being headed for. GT_INVALID_INPUT (outputs "
                 "zeroed) for a NULL path, a non-finite t, or a path not planned by gt_path_plan (counts out of "
                 "range, or values that give a non-finite output)."),
    ),
}

_BATCH_RULES = ("Returns GT_OK when it ran, with each pose's own status in status[i] (as the single-pose "
                "function's); GT_INVALID_INPUT, writing nothing, for n < 0, threads < 0 or a NULL array that "
                "may not be NULL.")
_IN_ORDER_RULES = _BATCH_RULES.replace(", threads < 0", "")  # the trajectories: no threads
_THREAD_RULES = ("threads <= 1 runs in the caller, with no allocation; more share the poses, a chunk at a "
                 "time, between the caller and threads - 1 POSIX threads (at most GT_BATCH_MAX_THREADS), and "
                 "the results are the same for any thread count.")
FUNCTIONS["gantrytau_batch.h"] = (
    Function("gt_ik_batch", "gt_status",
             (_rows("poses", 5, const=True), _N, Param("mode", "int"), _THREADS, _rows("solutions", 0, type_="gt_solution"),
              _STATUS_ROWS, _LINK_ROWS),
             "gt_ik of each of poses[n][5] into solutions[i], status[i], link[i]. " + _THREAD_RULES + " "
             + _BATCH_RULES),
    Function("gt_ik_all_batch", "gt_status",
             (_rows("poses", 5, const=True), _N, _THREADS, _rows("solutions", "MAX_SOLUTIONS", type_="gt_solution"),
              _rows("count", 0, type_="int"), _STATUS_ROWS, _LINK_ROWS),
             "gt_ik_all of each pose into solutions[i][0..count[i]-1]. " + _THREAD_RULES + " " + _BATCH_RULES),
    Function("gt_ik_track_batch", "gt_status",
             (_rows("poses", 5, const=True), _N, Param("mode", "int"), Param("beta_start", "double"),
              _rows("solutions", 0, type_="gt_solution"), _STATUS_ROWS, _LINK_ROWS),
             "gt_ik_track along a trajectory: pose i starts from the beta of the last pose solved before it "
             "(pose 0 from beta_start). In the caller, one pose after the other. " + _IN_ORDER_RULES),
    Function("gt_jacobians_batch", "gt_status",
             (_rows("poses", 5, const=True), _rows("solutions", 0, const=True, type_="gt_solution"), _N, _THREADS,
              _rows("j5x5", 25), _rows("j5x6", 30), _STATUS_ROWS),
             "gt_jacobians of each pose at its solution (from gt_ik_batch). Either output may be NULL. "
             + _THREAD_RULES + " " + _BATCH_RULES),
    Function("gt_fk_track_batch", "gt_status",
             (_rows("q", 5, const=True), _N, Param("guess6", "double", (6,), const=True), _rows("poses6", 6),
              _rows("iterations", 0, type_="int"), _STATUS_ROWS),
             "gt_fk along a trajectory: q[i] starts from the pose of the last q solved before it (q[0] from "
             "guess6, or the home pose when it is NULL). iterations may be NULL. In the caller, one after the "
             "other. " + _IN_ORDER_RULES),
    Function("gt_limit_margins_batch", "gt_status",
             (_rows("poses", 5, const=True), _rows("solutions", 0, const=True, type_="gt_solution"), _N, _THREADS,
              _rows("margins", "LIMIT_COUNT"), _STATUS_ROWS),
             "gt_limit_margins of each pose at its solution (from gt_ik_batch). " + _THREAD_RULES + " "
             + _BATCH_RULES),
    Function("gt_constraints_batch", "gt_status",
             (_rows("poses6", 6, const=True), _rows("q", 5, const=True), _N, _THREADS, _rows("phi", 6),
              _rows("dphi_dpose", 36), _rows("dphi_dq", 30), _STATUS_ROWS),
             "gt_constraints of each (poses6[i], q[i]). Any output but status may be NULL. " + _THREAD_RULES + " "
             + _BATCH_RULES),
)
_POOL_RULES = ("on the pool's threads (its workers and the caller), which serve one batch at a time: a call "
               "made while another runs on the pool starts threads of its own, as with threads. The same "
               "results as on any thread count. GT_INVALID_INPUT, writing nothing, also for a NULL pool.")


def _pooled(function: Function) -> Function:
    """The batch function on a pool's threads: gt_pool_<name>(pool, ...), without threads."""
    return Function("gt_pool_" + function.name[3:], function.returns,
                    (_POOL, *(p for p in function.params if p != _THREADS)),
                    f"{function.name} {_POOL_RULES}")


FUNCTIONS["gantrytau_batch.h"] += (
    Function("gt_pool_size", "gt_status", (Param("threads", "int"), Param("bytes", "int", pointer=True)),
             "*bytes: the memory a pool of threads (at most GT_BATCH_MAX_THREADS) takes. GT_INVALID_INPUT, "
             "*bytes 0, for threads < 1; GT_INVALID_INPUT for a NULL bytes."),
    Function("gt_pool_start", "gt_status", (_POOL, Param("bytes", "int"), Param("threads", "int")),
             "Makes a pool in the caller's memory (bytes of it, aligned for any scalar; gt_pool_size) and starts "
             "its threads - 1 worker threads (threads at most GT_BATCH_MAX_THREADS), kept asleep between the "
             "batch calls on it (gt_pool_ik_batch, ...), which then do not pay for starting threads: tens of "
             "microseconds each, a tenth of a 1000-pose batch. On Linux each worker is held to one CPU other "
             "than its caller's, the next ones after the caller's, chosen again at a batch whose caller is on "
             "another CPU than the last one's. A worker that cannot be started is not an error: the pool has "
             "fewer (even none), and the caller takes their share. GT_INVALID_INPUT, starting nothing, for "
             "threads < 1, a NULL or misaligned pool, fewer bytes than gt_pool_size gives, or when its mutexes "
             "cannot be made. Start a pool once; a forked child may neither use nor stop its parent's."),
    Function("gt_pool_stop", "gt_status", (_POOL,),
             "Ends a pool's workers, once no call on it runs (and once only; not in a forked child for its "
             "parent's pool); its memory is then the caller's again. GT_INVALID_INPUT for NULL."),
    *(_pooled(f) for f in FUNCTIONS["gantrytau_batch.h"] if _THREADS in f.params),
)

HEADERS = {
    "gantrytau.h": """Gantry-Tau 5-DoF kinematics: inverse kinematics, Jacobians, forward kinematics.

C99, no allocation, no global mutable state, no I/O, bounded loops. Geometry is compiled in.
Every function returns a gt_status. Outputs are never NaN or inf (on failure they are
zeroed), and GT_OK means they satisfy their equations (the IK: all six link equations, to
better than 1e-9 m). GT_INVALID_INPUT: NaN or inf, a length (X, Y, Z, q) beyond
GT_MAX_LENGTH m, an angle (alpha, gamma, an input beta) beyond GT_MAX_ANGLE rad, a mode
outside 0..7, or NULL for a pointer that may not be NULL.

Limits (the geometry's [limits] table; none when it has none): the IK checks every solution
against the actuator ranges, the joint cones and the collision model (links as capsules, the
platform's hub as a sphere about the TCP), in gt_limit order. A solution that breaks one is
not GT_OK but GT_JOINT_LIMIT or GT_COLLISION: gt_ik and gt_ik_track zero it as any failure,
but for solution->limit naming the first broken limit and solution->excess by how much.
gt_ik_all keeps every solution and marks each so; it is GT_OK when one of them keeps every
limit, else the first one's verdict. gt_limit_margins gives every margin.

Pose5 = (X, Y, Z, alpha, gamma) in m and rad; pose6 = (X, Y, Z, alpha, beta, gamma).
R = Rx(alpha) Rz(gamma) Ry(beta); beta follows from links D and E.
Mode = assembly mode "ba1 ba2 ba3" of the seed (0 = right-hand, 1 = left-hand), encoded as
the integer ba1*4 + ba2*2 + ba3 (so "010" is 2).""",
    "gantrytau_path.h": """Gantry-Tau Cartesian path planner (seed chapter 3, Appendix C): straight moves joined by
parabolic blends in X, Y, Z, alpha, gamma. C99, no allocation, no I/O, bounded loops; the
plan lives in a caller-owned gt_path. The default planner ramps start, stop and fine points
at a bounded acceleration, clips zones to half the shorter neighbouring segment, blends
orientation with position and times pure turns by an orientation speed; seed_compatible
evaluates Appendix C literally. gantrytau/path/planner.py is the same algorithm in Python.

Moves: X, Y, Z (m), alpha, gamma (rad), vel (mm/s), zone (mm), as the seed's moveL.""",
}
HEADERS["gantrytau_batch.h"] = """Gantry-Tau kinematics over arrays of poses: the functions of gantrytau.h, one call for n
poses, each with its own status; optionally on several threads (POSIX threads; the results do
not depend on their number), started by the call or kept in a pool between calls (gt_pool_*).
C99, no allocation (a pool lives in the caller's memory), no I/O; with threads <= 1 bounded
loops and no thread."""
GEOMETRY_HEADER = "gantrytau.h"  # the header that records the geometry's hash
ENUMS = {"gantrytau.h": (("gt_status", "", STATUSES), ("gt_link", "LINK_", LINKS), ("gt_limit", "LIMIT_", LIMITS))}
INCLUDES = {"gantrytau.h": (), "gantrytau_path.h": ("gantrytau.h",), "gantrytau_batch.h": ("gantrytau.h",)}

# ---------------------------------------------------------------- numerical settings


@dataclass(frozen=True)
class Setting:
    name: str         # without the GT_ prefix
    value: float | int
    doc: str
    c_value: str = ""  # when C spells it otherwise (in terms of <float.h>)


EPSILON = 2.220446049250313e-16  # DBL_EPSILON
# The pose's cosines and sines on |x| <= pi/4 (gt_cos_sin, solver._cos_sin): the polynomials of
# FreeBSD's msun, S1..S6 of k_sin.c and C1..C6 of k_cos.c (Copyright (C) 1993 by Sun Microsystems,
# Inc. All rights reserved. Developed at SunSoft, a Sun Microsystems, Inc. business. Permission to
# use, copy, modify, and distribute this software is freely granted, provided that this notice is
# preserved.)
MSUN_SIN = (-1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04,
            2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10)
MSUN_COS = (4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
            -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11)
SETTINGS = (
    Setting("INVERSE_FLOOR", 1e-300, "below this a kernel's guarded reciprocal returns 0; callers check the pivot"),
    Setting("ROOT_MAX_ITERATIONS", 60, "safeguarded Halley per root: bisection alone needs ~55"),
    Setting("ROOT_CLUSTER", 1e-11, "an interval narrower than this with sign changes is one (multiple) root"),
    Setting("ROOT_TOUCH", 64.0 * EPSILON, "relative size below which a Bernstein coefficient or value is zero",
            "(64.0 * DBL_EPSILON)"),
    Setting("SUBDIVISION_STACK", 48, "pieces pending in the Bernstein subdivision"),
    Setting("SUBDIVISION_MAX_STEPS", 400, "pieces examined at most"),
    Setting("POLISH_MAX_ITERATIONS", 8, "Newton on the D, E equations per root"),
    Setting("POLISH_FINAL_STEP", 1e-8, "rad or m: a Newton step this small may be the last, if the rate of the steps before says so"),
    Setting("POLISH_ROUNDING", 1e-17, "rad or m: the error a last step may leave (s^3 / s0^2 for steps s0, s)"),
    Setting("LENGTH_TOLERANCE", 1e-11, "m: a polished root must satisfy D and E to this"),
    Setting("ROOT_MERGE", 1e-9, "rad: roots closer than this are one root"),
    Setting("PRINCIPAL_TIE", 1e-6, "in |W|: once a root gives the principal solution, the roots this close to it are "
            "polished too (one of them may be preferred), and no others"),
    Setting("PRINCIPAL_TIE_BETA", 1e-9, "rad: two candidates whose |beta| differ by less are a tie, taken by the sign "
            "of beta (+ first), so that rounding cannot decide the principal solution"),
    Setting("TRACK_MAX_JUMP", 0.25, "rad: a tracking step that moves beta more falls back to a full solve"),
    Setting("SINGULAR_PIVOT", 1e-6, "m: |dPhi_k/dq_k| / 2 below this (Jacobian entries ~1e6) is singular"),
    Setting("SINGULAR_DETERMINANT", 1e-12, "arm-3 (beta, q3) determinant below this is singular"),
    Setting("FK_RESIDUAL_TOLERANCE", 1e-13, "m^2 on |Kp - Kb|^2 - L^2: about 4e-14 m of link length"),
    Setting("FK_MAX_STEP", 0.2, "m or rad: a longer Newton step is cut back (far away Newton overshoots)"),
    Setting("MAX_RATE", 100.0, "m/s, rad/s: |rate| of a pose (X, Y, Z, alpha, gamma) the inverse dynamics takes; "
            "beyond it a unit error, GT_INVALID_INPUT"),
    Setting("MAX_ACCEL", 1.0e4, "m/s^2, rad/s^2: |acceleration| of a pose the inverse dynamics takes; beyond it "
            "GT_INVALID_INPUT"),
    Setting("MAX_INERTIAL", 1.0e6, "kg, kg m, kg m^2: |inertial parameter| the inverse dynamics takes"),
    Setting("MAX_GRAVITY", 1.0e3, "m/s^2: |gravity component| the inverse dynamics takes"),
    Setting("FK_FINAL_RATE", 1e-2, "residual ratio below which FK trusts Newton's quadratic rate to predict the next residual"),
    *(Setting(f"SIN_{k}", value, f"sin x = x + x^3 (S1 + x^2 (S2 + ...)) on |x| <= pi/4: S{k} of FreeBSD msun k_sin.c")
      for k, value in enumerate(MSUN_SIN, 1)),
    *(Setting(f"COS_{k}", value, f"cos x = 1 - x^2/2 + x^4 (C1 + x^2 (C2 + ...)) on |x| <= pi/4: C{k} of FreeBSD msun "
              "k_cos.c") for k, value in enumerate(MSUN_COS, 1)),
)
SETTING = {s.name: s.value for s in SETTINGS}
