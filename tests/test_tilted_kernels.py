"""The SymPy kernels on a machine with tilted tracks and encoder offsets (issue 27 item 1,
design/general-geometry.md; geometry/tilted_example.toml), against a direct numeric evaluation of
the six tilted constraints in numpy from the geometry's floats (tests/tilted_reference.py):

    Kp = Rx(alpha) Rz(gamma) Ry(beta) p + TCP,  Kb = b + (q_cart + o_cart) d_cart,
    Phi = |Kp - Kb|^2 - L^2,  L_C = q4 + o4,  L_F = q5 + o5.

And the W polynomial's degree and its (1 + W^2) factor at exact rational poses."""
from __future__ import annotations

import math
import random
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from gantrytau.derive import symbolic_model as model
from gantrytau.derive.kernel_expressions import (actuators_kernel, arm3_coefficients_kernel, arm3_kernel,
                                                 constraints_dq_kernel, constraints_kernel, jacobians_kernel,
                                                 joints_kernel, link_velocities_kernel, w_poly_kernel)
from gantrytau.derive.kernel_expressions_3dof import constraints3_kernel
from gantrytau.kinematics.arm3 import deflate_w_poly
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, load_geometry
from tilted_reference import B, D, GEOMETRY, O, brute_force_betas, phi, phis, platform, base

W = sp.Symbol("W")


# --- the kernels as numeric functions -----------------------------------------------------------

_NUMERIC = [{"safe_inverse": lambda x: 1.0 / x, "safe_sqrt": lambda x: math.sqrt(max(x, 0.0))}, "math"]


def compiled(kernel):
    symbols = [s for _, group in kernel.inputs for s in group]
    functions = {o.name: sp.lambdify(symbols, list(o.values), _NUMERIC) for o in kernel.outputs}

    def run(*values):
        return {name: np.array(f(*values), dtype=float) for name, f in functions.items()}
    return run


def trig5(p5):
    x, y, z, a, g = p5
    return [x, y, z, math.cos(a), math.sin(a), math.cos(g), math.sin(g)]


def trig6(p5, b):
    return trig5(p5) + [math.cos(b), math.sin(b)]


@pytest.fixture(scope="module")
def kernels():
    return {k.name: compiled(k) for k in (w_poly_kernel(GEOMETRY), arm3_coefficients_kernel(GEOMETRY),
                                           arm3_kernel(GEOMETRY), actuators_kernel(GEOMETRY),
                                           jacobians_kernel(GEOMETRY), constraints_kernel(GEOMETRY),
                                           constraints_dq_kernel(GEOMETRY), link_velocities_kernel(GEOMETRY),
                                           joints_kernel(GEOMETRY), constraints3_kernel(GEOMETRY))}


def random_poses(seed, count):
    rng = random.Random(seed)
    return [[rng.uniform(0.6, 1.7), rng.uniform(0.70, 0.90), rng.uniform(0.74, 1.10),
             rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25)] for _ in range(count)]


def kernel_betas(kernels, p5):
    coefficients = kernels["w_poly_coefficients"](*trig5(p5))["coefficients"]
    sextic = deflate_w_poly(coefficients)
    betas = []
    for w in np.roots(sextic[::-1]):
        if abs(w.imag) < 1e-7:
            betas.append(2.0 * math.atan(w.real))
    return sorted(betas)


def polished(kernels, p5, b):
    """(beta, s') polished by Newton on the arm-3 equations (the kernels' own, as the solvers)."""
    k = kernels["arm3_coefficients"](*trig5(p5))["coefficients"]
    e = kernels["arm3_equations"](*k, math.cos(b), math.sin(b))
    s = (e["phi_d"][0] - e["phi_e"][0]) / (2 * (e["x_d"][0] - e["x_e"][0]))  # eq. 2.41 in s'
    for _ in range(50):
        e = kernels["arm3_equations"](*k, math.cos(b), math.sin(b))
        # Phi_k(s) = Phi_k(0) + s (s - 2 x_k)
        f = np.array([e["phi_d"][0] + s * (s - 2 * e["x_d"][0]), e["phi_e"][0] + s * (s - 2 * e["x_e"][0])])
        j = np.array([[e["dphi_d_dbeta"][0] - 2 * s * e["dx_d_dbeta"][0], 2 * s - 2 * e["x_d"][0]],
                      [e["dphi_e_dbeta"][0] - 2 * s * e["dx_e_dbeta"][0], 2 * s - 2 * e["x_e"][0]]])
        step = np.linalg.solve(j, -f)
        b, s = b + step[0], s + step[1]
        if max(abs(step)) < 1e-15:
            break
    return math.remainder(b, 2 * math.pi), s


