"""`gantrytau workspace`: the machine's workspace on a grid, its conditioning and its margins.

The method. Positions (X, Y, Z) are laid on a regular grid of spacing `resolution` over a box.
Each grid point is a cell of resolution^3, so the volume is the number of cells in the
workspace times resolution^3. A position is in the workspace at one orientation
(alpha, gamma) when the IK of that pose on the chosen assembly mode is "ok". In the C solver
"ok" already means reachable on the branch, within every actuator range and joint cone, and
collision-free (gantrytau.geometry_limits). With a range of orientations (`--alpha MIN:MAX:K`,
`--gamma ...`), the grid of K_alpha x K_gamma orientations is sampled, and a position is in
the workspace when it is ok at every one of them (the total-orientation workspace). Its
figures are then the worst over the orientations: the largest condition number and the
smallest margin. A position that fails one orientation is not solved at the ones after it.

The figures at a position in the workspace:
- condition number: np.linalg.cond of the 5x5 Jacobian dq/d(X, Y, Z, alpha, gamma), as it
  comes (m/m and m/rad columns, not rescaled); inf where that Jacobian is singular;
- margin to the nearest limit, m: the smallest of the limit margins (gantrytau.core.abi.LIMIT_LABELS).
  Actuator ranges and collision clearances are already lengths. A cone margin (rad) is
  multiplied by its link's length (q4, q5 for C and F at that solution), which gives the arc
  its far end can still travel. Pairs in the geometry's `collision_exempt` are no limit and
  are left out.

The box. `--bounds` gives it. Without it, the box comes from the geometry's limits. A platform
joint is at most its link's length from that link's base joint, and the TCP is at most
|platform offset| from the platform joint. So the TCP is within r_k = L_k + |p_k| of base
joint k, where L_k is the length of a fixed link and the highest of the telescopic range for
C and F. Base joint k is at b_k + (q_c + o_c) d_c: its base offset, moved along its cart's
track direction d_c by the encoder reading q_c plus the encoder's offset o_c, with q_c within
the cart's stroke (the limits are in readings). So the base joint is on the segment
b_k + [low + o_c, high + o_c] d_c, and every link gives a box that holds the workspace: the
segment's box widened by r_k along each axis (for tracks along X: the stroke plus b_kx in X,
b_ky and b_kz in Y and Z, each +- r_k). The default is the intersection of the six. For the default geometry that is 4.0 x 2.2 x 1.3 m: 1.5 million
points at 0.02 m, evaluated in 0.9 s on two cores (11.5 million at 0.01 m in 8 s). The looser
box "the strokes +- the longest link in X, the base offsets +- the longest link and the largest
platform offset in Y and Z" is 4.9 x 3.4 x 4.5 m, 9.5 million points at 0.02 m, all but the
1.5 million certainly outside. Without a [limits] table the carts' travel along X has no end,
so there is no box and `--bounds` is required.

The grid is evaluated in chunks of CHUNK_POSES poses through the batch functions (C, on
threads, the GIL released): ik_batch for the verdict, and for the ok rows only,
jacobian_batch and limit_margins_batch.
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from gantrytau.core import abi
from gantrytau.core import resources
from gantrytau.core.errors import UserError
from gantrytau.model.geometry import LINK_NAMES, TELESCOPIC_LINKS

DEFAULT_RESOLUTION = 0.02          # m
DEFAULT_ORIENTATION_SAMPLES = 3    # K of MIN:MAX when not given
MAX_ORIENTATION_SAMPLES = 50
MAX_POINTS = 200_000_000           # grid points x orientations; beyond, the run is refused
CHUNK_POSES = 20_000               # big enough for the threads, small enough for the progress bar
PATH_SAMPLES = 2000                # positions drawn per shipped path
SHIPPED_PATHS = ("short_path", "long_path")

OK = abi.STATUS["ok"]
_LIMIT_CODES = {label: code for code, label in abi.LIMIT_LABELS.items() if label is not None}
# the margin columns of each link's base and platform cones, links A..F in geometry order
BASE_CONES = [_LIMIT_CODES[f"{name}_base"] for name in LINK_NAMES]
PLATFORM_CONES = [_LIMIT_CODES[f"{name}_platform"] for name in LINK_NAMES]
NO_LIMIT = -1


# ---------------------------------------------------------------- the arguments


def orientation_values(text: str, name: str) -> tuple[float, ...]:
    """`--alpha`/`--gamma`: one value (rad), or `MIN:MAX[:K]`, K values from MIN to MAX (default 3)."""
    from gantrytau.core.numbers import parse_number

    parts = str(text).split(":")
    if len(parts) > 3:
        raise UserError(f"--{name} {text}: give a value or MIN:MAX[:K]")
    try:
        ends = [parse_number(p.strip()) for p in parts[:2]]
    except ValueError as error:
        raise UserError(f"--{name} {text}: the value, MIN and MAX must be numbers in rad ({error})") from None
    if not all(abs(v) <= abi.MAX_ANGLE for v in ends):
        raise UserError(f"--{name} {text}: angles must be within +-{abi.MAX_ANGLE} rad")
    if len(ends) == 1:
        return (ends[0],)
    low, high = ends
    if not low < high:
        raise UserError(f"--{name} {text}: MIN must be below MAX")
    count = DEFAULT_ORIENTATION_SAMPLES
    if len(parts) == 3:
        if not parts[2].strip().isdigit() or not 2 <= int(parts[2]) <= MAX_ORIENTATION_SAMPLES:
            raise UserError(f"--{name} {text}: K must be a whole number from 2 to {MAX_ORIENTATION_SAMPLES}")
        count = int(parts[2])
    return tuple(float(v) for v in np.linspace(low, high, count))


def checked_bounds(values) -> tuple[tuple[float, float], ...]:
    """--bounds XMIN XMAX YMIN YMAX ZMIN ZMAX as three (low, high) pairs, each low below its high."""
    values = [float(v) for v in values]
    if len(values) != 6 or not all(math.isfinite(v) and abs(v) <= abi.MAX_LENGTH for v in values):
        raise UserError(f"--bounds: give six finite numbers within +-{abi.MAX_LENGTH} m: XMIN XMAX YMIN YMAX ZMIN ZMAX")
    pairs = tuple((values[i], values[i + 1]) for i in (0, 2, 4))
    for axis, (low, high) in zip("XYZ", pairs):
        if not low < high:
            raise UserError(f"--bounds: {axis}MIN ({low}) must be below {axis}MAX ({high})")
    return pairs


def _checked_resolution(resolution: float) -> float:
    resolution = float(resolution)
    if not (math.isfinite(resolution) and 1e-4 <= resolution <= 10.0):
        raise UserError(f"--resolution {resolution}: give a grid spacing from 0.0001 to 10 m")
    return resolution


# ---------------------------------------------------------------- the box and the grid


def _actuator_of(link) -> int:
    """The index in q1..q5 of the actuator that sets a telescopic link's length (q4: C, q5: F)."""
    return TELESCOPIC_LINKS[link.name] - 1


