"""CSV files of poses, streamed: read a line at a time and solved in chunks of what has arrived.

A CSV of poses (`gantrytau ik --input`) is read one line at a time, so any size streams in constant memory
and the first result is out at once. It is UTF-8 (a byte-order mark is allowed), comma-separated
without quoting, its first line the header X,Y,Z,alpha,gamma; spaces and tabs around a value are
ignored, lines end in LF or CRLF. Every line after the header gives one result, in order: the
IK of its pose, or, for a line that is not five numbers, `invalid_input` with its line number
and the reason naming the column (`--json`: {"line": N, "status": "invalid_input", "error": ...});
an empty line is such an error too, so no line is passed over silently. A line of any length,
or with bytes that are not UTF-8, is that line's error; the run goes on.
Numbers are read as gantrytau.core.numbers defines them.
"""
from __future__ import annotations

import math
import os
import queue
import re
import threading
from collections.abc import Callable, Iterator
from typing import IO, TYPE_CHECKING, NamedTuple

from gantrytau.core.errors import UsageError
from gantrytau.core.numbers import MAX_NUMBER_CHARS, NUMBER, parse_number

if TYPE_CHECKING:
    from gantrytau.kinematics.api import IKResult

CSV_HEADER = ["X", "Y", "Z", "alpha", "gamma"]
_CHUNK = 1 << 16  # bytes read at a time from a CSV line
_BLANKS = b" \t\r"
# a whole line of five numbers at once (the usual line, and the fast way); anything else, or a
# line so long that one of its values might be too long, is taken apart value by value
_BLANK = rb"[ \t\r]*"
_ROW = re.compile(rb",".join([_BLANK + b"(" + NUMBER.pattern.encode() + b")" + _BLANK] * 5) + rb"\n?")
_FAST_LINE = MAX_NUMBER_CHARS + 5  # no value of a line this short can be too long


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
