"""Our inverse dynamics checked by MuJoCo (issue 28 item 7): `gantrytau verify-mujoco --dynamics`.

The model is `gantrytau mjcf`'s, with the mass model's masses and inertias
(gantrytau/viz/mjcf.py, mass_properties), compiled with dynamics_settings: the mass model's
gravity, no joint damping, no armature, the actuators disabled (our forces are applied as
generalized forces on the slide joints q1..q5, qfrc_applied: the mechanism's force, no rotor
inertia and no friction), the Newton solver run to its iteration cap (tolerance 0), and the
connect constraints as stiff as MuJoCo makes them.

At each motion (a pose with rates and accelerations of X, Y, Z, alpha, gamma) our InverseDynamics
gives beta, q, q', q'' and the forces f. MuJoCo's state is set to that motion: every joint where
the configuration puts it (the six loops closed to 1e-15 m), every velocity the motion's (the
links' angular velocities (u x u') / |u|^2, no spin about their axes; the platform's linear and
angular velocity), so that the loops' velocities J v are 0 to rounding. Two comparisons:

  forward:  MuJoCo's forward dynamics (mj_forward) under our forces: its qacc of q1..q5 against
            our q'' (and every other joint's, the links' spins aside, against the motion's).
  inverse:  MuJoCo's inverse dynamics of its tree at the motion's full acceleration (mj_inverse
            with the constraints off: M qacc + c by its own RNE and mass matrix) projected onto
            the actuators through MuJoCo's own loop Jacobian (the connect rows of efc_J): f and
            the loop forces lambda from S^T f + J^T lambda = M qacc + c by least squares. Its f
            against ours, and the residual of that fit.

How stiff the loops are. MuJoCo's equality constraints are soft: the constraint force is
-(A + R)^-1 (J qacc_free - aref) with R = (1 - d) / d * diagApprox, d the impedance (solimp) and
diagApprox the bodies' inverse weights at qpos0 (body_invweight0). The reference acceleration
aref = -b J v - k r (solref) is 0 on an assembled state (r ~ 1e-16 m, J v ~ 1e-16 m/s) apart from
the velocity-product term -J' v, which MuJoCo includes (measured: efc_aref = -J' v to 1e-9 here),
so a moving mechanism is handled exactly. What is left is R: each loop gives way by R lambda.
d is at most 0.9999 (mjMAXIMP): with the MJCF's settings alone MuJoCo's q'' differ from ours by
2e-2 to 4e-2 relative (reported as "plain"). The one lever left on R is diagApprox: the compiled
model's body_invweight0 (a run-time field, no MJCF attribute) is scaled by STIFFEN = 1e-8, which
makes the loops rigid to the solver's precision: measured over 2006 motions (1003 moving, 1003 at
rest) MuJoCo's q'' of q1..q5 agree with ours to 2e-9 relative, every joint's to 8e-9, held at
FORWARD_AGREEMENT = 3e-8. The inverse comparison does not depend on any of this (the constraints
are off in mj_inverse, the projection is exact): 1.3e-13, held at INVERSE_AGREEMENT = 1e-11.
"""
from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from gantrytau.core.errors import UserError
from gantrytau.dynamics.accelerations import CART_OF_LINK, platform_rotation_rates
from gantrytau.model.geometry import LINK_NAMES
from gantrytau.viz.mjcf import ROD_AXIS_INERTIA, Settings, assembly
from gantrytau.viz.mujoco_verify import MuJoCoMachine, random_poses

# the connect constraints as hard as MuJoCo's options make them: impedance 0.9999 (mjMAXIMP) over
# the whole width; a 1 ms time constant (the smallest refsafe allows at a 0.5 ms step; the step
# itself is irrelevant to mj_forward) damped critically: -b J v - k r is ~1e-10 m/s^2 at an
# assembled state (r ~ 1e-16 m)
DYNAMICS_SOLREF = "0.001 1"
DYNAMICS_SOLIMP = "0.9999 0.9999 0.001 0.5 2"
DYNAMICS_TIMESTEP = 0.0005
STIFFEN = 1e-8              # body_invweight0 scaled by this: R = (1 - d) / d * diagApprox 1e-8 as large
FINITE_STEP = 1e-5          # s: J' v by central differences of MuJoCo's J along v (the aref check)
# the agreement `verify_dynamics` and the tests hold (relative, infinity norms: the largest error
# over the largest value, at least 1e-3); the figures measured are in the docstring and
# docs/guides/mujoco.md#dynamics
FORWARD_AGREEMENT = 3e-8    # MuJoCo's q'' under our forces, the loops stiffened
INVERSE_AGREEMENT = 1e-11   # MuJoCo's projected inverse dynamics against our forces
PLAIN_AGREEMENT = 1e-1      # MuJoCo's q'' with the MJCF's settings alone (impedance 0.9999): reported only
RATE_BOX = (0.5, 0.5, 0.5, 0.5, 0.5)       # m/s, rad/s: |rate| up to these
ACCEL_BOX = (5.0, 5.0, 5.0, 5.0, 5.0)      # m/s^2, rad/s^2