def _link_reach(geometry, link) -> float:
    """r_k = L_k + |p_k|: how far the TCP can be from the link's base joint."""
    if link.telescopic:
        length = float(geometry.limits.actuators[_actuator_of(link)][1])
    else:
        length = float(link.length)
    return length + math.hypot(*map(float, link.platform_offset))


def _base_joint_travel(geometry, link) -> tuple[list[float], list[float]]:
    """The ends of the segment the link's base joint travels on: b + (q + o) d at the lowest and
    the highest reading q of its cart's stroke. (For a track along X with no offset this is
    exactly (low + b_x, b_y, b_z) and (high + b_x, b_y, b_z): the default box is unchanged.)"""
    low, high = (float(v) for v in geometry.limits.actuators[link.cart - 1])
    offset = float(geometry.encoder_offset(link.cart))
    direction = [float(v) for v in geometry.direction(link.cart)]
    base = [float(v) for v in link.base_offset]
    return ([(low + offset) * d + b for d, b in zip(direction, base)],
            [(high + offset) * d + b for d, b in zip(direction, base)])


def default_bounds(geometry) -> tuple[tuple[float, float], ...]:
    """The box every link's reach allows (module docstring); a UserError without limits."""
    if geometry.limits is None:
        raise UserError("this machine's geometry has no [limits] table, so its carts' travel along their tracks has no end "
                        "and the workspace has no default box: give --bounds XMIN XMAX YMIN YMAX ZMIN ZMAX")
    boxes = []
    for link in geometry.links:
        reach = _link_reach(geometry, link)
        start, end = _base_joint_travel(geometry, link)
        boxes.append(tuple((min(a, b) - reach, max(a, b) + reach) for a, b in zip(start, end)))
    box = tuple((max(b[axis][0] for b in boxes), min(b[axis][1] for b in boxes)) for axis in range(3))
    if any(low >= high for low, high in box):
        raise UserError(f"no position is within reach of every link (the box {box} is empty)")
    return box