def ik_all(kernels, p5):
    """Every (pose6, q) of the kernels at p5: roots, polish, q3 = s' + q3_at_s0, the actuators."""
    out = []
    shift = kernels["arm3_coefficients"](*trig5(p5))["q3_at_s0"][0]
    for b0 in kernel_betas(kernels, p5):
        b, s = polished(kernels, p5, b0)
        q3 = s + shift
        for s1 in (-1.0, 1.0):
            for s2 in (-1.0, 1.0):
                a = kernels["actuators"](*trig6(p5, b), s1, s2, q3)
                if a["radicand_a"][0] < 0 or a["radicand_b"][0] < 0:
                    continue
                q = [a["q1"][0], a["q2"][0], q3, a["q4"][0], a["q5"][0]]
                out.append((p5[:3] + [p5[3], b, p5[4]], q))
    return out


# --- the tests ----------------------------------------------------------------------------------

def test_the_fixture_is_tilted():
    assert not GEOMETRY.ideal_tracks and not GEOMETRY.tracks_along_x
    names = [o.name for o in arm3_coefficients_kernel(GEOMETRY).outputs]
    assert names == ["coefficients", "q3_at_s0"]
    assert [o.name for o in arm3_coefficients_kernel(load_geometry()).outputs] == ["coefficients"]


def test_constraints_kernels_match_the_direct_model(kernels):
    rng = random.Random(5)
    for p5 in random_poses(1, 6):
        b = rng.uniform(-0.6, 0.6)
        pose6 = p5[:3] + [p5[3], b, p5[4]]
        q = [rng.uniform(-0.5, 1.5) for _ in range(3)] + [rng.uniform(0.9, 1.4) for _ in range(2)]
        out = kernels["constraints"](*trig6(p5, b), *q)
        assert np.allclose(out["phi"], phis(pose6, q), rtol=0, atol=1e-13)
        h = 1e-6
        fd = np.column_stack([(phis([v + h * (i == j) for i, v in enumerate(pose6)], q)
                               - phis([v - h * (i == j) for i, v in enumerate(pose6)], q)) / (2 * h) for j in range(6)])
        assert np.allclose(out["dphi_dpose"].reshape(6, 6), fd, rtol=0, atol=1e-8)
        dq = kernels["constraints_dq"](*trig6(p5, b), *q)["dphi_dq"].reshape(6, 5)
        fd = np.column_stack([(phis(pose6, [v + h * (i == j) for i, v in enumerate(q)])
                               - phis(pose6, [v - h * (i == j) for i, v in enumerate(q)])) / (2 * h) for j in range(5)])
        assert np.allclose(dq, fd, rtol=0, atol=1e-8)
        joints = kernels["joints"](*trig6(p5, b), *q)
        assert np.allclose(joints["base_joints"].reshape(6, 3), [base(q, n) for n in LINK_NAMES], rtol=0, atol=1e-14)
        assert np.allclose(joints["platform_joints"].reshape(6, 3), [platform(pose6, n) for n in LINK_NAMES],
                           rtol=0, atol=1e-14)
        # the 3-DoF constraints at alpha = gamma = 0
        p3 = p5[:3] + [0.0, 0.0]
        c3 = kernels["constraints3"](*trig6(p3, b), *q[:3])["phi"]
        full = phis(p3[:3] + [0.0, b, 0.0], q)
        assert np.allclose(c3, [full[LINK_NAMES.index(n)] for n in "ABDE"], rtol=0, atol=1e-13)


