"""The machine moving along a path, as a GIF (or an MP4 where ffmpeg is installed): one panel
(a 3D view or the front, side or top projection), the machine at each frame as
`drawing.machine_segments` gives it, and the tool point's trace so far.

    gantrytau animate PATH.toml|RUN.csv --out path.gif [--fps 20] [--duration S] [--view 3d]

The source is a path program (planned as `gantrytau plan` does, with the program's own planner)
or a co-simulation CSV (`gantrytau cosim --csv`: its t, tcp_X, tcp_Y, tcp_Z, tcp_alpha, tcp_beta,
tcp_gamma and q1..q5 columns). A path name that is not a file but one of the shipped paths
(`short_path.toml`, `long_path.toml`) is taken from the package.

Time. The whole source is always shown: its time span (the path's total time, or the CSV's
first to last t) is sampled at `round(fps * duration) + 1` evenly spaced instants, the first at
its start and the last at its end, played at `fps` frames per second. `duration` is the
animation's playing time: shorter than the path plays it faster, longer plays it slower (the
path is never cut). Without a duration the animation plays in real time, but for at most
DEFAULT_MAX_DURATION (10 s): a longer path is sped up to last 10 s (the 85 s SHORT PATH at 20
fps: 201 frames, 8.5 times real time). At most MAX_FRAMES (600) frames: more is refused, saying
to lower --fps or --duration. From a CSV each frame is the row nearest its instant (no
interpolation: the row's q and pose belong together).

Each frame's pose is solved by the IK in the given mode, tracking beta from frame to frame
(near_beta = the previous frame's beta; the first frame from the principal solution, or from
a CSV's tcp_beta). A pose the IK cannot solve stops the animation with a UserError naming the
time and the IK's status before anything is written. From a CSV, the IK of each row's pose must
agree with the row's own tcp_beta and q1..q5 to CSV_TOLERANCE, else the row is refused.

The progress ("rendering 37/201 frames", rewritten in place with a carriage return) goes to
stderr only when stderr is a terminal (`progress=None`), so logs and captured output stay clean;
`progress=True` always writes it, False never. The file is written all or nothing
(`files.write_atomically`): the GIF through matplotlib's PillowWriter into the temporary file
beside the target, then renamed; an MP4 through FFMpegWriter into a temporary folder, then
written the same way.
"""
from __future__ import annotations

import bisect
import csv
import math
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from gantrytau.viz.drawing import VIEWS, _PLANES, _bounds, _draw_view, machine_segments, unsolved
from gantrytau.core.errors import UserError
from gantrytau.core.files import write_atomically

MAX_FRAMES = 600            # frames in one animation, at most
MAX_FPS = 50.0              # GIF delays are in 1/100 s: faster than 50 fps is not kept by viewers
DEFAULT_FPS = 20.0
DEFAULT_MAX_DURATION = 10.0  # s: without --duration, a longer path is played faster to last this long
PLANNER_TSTEP = 0.01        # s, the seed-compatible planner's step (as `gantrytau plan`'s --dt default)
CSV_TOLERANCE = 1e-6        # m and rad: a CSV row's q and tcp_beta against the IK of its pose
FIGURE_SIZE = (7.5, 6.0)    # inches
DPI = 80                    # 600 x 480 pixels
FORMATS = (".gif", ".mp4")
CSV_COLUMNS = ("t", "tcp_X", "tcp_Y", "tcp_Z", "tcp_alpha", "tcp_beta", "tcp_gamma",
               "q1", "q2", "q3", "q4", "q5")


@dataclass(frozen=True)
class Frame:
    """The machine at one instant: `time` (s, the source's time), `pose` (X, Y, Z, alpha,
    gamma), `beta`, `q` (q1..q5) and `segments` (as `drawing.machine_segments`)."""
    time: float
    pose: tuple[float, ...]
    beta: float
    q: tuple[float, ...]
    segments: list[dict]

    @property
    def tcp(self) -> tuple[float, float, float]:
        return tuple(self.pose[:3])


def _positive(value, what: str, upper: float | None = None) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise UserError(f"{what} must be a number, got {value!r}") from None
    if not (math.isfinite(number) and number > 0.0):
        raise UserError(f"{what} must be a positive number, got {value!r}")
    if upper is not None and number > upper:
        raise UserError(f"{what} must be at most {upper:g}, got {value!r}")
    return number


