"""The identification model (issue 27 items 2 and 3): the generated kernel against an independent
CasADi derivation (AD), generated C against generated Python, the identification Jacobian against
finite differences of forward kinematics, forward kinematics on the machine's branch, and the
parameter combinations the measurements cannot determine."""
from __future__ import annotations

import ctypes
import subprocess

import casadi as ca
import numpy as np
import pytest

from gantrytau.calibration import identification_kernel as kernel
from gantrytau.calibration import measurement, model, nominal, simulate, tracker
from gantrytau.calibration.identifiability import analyse, observability_index
from gantrytau.calibration.parameters import MACHINE, NAMES, ErrorModel
from gantrytau.core import resources
from gantrytau.core.compiler import c_compiler
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS, load_geometry

GEOMETRY = load_geometry("default")
TILTED = load_geometry(resources.folder("geometry") / "tilted_example.toml")
SIZES = {"pose": 9, "q": 5, "platform": 18, "base": 18, "lengths": 4, "directions": 9, "offsets": 5}


@pytest.fixture(scope="module")
def error_model():
    return ErrorModel(GEOMETRY)


@pytest.fixture(scope="module")
def campaign(error_model):
    return simulate.campaign(error_model, nominal.nominal_inverse(GEOMETRY), 50, seed=1)


def _random_arguments(rng):
    angles = rng.uniform(-0.4, 0.4, 3)
    pose = [*rng.uniform(0.5, 1.2, 3), np.cos(angles[0]), np.sin(angles[0]), np.cos(angles[1]), np.sin(angles[1]),
            np.cos(angles[2]), np.sin(angles[2])]
    return angles, {"pose": np.array(pose), "q": rng.uniform(-0.5, 1.3, 5), "platform": rng.uniform(-0.2, 0.2, 18),
                    "base": rng.uniform(-0.5, 1.6, 18), "lengths": rng.uniform(1.0, 1.3, 4),
                    "directions": rng.uniform(-1.0, 1.0, 9), "offsets": rng.uniform(-0.01, 0.01, 5)}


def _casadi_constraints():
    """The six constraints written again, in CasADi, from the model's definition."""
    x = ca.SX.sym("x", 6)            # X, Y, Z, alpha, gamma, beta
    q = ca.SX.sym("q", 5)
    p, b, L, d, o = (ca.SX.sym(n, SIZES[k]) for n, k in
                     (("p", "platform"), ("b", "base"), ("L", "lengths"), ("d", "directions"), ("o", "offsets")))
    a, g, be = x[3], x[4], x[5]
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, ca.cos(a), -ca.sin(a)), ca.horzcat(0, ca.sin(a), ca.cos(a)))
    rz = ca.vertcat(ca.horzcat(ca.cos(g), -ca.sin(g), 0), ca.horzcat(ca.sin(g), ca.cos(g), 0), ca.horzcat(0, 0, 1))
    ry = ca.vertcat(ca.horzcat(ca.cos(be), 0, ca.sin(be)), ca.horzcat(0, 1, 0), ca.horzcat(-ca.sin(be), 0, ca.cos(be)))
    rotation = rx @ rz @ ry
    phis = []
    fixed = [n for n in LINK_NAMES if n not in TELESCOPIC_LINKS]
    for k, name in enumerate(LINK_NAMES):
        cart = CART_OF_LINK[name]
        u = rotation @ p[3 * k:3 * k + 3] + x[:3] - b[3 * k:3 * k + 3] - (q[cart - 1] + o[cart - 1]) * d[3 * cart - 3:3 * cart]
        if name in TELESCOPIC_LINKS:
            length = q[TELESCOPIC_LINKS[name] - 1] + o[TELESCOPIC_LINKS[name] - 1]
        else:
            length = L[fixed.index(name)]
        phis.append(ca.dot(u, u) - length ** 2)
    phi = ca.vertcat(*phis)
    inputs = [x, q, p, b, L, d, o]
    return ca.Function("phi", inputs, [phi] + [ca.jacobian(phi, v) for v in (x, p, b, L, d, o)])