def test_arm3_coefficients_are_the_links_at_s_prime_zero(kernels):
    rng = random.Random(7)
    for p5 in random_poses(2, 5):
        out = kernels["arm3_coefficients"](*trig5(p5))
        tcp = np.array(p5[:3])
        assert out["q3_at_s0"][0] == pytest.approx(tcp @ D[3] - O[3], abs=1e-15)
        for _ in range(3):
            b, s = rng.uniform(-math.pi, math.pi), rng.uniform(-0.3, 0.3)
            e = kernels["arm3_equations"](*out["coefficients"], math.cos(b), math.sin(b))
            pose6 = p5[:3] + [p5[3], b, p5[4]]
            q = [0.0, 0.0, s + out["q3_at_s0"][0], 0.0, 0.0]
            for name, key in (("D", "d"), ("E", "e")):
                # Phi at s' from the s' = 0 values: Phi(s') = Phi(0) + s' (s' - 2 x)
                value = e[f"phi_{key}"][0] + s * (s - 2 * e[f"x_{key}"][0])
                assert value == pytest.approx(phi(pose6, q, name), abs=1e-13)
                # x: (Kp - b) . d3 without the cart position, at s' = 0
                assert e[f"x_{key}"][0] == pytest.approx((platform(pose6, name) - B[name]) @ D[3] - tcp @ D[3],
                                                         abs=1e-14)


@pytest.mark.parametrize("seed", [3, 4])
def test_w_polynomial_roots_match_a_brute_force_scan(kernels, seed):
    for p5 in random_poses(seed, 3):
        found = kernel_betas(kernels, p5)
        polished_betas = sorted(polished(kernels, p5, b)[0] for b in found)
        brute = brute_force_betas(p5)
        assert len(found) == len(brute) > 0
        assert np.allclose(polished_betas, sorted(brute), rtol=0, atol=1e-9)
        assert np.allclose(found, sorted(brute), rtol=0, atol=1e-6)


def test_ik_satisfies_the_six_tilted_constraints(kernels):
    count = 0
    for p5 in random_poses(6, 4):
        for pose6, q in ik_all(kernels, p5):
            count += 1
            assert max(abs(phis(pose6, q))) < 1e-12, (p5, pose6, q)
    assert count >= 16


def test_jacobians_against_finite_differences_of_the_ik(kernels):
    p5 = [1.0, 0.8, 0.9, 0.05, -0.05]
    pose6, q = min(ik_all(kernels, p5), key=lambda sol: abs(sol[0][4]) + 10 * (sol[1][0] < 0))

    def same_branch(p):
        return min(ik_all(kernels, p), key=lambda sol: abs(sol[0][4] - pose6[4]) + sum(abs(a - c) for a, c in zip(sol[1], q)))
    out = kernels["jacobians"](*trig6(p5, pose6[4]), *q)
    j5x5 = out["j5x5"].reshape(5, 5)
    h = 1e-6
    for col in range(5):
        plus = same_branch([v + h * (i == col) for i, v in enumerate(p5)])
        minus = same_branch([v - h * (i == col) for i, v in enumerate(p5)])
        fd = (np.array(plus[1]) - np.array(minus[1])) / (2 * h)
        assert np.allclose(j5x5[:, col], fd, rtol=0, atol=1e-6), (col, j5x5[:, col], fd)
    # the X column is no longer (1, 1, 1, 0, 0) on tilted tracks
    assert max(abs(j5x5[:, 0] - [1, 1, 1, 0, 0])) > 1e-4
    # J5x6 solves the five constraints that fix the actuators at fixed beta
    j5x6 = out["j5x6"].reshape(5, 6)
    dphi_dpose = kernels["constraints"](*trig6(p5, pose6[4]), *q)["dphi_dpose"].reshape(6, 6)
    dphi_dq = kernels["constraints_dq"](*trig6(p5, pose6[4]), *q)["dphi_dq"].reshape(6, 5)
    rows = [LINK_NAMES.index(n) for n in "ABCDF"]
    assert np.allclose(dphi_dpose[rows] + dphi_dq[rows] @ j5x6, 0, atol=1e-12)
    assert out["pivot_c"][0] == pytest.approx(-2 * (q[3] + O[4]))
    assert out["pivot_f"][0] == pytest.approx(-2 * (q[4] + O[5]))
    # the velocities: q_dot = J5x5 . rate, the base joints move along their tracks
    rate = [0.1, -0.05, 0.02, 0.3, -0.2]
    v = kernels["link_velocities"](*trig6(p5, pose6[4]), *q, *rate)
    assert np.allclose(v["q_dot"], j5x5 @ rate, rtol=0, atol=1e-12)
    expected = [v["q_dot"][CART_OF_LINK[n] - 1] * D[CART_OF_LINK[n]] for n in LINK_NAMES]
    assert np.allclose(v["base_joint_velocity"].reshape(6, 3), expected, rtol=0, atol=1e-15)


