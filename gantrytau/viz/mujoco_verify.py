"""`gantrytau verify-mujoco`: this project's kinematics checked by a multibody engine nobody here
wrote (MuJoCo), as the seed checked its Matlab against SimulationX (section 2.2.4).

The model is gantrytau/viz/mjcf.py's. Each check places the mechanism (carts, links, slides and
platform where a configuration puts them), sets the position actuators to q, nudges the platform
(1 mm along each axis and 1 mrad about a skew axis) so that staying put proves nothing, and lets
MuJoCo settle the closed chain (its connect constraints and the actuators) until every velocity
is below SETTLED_SPEED. Then it compares MuJoCo's platform (the site "tcp": position and frame)
with the pose the configuration was made for:

  IK:      our IK's q at the seed's test poses, the SHORT PATH every 10 ms (one settle after the
           other, as a machine follows it) and N random reachable poses;
  FK:      q read back from MuJoCo, our FK of it against MuJoCo's platform pose;
  modes:   every solution of `ik --all` at some poses, placed and nudged: does it hold there?
  plant:   the plant FMU's q along the path (a `gantrytau cosim` run), MuJoCo's TCP against the
           plant's own FK output.

Settings (mjcf.Settings): no gravity and no contacts (a kinematic check), the implicit
integrator at 2 ms, connect constraints with impedance 0.9999 and a 4 ms time constant, the
Newton solver to a tolerance of 1e-12. At rest no constraint carries a force, so MuJoCo's soft
constraints hold exactly and the error left is the solver's and rounding's.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from gantrytau.core.errors import UserError
from gantrytau.model.geometry import LINK_NAMES, TELESCOPIC_LINKS
from gantrytau.viz.mjcf import Settings, assembly, mjcf_text, quat_of_matrix, quat_z_to, rotation, telescopic_reading

SETTLED_SPEED = 1e-11      # m/s and rad/s: every joint slower than this is at rest
SETTLE_CHUNK = 50          # steps between two looks at the speeds
MAX_SETTLE_STEPS = 20000   # 40 s of simulated time
NUDGE_POSITION = 1e-3      # m along X, Y and Z
NUDGE_ANGLE = 1e-3         # rad about (1, 1, 1) / sqrt(3)
HOLDS = 1e-6               # m and rad: an assembly mode holds when MuJoCo settles this close to it
POSE_BOX = ((0.6, 1.7), (0.70, 0.90), (0.74, 1.10), (-0.25, 0.25), (-0.25, 0.25))


def _mujoco():
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering; read when MuJoCo is first imported
    try:
        import mujoco
    except ImportError:
        raise UserError("verify-mujoco needs MuJoCo: pip install 'gantrytau[mujoco]' (PyPI mujoco)") from None
    return mujoco


def _quat_multiply(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw]


def _conjugate(q):
    return [q[0], -q[1], -q[2], -q[3]]


def angle_between(r1, r2) -> float:
    """The angle of the rotation that takes frame r1 onto r2 (3x3 matrices)."""
    m = np.asarray(r1).T @ np.asarray(r2)
    # from the skew part and the trace together: accurate for small and large angles alike
    s = 0.5 * math.sqrt((m[2, 1] - m[1, 2]) ** 2 + (m[0, 2] - m[2, 0]) ** 2 + (m[1, 0] - m[0, 1]) ** 2)
    return math.atan2(s, 0.5 * (np.trace(m) - 1.0))


class MuJoCoMachine:
    """The MJCF model compiled once (assembled at the home pose), and the means to place it in
    any configuration, nudge it and let it settle."""

    def __init__(self, machine=None, settings: Settings = Settings()):
        from gantrytau.kinematics.api import Kinematics
        from gantrytau.machine.folder import resolve

        mujoco = self.mujoco = _mujoco()
        self.machine = resolve(machine)
        self.kinematics = Kinematics("c", machine=self.machine)
        home = [float(v) for v in self.machine.geometry.home_pose]
        self.model = mujoco.MjModel.from_xml_string(mjcf_text(home, machine=self.machine, settings=settings))
        self.data = mujoco.MjData(self.model)
        joint = self.model.joint
        self.cart_address = [joint(f"q{k}").qposadr[0] for k in (1, 2, 3)]
        self.ball_address = {name: joint(f"{name}_base").qposadr[0] for name in LINK_NAMES}
        self.slide_address = {name: joint(f"q{TELESCOPIC_LINKS[name]}").qposadr[0] for name in TELESCOPIC_LINKS}
        self.q_address = [joint(f"q{k}").qposadr[0] for k in range(1, 6)]
        self.platform_address = joint("platform").qposadr[0]
        self.home_quat = {name: np.array(self.model.body(f"link_{name}").quat) for name in LINK_NAMES}
        self.tcp = self.model.site("tcp").id

    def place(self, placed: dict) -> None:
        """Every joint where the configuration `placed` (mjcf.assembly) puts it, at rest, with
        the actuators holding its q."""
        d, q = self.data, placed["q"]
        d.qpos[:] = self.model.qpos0
        d.qvel[:] = 0.0
        for k, address in enumerate(self.cart_address):
            d.qpos[address] = q[k]
        for name in LINK_NAMES:
            u = np.subtract(placed["platform"][name], placed["base"][name])
            length = float(np.linalg.norm(u))
            # the body turned from its home frame onto the new link direction (spin is free)
            ball = _quat_multiply(_conjugate(self.home_quat[name]), quat_z_to(u / length))
            d.qpos[self.ball_address[name]:self.ball_address[name] + 4] = ball
            if name in self.slide_address:  # the slide's value is the reading, as its ref (mjcf.py)
                d.qpos[self.slide_address[name]] = telescopic_reading(self.machine.geometry, name, length)
        a = self.platform_address
        d.qpos[a:a + 3] = placed["pose"][:3]
        d.qpos[a + 3:a + 7] = quat_of_matrix(placed["rotation"])
        d.ctrl[:] = q
        self.mujoco.mj_forward(self.model, d)

    def nudge(self) -> None:
        a = self.platform_address
        self.data.qpos[a:a + 3] += NUDGE_POSITION
        half = 0.5 * NUDGE_ANGLE
        axis = np.ones(3) / math.sqrt(3.0)
        turn = [math.cos(half), *(math.sin(half) * axis)]
        self.data.qpos[a + 3:a + 7] = _quat_multiply(turn, list(self.data.qpos[a + 3:a + 7]))
        self.mujoco.mj_forward(self.model, self.data)

    def settle(self) -> int:
        """Step until every joint is at rest; the number of steps it took."""
        steps = 0
        while steps < MAX_SETTLE_STEPS:
            self.mujoco.mj_step(self.model, self.data, nstep=SETTLE_CHUNK)
            steps += SETTLE_CHUNK
            if np.max(np.abs(self.data.qvel)) < SETTLED_SPEED:
                break
        self.mujoco.mj_forward(self.model, self.data)
        return steps

    def platform(self) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo's TCP: position (3,) and platform frame (3, 3)."""
        return np.array(self.data.site_xpos[self.tcp]), np.array(self.data.site_xmat[self.tcp]).reshape(3, 3)

    def q(self) -> list[float]:
        """q1..q5 as the encoders read them (every slide's value is its reading)."""
        return [float(self.data.qpos[a]) for a in self.q_address]


