"""The `gantrytau` command: IK, Jacobians, FK, regeneration and the demo.

Each command is a thin wrapper over a plain function (`plan_and_check`, `cosimulate_path`, the
`gantrytau.api` calls) that the demo and other Python code call too.

Exit status: 0 when the command ran, 1 when a path fails its check or the FMUs end in error,
2 for a user error (`gantrytau.errors.UserError`: a bad argument, an unreadable or malformed
input file, an output file that cannot be written), 3 when the one pose of `ik`, `jacobian` or
`fk` has no solution (unreachable, singular, ...: the result is printed as usual, with its
status). `ik --input` reports each row's status (and each bad row's error) and exits 0. Any
other exception is a bug and shows its traceback.

Numbers, on the command line and in a CSV of poses, are decimal: an optional sign, digits with
an optional point, an optional exponent (`1`, `-0.25`, `.5`, `3e-2`, `+1.E5`), ASCII only, finite
(`1e-400` is 0, `1e400` is refused), at most 100 characters (in a CSV: 100 bytes with the spaces
around it); no underscores, no `nan` or `inf`, no hexadecimal, no quotes.

A CSV of poses (`ik --input`) is read one line at a time, so any size streams in constant memory
and the first result is out at once. It is UTF-8 (a byte-order mark is allowed), comma-separated
without quoting, its first line the header X,Y,Z,alpha,gamma; spaces and tabs around a value are
ignored, lines end in LF or CRLF. Every line after the header gives one result, in order: the
IK of its pose, or, for a line that is not five numbers, `invalid_input` with its line number
and the reason naming the column (`--json`: {"line": N, "status": "invalid_input", "error": ...});
an empty line is such an error too, so no line is passed over silently. A line of any length,
or with bytes that are not UTF-8, is that line's error; the run goes on.
"""
from __future__ import annotations

import argparse
import csv
import json
import math
import os
import queue
import re
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, TYPE_CHECKING, NamedTuple

from gantrytau.core.errors import UserError
from gantrytau.core.files import write_atomically

if TYPE_CHECKING:
    from gantrytau.kinematics.api import IKResult
    from gantrytau.fmu.master import CosimResult
    from gantrytau.path.program import PathProgram
    from gantrytau.path.planner import SeedTrajectory, Trajectory
    from gantrytau.path.preflight import PreflightReport

CSV_HEADER = ["X", "Y", "Z", "alpha", "gamma"]
EXIT_NOT_SOLVED = 3  # the one pose of ik, jacobian or fk has no solution
MAX_NUMBER_CHARS = 100  # a number, or a CSV value with the spaces around it
_UNSIGNED = r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_NUMBER = re.compile(r"[+-]?" + _UNSIGNED)
# a negative number, or a range MIN:MAX[:K] that starts with one (workspace --alpha -0.2:0.2)
_NEGATIVE_NUMBER = re.compile("-" + _UNSIGNED + "(:-?" + _UNSIGNED + "(:[0-9]+)?)?$")
_CHUNK = 1 << 16  # bytes read at a time from a CSV line
_BLANKS = b" \t\r"
# a whole line of five numbers at once (the usual line, and the fast way); anything else, or a
# line so long that one of its values might be too long, is taken apart value by value
_BLANK = rb"[ \t\r]*"
_ROW = re.compile(rb",".join([_BLANK + b"(" + _NUMBER.pattern.encode() + b")" + _BLANK] * 5) + rb"\n?")
_FAST_LINE = MAX_NUMBER_CHARS + 5  # no value of a line this short can be too long
SEED_POSES = (
    ("home pose (seed ch. 4 and Appendix C)", (0.6542, 0.7964, 1.0886, 0.0, 0.0)),
    ("Simulation 1 (seed 2.2.4)", (1.2, 0.8, 1.0, 0.0, 0.0)),
    ("Simulation 2 (seed 2.2.4, NOTES erratum 4)", (1.2, 0.8, 1.0, 0.2, 0.6)),
)


class UsageError(UserError):
    """A command line the command cannot run: wrong number of values, conflicting options."""


def _json_value(value):
    """JSON has no NaN or infinity: they are written as null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, (list, tuple)):
        return [_json_value(v) for v in value]
    if isinstance(value, dict):
        return {k: _json_value(v) for k, v in value.items()}
    return value


def _dump(obj) -> str:
    return json.dumps(_json_value(obj), allow_nan=False)


def _kinematics(backend: str | None, machine=None, limits: bool = True):
    from gantrytau.kinematics.api import Kinematics

    return Kinematics(backend or "c", machine=machine, limits=limits)


def _print_ik_text(result, prefix: str = "") -> None:
    from gantrytau.kinematics.api import limit_text

    pose = ", ".join(f"{v:.6g}" for v in result.pose)
    line = f"{prefix}pose ({pose}): {result.status}"
    if result.link:
        line += f" (link {result.link})"
    if result.limit:
        line += f": past {limit_text(result.limit, result.excess)}"
    print(line)
    for s in result.solutions:
        q = "  ".join(f"q{i + 1}={v:+.6f}" for i, v in enumerate(s.q))
        past = f"  past {limit_text(s.limit, s.excess)}" if s.limit else ""
        print(f"  mode {s.mode}  beta={s.beta:+.6f} rad  {q} m{past}")


def parse_number(text: str) -> float:
    """A number as the module docstring defines it, or ValueError saying why not."""
    if len(text) > MAX_NUMBER_CHARS:
        raise ValueError(f"{len(text)} characters, too long to be a number (at most {MAX_NUMBER_CHARS})")
    if not _NUMBER.fullmatch(text):
        raise ValueError(f"{text!a} is not a number (decimal: -1.25, 3e-2)")
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text!a} is out of range (not a finite double)")
    return value


def _number_argument(text: str) -> float:
    """argparse's type for a number on the command line: strict, as in a CSV."""
    try:
        return parse_number(text)
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