def test_the_kernel_agrees_with_casadi_ad():
    phi = _casadi_constraints()
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(20):
        angles, args = _random_arguments(rng)
        out = kernel.identification(*(args[k] for k in SIZES))
        x = np.concatenate([args["pose"][:3], angles])
        ref = [np.array(v) for v in phi(x, args["q"], args["platform"], args["base"], args["lengths"],
                                          args["directions"], args["offsets"])]
        res, d_x, d_p, d_b, d_l, d_d, d_o = ref
        scale = max(1.0, float(np.max(np.abs(res))))
        checks = [(np.array(out.residual), res.ravel()), (np.array(out.d_pose), d_x.ravel())]
        for k, name in enumerate(LINK_NAMES):
            cart = CART_OF_LINK[name]
            checks.append((np.array(out.d_platform[3 * k:3 * k + 3]), d_p[k, 3 * k:3 * k + 3]))
            checks.append((np.array(out.d_base[3 * k:3 * k + 3]), d_b[k, 3 * k:3 * k + 3]))
            checks.append((np.array(out.d_direction[3 * k:3 * k + 3]), d_d[k, 3 * cart - 3:3 * cart]))
            own = TELESCOPIC_LINKS.get(name)
            checks.append((np.array([out.d_offset[k]]), np.array([d_o[k, cart - 1]])))
            checks.append((np.array([out.d_length[k]]),
                           np.array([d_o[k, own - 1] if own else d_l[k, [n for n in LINK_NAMES if n not in TELESCOPIC_LINKS].index(name)]])))
        for mine, theirs in checks:
            worst = max(worst, float(np.max(np.abs(mine - theirs))) / scale)
    assert worst < 1e-12, worst


def test_generated_c_agrees_with_generated_python(tmp_path):
    header = resources.folder("generated") / "c" / "gantrytau_identification.h"
    source = tmp_path / "identification.c"
    source.write_text(f'#include "{header}"\n'
                      "void identification(const double *pose, const double *q, const double *p, const double *b,\n"
                      "                    const double *l, const double *d, const double *o, double *out)\n"
                      "{ gt_kernel_identification(pose, q, p, b, l, d, o, out); }\n", encoding="utf-8")
    library = tmp_path / "libidentification.so"
    subprocess.run([c_compiler(), "-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror", "-Wpedantic",
                    "-shared", "-fPIC", str(source), "-o", str(library), "-lm"], check=True)
    lib = ctypes.CDLL(str(library))
    size = kernel.OP_COUNTS and sum(len(v) for v in kernel.identification(*(np.zeros(SIZES[k]) for k in SIZES)))
    rng = np.random.default_rng(6)
    worst = 0.0
    for _ in range(20):
        _, args = _random_arguments(rng)
        buffers = [(ctypes.c_double * SIZES[k])(*args[k]) for k in SIZES]
        out = (ctypes.c_double * size)()
        lib.identification(*buffers, out)
        python = np.concatenate([np.array(v, dtype=float) for v in kernel.identification(*(args[k] for k in SIZES))])
        worst = max(worst, float(np.max(np.abs(np.array(out[:]) - python) / np.maximum(1.0, np.abs(python)))))
    assert worst < 1e-13, worst


@pytest.mark.parametrize("geometry", [GEOMETRY, TILTED], ids=["default", "tilted"])
def test_identification_jacobian_against_finite_differences(geometry):
    error_model = ErrorModel(geometry)
    solve = nominal.nominal_inverse(geometry) if geometry is GEOMETRY else None
    rng = np.random.default_rng(2)
    if solve is None:  # the tilted machine: its own poses by continuation from home
        from gantrytau.calibration.estimate import home_start
        home6, home_q = home_start(geometry)
        poses5 = np.array(home6[:5]) + rng.uniform(-1, 1, (8, 5)) * [0.3, 0.08, 0.12, 0.2, 0.2]
        beta, q, ok = model.inverse(error_model, error_model.nominal, poses5, home6[5], home_q)
        assert ok.all()
    else:
        poses5, beta, q = nominal.candidate_poses(geometry, 8, rng, solve)
    poses6 = np.column_stack([poses5, beta])
    jacobian = model.pose_jacobian(error_model, error_model.nominal, q, poses6)
    step = 1e-7
    worst = 0.0
    for i in range(len(MACHINE)):
        plus, minus = error_model.nominal.copy(), error_model.nominal.copy()
        plus[i] += step
        minus[i] -= step
        difference = (model.forward(error_model, plus, q, poses6) - model.forward(error_model, minus, q, poses6)) / (2 * step)
        worst = max(worst, float(np.max(np.abs(difference - jacobian[:, :, i]))))
    assert worst < 1e-6, worst