@dataclass
class Figures:
    """The largest errors of one check and how many configurations it covered."""
    count: int = 0
    max_position_m: float = 0.0
    max_angle_rad: float = 0.0
    max_steps: int = 0
    failures: list[str] = field(default_factory=list)

    def add(self, position: float, angle: float, steps: int = 0) -> None:
        self.count += 1
        self.max_position_m = max(self.max_position_m, position)
        self.max_angle_rad = max(self.max_angle_rad, angle)
        self.max_steps = max(self.max_steps, steps)

    def as_dict(self) -> dict:
        return {"count": self.count, "max_position_error_m": self.max_position_m,
                "max_angle_error_rad": self.max_angle_rad, "max_settle_steps": self.max_steps,
                "failures": self.failures}


def _errors(engine: MuJoCoMachine, pose5, beta) -> tuple[float, float]:
    position, frame = engine.platform()
    commanded = rotation(pose5[3], beta, pose5[4])
    return float(np.max(np.abs(position - np.asarray(pose5[:3])))), angle_between(commanded, frame)


def _fk_errors(engine: MuJoCoMachine, pose5, beta) -> tuple[float, float] | None:
    """Our FK of MuJoCo's q against MuJoCo's platform; None when our FK does not converge."""
    fk = engine.kinematics.fk(engine.q(), [pose5[0], pose5[1], pose5[2], pose5[3], beta, pose5[4]])
    if fk.status != "ok":
        return None
    x, y, z, alpha, fk_beta, gamma = fk.pose
    position, frame = engine.platform()
    return float(np.max(np.abs(position - np.array([x, y, z])))), angle_between(rotation(alpha, fk_beta, gamma), frame)


