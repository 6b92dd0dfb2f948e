"""Writing output files all or nothing: a temporary file beside the target, renamed when complete."""
from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO

from .errors import UserError


def write_atomically(target: str | Path, write: Callable[[IO], None] | str | bytes, *, text: bool = True,
                     make_folder: bool = False) -> Path:
    """Write `target` through a temporary file in its folder and rename it into place, so a
    failure (or an interrupt) leaves either the old file or none, never half a file.

    `write` is the content (str or bytes) or a function that writes to the open file (opened
    in text mode with newline='' when `text`, else binary). The folder must exist unless
    `make_folder`. A file that cannot be written is a UserError naming it and the reason."""
    target = Path(target)
    folder = target.parent if str(target.parent) else Path(".")
    if isinstance(write, bytes):
        text = False
    try:
        if make_folder:
            folder.mkdir(parents=True, exist_ok=True)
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