def test_tracking_along_d3_keeps_beta(kernels):
    p5 = [1.0, 0.8, 0.9, 0.05, -0.05]
    lam = 0.2
    moved = [p5[0] + lam * D[3][0], p5[1] + lam * D[3][1], p5[2] + lam * D[3][2], p5[3], p5[4]]
    first, second = ik_all(kernels, p5), ik_all(kernels, moved)
    betas = sorted({round(s[0][4], 12) for s in first})
    assert np.allclose(betas, sorted({round(s[0][4], 12) for s in second}), atol=1e-11)
    q3_first = sorted({round(s[1][2], 12) for s in first})
    q3_second = sorted({round(s[1][2], 12) for s in second})
    assert np.allclose(np.array(q3_second) - np.array(q3_first), lam, atol=1e-11)


def _rational_pose(rng, flat=False):
    def pair(t):
        t = sp.Rational(t).limit_denominator(10 ** 6)
        return (1 - t ** 2) / (1 + t ** 2), 2 * t / (1 + t ** 2)
    pose = {model.X: sp.Rational(rng.uniform(0.6, 1.7)).limit_denominator(10 ** 6),
            model.Y: sp.Rational(rng.uniform(0.70, 0.90)).limit_denominator(10 ** 6),
            model.Z: sp.Rational(rng.uniform(0.74, 1.10)).limit_denominator(10 ** 6)}
    (ca, sa), (cg, sg) = ((1, 0), (1, 0)) if flat else (pair(math.tan(rng.uniform(-0.25, 0.25) / 2)),
                                                        pair(math.tan(rng.uniform(-0.25, 0.25) / 2)))
    pose.update({model.ca: ca, model.sa: sa, model.cg: cg, model.sg: sg})
    return pose


def _one_plus_w2(poly):
    divisor, multiplicity = sp.Poly(1 + W ** 2, W), 0
    while True:
        quotient, remainder = sp.div(poly, divisor)
        if not remainder.is_zero:
            return multiplicity, poly
        multiplicity, poly = multiplicity + 1, quotient


def test_degree_and_the_one_plus_w_squared_factor_on_tilted_tracks():
    coefficients = w_poly_kernel(GEOMETRY).outputs[0].values
    assert len(coefficients) == 9
    rng = random.Random(27)
    for flat in (False, False, True):
        pose = _rational_pose(rng, flat)
        poly = sp.Poly(sum(c.xreplace(pose) * W ** i for i, c in enumerate(coefficients)), W)
        assert poly.degree() == 8
        multiplicity, rest = _one_plus_w2(poly)
        # once in general, twice at alpha = gamma = 0 (as the ideal machine's)
        assert (multiplicity, rest.degree()) == ((2, 4) if flat else (1, 6))
        if flat:
            # the tilt breaks the +-beta symmetry of the ideal machine at alpha = gamma = 0
            expr = rest.as_expr()
            assert sp.expand(expr - expr.subs(W, -W)) != 0


# --- against CasADi's independent derivation (design step 5's part) ------------------------------