def random_poses(kinematics, count: int, seed: int = 12) -> list[list[float]]:
    """count poses of POSE_BOX that the IK solves on its principal branch with a regular Jacobian."""
    rng = np.random.default_rng(seed)
    low, high = np.array(POSE_BOX).T
    poses = []
    while len(poses) < count:
        pose = list(rng.uniform(low, high))
        if kinematics.ik(pose).status == "ok" and kinematics.jacobian(pose).status == "ok":
            poses.append([float(v) for v in pose])
    return poses


def check_poses(engine: MuJoCoMachine, poses, ik: Figures, fk: Figures) -> None:
    """Place each pose's principal IK solution, nudge, settle, compare (IK) and FK it back."""
    for pose in poses:
        placed = assembly(pose, machine=engine.machine)
        engine.place(placed)
        engine.nudge()
        steps = engine.settle()
        ik.add(*_errors(engine, pose, placed["beta"]), steps)
        fk_errors = _fk_errors(engine, pose, placed["beta"])
        if fk_errors is None:
            fk.failures.append(f"pose {pose}: our FK of MuJoCo's q did not converge")
        else:
            fk.add(*fk_errors)


def check_modes(engine: MuJoCoMachine, poses) -> dict:
    """Every `ik --all` solution at each pose, placed and nudged: how many hold. One that has not
    settled within HOLDS after MAX_SETTLE_STEPS is given as long again: if it came closer (near a
    singularity the restoring stiffness is tiny and MuJoCo creeps back), it is "returning", with
    the condition number of its J5x5; else a failure."""
    held, total, worst, returning = 0, 0, Figures(), []
    for pose in poses:
        for solution in engine.kinematics.ik(pose, all_solutions=True).solutions:
            placed = assembly(pose, machine=engine.machine, solution=solution)
            engine.place(placed)
            engine.nudge()
            steps = engine.settle()
            position, angle = _errors(engine, pose, solution.beta)
            total += 1
            if position <= HOLDS and angle <= HOLDS:
                held += 1
                worst.add(position, angle, steps)
                continue
            engine.settle()
            later, later_angle = _errors(engine, pose, solution.beta)
            where = {"pose": pose, "mode": solution.mode, "beta": solution.beta, "position_error_m": later,
                     "angle_error_rad": later_angle, "before_m": position}
            if later < position and later < NUDGE_POSITION:
                status, j5x5, _ = engine.kinematics.jacobians_at(pose, solution.beta, solution.q)
                where["j5x5_condition"] = float(np.linalg.cond(np.array(j5x5))) if status == "ok" else None
                returning.append(where)
            else:
                worst.failures.append(f"pose {pose} mode {solution.mode} beta {solution.beta:.6f}: settled "
                                      f"{later:.3g} m, {later_angle:.3g} rad away")
    return {"solutions": total, "held": held, "returning": returning, **worst.as_dict()}


def _sequence(engine: MuJoCoMachine, samples, figures: Figures) -> None:
    """Drive MuJoCo through (q, pose5, beta) samples, each settled from the one before."""
    from gantrytau.kinematics.api import Solution

    first = True
    for q, pose, beta in samples:
        if first:
            placed = assembly(pose, machine=engine.machine, solution=Solution("000", beta, tuple(q)))
            engine.place(placed)
            first = False
        engine.data.ctrl[:] = q
        steps = engine.settle()
        figures.add(*_errors(engine, pose, beta), steps)


def path_samples(engine: MuJoCoMachine, path, dt: float, stop: float | None):
    """(q, pose5, beta) of the path program every dt (tracking IK along it), to `stop` seconds."""
    from gantrytau.path.program import load_path_program
    from gantrytau.path.planner import plan
    from gantrytau.path.preflight import sample_times

    trajectory = plan(load_path_program(path))
    total = trajectory.total_time if stop is None else min(stop, trajectory.total_time)
    beta, samples = None, []
    for t in sample_times(total, dt):
        pose = [float(v) for v in trajectory.evaluate(t)[0]]
        result = engine.kinematics.ik(pose, "000", beta)
        if result.status != "ok":
            raise UserError(f"{path}: at t = {t:.3f} s the IK gives {result.status}: nothing for MuJoCo to follow")
        solution = result.solutions[0]
        beta = solution.beta
        samples.append((list(solution.q), pose, beta))
    return samples