def frame_times(start: float, end: float, fps: float, duration: float | None = None) -> list[float]:
    """The instants of the frames over [start, end] (module docstring: `duration` is the playing
    time, default the span in real time up to DEFAULT_MAX_DURATION)."""
    fps = _positive(fps, "fps", MAX_FPS)
    span = end - start
    if duration is None:
        duration = min(span, DEFAULT_MAX_DURATION)
    else:
        duration = _positive(duration, "duration (s)")
    if span <= 0.0:  # one instant (a CSV of one row): one frame
        return [float(start)]
    count = max(round(fps * duration) + 1, 2)  # the first frame at the start, the last at the end
    if count > MAX_FRAMES:
        raise UserError(f"{fps:g} fps for {duration:g} s is {count} frames, more than the {MAX_FRAMES} allowed: "
                        "lower --fps or --duration")
    return [start + span * k / (count - 1) if k < count - 1 else float(end) for k in range(count)]


def _source_path(source) -> Path:
    from gantrytau.path.program import PATHS

    path = Path(source)
    if path.suffix.lower() not in (".toml", ".csv"):
        raise UserError(f"{source}: give a path program (.toml) or a co-simulation CSV (.csv)")
    if not path.exists() and len(path.parts) == 1 and (PATHS / path.name).is_file():
        return PATHS / path.name  # a shipped path by its name
    return path


class _Solver:
    """The IK of frame after frame, tracking beta, with the drawing's segments of each."""

    def __init__(self, machine, backend: str, mode: str):
        from gantrytau.kinematics.api import Kinematics
        from gantrytau.machine.folder import resolve

        self.machine = resolve(machine)  # resolved (and its manifest checked) once, not per frame
        self.kinematics = Kinematics(backend, machine=self.machine)
        self.backend, self.mode = backend, mode
        self.beta = None

    def solve(self, t: float, pose, where: str = ""):
        result = self.kinematics.ik(pose, self.mode, near_beta=self.beta)
        if result.status != "ok":
            raise UserError(f"{where}t = {t:.6g} s: {unsolved(result)}: nothing written")
        solution = result.solutions[0]
        scene = machine_segments(result.pose, self.mode, self.machine, self.backend, near_beta=self.beta)
        self.beta = float(solution.beta)
        return tuple(float(v) for v in result.pose), self.beta, tuple(float(v) for v in solution.q), scene["segments"]


def _path_frames(path: Path, fps, duration, solver: _Solver) -> list[Frame]:
    from gantrytau.path.program import load_path_program
    from gantrytau.path.planner import make_trajectory

    program = load_path_program(path)
    trajectory = make_trajectory(program, None, tstep=PLANNER_TSTEP)
    frames = []
    for t in frame_times(0.0, trajectory.total_time, fps, duration):
        pose5, _, _ = trajectory.evaluate(t)
        frames.append(Frame(t, *solver.solve(t, pose5, f"{path.name}: ")))
    return frames


def read_cosim_csv(path: str | Path) -> list[tuple[int, dict[str, float]]]:
    """The rows of a co-simulation CSV as (line number, {column: value}) for CSV_COLUMNS; a
    missing column, a value that is not a finite number, or t going back is a UserError naming it."""
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            reader = csv.reader(handle)
            header = next(reader, None)
            if header is None:
                raise UserError(f"{path}: the file is empty; a co-simulation CSV has a header "
                                f"({', '.join(CSV_COLUMNS)}, ...) and rows")
            names = [name.strip().lstrip("\ufeff") for name in header]
            missing = [name for name in CSV_COLUMNS if name not in names]
            if missing:
                raise UserError(f"{path}: no column {', '.join(missing)} in the header (a co-simulation CSV "
                                f"has {', '.join(CSV_COLUMNS)})")
            index = {name: names.index(name) for name in CSV_COLUMNS}
            rows = []
            for fields in reader:
                line = reader.line_num
                if not fields or all(not f.strip() for f in fields):
                    continue
                if len(fields) != len(names):
                    raise UserError(f"{path}: line {line}: {len(fields)} values for {len(names)} columns")
                row = {}
                for name, i in index.items():
                    try:
                        value = float(fields[i])
                    except ValueError:
                        value = math.nan
                    if not math.isfinite(value):
                        raise UserError(f"{path}: line {line}, column {name}: not a finite number: {fields[i]!r}")
                    row[name] = value
                if rows and row["t"] < rows[-1][1]["t"]:
                    raise UserError(f"{path}: line {line}, column t: {row['t']:g} s is before the line above "
                                    f"({rows[-1][1]['t']:g} s); t must not decrease")
                rows.append((line, row))
    except OSError as error:
        raise UserError(f"{path}: cannot read ({error.strerror or error})") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: cannot read: not valid UTF-8") from None
    except csv.Error as error:
        raise UserError(f"{path}: not a CSV file ({error})") from None
    if not rows:
        raise UserError(f"{path}: a header and no rows; nothing to animate")
    return rows


