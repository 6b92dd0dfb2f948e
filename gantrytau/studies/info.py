"""`gantrytau info [--json]`: what the machine is, from its geometry.

The mobility of the 5-DoF and the 3-DoF configuration with the parts of the count (seed eq. 2.1,
`gantrytau.mobility`), the links, the joint table, the carts and what moves them, the home pose,
and the source note of every value. The geometry gives no track lengths and no telescopic
strokes, so `info` says so and shows what it has instead: the carts, their axis and their links.
Each cart's axis is its track's direction d_k and each encoder has an offset o_j (the geometry's
[tracks] table, design/general-geometry.md): the JSON's "tracks" gives both, and whether the
machine is the ideal one (every track along +X, every offset 0); the text shows them when not.
The mass model (the geometry's [dynamics] table, gantrytau.model.mass_model) and the drive
train's [dynamics] table (rotor inertia, friction, rated and peak torque) are the JSON's
"dynamics", with their source notes and the 21 inertial parameters; null when neither is given.

`machine_info(geometry, drive_train)` is the plain function; `register(subparsers)` adds the subcommand, whose
`cmd_info(args)` reads the geometry and drive train of `args.machine` (a machine folder, or None for the default).
"""
from __future__ import annotations

import math

from gantrytau.model.drive_train import DriveTrain
from gantrytau.model.geometry import ACTUATORS, CART_OF_LINK, LINK_NAMES, TELESCOPIC_LINKS, TRACK_NAMES, Geometry
from gantrytau.model.mass_model import INERTIAL_PARAMETER_NAMES
from gantrytau.model.mobility import SPATIAL, configurations, telescopic_joints

POSE_NAMES = ("X", "Y", "Z", "alpha", "gamma")
LIMITED = ("the geometry's [limits] table: cart strokes (track ends) for q1..q3 and telescopic ranges for "
           "q4, q5, a cone at every joint, links as capsules and the platform's hub as a sphere; the IK refuses "
           "a solution past any of them (joint_limit, collision)")
NO_STROKES = ("the geometry gives no track lengths and no telescopic strokes: the carts move along their tracks and "
              "the telescopic links C and F change length without limits in the model")


def _floats(values) -> list[float]:
    return [float(v) for v in values]


def _joints_of_link(geometry: Geometry, link: str) -> list[str]:
    """The joints that touch a body of the link (the link, or one of its halves, `C_cart_half`)."""
    return [j.name for j in geometry.joints or ()
            if any(body == link or body.startswith(link + "_") for body in j.bodies)]


def machine_info(geometry: Geometry, drive_train: DriveTrain | None = None) -> dict:
    """The machine's description as plain JSON-ready values (floats, strings, lists, dicts);
    the drive train, when given, adds its [dynamics] table to "dynamics"."""
    if geometry.joints is None:
        mobility = None
    else:
        counts = configurations(geometry)
        mobility = {
            "5dof": counts["5dof"].mobility,
            "3dof": counts["3dof"].mobility,
            "formula": "l = d (n - 1 - j) + sum f_i (seed eq. 2.1): n bodies including the ground, "
                       "j joints, f_i the freedoms of joint i",
            "d": SPATIAL,
            "locked_in_3dof": list(telescopic_joints(geometry)),
            "parts": {name: count.as_dict() for name, count in counts.items()},
        }
    links = {}
    for link in geometry.links:
        links[link.name] = {
            "cart": link.cart,
            "telescopic": link.telescopic,
            "actuator": f"q{TELESCOPIC_LINKS[link.name]}" if link.telescopic else None,
            "length": None if link.length is None else float(link.length),
            "locked_length": None if link.locked_length is None else float(link.locked_length),
            "platform_offset": _floats(link.platform_offset),
            "base_offset": _floats(link.base_offset),
            "joints": _joints_of_link(geometry, link.name),
        }
    joints = None if geometry.joints is None else [
        {"name": j.name, "kind": j.kind, "freedoms": j.freedoms, "bodies": list(j.bodies), "actuator": j.actuator}
        for j in geometry.joints]
    carts = {}
    for cart in sorted(set(CART_OF_LINK.values())):
        carts[str(cart)] = {"actuator": f"q{cart}", "axis": _floats(geometry.direction(cart)),
                            "links": [name for name in LINK_NAMES if CART_OF_LINK[name] == cart]}
    sources = {
        "links": {link.name: dict(link.sources) for link in geometry.links},
        "joints": None if geometry.joints is None else {j.name: dict(j.sources) for j in geometry.joints},
        "home": geometry.home_source,
        "tracks": _tracks_source(geometry),
        "dynamics": None,
    }
    dynamics = _dynamics(geometry, drive_train)
    if dynamics is not None:
        sources["dynamics"] = _dynamics_sources(dynamics)
    return {
        "geometry": {"file": geometry.source_file, "hash": geometry.content_hash()},
        "mobility": mobility,
        "links": links,
        "joints": joints,
        "carts": carts,
        "tracks": _tracks(geometry),
        "strokes": _strokes(geometry),
        "strokes_note": NO_STROKES if geometry.limits is None else LIMITED,
        "limits": _limits(geometry),
        "home": {"pose": _floats(geometry.home_pose), "names": list(POSE_NAMES), "source": geometry.home_source},
        "dynamics": dynamics,
        "sources": sources,
    }