def grid_axis(low: float, high: float, resolution: float, anchor: float | None = None) -> np.ndarray:
    """Grid points from low to high, `resolution` apart; with an anchor, the grid is shifted to
    pass through it (so the slices through the home pose are grid planes) and widened to cover
    [low, high]."""
    if anchor is not None:
        low = anchor + math.floor((low - anchor) / resolution + 1e-9) * resolution
        high = anchor + math.ceil((high - anchor) / resolution - 1e-9) * resolution
    count = int(math.floor((high - low) / resolution + 1e-9)) + 1
    return low + resolution * np.arange(count)


def grid_axes(geometry, resolution: float, bounds=None) -> list[np.ndarray]:
    """The X, Y, Z grid: over bounds ((xmin, xmax), (ymin, ymax), (zmin, zmax)) as given, or over
    default_bounds through the home position."""
    resolution = _checked_resolution(resolution)
    if bounds is None:
        home = [float(v) for v in geometry.home_pose[:3]]
        return [grid_axis(lo, hi, resolution, anchor) for (lo, hi), anchor in zip(default_bounds(geometry), home)]
    return [grid_axis(lo, hi, resolution) for lo, hi in checked_bounds([v for pair in bounds for v in pair])]


# ---------------------------------------------------------------- the result


@dataclass
class WorkspaceMap:
    """The workspace on the grid x, y, z (m): ok (nx, ny, nz), the worst condition number and the
    smallest margin (m) over the orientations at each point in it (NaN outside)."""
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    resolution: float
    alphas: tuple[float, ...]
    gammas: tuple[float, ...]
    mode: str
    ok: np.ndarray
    condition: np.ndarray
    margin_m: np.ndarray
    nearest_limit: np.ndarray          # the abi.LIMIT_LABELS code of the nearest limit, NO_LIMIT outside
    has_limits: bool
    status_counts: dict[str, int] = field(default_factory=dict)   # over every pose solved
    seconds: float = 0.0

    @property
    def points(self) -> int:
        return int(self.ok.size)

    @property
    def reachable_points(self) -> int:
        return int(np.count_nonzero(self.ok))

    @property
    def volume_m3(self) -> float:
        return self.reachable_points * self.resolution ** 3

    @property
    def bounds(self) -> list[list[float]] | None:
        """[[xmin, xmax], [ymin, ymax], [zmin, zmax]] of the cells in the workspace; None when empty."""
        if not self.ok.any():
            return None
        half = self.resolution / 2
        out = []
        for axis, values in enumerate((self.x, self.y, self.z)):
            present = np.flatnonzero(self.ok.any(axis=tuple(a for a in range(3) if a != axis)))
            out.append([float(values[present[0]] - half), float(values[present[-1]] + half)])
        return out

    @property
    def worst_condition(self) -> float | None:
        return float(np.max(self.condition[self.ok])) if self.ok.any() else None

    @property
    def condition_p95(self) -> float | None:
        """The 95th percentile of the condition number over the workspace: the worst is set by the
        few points nearest a singular edge, so it jumps with the grid; this does not."""
        return float(np.percentile(self.condition[self.ok], 95)) if self.ok.any() else None

    @property
    def smallest_margin_m(self) -> float | None:
        inside = self.margin_m[self.ok]
        return float(np.min(inside)) if inside.size and not np.isnan(inside).all() else None

    def nearest_limit_counts(self) -> dict[str, int]:
        """How many points have each limit as their nearest, most first."""
        codes, counts = np.unique(self.nearest_limit[self.nearest_limit != NO_LIMIT], return_counts=True)
        return {abi.LIMIT_LABELS[int(c)]: int(n) for n, c in sorted(zip(counts, codes), reverse=True)}

    def summary(self) -> dict:
        """The figures as plain data (what --json prints; inf and NaN as null)."""
        grid = [[float(a[0]), float(a[-1])] for a in (self.x, self.y, self.z)]
        return {"volume_m3": self.volume_m3, "bounds": self.bounds, "resolution": self.resolution,
                "points": self.points, "reachable_points": self.reachable_points,
                "worst_condition": _finite_or_none(self.worst_condition),
                "condition_p95": _finite_or_none(self.condition_p95),
                "smallest_margin_m": _finite_or_none(self.smallest_margin_m),
                "alpha": list(self.alphas), "gamma": list(self.gammas),
                "orientations": len(self.alphas) * len(self.gammas), "mode": self.mode, "grid": grid,
                "grid_shape": list(self.ok.shape), "status_counts": dict(self.status_counts),
                "nearest_limit_counts": self.nearest_limit_counts(),
                "seconds": round(self.seconds, 3)}