def _csv_frames(path: Path, fps, duration, solver: _Solver) -> list[Frame]:
    rows = read_cosim_csv(path)
    times = [row["t"] for _, row in rows]
    solver.beta = rows[0][1]["tcp_beta"]
    frames = []
    for t in frame_times(times[0], times[-1], fps, duration):
        # the row nearest t
        k = bisect.bisect_left(times, t)
        if k == len(times) or (k > 0 and t - times[k - 1] <= times[k] - t):
            k -= 1
        line, row = rows[k]
        pose = tuple(row[f"tcp_{c}"] for c in ("X", "Y", "Z", "alpha", "gamma"))
        q = tuple(row[f"q{i}"] for i in range(1, 6))
        where = f"{path.name}: line {line}, "
        _, beta, q_ik, segments = solver.solve(row["t"], pose, where)
        wrapped = math.remainder(beta - row["tcp_beta"], 2 * math.pi)
        worst = max(range(5), key=lambda i: abs(q_ik[i] - q[i]))
        if abs(wrapped) > CSV_TOLERANCE or abs(q_ik[worst] - q[worst]) > CSV_TOLERANCE:
            raise UserError(f"{where}t = {row['t']:.6g} s: the row's tcp_beta and q1..q5 are not the IK of its pose "
                            f"(beta {row['tcp_beta']:.9g} against {beta:.9g}, q{worst + 1} {q[worst]:.9g} against "
                            f"{q_ik[worst]:.9g}; tolerance {CSV_TOLERANCE:g}): nothing written")
        frames.append(Frame(row["t"], pose, row["tcp_beta"], q, segments))
    return frames


def animation_frames(source, fps: float = DEFAULT_FPS, duration: float | None = None, machine=None,
                     backend: str = "c", mode: str = "000") -> list[Frame]:
    """The frames of the animation of `source`, a path program (.toml) or a co-simulation CSV
    (.csv), at `fps` frames per second lasting `duration` s of playing time (the module
    docstring); `machine`: a machine folder (default the package's own)."""
    path = _source_path(source)
    fps = _positive(fps, "fps", MAX_FPS)
    if duration is not None:
        duration = _positive(duration, "duration (s)")
    solver = _Solver(machine, backend, mode)
    if path.suffix.lower() == ".toml":
        return _path_frames(path, fps, duration, solver)
    return _csv_frames(path, fps, duration, solver)


def _limits(frames: list[Frame]) -> list[tuple[float, float]]:
    """One box for all frames: every segment of every frame, with a margin."""
    lows, highs = [math.inf] * 3, [-math.inf] * 3
    for frame in frames:
        for axis, (lo, hi) in enumerate(_bounds({"segments": frame.segments})):
            lows[axis], highs[axis] = min(lows[axis], lo), max(highs[axis], hi)
    limits = []
    for lo, hi in zip(lows, highs):
        half = max((hi - lo) / 2 * 1.05, 0.1)
        limits.append(((lo + hi) / 2 - half, (lo + hi) / 2 + half))
    return limits


class _Scene:
    """The figure and the drawing of one frame on it."""

    def __init__(self, frames: list[Frame], view: str, title: str):
        import matplotlib

        matplotlib.use("Agg")
        from matplotlib.figure import Figure

        self.frames, self.view, self.title = frames, view, title
        self.figure = Figure(figsize=FIGURE_SIZE, dpi=DPI)
        self.limits = _limits(frames)
        if view == "3d":
            self.ax = self.figure.add_subplot(1, 1, 1, projection="3d")
        else:
            self.ax = self.figure.add_subplot(1, 1, 1)
        self.figure.subplots_adjust(left=0.02, right=0.95, bottom=0.04, top=0.9)

    def draw(self, index: int) -> None:
        ax, frame = self.ax, self.frames[index]
        ax.cla()
        trace = [f.tcp for f in self.frames[:index + 1]]
        whole = [f.tcp for f in self.frames]
        names = "XYZ"
        if self.view == "3d":
            _draw_view(ax, {"segments": frame.segments})
            ax.plot(*zip(*whole), color="0.6", linewidth=0.8, linestyle=":", zorder=2)
            ax.plot(*zip(*trace), color="red", linewidth=1.4, zorder=7)
            for axis, (lo, hi) in enumerate(self.limits):
                getattr(ax, f"set_{'xyz'[axis]}lim")(lo, hi)
            ax.set_box_aspect([hi - lo for lo, hi in self.limits], zoom=1.15)
            ax.view_init(elev=20, azim=-60)
            ax.set(xlabel="X (m)", ylabel="Y (m)", zlabel="Z (m)")
        else:
            i, j, view_title = _PLANES[self.view]
            _draw_view(ax, {"segments": frame.segments}, (i, j))
            ax.plot([p[i] for p in whole], [p[j] for p in whole], color="0.6", linewidth=0.8, linestyle=":", zorder=2)
            ax.plot([p[i] for p in trace], [p[j] for p in trace], color="red", linewidth=1.4, zorder=7)
            ax.set_xlim(*self.limits[i])
            ax.set_ylim(*self.limits[j])
            ax.set_aspect("equal", adjustable="box")
            ax.grid(True, alpha=0.3)
            ax.set(xlabel=f"{names[i]} (m)", ylabel=f"{names[j]} (m)", title=view_title)
        q = frame.q
        self.figure.suptitle(
            f"{self.title}   t = {frame.time:7.2f} s   beta = {frame.beta:+.4f} rad\n"
            f"q1={q[0]:+.4f}  q2={q[1]:+.4f}  q3={q[2]:+.4f}  q4={q[3]:.4f}  q5={q[4]:.4f} m", fontsize=10)


