"""An MJCF model of the machine for MuJoCo (issue 12), from the geometry and this project's IK.

No URDF can hold the closed chain; MJCF can: carts on slide joints q1..q3 along their tracks'
directions d_k, links on ball joints at their base joints, C and F as two bodies with a slide
joint q4, q5 along the link, the platform a free body with a site "tcp", the loops closed by
connect constraints at the six platform joints, position actuators on q1..q5
(templates/mujoco/gantry_tau.xml.jinja). The model is assembled at a pose: every body is placed
where our IK puts it, so MuJoCo's initial state (qpos0, and the keyframe "assembled" with its
actuator targets) is that configuration.

Every slide's value is the encoder reading q, as the actuators' targets are: a cart is at
centroid + (q + o) d_k, the base joints as the kinematics put them, and a telescopic link is
q + o long (o the geometry's [tracks] encoder offsets, 0 on the ideal machine). So each slide's
`ref` and its keyframe value are the reading (for C: its length - o4), and MuJoCo's q read back
is what our FK takes.

The masses and inertias are the geometry's mass model's (mass_properties; placeholders when it
has none): carts, the links as slender rods, the tubes of C and F, the platform. The file has no
gravity (the kinematic checks run without it); the dynamics check (gantrytau/viz/mujoco_dynamics.py)
sets the mass model's, with no damping and no armature.

`gantrytau mjcf [--pose X Y Z ALPHA GAMMA] [--mode 000] --out robot.xml`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gantrytau.core.errors import UserError
from gantrytau.model.geometry import CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS
from gantrytau.model.rotation import rotation_matrix as rotation
from gantrytau.viz.tracks import IDEAL_AXIS, cart_centre, encoder_offset, point_at_x, track_direction

TEMPLATE = "mujoco/gantry_tau.xml.jinja"
TRACK_MARGIN = 0.25  # m beyond the outermost joint on each end of the drawn tracks (as gantrytau draw)


@dataclass(frozen=True)
class Settings:
    """The simulation settings the checks use (gantrytau/viz/mujoco_verify.py says why these)."""
    timestep: float = 0.002
    iterations: int = 100
    tolerance: float = 1e-12
    joint_damping: float = 2.0
    armature: float = 0.01
    solref: str = "0.004 1"             # constraint time constant 4 ms, critically damped
    solimp: str = "0.9999 0.9999 0.001"  # impedance near 1: the connect constraints are nearly hard
    kp: float = 20000.0                 # position actuators, N/m
    kv: float = 400.0
    # the masses of a geometry without a mass model (no [dynamics] table); with one, the mass
    # model's (mass_properties)
    cart_mass: float = 2.0
    link_mass: float = 0.5
    platform_mass: float = 2.0
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the kinematic checks run without it


# A slender rod has no inertia about its own axis; MuJoCo needs every principal moment positive.
# Each rod gets ROD_AXIS_INERTIA times its inertia across: small enough to change no force we
# compare (1e-9 relative), large enough for MuJoCo's mass matrix to stay positive definite (its
# factorisation and the constraint solver take a condition number of 1e9 on these axes, which
# no force drives: tests/test_mujoco_dynamics.py).
ROD_AXIS_INERTIA = 1e-9
# A body MuJoCo moves needs a positive mass and inertia: a zero mass of the mass model (a massless
# tube) becomes MASS_FLOOR times the platform's mass, and each platform inertia whose smallest
# principal moment is below MASS_FLOOR of its trace is raised to it (neither happens on the
# shipped machines).
MASS_FLOOR = 1e-9


def _number(value: float) -> str:
    return repr(float(value)) if value != 0.0 else "0"


def _vector(values) -> str:
    return " ".join(_number(v) for v in values)


def quat_z_to(u) -> list[float]:
    """The unit quaternion (w, x, y, z) turning +Z onto the unit vector u."""
    ux, uy, uz = u
    # half-angle form: q = (1 + z.u, z x u) normalised; z x u = (-uy, ux, 0)
    w = 1.0 + uz
    if w < 1e-12:  # u = -Z: half a turn about X
        return [0.0, 1.0, 0.0, 0.0]
    norm = math.sqrt(w * w + uy * uy + ux * ux)
    return [w / norm, -uy / norm, ux / norm, 0.0]


def quat_of_matrix(r) -> list[float]:
    """The unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    trace = r[0][0] + r[1][1] + r[2][2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = [0.25 * s, (r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s]
    elif r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        q = [(r[2][1] - r[1][2]) / s, 0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s]
    elif r[1][1] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2])
        q = [(r[0][2] - r[2][0]) / s, (r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1])
        q = [(r[1][0] - r[0][1]) / s, (r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s]
    return q if q[0] >= 0.0 else [-v for v in q]


def _camera(target, offset) -> dict:
    """A camera at target + offset looking at target, Z up (MuJoCo looks along the camera's -Z)."""
    forward = [-v / math.sqrt(sum(o * o for o in offset)) for v in offset]
    right = [forward[1], -forward[0], 0.0]  # forward x Z
    norm = math.sqrt(right[0] ** 2 + right[1] ** 2)
    right = [v / norm for v in right]
    up = [right[1] * forward[2] - right[2] * forward[1], right[2] * forward[0] - right[0] * forward[2],
          right[0] * forward[1] - right[1] * forward[0]]
    return {"pos": _vector([t + o for t, o in zip(target, offset)]), "xyaxes": _vector(right + up)}


def assembly(pose5, mode: str = "000", machine=None, solution=None) -> dict:
    """Where each body is at `pose5` on the IK's solution in `mode` (or the given `solution`, an
    api.Solution of that pose): the joints in world coordinates, beta, q."""
    from gantrytau.kinematics.api import Kinematics

    kinematics = Kinematics("c", machine=machine)
    if solution is None:
        result = kinematics.ik(pose5, mode)
        if result.status != "ok":
            from gantrytau.viz.drawing import unsolved

            raise UserError(unsolved(result) + ": no MuJoCo model to assemble there")
        solution = result.solutions[0]
    from gantrytau.viz.drawing import joint_positions

    geometry = kinematics.machine.geometry
    pose = [float(v) for v in pose5]
    beta, q = float(solution.beta), [float(v) for v in solution.q]
    base, platform = joint_positions(kinematics.machine.kernels, pose, beta, q)  # as `gantrytau draw` places them
    return {"geometry": geometry, "pose": pose, "beta": beta, "q": q, "mode": solution.mode,
            "rotation": rotation(pose[3], beta, pose[4]), "base": base, "platform": platform}


_LINK_COLOURS = {1: "0.12 0.47 0.71 1", 2: "1.0 0.5 0.05 1", 3: "0.17 0.63 0.17 1"}


def _axis(direction) -> str:
    # the ideal track's axis written as the template always wrote it ("1 0 0", not "1.0 0 0")
    return "1 0 0" if tuple(direction) == IDEAL_AXIS else _vector(direction)


def telescopic_reading(geometry, name: str, length: float) -> float:
    """The reading q4 (link C) or q5 (F) of a telescopic link `length` long: length - offset.
    The slide joint's ref and its qpos are readings, as the actuator's target is."""
    return length - encoder_offset(geometry, TELESCOPIC_LINKS[name])


def _rod(mass: float, length: float) -> str:
    """A uniform slender rod's diagonal inertia about its centre, its axis +Z: m L^2 / 12 across."""
    across = mass * length ** 2 / 12.0
    return _vector([across, across, ROD_AXIS_INERTIA * across])


def mass_properties(geometry) -> dict | None:
    """The MJCF's masses from the geometry's mass model (gantrytau.model.mass_model), or None
    when it has none (the Settings' placeholder masses are used). Per body:

      cart k:       cart_mass[k], a point mass on its slide (it only translates: its rotational
                    inertia enters nothing and stays the placeholder's);
      link A B D E: link_mass, a uniform rod from the base joint to the platform joint (centre at
                    L / 2, m L^2 / 12 across, ROD_AXIS_INERTIA of that about its axis);
      link C F:     the outer tube on the link's body (centre outer_length / 2 from the base
                    joint) and the inner rod on the slide's body (centre inner_length / 2 back
                    from the platform joint), each a rod of its own length;
      platform:     mass, com (platform frame, from the TCP) and the full inertia about the com."""
    masses = getattr(geometry, "mass_model", None)
    if masses is None:
        return None
    platform = masses.platform
    floor = MASS_FLOOR * float(platform.mass)
    mass = lambda value: max(float(value), floor)  # noqa: E731
    links = {}
    for name, value in zip(("A", "B", "D", "E"), masses.link_mass):
        links[name] = {"mass": mass(value)}
    for tube in masses.telescopic:
        links[tube.link] = {"mass": mass(tube.outer_mass), "length": float(tube.outer_length),
                            "inner_mass": mass(tube.inner_mass), "inner_length": float(tube.inner_length)}
    inertia = np.array([[float(v) for v in row] for row in platform.inertia])
    smallest, trace = float(np.linalg.eigvalsh(inertia)[0]), float(np.trace(inertia))
    least = MASS_FLOOR * max(trace, float(platform.mass) * 1e-6)
    if smallest < least:
        inertia = inertia + (least - smallest) * np.eye(3)
    return {"carts": [float(v) for v in masses.cart_mass], "links": links,
            "platform": {"mass": float(platform.mass), "com": [float(v) for v in platform.com],
                         "fullinertia": [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
                                         inertia[1, 2]]},
            "gravity": [float(v) for v in masses.gravity]}


def mjcf_context(placed: dict, settings: Settings = Settings()) -> dict:
    geometry, q = placed["geometry"], placed["q"]
    masses = mass_properties(geometry)
    carts, keyframe = [], []
    everything_x = [0.0]
    for cart in (1, 2, 3):
        names = [n for n in LINK_NAMES if CART_OF_LINK[n] == cart]
        mean = [sum(float(geometry.link(n).base_offset[axis]) for n in names) / len(names) for axis in range(3)]
        direction = track_direction(geometry, cart)
        links = []
        keyframe.append(q[cart - 1])
        for name in names:
            link = geometry.link(name)
            start, end = placed["base"][name], placed["platform"][name]
            vector = [e - s for s, e in zip(start, end)]
            length = math.sqrt(sum(v * v for v in vector))
            fixed = None if link.telescopic else float(link.length)
            modelled = length if fixed is None else fixed
            reading = telescopic_reading(geometry, name, modelled) if link.telescopic else None
            entry = {"name": name, "base": _vector(start), "quat": _vector(quat_z_to([v / length for v in vector])),
                     "length": _number(modelled), "half": _number(modelled / 2.0), "telescopic": link.telescopic,
                     "reading": None if reading is None else _number(reading),
                     "actuator": TELESCOPIC_LINKS.get(name), "rgba": _LINK_COLOURS[cart]}
            if masses is None:  # the placeholders
                inertia = max(settings.link_mass * modelled ** 2 / 12.0, 1e-4)
                entry.update(mass=_number(settings.link_mass), com=entry["half"],
                             inertia=_vector([inertia, inertia, 1e-4]), inner_mass=_number(settings.link_mass),
                             inner_com="0", inner_inertia="0.001 0.001 0.001")
            else:
                rod = masses["links"][name]
                rod_length = rod.get("length", modelled)  # a fixed link's rod runs joint to joint
                entry.update(mass=_number(rod["mass"]), com=_number(rod_length / 2.0),
                             inertia=_rod(rod["mass"], rod_length))
                if link.telescopic:  # the inner rod, back from the platform joint (the slide body's origin)
                    entry.update(inner_mass=_number(rod["inner_mass"]), inner_com=_number(-rod["inner_length"] / 2.0),
                                 inner_inertia=_rod(rod["inner_mass"], rod["inner_length"]))
            links.append(entry)
            keyframe += [1.0, 0.0, 0.0, 0.0] + ([reading] if link.telescopic else [])
            everything_x += [start[0], end[0]]
        centre = cart_centre(mean, direction, q[cart - 1], encoder_offset(geometry, cart))
        cart_mass = settings.cart_mass if masses is None else masses["carts"][cart - 1]
        carts.append({"number": cart, "q": _number(q[cart - 1]), "links": links, "axis": _axis(direction),
                      "mass": _number(cart_mass),
                      "centre": _vector(centre), "mean": mean, "direction": direction})
    low, high = min(everything_x) - TRACK_MARGIN, max(everything_x) + TRACK_MARGIN
    # one X extent for the three tracks, each along its direction (as gantrytau draw)
    tracks = [{"cart": c["number"], "fromto": _vector([*point_at_x(c["mean"], c["direction"], low),
                                                       *point_at_x(c["mean"], c["direction"], high)])}
              for c in carts]
    pose = placed["pose"]
    platform_quat = quat_of_matrix(placed["rotation"])
    keyframe += [*pose[:3], *platform_quat]
    joints = [{"name": name, "offset": _vector([float(v) for v in geometry.link(name).platform_offset])}
              for name in LINK_NAMES]
    middle = (low + high) / 2.0
    return {
        "geometry_file": geometry.source_file, "geometry_hash": geometry.content_hash(),
        "ideal_tracks": geometry.ideal_tracks,
        "pose": [_number(v) for v in pose], "beta": _number(placed["beta"]), "mode": placed["mode"],
        "timestep": _number(settings.timestep), "iterations": settings.iterations,
        "tolerance": _number(settings.tolerance), "joint_damping": _number(settings.joint_damping),
        "armature": _number(settings.armature), "solref": settings.solref, "solimp": settings.solimp,
        "kp": _number(settings.kp), "kv": _number(settings.kv), "gravity": _vector(settings.gravity),
        "mass_model": masses is not None, "rod_axis_inertia": _number(ROD_AXIS_INERTIA),
        "light": _vector([middle, 0.4, 4.0]),
        "camera": _camera([middle, 0.45, 0.9], [1.3, -2.7, 0.9]),
        "tracks": tracks, "carts": carts,
        "platform": {"pos": _vector(pose[:3]), "quat": _vector(platform_quat), "joints": joints,
                     **({"com": "0 0 0", "mass": _number(settings.platform_mass), "fullinertia": None}
                        if masses is None else
                        {"com": _vector(masses["platform"]["com"]), "mass": _number(masses["platform"]["mass"]),
                         "fullinertia": _vector(masses["platform"]["fullinertia"])})},
        "actuators": [{"joint": f"q{k}"} for k in range(1, 6)],
        "keyframe_qpos": _vector(keyframe), "keyframe_ctrl": _vector(q),
    }


def mjcf_text(pose5=None, mode: str = "000", machine=None, settings: Settings = Settings(), solution=None) -> str:
    """The MJCF of the machine assembled at pose5 (default: the geometry's home pose)."""
    from gantrytau.codegen.templating import environment

    if pose5 is None:
        from gantrytau.machine.folder import resolve

        pose5 = [float(v) for v in resolve(machine).geometry.home_pose]
    return environment().get_template(TEMPLATE).render(**mjcf_context(assembly(pose5, mode, machine, solution), settings))