class PoseRow(NamedTuple):
    """One line of a CSV of poses after its header: the pose, or why the line is not one."""
    line: int                                # 1-based line number in the file (the header is line 1)
    pose: tuple[float, ...] | None = None
    error: str | None = None                 # names the column where one is at fault


def _read_fields(readline: Callable[[], bytes], first: bytes) -> tuple[int, list]:
    """The rest of the line that begins with `first` (the first readline of it): the number of
    comma-separated fields and the first six, each as bytes, or as its length in bytes if it is
    longer than MAX_NUMBER_CHARS (the rest of it is read and dropped, so memory stays bounded)."""
    if first.endswith(b"\n") or len(first) < _CHUNK:  # the whole line: the usual case
        parts = first[:-1].split(b",") if first.endswith(b"\n") else first.split(b",")
        return len(parts), [p if len(p) <= MAX_NUMBER_CHARS else len(p) for p in parts[:6]]
    count, fields, kept, length = 1, [], bytearray(), 0
    chunk = first
    while chunk:
        ended = chunk.endswith(b"\n")
        for i, part in enumerate((chunk[:-1] if ended else chunk).split(b",")):
            if i > 0:
                if len(fields) < 6:
                    fields.append(bytes(kept) if length <= MAX_NUMBER_CHARS else length)
                count, kept, length = count + 1, bytearray(), 0
            length += len(part)
            if len(kept) <= MAX_NUMBER_CHARS:
                kept += part[:MAX_NUMBER_CHARS + 1 - len(kept)]
        if ended:
            break
        chunk = readline()
    if len(fields) < 6:
        fields.append(bytes(kept) if length <= MAX_NUMBER_CHARS else length)
    return count, fields


def _pose_of(count: int, fields: list) -> tuple[tuple[float, ...] | None, str | None]:
    """(pose, None) for a line of five numbers, else (None, the reason, naming the column)."""
    if count == 1 and isinstance(fields[0], bytes) and not fields[0].strip(_BLANKS):
        return None, "empty line"
    if count != len(CSV_HEADER):
        return None, f"expected {len(CSV_HEADER)} values {','.join(CSV_HEADER)}, got {count}"
    values = []
    for index, field in enumerate(fields):
        column = f"column {index + 1} ({CSV_HEADER[index]})"
        if isinstance(field, int):
            return None, (f"{column}: {field} bytes, too long to be a number "
                          f"(at most {MAX_NUMBER_CHARS} characters with the spaces around it)")
        try:
            text = field.decode("utf-8")
        except UnicodeDecodeError as failure:
            return None, f"{column}: not valid UTF-8 (byte 0x{field[failure.start]:02x})"
        text = text.strip(" \t\r")
        if not text:
            return None, f"{column}: empty"
        try:
            values.append(parse_number(text))
        except ValueError as failure:
            return None, f"{column}: {failure}"
    return tuple(values), None


def _header_problem(count: int, fields: list) -> str | None:
    shown = ",".join(f.decode("utf-8", "replace") if isinstance(f, bytes) else f"<{f} bytes>" for f in fields)
    names = [f.decode("utf-8", "replace").strip(" \t\r") if isinstance(f, bytes) else None for f in fields]
    if count == len(CSV_HEADER) and names == CSV_HEADER:
        return None
    if len(shown) > 60:
        shown = shown[:57] + "..."
    return f"got {shown!a}"


def read_poses(source: str | os.PathLike | IO[bytes]) -> Iterator[PoseRow]:
    """The rows of a CSV of poses (a file name, or a binary file open for reading), one
    `PoseRow` per line after the header, read as they are asked for (see the module docstring
    for the format). A missing or unreadable file, or a first line that is not the header, is
    a UsageError naming the file."""
    if isinstance(source, (str, os.PathLike)):
        name = os.fspath(source)
        try:
            handle = open(source, "rb")
        except OSError as error:
            raise UsageError(f"{name}: cannot read ({error.strerror or error})") from None
        with handle:
            yield from _rows(handle, name)
    else:
        yield from _rows(source, str(getattr(source, "name", "<input>")))


