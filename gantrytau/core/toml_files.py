"""Reading the project's TOML inputs with one kind of error message."""
from __future__ import annotations

import tomllib
from pathlib import Path


def read_toml(path: str | Path, error: type[Exception], what: str) -> dict:
    """The file's table, or `error` saying which file and why it cannot be read: unreadable, not
    UTF-8, not TOML (an integer longer than Python's 4300-digit limit included), or nested too
    deep for the parser (tomllib recurses once per level)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as failure:
        raise error(f"{path}: cannot read {what} ({failure.strerror or failure})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as failure:
        line = data.count(b"\n", 0, failure.start) + 1
        raise error(f"{path}: cannot read {what}: not valid UTF-8 (byte 0x{data[failure.start]:02x} "
                    f"on line {line})") from None
    try:
        return tomllib.loads(text)
    except ValueError as failure:  # TOMLDecodeError, and an integer of more digits than int() takes
        raise error(f"{path}: not valid TOML ({failure})") from None
    except RecursionError:
        raise error(f"{path}: not valid TOML (nested too deep for the parser)") from None
