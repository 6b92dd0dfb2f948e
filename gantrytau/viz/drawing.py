"""A drawing of the machine at one pose: tracks, carts, the six links, the platform and the TCP
(the seed's Figs 2.13 and 2.15), as coordinates (`machine_segments`) and as a PNG (`draw`).

Everything comes from the IK of the pose and the machine's geometry (docs/model.md#frames):
base joint k is `Kb = base_offset + (q_cart + o_cart) * d_cart` (d the track's direction and o
the encoder's offset, the geometry's [tracks]; d = +X and o = 0 on the ideal machine, so
`base_offset + [q_cart, 0, 0]`), platform joint k is
`Kp = Rx(alpha) Rz(gamma) Ry(beta) * platform_offset + TCP`, both as the machine's generated
`joints` kernel gives them (the one the limit checks use). q is what the encoders read.

The segments, each {"name", "kind", "start", "end"} with coordinates as plain floats (m):

- "link A" .. "link F" (kind "link"): base joint to platform joint, with "cart", "telescopic"
  and "length" (the fixed link length, or q4 + o4 / q5 + o5 for the telescopic C / F: the
  reading plus its encoder's offset).
- "track 1" .. "track 3" (kind "track"): the line along the track's direction through the
  centroid of the cart's base offsets (along X on the ideal machine; track 1: y = 0, z = 1.6;
  track 2: y = 0.3, z = 1.4; track 3: y = 0.125, z = 0.188 with the default geometry). The drawn
  extent in X is the same for all three tracks: from the smallest to the largest X of the global
  origin (the right end of track 3), the carts and every joint, widened by TRACK_MARGIN on each
  side. The real tracks' length is not in the seed.
- "cart 1" .. "cart 3" (kind "cart"): a CART_LENGTH long bar along its track centred at the
  centroid + (q_cart + o_cart) * d_cart (on the ideal machine x = q_cart plus the mean X base
  offset of its joints, 0 in the default geometry), with "q" (the reading) and "position" (the
  bar's centre); and "cart k - link X" (kind "cart"): the cart's crossbar from that centre to
  each of its base joints.
- "platform X-Y" (kind "platform"): the platform's outline, the triangle of the upper joints
  A-B-C and the triangle of the lower joints D-E-F, and its spokes "platform TCP-X" from the
  tool point to each joint (the platform is one rigid body with the TCP at its origin).
- "TCP" (kind "point"): the tool point, start = end.
"""
from __future__ import annotations

import math
from pathlib import Path

from gantrytau.core.errors import UserError
from gantrytau.kinematics.trig import trig_pose
from gantrytau.model.geometry import LINK_NAMES, TELESCOPIC_LINKS
from gantrytau.viz.tracks import cart_centre, encoder_offset, point_at_x, track_direction

TRACK_MARGIN = 0.25     # m beyond the outermost cart, joint or origin on each end of the drawn tracks
CART_LENGTH = 0.15      # m, the drawn length of a cart along its track
END_ON_LENGTH = 0.005   # m: a track or cart whose projection in a view is shorter is seen end on
VIEWS = ("3d", "front", "side", "top")
# a view's two axes (indices into x, y, z) and title; the 3D view is set apart
_PLANES = {"front": (0, 2, "front (XZ plane, looking along +Y)"),
           "side": (1, 2, "side (YZ plane, looking along -X)"),
           "top": (0, 1, "top (XY plane, looking down -Z)")}
_UPPER_OUTLINE = (("A", "B"), ("B", "C"), ("C", "A"))
_LOWER_OUTLINE = (("D", "E"), ("E", "F"), ("F", "D"))
_ARM_COLOURS = {1: "tab:blue", 2: "tab:orange", 3: "tab:green"}


def _point(values) -> list[float]:
    return [float(v) for v in values]


def _segment(name: str, kind: str, start, end, **extra) -> dict:
    return {"name": name, "kind": kind, "start": _point(start), "end": _point(end), **extra}