def dynamics_settings(machine) -> Settings:
    """Settings for the dynamics check: the mass model's gravity, no damping, no armature, the
    stiffest connect constraints MuJoCo takes."""
    masses = machine.geometry.mass_model
    if masses is None:
        raise UserError(f"{machine.geometry.source_file}: no [dynamics] table: MuJoCo's dynamics check needs the "
                        "masses (docs/model.md#mass-model)")
    return replace(Settings(), timestep=DYNAMICS_TIMESTEP, joint_damping=0.0, armature=0.0, solref=DYNAMICS_SOLREF,
                   solimp=DYNAMICS_SOLIMP, tolerance=0.0, gravity=tuple(float(v) for v in masses.gravity))


class DynamicsMachine(MuJoCoMachine):
    """MuJoCoMachine compiled with dynamics_settings, the actuators disabled, the loops stiffened
    by `stiffen` (1: the MJCF's settings alone). `inverse`: our InverseDynamics to check (default
    the machine's own)."""

    def __init__(self, machine=None, inverse=None, stiffen: float = STIFFEN):
        from gantrytau.dynamics.inverse import InverseDynamics
        from gantrytau.machine.folder import resolve

        resolved = resolve(machine)
        self.inverse = inverse or InverseDynamics(machine=resolved)
        super().__init__(resolved, settings=dynamics_settings(resolved))
        mujoco, model = self.mujoco, self.model
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION
        model.body_invweight0[:] *= stiffen
        self.q_dof = [model.joint(f"q{k}").dofadr[0] for k in range(1, 6)]
        self.ball_dof = {name: model.joint(f"{name}_base").dofadr[0] for name in LINK_NAMES}
        self.platform_dof = model.joint("platform").dofadr[0]
        self.link_body = {name: model.body(f"link_{name}").id for name in LINK_NAMES}
        self.platform_body = model.body("platform").id
        self.scratch = mujoco.MjData(model)

    # ------------------------------------------------------------ the state of a motion
    def set_motion(self, pose5, rates, accels, mode: str = "000"):
        """MuJoCo's qpos, qvel at the motion, our forces and the motion's full qacc (nv,)."""
        result = self.inverse.solve(pose5, rates, accels, mode)
        if result.status != "ok":
            raise UserError(f"pose {list(pose5)}: the inverse dynamics gives {result.status}")
        from gantrytau.kinematics.api import Solution

        placed = assembly(pose5, machine=self.machine, solution=Solution(mode, result.beta, tuple(result.q)))
        self.place(placed)
        force, z_dot, z_ddot = self.inverse.forces_at(pose5, result.beta, result.q, rates, accels)
        model, d = self.model, self.data
        geometry = self.machine.geometry
        alpha, beta, gamma = pose5[3], result.beta, pose5[4]
        omega, omega_dot = platform_rotation_rates(alpha, beta, gamma, (z_dot[3], z_dot[5], z_dot[4]),
                                                   (z_ddot[3], z_ddot[5], z_ddot[4]))
        rotation = np.array(placed["rotation"])
        qvel, qacc = np.zeros(model.nv), np.zeros(model.nv)
        for k in range(5):
            qvel[self.q_dof[k]], qacc[self.q_dof[k]] = z_dot[6 + k], z_ddot[6 + k]
        tcp = np.asarray(pose5[:3], float)
        for name in LINK_NAMES:
            link = geometry.link(name)
            cart = CART_OF_LINK[name]
            direction = np.array([float(v) for v in geometry.direction(cart)])
            r = rotation @ np.array([float(v) for v in link.platform_offset])
            kp = tcp + r
            kp_dot = z_dot[:3] + np.cross(omega, r)
            kp_ddot = z_ddot[:3] + np.cross(omega_dot, r) + np.cross(omega, np.cross(omega, r))
            kb = np.asarray(placed["base"][name])
            u, u_dot = kp - kb, kp_dot - z_dot[5 + cart] * direction
            u_ddot = kp_ddot - z_ddot[5 + cart] * direction
            uu = float(u @ u)
            w = np.cross(u, u_dot) / uu                     # no spin about the link's axis
            w_dot = np.cross(u, u_ddot) / uu - 2.0 * float(u @ u_dot) / uu * w
            frame = d.xmat[self.link_body[name]].reshape(3, 3)  # a ball's rates are in its body's frame
            a = self.ball_dof[name]
            qvel[a:a + 3], qacc[a:a + 3] = frame.T @ w, frame.T @ w_dot
        a = self.platform_dof
        frame = d.xmat[self.platform_body].reshape(3, 3)
        qvel[a:a + 3], qacc[a:a + 3] = z_dot[:3], z_ddot[:3]
        qvel[a + 3:a + 6], qacc[a + 3:a + 6] = frame.T @ omega, frame.T @ omega_dot
        d.qvel[:] = qvel
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[self.q_dof] = force
        self.mujoco.mj_forward(model, d)
        return np.asarray(force), qacc, result

    # ------------------------------------------------------------ the three comparisons
    def selection(self) -> np.ndarray:
        s = np.zeros((5, self.model.nv))
        s[range(5), self.q_dof] = 1.0
        return s

    def loops(self, data=None):
        """The connect rows' Jacobian (18 x nv) at data's state (after mj_forward)."""
        d = self.data if data is None else data
        ne = d.ne
        return np.array(d.efc_J[:ne * self.model.nv]).reshape(ne, self.model.nv) if ne else np.zeros((0, self.model.nv))

    def velocity_product(self) -> np.ndarray:
        """J' v of the loops, by central differences of MuJoCo's J along v."""
        mujoco, model, d, s = self.mujoco, self.model, self.data, self.scratch
        jacobians = []
        for sign in (1.0, -1.0):
            s.qpos[:] = d.qpos
            mujoco.mj_integratePos(model, s.qpos, d.qvel, sign * FINITE_STEP)
            s.qvel[:] = 0.0
            mujoco.mj_forward(model, s)
            jacobians.append(self.loops(s))
        return (jacobians[0] - jacobians[1]) / (2.0 * FINITE_STEP) @ np.asarray(d.qvel)

    def spin_free(self) -> np.ndarray:
        """The dofs to compare: all but each ball's spin about its link's axis (its body's Z, which
        no force drives and which a 1e-9 inertia leaves to rounding)."""
        keep = np.ones(self.model.nv, dtype=bool)
        for a in self.ball_dof.values():
            keep[a + 2] = False
        return keep

    def compare(self, pose5, rates, accels, mode: str = "000", force=None) -> dict:
        """Both comparisons at one motion (relative errors, infinity norms). `force`: apply these
        instead of our forces (a negative control)."""
        ours, qacc, result = self.set_motion(pose5, rates, accels, mode)
        mujoco, model, d = self.mujoco, self.model, self.data
        if force is not None:
            d.qfrc_applied[self.q_dof] = force
            mujoco.mj_forward(model, d)
        q_ddot = np.asarray(result.q_ddot)
        forward = np.array(d.qacc)
        # ball spins aside, in the frame each ball's rates are in (its link body's: Z the axis)
        keep = self.spin_free()
        loops = float(np.max(np.abs(d.efc_pos[:d.ne]))) if d.ne else 0.0
        j, s = self.loops(), self.selection()
        saved = model.opt.disableflags
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
        d.qacc[:] = qacc
        mujoco.mj_inverse(model, d)
        tree = np.array(d.qfrc_inverse)
        model.opt.disableflags = saved
        mujoco.mj_forward(model, d)
        basis = np.vstack([s, j]).T                       # nv x (5 + 18)
        fit, *_ = np.linalg.lstsq(basis, tree, rcond=None)
        relative = lambda error, scale: float(np.max(np.abs(error))) / max(float(np.max(np.abs(scale))), 1e-3)  # noqa: E731
        return {"pose": list(pose5), "rates": list(rates), "accels": list(accels), "beta": result.beta,
                "force": ours.tolist(), "q_ddot": q_ddot.tolist(),
                "mujoco_q_ddot": forward[self.q_dof].tolist(), "mujoco_force": fit[:5].tolist(),
                "forward": relative(forward[self.q_dof] - q_ddot, q_ddot),
                "forward_all": relative((forward - qacc)[keep], qacc[keep]),
                "inverse": relative(fit[:5] - ours, ours),
                "inverse_residual": relative(basis @ fit - tree, tree),
                "loops_m": loops}