def _finite_or_none(value):
    return value if value is not None and math.isfinite(value) else None


# ---------------------------------------------------------------- the evaluation


class _Progress:
    """A progress bar on stderr (tqdm), or nothing."""

    def __init__(self, total: int, quiet: bool):
        self.bar = None
        if not quiet:
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="pose", unit_scale=True, desc="workspace", file=sys.stderr,
                            leave=False, mininterval=0.5)

    def advance(self, count: int) -> None:
        if self.bar is not None:
            self.bar.update(count)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _link_lengths(geometry, q: np.ndarray) -> np.ndarray:
    """(n, 6) lengths of A..F at each solution: fixed, or q4 and q5 for C and F."""
    lengths = np.empty((len(q), 6))
    for i, link in enumerate(geometry.links):
        lengths[:, i] = q[:, _actuator_of(link)] if link.telescopic else float(link.length)
    return lengths


def _limit_columns(limits) -> np.ndarray:
    """Which of the abi.LIMIT_COUNT margins are limits (the collision_exempt pairs are not)."""
    exempt = set(limits.collision_exempt) if limits is not None else set()
    return np.array([abi.LIMIT_LABELS[c] not in exempt for c in range(abi.LIMIT_COUNT)])


def margins_in_metres(geometry, margins: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The smallest margin (m) of each row of margins (n, abi.LIMIT_COUNT) at solutions q (n, 5),
    cone margins (rad) times their link's length, exempt pairs left out; and which limit it is
    (its abi.LIMIT_LABELS code)."""
    metres = np.array(margins, dtype=np.float64, copy=True)
    lengths = _link_lengths(geometry, q)
    metres[:, BASE_CONES] *= lengths
    metres[:, PLATFORM_CONES] *= lengths
    columns = np.flatnonzero(_limit_columns(geometry.limits))
    nearest = metres[:, columns].argmin(axis=1)
    return metres[np.arange(len(metres)), columns[nearest]], columns[nearest]


def _condition_numbers(j5x5: np.ndarray, status: np.ndarray) -> np.ndarray:
    condition = np.full(len(status), np.inf)
    good = status == OK
    if good.any():
        condition[good] = np.linalg.cond(j5x5[good])
    return condition


def _evaluate_chunk(kinematics, positions, alpha, gamma, mode, threads, counts):
    """(ok, condition, margin, nearest limit) of each position (n, 3) at one orientation."""
    poses = np.column_stack([positions, np.full(len(positions), alpha), np.full(len(positions), gamma)])
    ik = kinematics.ik_batch(poses, mode, threads=threads)
    for code, count in zip(*np.unique(ik.status, return_counts=True)):
        name = abi.STATUS_NAMES[code]
        counts[name] = counts.get(name, 0) + int(count)
    ok = ik.status == OK
    condition, margin = np.full(len(poses), np.nan), np.full(len(poses), np.nan)
    nearest = np.full(len(poses), NO_LIMIT)
    if ok.any():
        inside = poses[ok]
        jacobian = kinematics.jacobian_batch(inside, mode, threads=threads)
        condition[ok] = _condition_numbers(jacobian.j5x5, jacobian.status)
        geometry = kinematics.machine.geometry
        if geometry.limits is not None:
            limits = kinematics.limit_margins_batch(inside, ik.beta[ok], ik.q[ok], threads=threads)
            margin[ok], nearest[ok] = margins_in_metres(geometry, limits.margins, ik.q[ok])
    return ok, condition, margin, nearest


def evaluate_workspace(kinematics, alphas=(0.0,), gammas=(0.0,), resolution: float = DEFAULT_RESOLUTION,
                       bounds=None, mode: str = "000", threads: int | None = None,
                       quiet: bool = True) -> WorkspaceMap:
    """The workspace of `kinematics`' machine (module docstring): every position of the grid over
    `bounds` (default: default_bounds) at every orientation (alpha, gamma) of alphas x gammas."""
    from gantrytau.kinematics.api import mode_to_int

    started = time.perf_counter()
    mode_to_int(mode)
    resolution = _checked_resolution(resolution)
    geometry = kinematics.machine.geometry
    axes = grid_axes(geometry, resolution, bounds)
    shape = tuple(len(a) for a in axes)
    orientations = [(a, g) for a in alphas for g in gammas]
    total = math.prod(shape) * len(orientations)
    if total > MAX_POINTS:
        raise UserError(f"the grid has {math.prod(shape):,} points x {len(orientations)} orientations = {total:,} "
                        f"poses, more than {MAX_POINTS:,}: coarsen --resolution or narrow --bounds")
    threads = threads or os.cpu_count() or 1
    alive = np.ones(math.prod(shape), dtype=bool)          # ok at every orientation so far
    condition = np.full(alive.size, -np.inf)
    margin = np.full(alive.size, np.inf)
    nearest = np.full(alive.size, NO_LIMIT)
    counts: dict[str, int] = {}
    progress = _Progress(total, quiet)
    try:
        for alpha, gamma in orientations:
            candidates = np.flatnonzero(alive)
            progress.advance(alive.size - candidates.size)   # already out: not solved again
            for start in range(0, candidates.size, CHUNK_POSES):
                chunk = candidates[start:start + CHUNK_POSES]
                positions = np.column_stack([a[i] for a, i in zip(axes, np.unravel_index(chunk, shape))])
                ok, c, m, limit = _evaluate_chunk(kinematics, positions, alpha, gamma, mode, threads, counts)
                alive[chunk[~ok]] = False
                inside = chunk[ok]
                condition[inside] = np.maximum(condition[inside], c[ok])
                closer = m[ok] < margin[inside]
                margin[inside[closer]], nearest[inside[closer]] = m[ok][closer], limit[ok][closer]
                progress.advance(chunk.size)
    finally:
        progress.close()
    condition[~alive] = np.nan
    margin[~alive | ~np.isfinite(margin)] = np.nan   # no limits: no margin
    nearest[~alive] = NO_LIMIT
    return WorkspaceMap(x=axes[0], y=axes[1], z=axes[2], resolution=resolution, alphas=tuple(alphas),
                        gammas=tuple(gammas), mode=mode, ok=alive.reshape(shape),
                        condition=condition.reshape(shape), margin_m=margin.reshape(shape),
                        nearest_limit=nearest.reshape(shape),
                        has_limits=geometry.limits is not None, status_counts=counts,
                        seconds=time.perf_counter() - started)


# ---------------------------------------------------------------- the picture


def shipped_path_positions() -> dict[str, np.ndarray]:
    """The shipped paths' TCP positions (PATH_SAMPLES, 3), evenly in time, by name."""
    from gantrytau.path.program import load_path_program
    from gantrytau.path.planner import make_trajectory

    positions = {}
    for name in SHIPPED_PATHS:
        trajectory = make_trajectory(load_path_program(resources.folder("paths") / f"{name}.toml"))
        times = np.linspace(0.0, trajectory.total_time, PATH_SAMPLES)
        positions[name] = np.array([trajectory.evaluate(float(t))[0][:3] for t in times])
    return positions


def slice_index(values: np.ndarray, at: float, axis: str) -> int:
    index = int(np.argmin(np.abs(values - at)))
    if abs(values[index] - at) > (values[1] - values[0] if len(values) > 1 else 0.0) / 2 + 1e-9:
        raise UserError(f"--slice-{axis.lower()} {at}: outside the grid's {axis} from {values[0]:.4f} to "
                        f"{values[-1]:.4f} m")
    return index


def _edges(values: np.ndarray, resolution: float) -> np.ndarray:
    return np.append(values - resolution / 2, values[-1] + resolution / 2)


def plot_workspace(result: WorkspaceMap, output, slice_x: float, slice_y: float, paths=None) -> None:
    """XZ (at Y = slice_y) and YZ (at X = slice_x) slices coloured by condition number (log) and
    by the margin to the nearest limit (mm); outside the workspace grey; the paths drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    from gantrytau.viz.plots import _save

    iy, ix = slice_index(result.y, slice_y, "Y"), slice_index(result.x, slice_x, "X")
    paths = shipped_path_positions() if paths is None else paths
    slices = (("XZ", f"Y = {result.y[iy]:.3f} m", result.x, (0, 2), lambda a: a[:, iy, :]),
              ("YZ", f"X = {result.x[ix]:.3f} m", result.y, (1, 2), lambda a: a[ix, :, :]))
    finite = result.condition[np.isfinite(result.condition)]
    norm = LogNorm(vmin=max(float(finite.min()), 1e-12), vmax=max(float(finite.max()), float(finite.min()) * 1.01)) \
        if finite.size else None
    view = _view(result, paths)
    figure, axes = plt.subplots(2, 2, figsize=(15, 10))
    figure.suptitle(f"workspace, mode {result.mode}: alpha {_angles(result.alphas)}, gamma {_angles(result.gammas)} "
                    f"rad; volume {result.volume_m3:.4f} m^3 ({result.reachable_points:,} of {result.points:,} "
                    f"points at {result.resolution} m)")
    for column, (plane, where, horizontal, path_axes, cut) in enumerate(slices):
        for row, (values, label, colour_norm, cmap) in enumerate((
                (result.condition, "condition number of J5x5 (log)", norm, "viridis_r"),
                (1000.0 * result.margin_m, "margin to the nearest limit (mm)", None, "magma"))):
            ax = axes[row][column]
            ax.set_facecolor("0.85")   # outside the workspace (NaN) shows the face
            data = np.ma.masked_invalid(cut(values)).T
            if data.count():
                mesh = ax.pcolormesh(_edges(horizontal, result.resolution), _edges(result.z, result.resolution),
                                     data, norm=colour_norm, cmap=cmap, shading="flat")
                figure.colorbar(mesh, cax=make_axes_locatable(ax).append_axes("right", size="4%", pad=0.08),
                                label=label)
            elif row == 1 and not result.has_limits:
                ax.text(0.5, 0.5, "no [limits] in this geometry", transform=ax.transAxes, ha="center")
            for name, points in paths.items():
                ax.plot(points[:, path_axes[0]], points[:, path_axes[1]], lw=1.0, label=name)
            ax.set(xlabel=f"{plane[0]} (m)", ylabel="Z (m)", title=f"{plane} slice at {where}: {label}")
            if view is not None:
                ax.set(xlim=view[path_axes[0]], ylim=view[2])
            ax.set_aspect("equal", adjustable="box")
            ax.legend(loc="upper right", fontsize=8)
    _save(figure, axes, output)


def _view(result: WorkspaceMap, paths, pad: float = 0.1):
    """The plotted ranges: the workspace and the paths, with a pad (m); None (the whole grid) when empty."""
    if result.bounds is None:
        return None
    every = np.vstack([np.array(result.bounds).T, *(p.min(axis=0)[None] for p in paths.values()),
                       *(p.max(axis=0)[None] for p in paths.values())])
    return [(float(every[:, a].min()) - pad, float(every[:, a].max()) + pad) for a in range(3)]


def _angles(values) -> str:
    if len(values) == 1:
        return f"{values[0]:g}"
    return f"{values[0]:g}..{values[-1]:g} ({len(values)} values)"


# ---------------------------------------------------------------- the command


def format_summary(summary: dict, out) -> str:
    bounds = summary["bounds"]
    where = ("nowhere" if bounds is None else
             ", ".join(f"{axis} {lo:.3f}..{hi:.3f}" for axis, (lo, hi) in zip("XYZ", bounds)) + " m")
    worst = summary["worst_condition"]
    margin = summary["smallest_margin_m"]
    return (f"workspace {summary['volume_m3']:.4f} m^3: {summary['reachable_points']:,} of {summary['points']:,} "
            f"points at {summary['resolution']} m, {summary['orientations']} orientation(s), in {where}; "
            f"worst condition {'-' if worst is None else f'{worst:.1f}'}, smallest margin "
            f"{'-' if margin is None else f'{1000 * margin:.1f} mm'}; {summary['seconds']:.1f} s; wrote {out}")