def _rows(handle: IO[bytes], name: str) -> Iterator[PoseRow]:
    number = 0

    def readline() -> bytes:
        try:
            return handle.readline(_CHUNK)
        except OSError as error:
            raise UsageError(f"{name}: cannot read line {number + 1} ({error.strerror or error})") from None

    first = readline()
    number = 1
    header = f"the first line must be the header {','.join(CSV_HEADER)}"
    if first.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise UsageError(f"{name}: {header}; this file is UTF-16 (its byte-order mark says so), save it as UTF-8")
    if not first:
        raise UsageError(f"{name}: {header}; the file is empty")
    count, fields = _read_fields(readline, first)
    if isinstance(fields[0], bytes) and fields[0].startswith(b"\xef\xbb\xbf"):  # the UTF-8 byte-order mark
        fields[0] = fields[0][3:]
    problem = _header_problem(count, fields)
    if problem:
        raise UsageError(f"{name}: {header}, {problem}")
    while True:
        chunk = readline()
        if not chunk:
            return
        number += 1
        if len(chunk) <= _FAST_LINE:
            match = _ROW.fullmatch(chunk)
            if match:
                pose = tuple(map(float, match.groups()))
                if all(map(math.isfinite, pose)):
                    yield PoseRow(number, pose)
                    continue
        pose, error = _pose_of(*_read_fields(readline, chunk))
        yield PoseRow(number, pose, error)


CHUNK_ROWS = 256   # rows solved in one batch call at most


def arrived_chunks(rows: Iterator, limit: int = CHUNK_ROWS) -> Iterator[list]:
    """The items of `rows` in lists of what has arrived: a reader thread fills a bounded queue
    and each list holds what is waiting (at least one item, at most `limit`), so a file goes in
    large chunks while a pipe fed line by line still gets each answer at once. The reader's
    exception (an unreadable file) is raised here, in order."""
    waiting: queue.Queue = queue.Queue(maxsize=4 * limit)
    end = object()

    def read() -> None:
        try:
            for row in rows:
                waiting.put(row)
            waiting.put(end)
        except BaseException as error:  # noqa: BLE001 - handed over to the consumer, which raises it
            waiting.put(error)

    threading.Thread(target=read, daemon=True).start()
    while True:
        chunk = [waiting.get()]
        while len(chunk) < limit:
            try:
                chunk.append(waiting.get_nowait())
            except queue.Empty:
                break
        stop = next((i for i, item in enumerate(chunk) if item is end or isinstance(item, BaseException)), None)
        if stop is None:
            yield chunk
            continue
        if stop:
            yield chunk[:stop]
        if chunk[stop] is not end:
            raise chunk[stop]
        return


def ik_rows(source, kinematics, mode: str = "000", near_beta: float | None = None,
            all_solutions: bool = False) -> Iterator[tuple[PoseRow, IKResult | None]]:
    """Each line of a CSV of poses (`read_poses`) with its IK result, or None for a bad line
    (`row.error` says why), in order, as the lines arrive. The rows are solved in batches of
    what has arrived (Kinematics.ik_batch); with near_beta, each row on its own from that beta."""
    if near_beta is not None:
        for row in read_poses(source):
            yield row, None if row.error is not None else kinematics.ik(row.pose, mode, near_beta, all_solutions)
        return
    for chunk in arrived_chunks(read_poses(source)):
        good = [row for row in chunk if row.error is None]
        results = iter(kinematics.ik_results([row.pose for row in good], mode, all_solutions=all_solutions))
        for row in chunk:
            yield row, None if row.error is not None else next(results)


def _machine(machine):
    from gantrytau.machine.machine import resolve

    return resolve(machine)


def _three_dof(args):
    """The machine's general 3-DoF model (C and F locked), for --dof 3: the Python solvers over
    its generated 3-DoF kernels."""
    if args.backend == "c":
        raise UsageError("--dof 3 runs the Python solvers over the generated 3-DoF kernels; the C library has no "
                         "3-DoF entry points: leave out --backend c (or give --backend python)")
    machine = _machine(args.machine)
    if getattr(args, "no_limits", False):
        from gantrytau.kinematics.three_dof import General3DoF

        return General3DoF(machine.general_3dof.kernels, limits=False)
    return machine.general_3dof


