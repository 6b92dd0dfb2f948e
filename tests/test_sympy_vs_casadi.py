"""The SymPy derivation (what the code is generated from) and the generated kernels themselves,
against CasADi's independent derivation."""
import math

import numpy as np
import pytest
import sympy as sp

from gantrytau.derive import kernel_expressions as sympy_kernels
from gantrytau.derive.casadi_model import casadi_functions
from gantrytau.machine import default_kernels


@pytest.fixture(scope="module")
def casadi_model(geometry):
    return casadi_functions(geometry)


def _lambdified(kernel):
    """A SymPy kernel lambdified as it stands in gantrytau/derive/ (before CSE and printing)."""
    safe = {"safe_inverse": lambda x: 1.0 / x, "safe_sqrt": math.sqrt}
    arguments = [s for _, symbols in kernel.inputs for s in symbols]
    values = [e for _, vs in kernel.outputs for e in vs]
    return sp.lambdify(arguments, values, modules=[safe, "math"])


def _generated(kernel):
    """The generated Python kernel of that name (generated/python/kernels.py: after CSE and
    printing, the code the Python twin runs and the C is printed from), called with the same flat
    arguments and giving the same flat values."""
    function, sizes = getattr(default_kernels, kernel.name), [len(symbols) for _, symbols in kernel.inputs]

    def call(*flat):
        groups, start = [], 0
        for size in sizes:
            groups.append(list(flat[start:start + size]))
            start += size
        return [v for output in function(*groups) for v in (output if isinstance(output, list) else [output])]
    return call


@pytest.fixture(scope="module", params=["sympy", "generated"])
def sympy_model(geometry, request):
    """Our kernels by name: the SymPy expressions themselves, and the code generated from them."""
    make = _lambdified if request.param == "sympy" else _generated
    return {kernel.name: make(kernel) for kernel in sympy_kernels.all_kernels(geometry)}


def _trig(pose5, beta):
    x, y, z, a, g = pose5
    return [x, y, z, math.cos(a), math.sin(a), math.cos(g), math.sin(g), math.cos(beta), math.sin(beta)]


def _relative(a, b):
    a, b = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def test_w_polynomial_coefficients_agree(random_poses, sympy_model, casadi_model):
    worst = 0.0
    for pose in random_poses[:300]:
        ours = sympy_model["w_poly_coefficients"](*_trig(pose, 0.0)[:7])
        theirs = casadi_model["w_poly_coefficients"](pose)
        worst = max(worst, _relative(ours, theirs))
    assert worst <= 1e-12


def test_arm3_coefficients_give_links_d_and_e_at_every_beta(random_poses, sympy_model, casadi_model):
    """arm3_equations from the pose's arm3_coefficients, at betas all round, against CasADi's
    constraints at q3 = X (the default geometry's s' = q3 + o3 - TCP.d3 = q3 - X = 0, where the
    coefficients are taken): Phi_D, Phi_E and their d/dbeta, and
    x = (Phi(s = 0) + 1 - Phi(s = 1)) / 2; in the workspace and 50 m off it."""
    rng = np.random.default_rng(6)
    d, e = "ABCDEF".index("D"), "ABCDEF".index("E")

    def phi(pose, beta, s):
        return np.asarray(casadi_model["phi"]((*pose[:4], beta, pose[4]), [0.0, 0.0, pose[0] + s, 0.0, 0.0])).ravel()

    def x(pose, beta):
        return (phi(pose, beta, 0.0) + 1.0 - phi(pose, beta, 1.0)) / 2.0

    worst = 0.0
    for pose in [*random_poses[:150], *((p[0] + 50.0, *p[1:]) for p in random_poses[150:200])]:
        coefficients = sympy_model["arm3_coefficients"](*_trig(pose, 0.0)[:7])
        for beta in rng.uniform(-math.pi, math.pi, 4):
            ours = sympy_model["arm3_equations"](*coefficients, math.cos(beta), math.sin(beta))
            pose6 = (*pose[:4], beta, pose[4])
            dphi = np.reshape(np.asarray(casadi_model["dphi_dpose"](pose6, [0.0, 0.0, pose[0], 0.0, 0.0])), (6, 6))
            at_0, x_at = phi(pose, beta, 0.0), x(pose, beta)
            theirs = [at_0[d], at_0[e], dphi[d, 4], dphi[e, 4], x_at[d], x_at[e]]
            worst = max(worst, _relative(ours[:6], theirs))
            # d(x)/d(beta) by central differences of CasADi's x (its error ~h^2 and rounding / h)
            h = 1e-5
            dx = (x(pose, beta + h) - x(pose, beta - h)) / (2 * h)
            assert abs(ours[6] - dx[d]) < 1e-8 and abs(ours[7] - dx[e]) < 1e-8
    assert worst <= 1e-12


