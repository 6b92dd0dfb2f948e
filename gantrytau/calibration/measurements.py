"""The tracker CSV: a header `q1,q2,q3,q4,q5,x,y,z`, then one measured pose per line: the five
encoder readings (m) and the tracker's TCP (m, tracker frame). A bad line is refused with its
line number; blank lines are skipped."""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gantrytau.core.errors import UserError

HEADER = ("q1", "q2", "q3", "q4", "q5", "x", "y", "z")
MAX_MAGNITUDE = 1e3   # m: a reading or coordinate beyond this is a unit error, not a measurement


class MeasurementError(UserError):
    """A measurements file that cannot be read; the message names the line."""


@dataclass(frozen=True)
class Measurements:
    q: np.ndarray          # (N, 5) encoder readings
    tcp: np.ndarray        # (N, 3) tracker coordinates
    lines: tuple[int, ...] # each row's line in the file
    sha256: str            # of the file's bytes
    source: str            # the file's name, for messages and source notes

    def labels(self) -> list[str]:
        return [f"{self.source} line {line}" for line in self.lines]


def _number(text: str, where: str, column: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise MeasurementError(f"{where}: {column} is not a number: {text.strip()!r}") from None
    if not math.isfinite(value) or abs(value) > MAX_MAGNITUDE:
        raise MeasurementError(f"{where}: {column} = {text.strip()} is not a finite value within "
                               f"+-{MAX_MAGNITUDE:g} m")
    return value


def read_measurements(path: str | Path) -> Measurements:
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as failure:
        raise MeasurementError(f"{path}: cannot read the measurements ({failure.strerror or failure})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise MeasurementError(f"{path}: not a text file (not UTF-8)") from None
    rows, lines = [], []
    header_seen = False
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        cells = [cell.strip() for cell in line.split(",")]
        where = f"{path} line {number}"
        if not header_seen:
            if tuple(cells) != HEADER:
                raise MeasurementError(f"{where}: expected the header {','.join(HEADER)}, got {line.strip()!r}")
            header_seen = True
            continue
        if len(cells) != len(HEADER):
            raise MeasurementError(f"{where}: expected {len(HEADER)} values ({','.join(HEADER)}), got {len(cells)}")
        rows.append([_number(cell, where, column) for cell, column in zip(cells, HEADER)])
        lines.append(number)
    if not header_seen:
        raise MeasurementError(f"{path}: empty (expected the header {','.join(HEADER)} and a line per pose)")
    if not rows:
        raise MeasurementError(f"{path}: the header but no measurements")
    table = np.array(rows)
    return Measurements(table[:, :5], table[:, 5:], tuple(lines), hashlib.sha256(data).hexdigest(), path.name)


def measurements_text(q, tcp) -> str:
    """The CSV of readings and tracker TCPs (what a campaign writes; repr floats round-trip)."""
    out = [",".join(HEADER)]
    for reading, point in zip(np.asarray(q), np.asarray(tcp)):
        out.append(",".join(repr(float(v)) for v in (*reading, *point)))
    return "\n".join(out) + "\n"