def cmd_ik_3dof(args) -> int:
    if args.input:
        raise UsageError("--dof 3 solves one pose X Y Z; --input streams 5-DoF poses")
    if len(args.values) != 3:
        raise UsageError("ik --dof 3 takes X Y Z (m)")
    if args.model == "simplified":
        from gantrytau.kinematics.three_dof import SimplifiedParameters, simplified_ik

        if args.near_beta is not None:
            raise UsageError("the simplified model has no branches to track: --near-beta needs --model general")
        geometry = _machine(args.machine).geometry
        result = simplified_ik(SimplifiedParameters.from_geometry(geometry), args.values, args.mode, args.all)
    else:
        result = _three_dof(args).ik(args.values, args.mode, args.near_beta, args.all)
    if args.json:
        print(_dump(result.as_dict()))
    else:
        _print_ik_text(result)
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_ik(args) -> int:
    if args.dof == 3:
        return cmd_ik_3dof(args)
    if args.model != "general":
        raise UsageError("--model simplified is a 3-DoF model: give --dof 3")
    kinematics = _kinematics(args.backend, args.machine, not args.no_limits)
    if args.input:
        if args.values:
            raise UsageError("give either a pose X Y Z ALPHA GAMMA or --input POSES.csv, not both")
        for row, result in ik_rows(args.input, kinematics, args.mode, args.near_beta, args.all):
            if result is None:
                if args.json:
                    print(_dump({"line": row.line, "status": "invalid_input", "error": row.error}))
                else:
                    print(f"line {row.line}: invalid_input: {row.error}")
            elif args.json:
                print(_dump({"line": row.line, **result.as_dict()}))
            else:
                _print_ik_text(result, prefix=f"line {row.line}: ")
        return 0
    if len(args.values) != 5:
        raise UsageError("ik takes X Y Z ALPHA GAMMA (m, rad) or --input POSES.csv")
    result = kinematics.ik(args.values, args.mode, args.near_beta, args.all)
    if args.json:
        print(_dump(result.as_dict()))
    else:
        _print_ik_text(result)
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_jacobian_3dof(args) -> int:
    if len(args.values) != 3:
        raise UsageError("jacobian --dof 3 takes X Y Z (m)")
    result = _three_dof(args).jacobian(args.values, args.mode, args.near_beta)
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    if args.json:
        print(_dump(result.as_dict()))
        return status
    print(f"status {result.status}, beta {result.beta}, q {result.q}")
    print("J3x3 = dq/d(X,Y,Z)")
    for row in result.j3x3:
        print("  " + " ".join(f"{v:+.6f}" for v in row))
    return status


def cmd_jacobian(args) -> int:
    if args.dof == 3:
        return cmd_jacobian_3dof(args)
    if len(args.values) != 5:
        raise UsageError("jacobian takes X Y Z ALPHA GAMMA (m, rad)")
    result = _kinematics(args.backend, args.machine, not args.no_limits).jacobian(args.values, args.mode,
                                                                                   args.near_beta)
    status = 0 if result.status == "ok" else EXIT_NOT_SOLVED
    if args.json:
        print(_dump(result.as_dict()))
        return status
    print(f"status {result.status}, beta {result.beta}, q {result.q}")
    for name, matrix in (("J5x5 = dq/d(X,Y,Z,alpha,gamma)", result.j5x5),
                         ("J5x6 = dq/d(X,Y,Z,alpha,beta,gamma)", result.j5x6)):
        print(name)
        for row in matrix:
            print("  " + " ".join(f"{v:+.6f}" for v in row))
    return status


def cmd_fk_3dof(args) -> int:
    if len(args.values) != 3:
        raise UsageError("fk --dof 3 takes Q1 Q2 Q3 (m)")
    if args.guess is not None and len(args.guess) != 4:
        raise UsageError("fk --dof 3 --guess takes X Y Z BETA (m, rad)")
    result = _three_dof(args).fk(args.values, args.guess)
    if args.json:
        print(_dump(result.as_dict()))
    else:
        print(f"status {result.status} after {result.iterations} iterations: pose (X,Y,Z) = "
              + ", ".join(f"{v:.9f}" for v in result.pose) + f", beta = {result.beta:.9f}")
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_fk(args) -> int:
    if args.dof == 3:
        return cmd_fk_3dof(args)
    if len(args.values) != 5:
        raise UsageError("fk takes Q1 Q2 Q3 Q4 Q5 (m)")
    if args.guess is not None and len(args.guess) != 6:
        raise UsageError("fk --guess takes X Y Z ALPHA BETA GAMMA (m, rad; with --dof 3: X Y Z BETA)")
    result = _kinematics(args.backend, args.machine).fk(args.values, args.guess)
    if args.json:
        print(_dump(result.as_dict()))
    else:
        print(f"status {result.status} after {result.iterations} iterations: pose (X,Y,Z,alpha,beta,gamma) = "
              + ", ".join(f"{v:.9f}" for v in result.pose))
    return 0 if result.status == "ok" else EXIT_NOT_SOLVED


def cmd_regenerate(args) -> int:
    from gantrytau.core import resources
    from gantrytau.codegen.render import GENERATED, regenerate
    from gantrytau.model.geometry import DEFAULT_GEOMETRY_FILE, load_geometry

    if args.machine is not None:
        raise UsageError("regenerate rewrites the package's own generated/; for a machine folder run "
                         "`gantrytau generate --geometry FILE --out DIR` again")
    if args.output is None and not resources.is_checkout():
        raise UsageError("without --output, regenerate rewrites generated/ of a source checkout, and this "
                         f"gantrytau is installed ({GENERATED}): give --output DIR, or make a folder for your own "
                         "machine with `gantrytau generate --geometry FILE --out DIR`")
    destination = Path(args.output) if args.output else GENERATED
    if destination.exists() and not destination.is_dir():  # before the derivation, which takes seconds
        raise UsageError(f"--output {destination}: not a folder")
    geometry = load_geometry(args.geometry or DEFAULT_GEOMETRY_FILE)
    for path in regenerate(geometry, destination):
        print(f"wrote {path}")
    return 0


def _write_csv(rows, columns, output) -> None:
    """All or nothing; a file that cannot be written is the user's to fix, not a bug."""
    def write_rows(handle) -> None:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([repr(float(v)) for v in row] for row in rows)

    write_atomically(output, write_rows)