def unsolved(result) -> str:
    """Why an IK result has no solution: "pose (1, 0.8, 5, 0, 0) is unreachable (link D/E)"."""
    message = f"pose ({', '.join(f'{v:.6g}' for v in result.pose)}) is {result.status}"
    return message + (f" (link {result.link})" if result.link else "")


def joint_positions(kernels, pose5, beta: float, q) -> tuple[dict, dict]:
    """Every base joint (on its cart, at q + o along its track) and platform joint (R p + TCP,
    R = Rx Rz Ry) in world coordinates at an IK solution, by the `joints` kernel of `kernels` (a
    machine's generated kernels module, `machine.kernels`): ({link: [x, y, z]}, {link: [x, y, z]})."""
    out = kernels.joints(trig_pose([float(v) for v in pose5], float(beta)), [float(v) for v in q])
    base = {name: list(out.base_joints[3 * i:3 * i + 3]) for i, name in enumerate(LINK_NAMES)}
    platform = {name: list(out.platform_joints[3 * i:3 * i + 3]) for i, name in enumerate(LINK_NAMES)}
    return base, platform


def telescopic_length(geometry, name: str, q) -> float:
    """The length of telescopic link C or F: its reading q4 / q5 plus the encoder's offset."""
    actuator = TELESCOPIC_LINKS[name]
    return q[actuator - 1] + encoder_offset(geometry, actuator)


def machine_segments(pose5, mode: str = "000", machine=None, backend: str = "c", near_beta: float | None = None) -> dict:
    """The machine at `pose5` = (X, Y, Z, alpha, gamma) in assembly `mode`, as segments (see the
    module docstring): {"pose", "mode", "beta", "q", "tcp", "segments"}. A pose the IK cannot
    solve is a UserError with the IK's status and link. `machine`: a machine folder (default:
    the package's own machine); `near_beta`: the branch nearest this beta (tracking), else the
    principal one."""
    from gantrytau.kinematics.api import Kinematics

    kinematics = Kinematics(backend, machine=machine)
    result = kinematics.ik(pose5, mode, near_beta)
    if result.status != "ok":
        raise UserError(unsolved(result) + ": nothing to draw")
    solution = result.solutions[0]
    geometry = kinematics.machine.geometry
    x, y, z = result.pose[:3]
    beta, q = float(solution.beta), [float(v) for v in solution.q]
    tcp = [float(x), float(y), float(z)]
    base, platform = joint_positions(kinematics.machine.kernels, result.pose, beta, q)
    carts = {1: [], 2: [], 3: []}
    for name in LINK_NAMES:
        carts[geometry.link(name).cart].append(name)

    links = []
    for name in LINK_NAMES:
        link = geometry.link(name)
        length = telescopic_length(geometry, name, q) if link.telescopic else float(link.length)
        links.append(_segment(f"link {name}", "link", base[name], platform[name], link=name, cart=link.cart,
                              telescopic=link.telescopic, length=length))

    # the tracks: one X extent for all three (the module docstring)
    xs = [0.0, *q[:3], *(p[0] for p in base.values()), *(p[0] for p in platform.values()), tcp[0]]
    low, high = min(xs) - TRACK_MARGIN, max(xs) + TRACK_MARGIN
    tracks, cart_segments = [], []
    for cart, names in carts.items():
        # the centroid of the joints' offsets, exact (the geometry's rationals), then as floats
        mean = [float(sum(geometry.link(n).base_offset[axis] for n in names) / len(names)) for axis in range(3)]
        direction = track_direction(geometry, cart)
        tracks.append(_segment(f"track {cart}", "track", point_at_x(mean, direction, low),
                               point_at_x(mean, direction, high), cart=cart))
        centre = cart_centre(mean, direction, q[cart - 1], encoder_offset(geometry, cart))
        half = [CART_LENGTH / 2 * d for d in direction]
        cart_segments.append(_segment(f"cart {cart}", "cart", [c - h for c, h in zip(centre, half)],
                                      [c + h for c, h in zip(centre, half)], cart=cart, q=q[cart - 1],
                                      position=_point(centre)))
        for n in names:
            cart_segments.append(_segment(f"cart {cart} - link {n}", "cart", centre, base[n], cart=cart, link=n))

    outline = [_segment(f"platform {a}-{b}", "platform", platform[a], platform[b])
               for a, b in (*_UPPER_OUTLINE, *_LOWER_OUTLINE)]
    spokes = [_segment(f"platform TCP-{n}", "platform", tcp, platform[n]) for n in LINK_NAMES]
    return {
        "pose": [float(v) for v in result.pose],
        "mode": solution.mode,
        "beta": beta,
        "q": q,
        "tcp": tcp,
        "segments": [*links, *tracks, *cart_segments, *outline, *spokes, _segment("TCP", "point", tcp, tcp)],
    }