def _tracks_source(geometry: Geometry) -> dict | None:
    """The [tracks] table's source notes, None when the geometry has no table (the ideal default)."""
    return None if geometry.tracks_source is None else dict(geometry.tracks_source)


def _tracks(geometry: Geometry) -> dict:
    """The tracks' unit directions (q1..q3) and the encoders' offsets (q1..q5, m): q is what an
    encoder reads, the model takes q + offset."""
    return {"direction": {name: _floats(d) for name, d in zip(TRACK_NAMES, geometry.directions)},
            "encoder_offset": {name: float(o) for name, o in zip(ACTUATORS, geometry.encoder_offsets)},
            "source": _tracks_source(geometry),
            "ideal": geometry.ideal_tracks}


def _strokes(geometry: Geometry) -> dict | None:
    """The actuator ranges of the [limits] table, {"q1": [lowest, highest], ...} m, or None."""
    if geometry.limits is None:
        return None
    return {f"q{i + 1}": [float(lo), float(hi)] for i, (lo, hi) in enumerate(geometry.limits.actuators)}


def _limits(geometry: Geometry) -> dict | None:
    limits = geometry.limits
    if limits is None:
        return None
    return {"actuators": _strokes(geometry),
            "cones": {c.joint: {"axis": _floats(c.axis), "max_angle": float(c.max_angle), "source": c.source}
                      for c in limits.cones},
            "link_radius": dict(zip(LINK_NAMES, _floats(limits.link_radius))),
            "platform_radius": float(limits.platform_radius),
            "collision_exempt": list(limits.collision_exempt),
            "sources": dict(limits.sources)}


MASS_MODEL_NOTE = ("the geometry's [dynamics] table (docs/model.md#mass-model): carts, fixed links (uniform slender "
                   "rods, joint centre to joint centre), telescopic links (an outer tube from the base joint, an "
                   "inner rod from the platform joint) and the platform")


def _dynamics(geometry: Geometry, drive_train: DriveTrain | None) -> dict | None:
    """The mass model and the drive train's [dynamics], each with its sources; None when neither is given.

    The source notes: "source" (gravity, cart_mass, link_mass), "telescopic"."C"/"F"."source",
    "platform"."source", "drive_train"."source"; with the mass model its inertial parameters
    (gantrytau.model.mass_model.MassModel.inertial_parameters, "inertial_parameter_names" in order)
    and tube lengths (C outer, C inner, F outer, F inner)."""
    model = geometry.mass_model
    drive = None if drive_train is None else drive_train.dynamics
    if model is None and drive is None:
        return None
    values = model.as_dict() if model is not None else dict.fromkeys(
        ("gravity", "cart_mass", "link_mass", "telescopic", "platform", "source"))
    values["note"] = MASS_MODEL_NOTE if model is not None else "the geometry has no [dynamics] table"
    values["inertial_parameters"] = None if model is None else list(model.inertial_parameters())
    values["inertial_parameter_names"] = list(INERTIAL_PARAMETER_NAMES)
    values["tube_lengths"] = None if model is None else [float(v) for v in model.tube_lengths()]
    values["drive_train"] = None if drive is None else drive.as_dict()
    return values


def _dynamics_sources(dynamics: dict) -> dict:
    """Every source note of the dynamics, as info["sources"]["dynamics"] lists them."""
    drive = dynamics["drive_train"]
    mass_model = None if dynamics["source"] is None else {
        **dynamics["source"], "telescopic": {name: t["source"] for name, t in dynamics["telescopic"].items()},
        "platform": dynamics["platform"]["source"]}
    return {"mass_model": mass_model, "drive_train": None if drive is None else drive["source"]}