class _PathRefused(Exception):
    """A path failed its pre-flight check while its samples were streamed into the CSV."""


def _preflight_into_csv(check, output) -> PreflightReport:
    """Run `check(sink)` (the pre-flight) with each sample's row written to `output` as it comes,
    through a temporary file that becomes `output` only if the path passes (so memory stays
    constant, and a refused path writes nothing)."""
    from gantrytau.path.preflight import CSV_COLUMNS

    report = None

    def write_rows(handle) -> None:
        nonlocal report
        writer = csv.writer(handle)
        writer.writerow(CSV_COLUMNS)
        report = check(lambda row: writer.writerow([repr(float(v)) for v in row]))
        if not report.ok:
            raise _PathRefused

    try:
        write_atomically(output, write_rows)
    except _PathRefused:
        pass
    return report


@dataclass
class PlannedPath:
    """A path program, its trajectory and the pre-flight check of it (`report.ok`: it may run)."""
    program: PathProgram
    trajectory: Trajectory | SeedTrajectory
    report: PreflightReport


def plan_and_check(pathfile: str | Path, *, dt: float = 0.01, seed_compatible: bool = False, backend: str = "c",
                   csv: str | Path | None = None, plot: str | Path | None = None, machine=None) -> PlannedPath:
    """Plan the path program in `pathfile` and check every sample, `dt` s apart, through the IK
    and the Jacobian against the drives; only a path that passes is written (samples to `csv`,
    their plot to `plot`). `seed_compatible` forces Appendix C as written; otherwise the
    program's own `seed_compatible` decides. `machine`: a machine folder (default: the package's)."""
    from gantrytau.path.program import load_path_program
    from gantrytau.path.planner import make_trajectory
    from gantrytau.path.preflight import CSV_COLUMNS, preflight

    program = load_path_program(pathfile)
    trajectory = make_trajectory(program, True if seed_compatible else None, tstep=dt)
    kinematics = _kinematics(backend, machine)
    drive = kinematics.machine.drive_train

    def check(sink=None) -> PreflightReport:
        return preflight(trajectory, kinematics, drive, dt, keep_rows=bool(plot), sink=sink)

    # the samples stream into the CSV (a temporary file until the path has passed)
    report = _preflight_into_csv(check, csv) if csv else check()
    planned = PlannedPath(program, trajectory, report)
    if not report.ok:
        return planned  # a path that fails is not to be run, so nothing of it is written
    if plot:
        from gantrytau.viz.plots import plot_path

        mode = "seed-compatible" if (seed_compatible or program.seed_compatible) else "default planner"
        plot_path(report.rows, CSV_COLUMNS, f"{program.name} ({mode}, dt = {dt} s)", plot)
    return planned


def _print_check(planned: PlannedPath) -> int:
    """The planner's warnings and a failed check on stderr; the exit status (1: the path is refused)."""
    for warning in planned.trajectory.warnings:
        print(f"warning: {warning}", file=sys.stderr)
    if planned.report.ok:
        return 0
    print(f"gantrytau plan: {planned.program.name} fails its pre-flight check at {planned.report.failure}; "
          "nothing written", file=sys.stderr)
    return 1


def _print_plan_summary(planned: PlannedPath, dt: float) -> None:
    report = planned.report
    clipped = sum("clipped" in w for w in planned.trajectory.warnings)
    print(f"{planned.program.name}: total time {report.total_time:.3f} s, {report.samples} samples at dt = {dt} s, "
          f"{clipped} clipped zone(s)")
    print("peak actuator speeds (m/s; drive limit):")
    for name, peak, limit in zip(("q1", "q2", "q3", "q4", "q5"), report.peak_speeds, report.speed_limits):
        print(f"  {name}: {peak:.4f} ({100.0 * peak / limit:.1f} % of {limit:.3f})")


def cmd_plan(args) -> int:
    # checked here, before the path file is read, so that the message names the option
    if not (args.dt > 0.0 and math.isfinite(args.dt)):
        raise UsageError(f"--dt must be a positive number of seconds, got {args.dt}")
    planned = plan_and_check(args.pathfile, dt=args.dt, seed_compatible=args.seed_compatible,
                             backend=args.backend, csv=args.csv, plot=args.plot, machine=args.machine)
    status = _print_check(planned)
    if status == 0 and not args.csv:  # with a CSV the file is the answer
        _print_plan_summary(planned, args.dt)
    return status


def cosimulate_path(pathfile: str | Path | None = None, *, step: float = 0.001, fmi: int = 2, feedforward: int = 1,
                    csv: str | Path | None = None, plot: str | Path | None = None, machine=None,
                    params: dict[str, str] | None = None) -> CosimResult:
    """Co-simulate the controller and plant FMUs (FMI `fmi`) of `machine` (a machine folder;
    default the package's own, its FMUs rebuilt first if out of date) on the path program in
    `pathfile` (default the seed's SHORT PATH); the result, also written to `csv` and plotted
    to `plot`."""
    from gantrytau.fmu.build import fmus_for
    from gantrytau.fmu.master import cosimulate
    from gantrytau.machine.machine import resolve

    machine = resolve(machine)
    result = cosimulate(pathfile, step=step, fmi=fmi, feedforward=feedforward, folder=fmus_for(machine, (fmi,)),
                        machine=machine, params=params)
    if csv:
        _write_csv(result.data, result.columns, csv)
    if plot:
        from gantrytau.viz.plots import plot_cosim

        plot_cosim(result, plot)
    return result