def locked_scene(scene: dict) -> dict:
    """The scene in the 3-DoF configuration (C and F locked; alpha = gamma = 0): "dof": 3, q of
    q1..q3, "locked": the lengths of C and F, and their link segments marked "locked"."""
    pose = scene["pose"]
    if pose[3] != 0.0 or pose[4] != 0.0:
        raise UserError(f"the 3-DoF configuration keeps alpha = gamma = 0 (C and F locked), got alpha = {pose[3]:g}, "
                        f"gamma = {pose[4]:g}")
    q = scene["q"]
    segments = [{**s, "locked": True} if s["kind"] == "link" and s.get("telescopic") else s for s in scene["segments"]]
    lengths = {s["link"]: s["length"] for s in segments if s.get("locked")}  # reading + offset
    return {**scene, "dof": 3, "q": q[:3], "locked": {"C": lengths["C"], "F": lengths["F"]}, "segments": segments}


def _layout(count: int) -> tuple[int, int]:
    return {1: (1, 1), 2: (1, 2), 3: (1, 3)}.get(count, (2, (count + 1) // 2))


def check_views(views) -> tuple[str, ...]:
    if isinstance(views, str):
        views = tuple(v.strip() for v in views.split(",") if v.strip())
    views = tuple(views)
    unknown = [v for v in views if v not in VIEWS]
    if not views or unknown or len(set(views)) != len(views):
        raise UserError(f"views must be distinct names among {', '.join(VIEWS)}, got {', '.join(map(str, views)) or 'none'}")
    return views


def _middle(segment) -> list[float]:
    return [(a + b) / 2 for a, b in zip(segment["start"], segment["end"])]


def seen_end_on(segment, plane) -> bool:
    """Whether a track or cart, projected onto the view's `plane` (i, j), is shorter than
    END_ON_LENGTH: the side view looks along X, and a track tilted by 1 mrad spans a few mm
    there; it is drawn as its cross-section, as an exactly X-aligned one. Never in 3D (None)."""
    if plane is None:
        return False
    start, end = segment["start"], segment["end"]
    return math.hypot(*(end[axis] - start[axis] for axis in plane)) < END_ON_LENGTH


def _draw_view(ax, scene: dict, plane=None) -> None:
    """The segments on one axes: `plane` (i, j) for a 2D projection, None for the 3D axes."""
    def coords(segment):
        start, end = segment["start"], segment["end"]
        if plane is None:
            return [start[0], end[0]], [start[1], end[1]], [start[2], end[2]]
        i, j = plane
        return [start[i], end[i]], [start[j], end[j]]

    def place(point):
        return point if plane is None else [point[plane[0]], point[plane[1]]]

    def end_on(segment):
        return seen_end_on(segment, plane)

    for segment in scene["segments"]:
        kind = segment["kind"]
        if kind == "track":
            if end_on(segment):  # a track seen (nearly) end on, as in the side view: its cross-section
                middle = place(_middle(segment))
                ax.plot(*middle, marker="s", markersize=11, color="0.55", alpha=0.6, zorder=1)
                ax.text(*middle, f"   track {segment['cart']}", color="0.35", fontsize=8, va="top")
            else:
                ax.plot(*coords(segment), color="0.55", linewidth=5, solid_capstyle="butt", alpha=0.6, zorder=1)
                ax.text(*place(segment["start"]), f" track {segment['cart']}", color="0.35", fontsize=7,
                        va="bottom")
        elif kind == "cart":
            if "link" in segment:
                ax.plot(*coords(segment), color="black", linewidth=1.5)
            elif end_on(segment):
                ax.plot(*place(segment["position"]), marker="s", markersize=6, color="black", zorder=3)
            else:
                ax.plot(*coords(segment), color="black", linewidth=8, solid_capstyle="butt", zorder=3)
                label = f"  cart {segment['cart']}"
                if plane == (0, 2):  # the front view, where the carts stand apart: their q too
                    label += f"\n  q{segment['cart']}={segment['q']:+.4f} m"
                ax.text(*place(segment["end"]), label, fontsize=7, va="center")
        elif kind == "link":
            telescopic = segment["telescopic"] and not segment.get("locked")
            ax.plot(*coords(segment), color="tab:red" if telescopic else _ARM_COLOURS[segment["cart"]],
                    linewidth=2.2, linestyle="--" if telescopic else "-", zorder=4)
            # labels apart along the link: B || C and D || F share a line in some views
            share = 0.4 if telescopic else 0.6
            middle = [a + share * (b - a) for a, b in zip(segment["start"], segment["end"])]
            ax.text(*place(middle), f" {segment['link']}", fontsize=9, fontweight="bold",
                    color="tab:red" if telescopic else _ARM_COLOURS[segment["cart"]])
            ax.plot(*([[c] for c in place(segment["start"])]), marker="o", markersize=3.5, color="black")
            ax.plot(*([[c] for c in place(segment["end"])]), marker="o", markersize=3.5, color="black")
        elif kind == "platform":
            spoke = "TCP-" in segment["name"]
            ax.plot(*coords(segment), color="darkmagenta", linewidth=0.8 if spoke else 2.0,
                    linestyle=":" if spoke else "-", zorder=5)
        elif kind == "point":
            ax.plot(*([[c] for c in place(segment["start"])]), marker="*", markersize=12, color="red", zorder=6)


def track_legend(scene: dict) -> str:
    """The legend of the tracks: "along X" when every drawn track is exactly along X (the ideal
    machine, its picture as before), else "along their directions"."""
    tracks = [s for s in scene["segments"] if s["kind"] == "track"]
    along_x = all(t["start"][1:] == t["end"][1:] for t in tracks)
    return f"tracks 1-3 ({'along X' if along_x else 'along their directions'})"


def telescopic_legend(scene: dict) -> str:
    """The legend of C and F: "C = q4, F = q5" when their lengths are the readings (no encoder
    offsets, the ideal machine's picture as before), else the lengths as reading + offset."""
    q, links = scene["q"], {s["link"]: s for s in scene["segments"] if s["kind"] == "link"}
    readings = links["C"]["length"] == q[3] and links["F"]["length"] == q[4]
    return f"telescopic: {'C = q4, F = q5' if readings else 'C = q4 + o4, F = q5 + o5'}"


def _bounds(scene: dict) -> list[tuple[float, float]]:
    points = [p for s in scene["segments"] for p in (s["start"], s["end"])]
    return [(min(p[i] for p in points), max(p[i] for p in points)) for i in range(3)]


def _figure(scene: dict, views: tuple[str, ...]):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    rows, columns = _layout(len(views))
    figure = Figure(figsize=(7.0 * columns, 6.0 * rows))
    bounds = _bounds(scene)
    names = "XYZ"
    for index, view in enumerate(views, start=1):
        if view == "3d":
            ax = figure.add_subplot(rows, columns, index, projection="3d")
            _draw_view(ax, scene)
            ax.set(xlabel="X (m)", ylabel="Y (m)", zlabel="Z (m)", title="3D view")
            centre = [(lo + hi) / 2 for lo, hi in bounds]
            spans = []
            for i, (lo, hi) in enumerate(bounds):
                h = max((hi - lo) / 2 * 1.05, 0.1)
                spans.append(2 * h)
                getattr(ax, f"set_{'xyz'[i]}lim")(centre[i] - h, centre[i] + h)
            ax.set_box_aspect(spans, zoom=1.15)
            ax.view_init(elev=20, azim=-60)
        else:
            i, j, title = _PLANES[view]
            ax = figure.add_subplot(rows, columns, index)
            _draw_view(ax, scene, (i, j))
            ax.set(xlabel=f"{names[i]} (m)", ylabel=f"{names[j]} (m)", title=title)
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(True, alpha=0.3)
    q = scene["q"]
    pose = scene["pose"]
    if scene.get("dof") == 3:
        locked = scene["locked"]
        heading = (f"Gantry-Tau, 3 DoF (C, F locked at {locked['C']:.4f}, {locked['F']:.4f} m), at X={pose[0]:.4f} "
                   f"Y={pose[1]:.4f} Z={pose[2]:.4f} m, mode {scene['mode']}")
        actuators = f"q1={q[0]:+.5f}  q2={q[1]:+.5f}  q3={q[2]:+.5f} m"
    else:
        heading = (f"Gantry-Tau at X={pose[0]:.4f} Y={pose[1]:.4f} Z={pose[2]:.4f} m, alpha={pose[3]:.4f} "
                   f"gamma={pose[4]:.4f} rad, mode {scene['mode']}")
        actuators = f"q1={q[0]:+.5f}  q2={q[1]:+.5f}  q3={q[2]:+.5f}  q4={q[3]:.5f}  q5={q[4]:.5f} m"
    figure.suptitle(f"{heading}\nbeta={scene['beta']:+.5f} rad   {actuators}", fontsize=12)
    legend = [Line2D([], [], color=_ARM_COLOURS[1], lw=2.2, label="arm 1: link A (fixed)"),
              Line2D([], [], color=_ARM_COLOURS[2], lw=2.2, label="arm 2: link B (fixed)"),
              Line2D([], [], color=_ARM_COLOURS[3], lw=2.2, label="arm 3: links D, E (fixed)"),
              Line2D([], [], color="tab:red", lw=2.2, ls="--", label=telescopic_legend(scene))
              if scene.get("dof") != 3 else Line2D([], [], color="0.3", lw=2.2, label="C, F locked (3 DoF)"),
              Line2D([], [], color="0.55", lw=5, alpha=0.6, label=track_legend(scene)),
              Line2D([], [], color="black", lw=6, label="carts at q1, q2, q3"),
              Line2D([], [], color="darkmagenta", lw=2, label="platform"),
              Line2D([], [], color="red", marker="*", ls="", markersize=12, label="TCP")]
    figure.legend(handles=legend, loc="lower center", ncol=4, fontsize=9, frameon=False)
    figure.tight_layout(rect=(0, 0.05, 1, 0.95))
    return figure


def draw(pose5, mode: str = "000", machine=None, out: str | Path = "robot.png", views=VIEWS,
         backend: str = "c", scene: dict | None = None) -> dict:
    """Draw the machine at `pose5` (as `machine_segments`) to the PNG `out`, one panel per view
    of `views` (among "3d", "front", "side", "top"; default all four, a 2x2 grid), with the
    actuator values q1..q5 and beta; written all or nothing (a pose that cannot be solved, or
    a file that cannot be written, is a UserError and leaves no file). The scene drawn, as
    `machine_segments` gives it (or `scene`, if given, already computed for this pose)."""
    views = check_views(views)
    out = Path(out)
    folder = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise UserError(f"{out}: cannot write (it is a folder)")
    if not folder.is_dir():
        raise UserError(f"{out}: cannot write (no folder {folder})")
    if scene is None:
        scene = machine_segments(pose5, mode, machine, backend)
    figure = _figure(scene, views)
    from gantrytau.core.files import write_atomically

    write_atomically(out, lambda handle: figure.savefig(handle, format="png", dpi=90), text=False)
    return scene