def models(machine) -> dict:
    """The 3-DoF models beside the 5-DoF one: the simplified model's parameters (with the seed
    value each comes from) and the op count of every generated kernel of both configurations."""
    from gantrytau.kinematics.three_dof import SimplifiedParameters, general_3dof

    # the seed's simplified model exists for the ideal machine only (tracks along X, no offsets)
    simplified = (SimplifiedParameters.from_geometry(machine.geometry).as_dict()
                  if machine.geometry.ideal_tracks else None)
    return {"simplified_3dof": simplified,
            "kernel_ops": {"5dof": dict(machine.kernels.OP_COUNTS),
                           "3dof": dict(general_3dof(machine).kernels.OP_COUNTS)}}


def _vector(values) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def _cart_lines(info: dict) -> list[str]:
    """The carts; with each one's axis, and the encoder offsets, when the machine is not ideal."""
    tracks = info["tracks"]
    if tracks["ideal"]:
        carts = ", ".join(f"cart {n} ({c['actuator']}: {' '.join(c['links'])})" for n, c in info["carts"].items())
        return [f"carts, along X: {carts}"]
    lines = ["carts, along their tracks (unit directions):"]
    lines += [f"  cart {n} ({c['actuator']}: {' '.join(c['links'])}) along ({', '.join(f'{v:.9f}' for v in c['axis'])})"
              for n, c in info["carts"].items()]
    offsets = ", ".join(f"{name} {1e3 * o:+g}" for name, o in tracks["encoder_offset"].items())
    lines.append(f"encoder offsets (mm; the model takes q + offset, q being what the encoder reads): {offsets}")
    return lines


def _notes(*tables) -> str:
    """The distinct source notes of some source tables (nested), as 'assumed' or 'assumed, seed'."""
    notes: set[str] = set()

    def collect(table):
        for value in (table or {}).values():
            collect(value) if isinstance(value, dict) else notes.add(value)
    for table in tables:
        collect(table)
    return ", ".join(sorted(notes))


def _dynamics_lines(dynamics: dict | None) -> list[str]:
    """The mass model and the drive train's dynamics, a short block."""
    if dynamics is None:
        return ["mass model: none (the geometry has no [dynamics] table, the drive train none either)"]
    lines = []
    if dynamics["gravity"] is None:
        lines.append("mass model: none (the geometry has no [dynamics] table)")
    else:
        links = ", ".join(f"{name} {m:g}" for name, m in dynamics["link_mass"].items())
        lines.append(f"mass model (docs/model.md#mass-model), gravity {_vector(dynamics['gravity'])} m/s^2, sources: "
                     + _notes(dynamics["source"], *(t["source"] for t in dynamics["telescopic"].values()),
                              dynamics["platform"]["source"]))
        lines.append(f"  carts {', '.join(f'{m:g}' for m in dynamics['cart_mass'])} kg; links {links} kg "
                     "(uniform slender rods)")
        tubes = "; ".join(f"{name} outer {t['outer_mass']:g} kg x {t['outer_length']:g} m, inner {t['inner_mass']:g} "
                          f"kg x {t['inner_length']:g} m" for name, t in dynamics["telescopic"].items())
        lines.append(f"  telescopic: {tubes}")
        platform = dynamics["platform"]
        inertia = platform["inertia"]
        if all(inertia[i][j] == 0 for i in range(3) for j in range(3) if i != j):
            shown = "diag " + _vector(inertia[i][i] for i in range(3))
        else:
            shown = "[" + ", ".join(_vector(row) for row in inertia) + "]"
        lines.append(f"  platform {platform['mass']:g} kg, centre of mass {_vector(platform['com'])} m from the TCP, "
                     f"inertia {shown} kg m^2 about it")
    drive = dynamics["drive_train"]
    if drive is None:
        lines.append("  drive train: no [dynamics] table")
    else:
        lines.append(f"  drive train (q1..q5; sources: {_notes(drive['source'])}): rotor inertia "
                     f"{_vector(drive['rotor_inertia'])} kg m^2, viscous {_vector(drive['viscous'])} N s/m, "
                     f"Coulomb {_vector(drive['coulomb'])} N")
        torques = ", ".join(f"{r:g}/{p:g}" for r, p in zip(drive["rated_torque"], drive["peak_torque"]))
        lines.append(f"  motor torque rated/peak (N m): {torques}")
    return lines