def _print_cosim(result: CosimResult, as_json: bool) -> int:
    """The summary on stdout; the exit status (1: an FMU ended in error)."""
    summary = result.summary()
    if as_json:
        print(_dump(summary))
    else:
        print(f"{result.path_name}: FMI {result.fmi}, feed-forward {result.feedforward}, step {result.step} s: "
              f"max TCP error {1e6 * summary['max_tcp_error_m']:.3f} um, RMS {1e6 * summary['rms_tcp_error_m']:.3f} um; "
              f"{summary['sim_time_s']:.1f} s simulated in {summary['wall_time_s']:.2f} s "
              f"({summary['realtime_factor']:.0f}x real time)")
    if result.final_status != (0, 0):
        print(f"gantrytau cosim: the FMUs ended with status {result.final_status} (controller, plant)", file=sys.stderr)
        return 1
    return 0


def _params(pairs) -> dict[str, str]:
    params = {}
    for pair in pairs or ():
        name, equals, value = pair.partition("=")
        if not equals or not name or not value:
            raise UsageError(f"--param {pair}: give NAME=VALUE (for example Kv=80 or plant.T_v=0.002)")
        params[name] = value
    return params


def cmd_cosim(args) -> int:
    result = cosimulate_path(args.pathfile, step=args.step, fmi=args.fmi, feedforward=args.feedforward,
                             csv=args.csv, plot=args.plot, machine=args.machine, params=_params(args.param))
    return _print_cosim(result, as_json=args.json)


def _print_seed_poses(kinematics) -> None:
    """IK, J5x5 and FK back of each of the seed's test poses."""
    for title, pose in SEED_POSES:
        print(f"== {title}")
        result = kinematics.ik(pose, "000")
        _print_ik_text(result)
        if result.status != "ok":
            continue
        jac = kinematics.jacobian(pose, "000")
        print(f"  J5x5 ({jac.status}), rows q1..q5, columns X Y Z alpha gamma:")
        for row in jac.j5x5:
            print("    " + " ".join(f"{round(v, 5) + 0.0:+.5f}" for v in row))
        fk = kinematics.fk(result.solutions[0].q)
        error = max(abs(a - b) for a, b in zip(fk.pose, (*pose[:4], result.solutions[0].beta, pose[4])))
        print(f"  FK from these q: {fk.status} in {fk.iterations} iterations, "
              f"max deviation from the pose {error:.2e}")


def cmd_demo(args) -> int:
    from gantrytau.path.program import PATHS

    output = Path(args.output)
    if output.exists() and not output.is_dir():
        raise UsageError(f"--output {output}: not a folder")
    try:
        output.mkdir(parents=True, exist_ok=True)  # the demo's own folder; other outputs need theirs to exist
    except OSError as error:
        raise UsageError(f"--output {output}: cannot make the folder ({error.strerror or error})") from None
    _print_seed_poses(_kinematics(args.backend, args.machine))
    from gantrytau.viz.drawing import draw

    # the seed's two test poses drawn as its Figs 2.13-2.16
    for index, (_, pose) in enumerate(SEED_POSES[1:], start=1):
        figure = output / f"robot_simulation{index}.png"
        draw(pose, machine=args.machine, out=figure, backend=args.backend)
        print(f"  drew Simulation {index} into {figure}")
    status = 0
    # the shipped paths, planned and checked through the IK, with their plots
    for name in ("short_path", "long_path"):
        print(f"== path {name}.toml")
        csv_file, plot_file = output / f"{name}.csv", output / f"{name}.png"
        planned = plan_and_check(PATHS / f"{name}.toml", dt=0.01, backend=args.backend, csv=csv_file, plot=plot_file,
                                 machine=args.machine)
        if _print_check(planned) != 0:
            status = 1
            continue
        print(f"  planned and pre-flight checked; wrote {csv_file} and {plot_file}")
    # the SHORT PATH animated (8 s at 10 frames per second keep the demo short)
    from gantrytau.viz.animation import animate

    animation_file = output / "short_path.gif"
    animate(PATHS / "short_path.toml", animation_file, fps=10, duration=8.0, machine=args.machine,
            backend=args.backend, progress=False)
    print(f"  animated the SHORT PATH into {animation_file}")
    # MuJoCo's view of the machine (issue 12), an extra: a machine without headless OpenGL says so
    from gantrytau.viz.mujoco_verify import render

    try:
        image = render(output / "mujoco_home.png", machine=args.machine)
        print(f"  rendered MuJoCo's model of the machine at the home pose into {image}")
    except UserError as error:
        print(f"  no MuJoCo image: {error}")
    # the main job: both FMUs built and co-simulated on the long path
    print("== co-simulation of the long path (controller and plant FMUs, FMI 2, fmpy)")
    csv_file, plot_file = output / "cosim_long_path.csv", output / "cosim_long_path.png"
    result = cosimulate_path(PATHS / "long_path.toml", step=0.001, fmi=2, feedforward=1, csv=csv_file, plot=plot_file,
                             machine=args.machine)
    if _print_cosim(result, as_json=False) != 0:
        status = 1
    print(f"  wrote {csv_file} and {plot_file}")
    return status