def _progress(enabled: bool, done: int, total: int) -> None:
    if enabled:
        end = "\n" if done == total else ""
        print(f"\rrendering {done}/{total} frames", end=end, file=sys.stderr, flush=True)


def _ffmpeg() -> str | None:
    import matplotlib

    return shutil.which(matplotlib.rcParams["animation.ffmpeg_path"])


def _check_out(out: Path) -> str:
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise UserError(f"{out}: the animation is written as .gif (or .mp4 where ffmpeg is installed), "
                        f"not {out.suffix or 'a file without extension'}")
    if suffix == ".mp4" and _ffmpeg() is None:
        raise UserError(f"{out}: writing .mp4 needs ffmpeg, which is not installed (not on PATH); install it "
                        "(e.g. apt-get install ffmpeg) or write a .gif")
    folder = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise UserError(f"{out}: cannot write (it is a folder)")
    if not folder.is_dir():
        raise UserError(f"{out}: cannot write (no folder {folder})")
    return suffix


def animate(source, out, fps: float = DEFAULT_FPS, duration: float | None = None, view: str = "3d", machine=None,
            backend: str = "c", mode: str = "000", progress: bool | None = None) -> dict:
    """Render the animation of `source` (as `animation_frames`) to `out` (.gif, or .mp4 with
    ffmpeg), one `view` panel among "3d", "front", "side", "top"; written all or nothing.
    `progress`: the frame count on stderr (None: only when stderr is a terminal). A summary:
    {"out", "frames", "fps", "duration", "time_span", "render_seconds"}."""
    if view not in VIEWS:
        raise UserError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
    out = Path(out)
    suffix = _check_out(out)
    fps = _positive(fps, "fps", MAX_FPS)
    start = time.perf_counter()
    frames = animation_frames(source, fps, duration, machine, backend, mode)
    if progress is None:
        progress = sys.stderr.isatty()
    scene = _Scene(frames, view, _source_path(source).name)

    def render(writer) -> None:
        for index in range(len(frames)):
            scene.draw(index)
            writer.grab_frame()
            _progress(progress, index + 1, len(frames))

    if suffix == ".gif":
        from matplotlib.animation import PillowWriter

        class GifWriter(PillowWriter):
            """PillowWriter onto an open file: the format said, not guessed from a file name."""

            def finish(self):
                self._frames[0].save(self.outfile, format="GIF", save_all=True, append_images=self._frames[1:],
                                     duration=int(1000 / self.fps), loop=0)

        def write(handle) -> None:
            writer = GifWriter(fps=fps)
            writer.setup(scene.figure, out, dpi=DPI)  # setup wants a path (to check its folder) ...
            writer.outfile = handle                    # ... but the frames go to the temporary file
            render(writer)
            writer.finish()

        write_atomically(out, write, text=False)
    else:
        from matplotlib.animation import FFMpegWriter

        with tempfile.TemporaryDirectory(prefix="gantrytau-animate-") as folder:
            movie = Path(folder) / "animation.mp4"
            writer = FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
            with writer.saving(scene.figure, str(movie), dpi=DPI):
                render(writer)
            write_atomically(out, movie.read_bytes(), text=False)
    return {"out": str(out), "frames": len(frames), "fps": fps, "duration": (len(frames) - 1) / fps,
            "time_span": [frames[0].time, frames[-1].time], "render_seconds": time.perf_counter() - start}