def random_motions(kinematics, count: int, seed: int = 28, at_rest: bool = False):
    """count (pose, rates, accels): verify-mujoco's random reachable poses, rates and accelerations
    uniform in +-RATE_BOX and +-ACCEL_BOX (the rates zero with at_rest)."""
    rng = np.random.default_rng(seed)
    motions = []
    for pose in random_poses(kinematics, count, seed):
        rates = [0.0] * 5 if at_rest else [float(v) for v in rng.uniform(-1.0, 1.0, 5) * RATE_BOX]
        motions.append((pose, rates, [float(v) for v in rng.uniform(-1.0, 1.0, 5) * ACCEL_BOX]))
    return motions


FIGURES = ("forward", "forward_all", "inverse", "inverse_residual", "loops_m")


def motions_for(kinematics, count: int, seed: int = 28) -> dict:
    """The seed's poses with one motion each, moving and at rest, and `count` random ones of each."""
    from gantrytau.kinematics.seed_poses import SEED_POSES

    accels, rates = [1.0, -2.0, 0.5, 1.5, -1.0], [0.2, -0.1, 0.15, 0.3, -0.2]
    return {"moving": [(list(p), rates, accels) for _, p in SEED_POSES] + random_motions(kinematics, count, seed),
            "at_rest": [(list(p), [0.0] * 5, accels) for _, p in SEED_POSES]
            + random_motions(kinematics, count, seed + 1, at_rest=True)}