def cmd_fmu(args) -> int:
    """`gantrytau fmu --path FILE [--geometry FILE] --out DIR`: the four FMUs and the SSP with a
    user's path program, which the controller runs by default and whose length is their default
    experiment; --geometry builds them for that geometry (through a machine folder made for it)."""
    import tempfile

    from gantrytau.fmu.build import build_all, user_path
    from gantrytau.fmu.ssp import build_ssp
    from gantrytau.machine.machine import load_machine, resolve

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: not a folder")
    with tempfile.TemporaryDirectory(prefix="gantrytau-fmu-") as work:
        if args.geometry is not None:
            from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE
            from gantrytau.machine.generate import generate_machine

            folder = Path(work) / "machine"
            generate_machine(args.geometry, folder, DEFAULT_DRIVE_TRAIN_FILE)
            machine = load_machine(folder)
        else:
            machine = resolve(args.machine)
        program = user_path(args.path, machine)
        out.mkdir(parents=True, exist_ok=True)
        written = build_all(out, machine=machine, program=program)
        written.append(build_ssp(out, stop_time=program.total_time))
    for path in written:
        print(f"wrote {path}")
    print(f"path {program.name!r} ({program.total_time:.3f} s) is the controller's default; the shipped "
          "short_path and long_path are there too")
    return 0