def test_the_measurement_jacobian_against_finite_differences(error_model, campaign):
    poses = model.forward(error_model, error_model.nominal, campaign.q[:6], campaign.true_poses[:6])
    reference = measurement.Reference(*tracker.rigid_fit(poses[:, :3], campaign.measured[:6]))
    parameters = np.concatenate([error_model.nominal, [0.01, -0.02, 0.03, 0.001, 0.002, -0.001]])
    analytic = measurement.jacobian(error_model, reference, parameters, campaign.q[:6], poses)
    step = 1e-7
    for i in range(len(MACHINE), len(NAMES)):  # the tracker's six (the machine's: the test above)
        plus, minus = parameters.copy(), parameters.copy()
        plus[i] += step
        minus[i] -= step
        numeric = (measurement.predict(reference, plus, poses[:, :3])
                   - measurement.predict(reference, minus, poses[:, :3])).ravel() / (2 * step)
        assert np.max(np.abs(numeric - analytic[:, i])) < 1e-7, NAMES[i]


def test_forward_kinematics_stays_on_the_machines_branch(error_model, campaign):
    """Continuation from home returns the very poses the nominal IK commanded, where a cold Newton
    from home lands on another assembly mode for some readings."""
    from gantrytau.calibration.estimate import home_start
    home6, home_q = home_start(GEOMETRY)
    rng = np.random.default_rng(8)
    poses5, beta, q = nominal.candidate_poses(GEOMETRY, 400, rng, nominal.nominal_inverse(GEOMETRY),
                                              half_widths=(0.8, 0.3, 0.4, 0.5, 0.5))
    commanded = np.column_stack([poses5, beta])
    walked = model.forward(error_model, error_model.nominal, q, home6, home_q)
    assert np.max(np.abs(walked - commanded)) < 1e-9
    cold, _ = model._newton(error_model, error_model.nominal, q, np.broadcast_to(home6, (len(q), 6)))
    elsewhere = np.max(np.abs(cold - commanded), axis=1) > 1e-6
    assert elsewhere.any(), "a cold start from home found every pose: the continuation is not what keeps the branch"


def test_the_unidentifiable_combinations(error_model, campaign):
    poses = model.forward(error_model, error_model.nominal, campaign.q, campaign.true_poses)
    reference = measurement.Reference(*tracker.rigid_fit(poses[:, :3], campaign.measured))
    jacobian = measurement.jacobian(error_model, reference, np.concatenate([error_model.nominal, np.zeros(6)]),
                                    campaign.q, poses)
    found = analyse(jacobian)
    # the 12 the mechanics predicts: the base's rigid motion (6, the tracker absorbs it), each cart's
    # encoder offset against its base joints along the track (3), the platform frame's rotation (3)
    assert len(found.fixed) == 12
    values = np.array(found.singular_values)
    assert values[-12:].max() < 1e-10 * values[0] and values[-13] > 1e-5 * values[0]
    equivalents = dict(found.equivalents)
    assert equivalents["A.base_offset.x"] == {"q1.encoder_offset": 1.0}
    assert equivalents["B.base_offset.x"] == {"C.base_offset.x": -1.0, "q2.encoder_offset": 1.0}
    assert {"track3.tilt_e2", "track3.tilt_e3", "E.base_offset.x", "E.base_offset.y", "E.base_offset.z"} <= set(found.fixed_names)
    assert not any(name.startswith("tracker.") for name in found.fixed_names)
    assert observability_index(jacobian, found.free) > 0.0
    # the free columns have full rank
    free = jacobian[:, list(found.free)] / np.linalg.norm(jacobian[:, list(found.free)], axis=0)
    assert np.linalg.matrix_rank(free, tol=1e-8) == len(found.free)
