"""The kernels of the general 3-DoF configuration (seed section 2.2.2): the real machine with the
telescopic links C and F locked at their locked lengths.

With B || C and D || F (the default geometry; docs/model.md#three-dof) locking C and F keeps the platform at
alpha = gamma = 0, so the 3-DoF model is the 5-DoF one there: the same constraints with
cos(alpha) = cos(gamma) = 1 and sin(alpha) = sin(gamma) = 0 substituted before the CSE. The
IK kernels keep the 5-DoF names and arguments (the solver runs over them unchanged; the angle
entries of the pose argument are simply not read), and two kernels are the 3-DoF model's own:
the 3x3 Jacobian dq/d(X, Y, Z) (beta implicit through links D and E, as the 5x5) and the
constraints of A, B, D, E in (X, Y, Z, beta) that forward kinematics from q1..q3 solves.

Seed 2.2.2 finds beta from an auxiliary link and platform joints 120 degrees apart (eq.
2.23-2.28), which the Appendix A offsets do not have (docs/model.md#erratum-9); here beta comes from the
exact W polynomial, as in the 5-DoF model.
"""
from __future__ import annotations

import sympy as sp

from gantrytau.model.geometry import Geometry

from gantrytau.derive import symbolic_model as model
from gantrytau.derive.kernel_expressions import (TRIG_POSE, TRIG_POSE_BETA, Kernel, _d, actuators_kernel, arm3_coefficients_kernel, arm3_kernel,
                      joints_kernel, safe_inverse, scalar, vector, w_poly_kernel)
from gantrytau.derive.symbolic_model import X, Y, Z, beta, ca, cg, q1, q2, q3, sa, sg

# alpha = gamma = 0: what locking C and F leaves of the platform orientation
LOCKED_ORIENTATION = {ca: sp.Integer(1), sa: sp.Integer(0), cg: sp.Integer(1), sg: sp.Integer(0)}
POSE3 = (X, Y, Z)
UNKNOWNS = (X, Y, Z, beta)          # what FK from q1..q3 solves for
FK_LINKS = ("A", "B", "D", "E")     # the constraints it solves (C and F follow from the locking)


def _locked(expr):
    return model.to_trig_symbols(expr).xreplace(LOCKED_ORIENTATION)


def specialised(kernel: Kernel, doc_prefix: str = "3-DoF (alpha = gamma = 0): ") -> Kernel:
    """The kernel with alpha = gamma = 0 substituted into every output."""
    outputs = tuple(type(output)(output.name, tuple(v.xreplace(LOCKED_ORIENTATION) for v in output.values))
                    for output in kernel.outputs)
    return Kernel(kernel.name, doc_prefix + kernel.doc, kernel.inputs, outputs)


def jacobian3_kernel(geometry: Geometry) -> Kernel:
    """dq/d(X, Y, Z) for q1, q2, q3 (links A, B, D), with d(beta)/d(X, Y, Z) from D and E."""
    phi = {name: model.constraint(geometry, name) for name in "ABDE"}
    pivots = {"A": _d(phi["A"], q1), "B": _d(phi["B"], q2), "D": _d(phi["D"], q3)}
    inverse = {name: safe_inverse(_locked(p)) for name, p in pivots.items()}
    dd_b, de_b = _d(phi["D"], beta), _d(phi["E"], beta)
    dd_q, de_q = _d(phi["D"], q3), _d(phi["E"], q3)
    det = _locked(dd_b * de_q - dd_q * de_b)
    rows = {"A": [], "B": [], "D": []}
    for var in POSE3:
        dbeta = _locked(-(_d(phi["D"], var) * de_q - dd_q * _d(phi["E"], var))) * safe_inverse(det)
        for name in rows:
            rows[name].append(-(_locked(_d(phi[name], var)) + _locked(_d(phi[name], beta)) * dbeta) * inverse[name])
    return Kernel(
        name="jacobian3",
        doc="3-DoF J3x3 = dq/d(X, Y, Z) for q1, q2, q3, row-major; the pivot of each actuator's constraint "
            "(pivot_a = dPhiA/dq1, pivot_b = dPhiB/dq2, pivot_d = dPhiD/dq3) and the arm-3 (beta, q3) determinant.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3))),
        outputs=(vector("j3x3", (e for name in "ABD" for e in rows[name])),
                 *(scalar(f"pivot_{n.lower()}", _locked(pivots[n])) for n in "ABD"),
                 scalar("arm3_determinant", det)),
    )


def constraints3_kernel(geometry: Geometry) -> Kernel:
    """Phi of A, B, D, E and their derivatives in (X, Y, Z, beta): forward kinematics from q1..q3."""
    phi = [model.constraint(geometry, name) for name in FK_LINKS]
    dphi = [_locked(_d(p, var)) for p in phi for var in UNKNOWNS]
    return Kernel(
        name="constraints3",
        doc="3-DoF Phi (A, B, D, E) and dPhi/d(X, Y, Z, beta) (4x4, row-major) for forward kinematics from q1..q3.",
        inputs=(("pose", TRIG_POSE_BETA), ("q", (q1, q2, q3))),
        outputs=(vector("phi", tuple(_locked(p) for p in phi)), vector("dphi", dphi)),
    )


def all_kernels_3dof(geometry: Geometry) -> list[Kernel]:
    """The IK kernels of the 5-DoF model specialised, then the 3-DoF model's own."""
    return [specialised(w_poly_kernel(geometry)), specialised(arm3_coefficients_kernel(geometry)), arm3_kernel(geometry),
            specialised(actuators_kernel(geometry)), jacobian3_kernel(geometry), constraints3_kernel(geometry),
            specialised(joints_kernel(geometry))]


__all__ = ["LOCKED_ORIENTATION", "POSE3", "TRIG_POSE", "all_kernels_3dof", "specialised"]