def cmd_generate(args) -> int:
    from gantrytau.model.drive_train import DEFAULT_DRIVE_TRAIN_FILE
    from gantrytau.machine.generate import generate_machine

    manifest = generate_machine(args.geometry, args.out, args.drive_train or DEFAULT_DRIVE_TRAIN_FILE)
    print(f"wrote {args.out}: geometry {manifest['geometry_file']} ({manifest['geometry_hash']}), "
          f"{len(manifest['files'])} files, built with {manifest['toolchain']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from gantrytau import __version__

    parser = argparse.ArgumentParser(prog="gantrytau", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"gantrytau {__version__}")
    parser.add_argument("--machine", metavar="DIR", default=None,
                        help="run the command on the machine folder DIR written by `gantrytau generate` "
                             "(default: the packaged default machine)")
    sub = parser.add_subparsers(dest="command", required=True)

    def backend(p):
        p.add_argument("--backend", choices=("c", "python"), default="c", help="generated C (default) or Python")

    def backend_5dof(p):
        # None: C for the 5-DoF model, Python for --dof 3 (so that an explicit c can be refused)
        p.add_argument("--backend", choices=("c", "python"), default=None,
                       help="generated C (default) or Python; --dof 3 runs Python")

    def no_limits(p):
        p.add_argument("--no-limits", action="store_true",
                       help="the mechanism's kinematics alone: refuse nothing past the geometry's [limits] (the C is "
                            "then compiled with -DGT_HAS_LIMITS=0)")

    def dof(p):
        p.add_argument("--dof", type=int, choices=(5, 3), default=5,
                       help="3: the 3-DoF configuration, C and F locked (alpha = gamma = 0; X Y Z or Q1 Q2 Q3); "
                            "Python solvers over the generated 3-DoF kernels")

    ik = sub.add_parser("ik", help="inverse kinematics of a pose or a CSV of poses")
    ik.add_argument("values", nargs="*", type=_number_argument, metavar="X Y Z ALPHA GAMMA")
    ik.add_argument("--input", metavar="POSES.csv",
                    help="CSV with header X,Y,Z,alpha,gamma, streamed; one result per line (JSON with --json), "
                         "a bad line's error with its line number")
    ik.add_argument("--mode", default="000", help="assembly mode 'ba1 ba2 ba3', 0 right / 1 left (default 000)")
    ik.add_argument("--near-beta", type=_number_argument, default=None, help="track: the root nearest this beta (rad)")
    ik.add_argument("--all", action="store_true", help="every real solution")
    ik.add_argument("--json", action="store_true")
    dof(ik)
    no_limits(ik)
    ik.add_argument("--model", choices=("general", "simplified"), default="general",
                    help="with --dof 3: general (the real machine, C and F locked; default) or simplified "
                         "(seed 2.2.1: three links meeting in one point)")
    backend_5dof(ik)
    ik.set_defaults(run=cmd_ik)

    jac = sub.add_parser("jacobian", help="the 5x5 and 5x6 inverse Jacobians at a pose")
    jac.add_argument("values", nargs="*", type=_number_argument, metavar="X Y Z ALPHA GAMMA")
    jac.add_argument("--mode", default="000")
    jac.add_argument("--near-beta", type=_number_argument, default=None)
    jac.add_argument("--json", action="store_true")
    dof(jac)
    no_limits(jac)
    backend_5dof(jac)
    jac.set_defaults(run=cmd_jacobian)

    fk = sub.add_parser("fk", help="forward kinematics from q1..q5")
    fk.add_argument("values", nargs="*", type=_number_argument, metavar="Q1 Q2 Q3 Q4 Q5")
    fk.add_argument("--guess", nargs="+", type=_number_argument, default=None, metavar="X Y Z ALPHA BETA GAMMA",
                    help="start here (default: the home pose); with --dof 3: X Y Z BETA")
    fk.add_argument("--json", action="store_true")
    dof(fk)
    backend_5dof(fk)
    fk.set_defaults(run=cmd_fk)

    regen = sub.add_parser("regenerate", help="derive and emit generated/ from a geometry file")
    regen.add_argument("--geometry", metavar="FILE", help="geometry TOML (default geometry/gantry_tau_default.toml)")
    regen.add_argument("--output", metavar="DIR", help="write here instead of generated/")
    regen.set_defaults(run=cmd_regenerate)

    generate = sub.add_parser("generate", help="a self-contained folder for your own machine: C sources, CMake "
                                               "package, pkg-config file, compiled library, manifest")
    generate.add_argument("--geometry", metavar="FILE", required=True, help="geometry TOML")
    generate.add_argument("--drive-train", metavar="FILE", help="drive train TOML (default geometry/drive_train.toml)")
    generate.add_argument("--out", metavar="DIR", required=True, help="the machine folder (new, empty or a previous one)")
    generate.set_defaults(run=cmd_generate)

    plan_parser = sub.add_parser("plan", help="plan a path program, check it through the IK, write CSV / plot")
    plan_parser.add_argument("pathfile", metavar="PATHFILE")
    plan_parser.add_argument("--dt", type=_number_argument, default=0.01, help="sampling (control) period, s (default 0.01)")
    plan_parser.add_argument("--csv", metavar="OUT.csv")
    plan_parser.add_argument("--plot", metavar="OUT.png")
    plan_parser.add_argument("--seed-compatible", action="store_true", help="evaluate exactly as the seed's Appendix C")
    backend(plan_parser)
    plan_parser.set_defaults(run=cmd_plan)

    cosim = sub.add_parser("cosim", help="co-simulate the controller and plant FMUs on a path (fmpy)")
    cosim.add_argument("pathfile", nargs="?", default=None, metavar="PATHFILE",
                       help="path program (default: the seed's SHORT PATH)")
    cosim.add_argument("--step", type=_number_argument, default=0.001, help="communication step, s (default 0.001)")
    cosim.add_argument("--fmi", type=int, choices=(2, 3), default=2)
    cosim.add_argument("--feedforward", type=int, choices=(0, 1, 2), default=1)
    cosim.add_argument("--param", action="append", metavar="NAME=VALUE",
                       help="set a parameter of the FMUs (Kv, T_v, w_max, belt_ratio[i], lead[i], q_start[i], ...); "
                            "controller.NAME or plant.NAME for one of them; repeatable")
    cosim.add_argument("--csv", metavar="OUT")
    cosim.add_argument("--plot", metavar="OUT.png")
    cosim.add_argument("--json", action="store_true")
    cosim.set_defaults(run=cmd_cosim)

    fmu = sub.add_parser("fmu", help="the controller and plant FMUs (FMI 2 and 3) and GantryTau.ssp with your path "
                                     "program built in")
    fmu.add_argument("--path", required=True, metavar="PATH.toml", help="path program; its file's stem names it")
    fmu.add_argument("--geometry", metavar="FILE", help="build for this geometry (default: the machine's)")
    fmu.add_argument("--out", required=True, metavar="DIR")
    fmu.set_defaults(run=cmd_fmu)

    demo = sub.add_parser("demo", help="IK, Jacobian and FK of the seed's test poses and home pose; the shipped "
                                        "paths planned, checked and plotted")
    demo.add_argument("--output", default="build/demo", help="folder for the paths' CSV and plots (default build/demo)")
    backend(demo)
    demo.set_defaults(run=cmd_demo)

    from gantrytau.viz import animation
    from gantrytau.viz import drawing
    from gantrytau.studies import info
    from gantrytau.viz import mjcf
    from gantrytau.viz import mujoco_verify as mujoco_check
    from gantrytau.studies import sweep
    from gantrytau.studies import velocities
    from gantrytau.studies import workspace

    velocities.register(sub)
    info.register(sub)
    drawing.register(sub)
    animation.register(sub)
    mjcf.register(sub)
    mujoco_check.register(sub)
    workspace.register(sub)
    sweep.register(sub)
    # argparse takes "-2e-1" for an option (its test for a negative number knows no exponent);
    # no option of ours looks like a number, so every negative number is a value
    for each in (parser, *sub.choices.values()):
        each._negative_number_matcher = _NEGATIVE_NUMBER
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from gantrytau.kinematics.api import mode_to_int

    try:
        if getattr(args, "mode", None) is not None:
            mode_to_int(args.mode)  # a bad mode is refused before any work is done
        return args.run(args)
    except UserError as error:  # only the user's errors: anything else is a bug and shows its traceback
        print(f"gantrytau {args.command}: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