def format_info(info: dict) -> str:
    """The readable summary `gantrytau info` prints."""
    lines = [f"geometry {info['geometry']['file']} (hash {info['geometry']['hash']})"]
    mobility = info["mobility"]
    if mobility is None:
        lines.append("mobility: unknown (the geometry has no joint table)")
    else:
        lines.append("mobility (Chebychev-Grubler-Kutzbach, seed eq. 2.1): l = 6 (n - 1 - j) + sum f_i")
        five, three = mobility["parts"]["5dof"], mobility["parts"]["3dof"]
        lines.append(f"  5-DoF: {five['formula']}   (n = {five['bodies']} bodies with the ground, "
                     f"j = {five['joints']} joints, {five['freedoms']} freedoms; L = {five['legs']} legs)")
        lines.append(f"  3-DoF, {' and '.join(three['locked'])} locked: {three['formula']}")
    if info["joints"] is not None:
        kinds: dict[str, list[int]] = {}
        for joint in info["joints"]:
            kinds.setdefault(joint["kind"], []).append(joint["freedoms"])
        summary = " + ".join(f"{len(f)} {kind} x {f[0]}" for kind, f in kinds.items())
        total = sum(sum(f) for f in kinds.values())
        lines.append(f"joints: {len(info['joints'])} ({summary} = {total} freedoms)")
        width = max(len(j["name"]) for j in info["joints"])
        for joint in info["joints"]:
            driven = f"  {joint['actuator']}" if joint["actuator"] else ""
            lines.append(f"  {joint['name']:<{width}}  {joint['kind']:<9}  {joint['freedoms']} DoF  "
                         f"{joint['bodies'][0]} - {joint['bodies'][1]}{driven}")
    lines.append("links:")
    for name, link in info["links"].items():
        if link["telescopic"]:
            size = f"telescopic, length {link['actuator']} (locked {link['locked_length']:g} m)"
        else:
            size = f"length {link['length']:g} m"
        lines.append(f"  {name}  cart {link['cart']}  {size}  platform offset {_vector(link['platform_offset'])}  "
                     f"base offset {_vector(link['base_offset'])}")
    lines += _cart_lines(info)
    lines.append(f"tracks and strokes: {info['strokes_note']}")
    limits = info.get("limits")
    if limits is not None:
        ranges = ", ".join(f"{name} [{lo:g}, {hi:g}]" for name, (lo, hi) in limits["actuators"].items())
        lines.append(f"  actuator ranges (m): {ranges}")
        cones = ", ".join(f"{name} {math.degrees(c['max_angle']):.0f}" for name, c in limits["cones"].items())
        lines.append(f"  joint cones (deg): {cones}")
        radii = sorted(set(limits["link_radius"].values()))
        exempt = ", ".join(limits["collision_exempt"]) or "none"
        lines.append(f"  collisions: links of radius {', '.join(f'{1e3 * r:g}' for r in radii)} mm, the platform's "
                     f"hub {1e3 * limits['platform_radius']:g} mm about the TCP; exempt pairs: {exempt}")
    home = info["home"]
    pose = ", ".join(f"{n} = {v:g}" for n, v in zip(home["names"], home["pose"]))
    lines.append(f"home: {pose} ({home['source']})")
    lines += _dynamics_lines(info.get("dynamics"))
    sources = info["sources"]
    counts: dict[str, int] = {}
    for table in list(sources["links"].values()) + list((sources["joints"] or {}).values()):
        for note in table.values():
            counts[note] = counts.get(note, 0) + 1
    if "kernel_ops" in info:
        ops = info["kernel_ops"]
        lines.append("generated kernels, operations after CSE (5-DoF | 3-DoF, C and F locked):")
        for name in sorted(set(ops["5dof"]) | set(ops["3dof"])):
            five, three = ops["5dof"].get(name, "-"), ops["3dof"].get(name, "-")
            lines.append(f"  {name:<22} {five:>5} | {three:>5}")
    if "simplified_3dof" in info and info["simplified_3dof"] is None:
        lines.append("simplified 3-DoF model (seed 2.2.1): none, it is the ideal machine's (tracks along X, "
                     "no encoder offsets)")
    elif "simplified_3dof" in info:
        simple = info["simplified_3dof"]
        parts = ", ".join(f"{n} = {v['length']:g} m (link {v['link']}, base Y {v['base_y']:g}, Z {v['base_z']:g})"
                          for n, v in simple["links"].items())
        lines.append(f"simplified 3-DoF model (seed 2.2.1): {parts}, y_offset {simple['y_offset']:g} m")
    lines.append("sources (values per note; --json lists each):")
    lines += [f"  {n:>3}  {note}" for note, n in sorted(counts.items())]
    return "\n".join(lines)