def worst(engine: DynamicsMachine, motions) -> dict:
    rows = [engine.compare(*m) for m in motions]
    return {"count": len(rows), **{key: max(r[key] for r in rows) for key in FIGURES}}


def verify_dynamics(motions: int = 20, machine=None, seed: int = 28) -> dict:
    """Both comparisons at the seed's poses and `motions` random motions, moving and at rest, with
    the loops stiffened; and the forward one with the MJCF's settings alone. The worst of each."""
    started = time.perf_counter()
    engine = DynamicsMachine(machine)
    groups = motions_for(engine.kinematics, motions, seed)
    figures = {group: worst(engine, chosen) for group, chosen in groups.items()}
    plain_engine = DynamicsMachine(engine.machine, inverse=engine.inverse, stiffen=1.0)
    plain = {group: worst(plain_engine, chosen) for group, chosen in groups.items()}
    model = engine.model
    ok = all(f["forward"] <= FORWARD_AGREEMENT and f["forward_all"] <= FORWARD_AGREEMENT
             and f["inverse"] <= INVERSE_AGREEMENT and f["inverse_residual"] <= INVERSE_AGREEMENT
             for f in figures.values())
    return {
        "mujoco": engine.mujoco.__version__,
        "settings": {"gravity": model.opt.gravity.tolist(), "timestep_s": model.opt.timestep,
                     "solref": DYNAMICS_SOLREF, "solimp": DYNAMICS_SOLIMP, "joint_damping": 0.0, "armature": 0.0,
                     "solver": "Newton", "iterations": int(model.opt.iterations), "tolerance": model.opt.tolerance,
                     "stiffen_body_invweight0": STIFFEN, "rod_axis_inertia": ROD_AXIS_INERTIA,
                     "actuators": "disabled: our forces as qfrc_applied on q1..q5",
                     "rate_box": list(RATE_BOX), "accel_box": list(ACCEL_BOX)},
        "agreement": {"forward": FORWARD_AGREEMENT, "inverse": INVERSE_AGREEMENT},
        "stiffened": figures,
        "plain": {group: {"count": f["count"], "forward": f["forward"]} for group, f in plain.items()},
        "ok": ok,
        "wall_time_s": time.perf_counter() - started,
    }
