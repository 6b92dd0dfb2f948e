"""Writing output files all or nothing: a temporary file beside the target, renamed when complete.

The temporary of `out.csv` is `.out.csv.XXXXXXXX` (eight characters from mkstemp) in the same
folder. A process killed outright (kill -9, power loss) cannot remove it, so the next write of
the same target removes that target's temporaries that have not changed for
`STALE_TEMPORARY_SECONDS` (10 minutes): a write in progress keeps its temporary's time fresh.
Only regular files of exactly that name pattern, owned by the user writing, are removed.
"""
from __future__ import annotations

import csv

import os
import re
import stat
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import IO

from gantrytau.core.errors import UserError

STALE_TEMPORARY_SECONDS = 600.0
_MKSTEMP_NAME = "[a-z0-9_]{8}"  # tempfile's random part: eight of [a-z0-9_]


def temporary_pattern(target: str | Path) -> re.Pattern:
    """The names of the temporaries `write_atomically` makes for `target`."""
    return re.compile(re.escape(f".{Path(target).name}.") + _MKSTEMP_NAME)


def remove_stale_temporaries(target: str | Path, older_than: float = STALE_TEMPORARY_SECONDS) -> list[Path]:
    """Remove the temporaries of `target` left by an interrupted write, untouched for `older_than`
    seconds; the paths removed. Best effort: a file that cannot be examined or removed stays."""
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    pattern = temporary_pattern(target)
    now = time.time()
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        if not pattern.fullmatch(entry.name):
            continue
        try:
            info = entry.stat(follow_symlinks=False)
            if (stat.S_ISREG(info.st_mode) and info.st_uid == os.getuid()
                    and now - info.st_mtime > older_than):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:
            continue
    return removed


def write_atomically(target: str | Path, write: Callable[[IO], None] | str | bytes, *, text: bool = True,
                     make_folder: bool = False) -> Path:
    """Write `target` through a temporary file in its folder and rename it into place, so a
    failure (or an interrupt) leaves either the old file or none, never half a file.

    `write` is the content (str or bytes) or a function that writes to the open file (opened
    in text mode with newline='' when `text`, else binary); if it raises, nothing is written and
    its exception propagates. The folder must exist unless `make_folder`. A file that cannot be
    written is a UserError naming it and the reason. Stale temporaries of the same target (see
    the module docstring) are removed first."""
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    if isinstance(write, bytes):
        text = False
    try:
        if make_folder:
            folder.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(target)
        fd, temporary = tempfile.mkstemp(dir=folder, prefix=f".{target.name}.")
    except OSError as error:
        raise UserError(f"{target}: cannot write ({error.strerror or error})") from None
    try:
        mode = "w" if text else "wb"
        options = {"encoding": "utf-8", "newline": ""} if text else {}
        with os.fdopen(fd, mode, **options) as handle:
            if callable(write):
                write(handle)
            else:
                handle.write(write)
        os.chmod(temporary, 0o644)  # mkstemp makes it private; outputs are for everyone
        os.replace(temporary, target)
    except OSError as error:
        raise UserError(f"{target}: cannot write ({error.strerror or error})") from None
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return target


def write_number_csv(rows, columns, output) -> None:
    """A CSV of numbers (each as repr, so it reads back exactly), all or nothing; a file that
    cannot be written is the user's to fix, not a bug."""
    def write_rows(handle) -> None:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([repr(float(v)) for v in row] for row in rows)

    write_atomically(output, write_rows)
