"""Numbers as the project reads them, on the command line, in a CSV of poses and in options:
decimal, an optional sign, digits with an optional point, an optional exponent (`1`, `-0.25`,
`.5`, `3e-2`, `+1.E5`), ASCII only, finite (`1e-400` is 0, `1e400` is refused), at most 100
characters; no underscores, no `nan` or `inf`, no hexadecimal, no quotes."""
from __future__ import annotations

import math
import re

MAX_NUMBER_CHARS = 100  # a number, or a CSV value with the spaces around it
UNSIGNED = r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
NUMBER = re.compile(r"[+-]?" + UNSIGNED)
# a negative number, or a range MIN:MAX[:K] that starts with one (workspace --alpha -0.2:0.2)
NEGATIVE_NUMBER = re.compile("-" + UNSIGNED + "(:-?" + UNSIGNED + "(:[0-9]+)?)?$")


def parse_number(text: str) -> float:
    """A number as this module's docstring defines it, or ValueError saying why not."""
    if len(text) > MAX_NUMBER_CHARS:
        raise ValueError(f"{len(text)} characters, too long to be a number (at most {MAX_NUMBER_CHARS})")
    if not NUMBER.fullmatch(text):
        raise ValueError(f"{text!a} is not a number (decimal: -1.25, 3e-2)")
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"{text!a} is out of range (not a finite double)")
    return value