@pytest.fixture(scope="module")
def casadi_model():
    from gantrytau.derive.casadi_model import casadi_functions
    return casadi_functions(GEOMETRY)


def _relative(a, b):
    a, b = np.asarray(a, dtype=float).ravel(), np.asarray(b, dtype=float).ravel()
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def test_sympy_kernels_against_casadi_on_tilted_tracks(kernels, casadi_model):
    worst = {"w": 0.0, "phi": 0.0, "q": 0.0, "J5x6": 0.0, "J5x5": 0.0, "velocities": 0.0}
    rng = np.random.default_rng(8)
    for p5 in random_poses(9, 8):
        ours = kernels["w_poly_coefficients"](*trig5(p5))["coefficients"]
        worst["w"] = max(worst["w"], _relative(ours, casadi_model["w_poly_coefficients"](p5)))
        for pose6, q in ik_all(kernels, p5):
            beta = pose6[4]
            # away from the solution too, so the residuals are not all zero
            off6 = np.array(pose6) + rng.uniform(-0.05, 0.05, 6)
            offq = np.array(q) + rng.uniform(-0.05, 0.05, 5)
            trig_off = trig6([off6[0], off6[1], off6[2], off6[3], off6[5]], off6[4])
            c = kernels["constraints"](*trig_off, *offq)
            worst["phi"] = max(worst["phi"], _relative(c["phi"], casadi_model["phi"](off6, offq)),
                               _relative(c["dphi_dpose"], casadi_model["dphi_dpose"](off6, offq)),
                               _relative(kernels["constraints_dq"](*trig_off, *offq)["dphi_dq"],
                                         casadi_model["dphi_dq"](off6, offq)))
            # CasADi's signs: carts 1 and 2 from the kernels' q, cart 3's side from D
            candidates = []
            for s1 in (-1.0, 1.0):
                for s2 in (-1.0, 1.0):
                    for s3 in (-1.0, 1.0):
                        theirs = np.asarray(casadi_model["actuators"](p5, beta, [s1, s2, s3])).ravel()
                        candidates.append((_relative(q, theirs), [s1, s2, s3], theirs))
            error, signs, theirs = min(candidates, key=lambda t: t[0])
            worst["q"] = max(worst["q"], error)
            j = kernels["jacobians"](*trig6(p5, beta), *q)
            worst["J5x6"] = max(worst["J5x6"], _relative(j["j5x6"], casadi_model["jacobian_5x6"](p5, beta, signs)))
            worst["J5x5"] = max(worst["J5x5"], _relative(j["j5x5"], casadi_model["jacobian_5x5"](p5, beta, signs)))
            rates = rng.uniform(-0.5, 0.5, 5)
            v = kernels["link_velocities"](*trig6(p5, beta), *q, *rates)
            ours = np.concatenate([v["beta_dot"], v["q_dot"], v["platform_joint_velocity"], v["base_joint_velocity"],
                                   v["link_angular_velocity"], v["link_length_rate"]])
            theirs = np.concatenate([np.ravel(np.asarray(x)) for x in
                                     casadi_model["link_velocities"](p5, beta, signs, rates)])
            worst["velocities"] = max(worst["velocities"], _relative(ours, theirs))
    assert worst["w"] <= 1e-12 and worst["phi"] <= 1e-12 and worst["q"] <= 1e-12, worst
    # relative to max(1, |J|) (seen: about 1e-14 on these poses)
    assert worst["J5x6"] <= 1e-12 and worst["J5x5"] <= 1e-12 and worst["velocities"] <= 1e-11, worst


def test_casadi_w_polynomial_keeps_the_one_plus_w_squared_factor(casadi_model):
    # N(i) = 0: the quartic terms cancel for a tilted d3 as for the ideal track
    for p5 in random_poses(10, 20):
        c = np.asarray(casadi_model["w_poly_coefficients"](p5)).ravel()
        value = sum(ck * 1j ** k for k, ck in enumerate(c))
        assert abs(value) <= 1e-12 * max(abs(c))