def plant_samples(path, dt: float, stop: float | None, machine=None):
    """(q, pose5, beta) of the plant FMU along a `gantrytau cosim` run every dt: its q and its own
    FK output (tcp_X .. tcp_gamma)."""
    from gantrytau.fmu.build import fmus_for
    from gantrytau.fmu.master import cosimulate
    from gantrytau.machine.folder import resolve

    # fmus_for takes a Machine (a --machine folder comes as its path)
    result = cosimulate(path, folder=fmus_for(resolve(machine), (2,)), stop_time=stop, machine=machine)
    every = max(1, round(dt / result.step))
    rows = result.data[::every]
    column = result.columns.index
    samples = []
    for row in rows:
        q = [float(row[column(f"q{k}")]) for k in range(1, 6)]
        pose = [float(row[column(name)]) for name in ("tcp_X", "tcp_Y", "tcp_Z", "tcp_alpha", "tcp_gamma")]
        samples.append((q, pose, float(row[column("tcp_beta")])))
    return samples


def verify(poses: int = 1000, path=None, dt: float = 0.01, path_stop: float | None = None, mode_poses: int = 20,
           machine=None) -> dict:
    """Every check; the figures as JSON-ready values."""
    from gantrytau.kinematics.seed_poses import SEED_POSES
    from gantrytau.path.program import PATHS

    started = time.perf_counter()
    path = path or PATHS / "short_path.toml"
    engine = MuJoCoMachine(machine)
    seed_ik, seed_fk = Figures(), Figures()
    check_poses(engine, [list(p) for _, p in SEED_POSES], seed_ik, seed_fk)
    random_ik, random_fk = Figures(), Figures()
    chosen = random_poses(engine.kinematics, poses) if poses else []
    check_poses(engine, chosen, random_ik, random_fk)
    along_path = Figures()
    _sequence(engine, path_samples(engine, path, dt, path_stop), along_path)
    plant = Figures()
    _sequence(engine, plant_samples(path, dt, path_stop, machine), plant)
    modes = check_modes(engine, [list(p) for _, p in SEED_POSES] + chosen[:max(0, mode_poses - len(SEED_POSES))])
    mujoco = engine.mujoco
    return {
        "mujoco": mujoco.__version__,
        "settings": {"timestep_s": engine.model.opt.timestep, "solver_tolerance": engine.model.opt.tolerance,
                     "settled_speed": SETTLED_SPEED, "nudge_m": NUDGE_POSITION, "nudge_rad": NUDGE_ANGLE},
        "ik": {"seed_poses": seed_ik.as_dict(), "random_poses": random_ik.as_dict(), "path": along_path.as_dict()},
        "fk": {"seed_poses": seed_fk.as_dict(), "random_poses": random_fk.as_dict()},
        "modes": modes,
        "plant": plant.as_dict(),
        "path": str(path), "path_dt_s": dt, "path_stop_s": path_stop,
        "wall_time_s": time.perf_counter() - started,
    }


def render(out, pose5=None, machine=None, width: int = 1280, height: int = 960) -> Path:
    """A PNG of MuJoCo's view of the machine (camera "view") assembled at pose5 (default home),
    through EGL (headless OpenGL; MUJOCO_GL=egl unless set). A machine without it is a UserError
    saying so, and nothing is written."""
    import os

    from gantrytau.core.files import write_atomically

    mujoco = _mujoco()
    model = mujoco.MjModel.from_xml_string(mjcf_text(pose5, machine=machine))
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    try:
        with mujoco.Renderer(model, height, width) as renderer:
            renderer.update_scene(data, camera="view")
            image = renderer.render()
    except Exception as error:  # no OpenGL context here: say why, write nothing
        raise UserError(f"MuJoCo cannot render here (MUJOCO_GL={os.environ['MUJOCO_GL']}): {error}") from None
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot

    out = Path(out)
    write_atomically(out, lambda handle: pyplot.imsave(handle, image, format="png"), text=False)
    return out


