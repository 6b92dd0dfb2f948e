"""The kernels' pose argument and the angles in it, as the C runtime keeps them
(runtime/c/gantrytau.c: gt_wrap_angle, gt_cos_sin, gt_trig_pose, gt_trig_with_beta,
gt_rotate_pair, gt_rotate), operation for operation: the Python twin's and the model check's.

trig = (X, Y, Z, cos alpha, sin alpha, cos gamma, sin gamma, cos beta, sin beta): every generated
kernel takes it (derive/kernel_expressions.TRIG_POSE_BETA); PythonSolver refuses a kernels module
whose POSE_* layout is another.
"""
import math

from gantrytau.core.abi import SETTING

POSE_LAYOUT = ("X", "Y", "Z", "ca", "sa", "cg", "sg", "cb", "sb")
POSE_X, POSE_Y, POSE_Z, POSE_CA, POSE_SA, POSE_CG, POSE_SG, POSE_CB, POSE_SB = range(len(POSE_LAYOUT))

SIN = tuple(SETTING[f"SIN_{k}"] for k in range(1, 7))
COS = tuple(SETTING[f"COS_{k}"] for k in range(1, 7))


def wrap_angle(angle):
    """Angle into (-pi, pi], as C's gt_wrap_angle."""
    wrapped = angle
    if wrapped > math.pi:
        wrapped -= 2.0 * math.pi
    elif wrapped <= -math.pi:
        wrapped += 2.0 * math.pi
    if -math.pi < wrapped <= math.pi:
        return wrapped
    wrapped = math.fmod(angle, 2.0 * math.pi)
    if wrapped > math.pi:
        wrapped -= 2.0 * math.pi
    if wrapped <= -math.pi:
        wrapped += 2.0 * math.pi
    return wrapped


def cos_sin(x, _s=SIN, _c=COS, _quarter_turn=0.25 * math.pi):
    """(cos x, sin x) as C's gt_cos_sin, operation for operation: msun's polynomials on |x| <= pi/4
    (below 1 ulp), math's elsewhere. (The coefficients are bound as defaults, local names, so
    that a call does not look each one up as a global.)"""
    if not abs(x) <= _quarter_turn:
        return math.cos(x), math.sin(x)
    if abs(x) < 7.450580596923828e-09:  # 2^-27: x^2 / 2 below half an ulp of 1 - 2^-53; sin(-0) = -0
        return 1.0, x
    z = x * x
    w = z * z
    rs = _s[1] + z * (_s[2] + z * _s[3]) + z * w * (_s[4] + z * _s[5])
    rc = z * (_c[0] + z * (_c[1] + z * _c[2])) + w * w * (_c[3] + z * (_c[4] + z * _c[5]))
    half_z = 0.5 * z
    one_less = 1.0 - half_z
    return one_less + (((1.0 - one_less) - half_z) + z * rc), x + z * x * (_s[0] + z * rs)


def trig_pose(pose5, beta):
    """trig of pose5 = (X, Y, Z, alpha, gamma) and beta, as C's gt_trig_pose."""
    return [pose5[0], pose5[1], pose5[2], *cos_sin(pose5[3]), *cos_sin(pose5[4]), *cos_sin(beta)]


def trig_with_beta(pose_trig, cb, sb):
    """The pose's part of trig with beta's cosine and sine (cb, sb), as C's gt_trig_with_beta."""
    return list(pose_trig[:POSE_CB]) + [cb, sb]


def rotate_pair(trig, at_cos, at_sin, delta):
    """(cos, sin) in trig[at_cos], trig[at_sin] turned by delta, as C's gt_rotate_pair (Taylor
    series below 1e-4 and 1e-2, exact to rounding there)."""
    d2 = delta * delta
    if abs(delta) < 1e-4:
        c, s = 1.0 - 0.5 * d2, delta * (1.0 - d2 * (1.0 / 6.0))
    elif abs(delta) < 1e-2:
        c = 1.0 - 0.5 * d2 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)))
        s = delta * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))))
    else:
        c, s = math.cos(delta), math.sin(delta)
    c0 = trig[at_cos]
    trig[at_cos] = c0 * c - trig[at_sin] * s
    trig[at_sin] = trig[at_sin] * c + c0 * s


def rotate_beta(trig, delta):
    """beta's cosine and sine in trig turned by delta, as C's gt_rotate."""
    rotate_pair(trig, POSE_CB, POSE_SB, delta)