def test_actuators_and_jacobians_agree(random_poses, c_kinematics, sympy_model, casadi_model):
    worst = {"q": 0.0, "J5x6": 0.0, "J5x5": 0.0}
    for pose in random_poses[:300]:
        for s in c_kinematics.ik(pose, all_solutions=True).solutions:
            signs = [1.0 if s.mode[i] == "1" else -1.0 for i in range(3)]
            trig = _trig(pose, s.beta)
            q_casadi = np.asarray(casadi_model["actuators"](pose, s.beta, signs)).ravel()
            q1, q2, q4, q5, _, _ = sympy_model["actuators"](*trig, signs[0], signs[1], s.q[2])
            worst["q"] = max(worst["q"], _relative([q1, q2, s.q[2], q4, q5], q_casadi))
            values = sympy_model["jacobians"](*trig, *s.q)
            j6, j5 = np.reshape(values[:30], (5, 6)), np.reshape(values[30:55], (5, 5))
            # Where a link is nearly perpendicular to its track, the seed's explicit square root
            # (CasADi's route) loses digits as L^2 / radicand: compare there on that scale.
            conditioning = max(1.0, float(np.max(np.abs(j6))) / 20.0) ** 2
            worst["J5x6"] = max(worst["J5x6"],
                                _relative(j6, casadi_model["jacobian_5x6"](pose, s.beta, signs)) / conditioning)
            worst["J5x5"] = max(worst["J5x5"], _relative(j5, casadi_model["jacobian_5x5"](pose, s.beta, signs)))
    assert worst["q"] <= 1e-12, worst
    # derivative entries reach ~1e2 near a link perpendicular to its track: relative to max(1, |J|)
    assert worst["J5x6"] <= 1e-12 and worst["J5x5"] <= 1e-12, worst


def test_constraints_and_their_jacobians_agree(random_poses, c_kinematics, sympy_model, casadi_model):
    rng = np.random.default_rng(3)
    worst = 0.0
    for pose in random_poses[:300]:
        s = c_kinematics.ik(pose).solutions[0]
        # away from the solution too, so the residuals are not all zero
        pose6 = np.array((*pose[:4], s.beta, pose[4])) + rng.uniform(-0.05, 0.05, 6)
        q = np.array(s.q) + rng.uniform(-0.05, 0.05, 5)
        trig = _trig((pose6[0], pose6[1], pose6[2], pose6[3], pose6[5]), pose6[4])
        values = sympy_model["constraints"](*trig, *q)
        phi, dpose = values[:6], values[6:]
        dq = sympy_model["constraints_dq"](*trig, *q)
        worst = max(worst, _relative(phi, casadi_model["phi"](pose6, q)),
                    _relative(np.reshape(dpose, (6, 6)), casadi_model["dphi_dpose"](pose6, q)),
                    _relative(np.reshape(dq, (6, 5)), casadi_model["dphi_dq"](pose6, q)))
    assert worst <= 1e-12


def test_link_velocities_agree(random_poses, c_kinematics, sympy_model, casadi_model):
    """The link_velocities kernel against CasADi's AD of the joint positions along pose6_dot."""
    rng = np.random.default_rng(4)
    worst = 0.0
    for pose in random_poses[:200]:
        rates = rng.uniform(-0.5, 0.5, 5)
        for s in c_kinematics.ik(pose, all_solutions=True).solutions:
            signs = [1.0 if s.mode[i] == "1" else -1.0 for i in range(3)]
            values = sympy_model["link_velocities"](*_trig(pose, s.beta), *s.q, *rates)
            ours = values[:1 + 5 + 18 * 3 + 6]   # beta_dot, q_dot, the three 6x3, the length rates
            theirs = np.concatenate([np.ravel(np.asarray(v)) for v in
                                     casadi_model["link_velocities"](pose, s.beta, signs, rates)])
            # relative to max(1, the largest velocity); the largest seen is ~2e-12
            worst = max(worst, _relative(ours, theirs))
    assert worst <= 1e-11, worst
