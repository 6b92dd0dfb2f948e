"""Exact float literals for generated code (C, Python, XML): the shortest decimal that reads back
as the same double, and never a non-finite one. Kept free of SymPy so that the FMU build, which
prints only numbers, needs no CAS.
"""
from __future__ import annotations

import math


class NonFiniteLiteral(ValueError):
    """A value with no finite double: generated code must never contain inf or nan."""


def _describe(value) -> str:
    text = str(value)
    return text if len(text) <= 40 else f"{text[:20]}...({len(text)} characters)"


def float_literal(value) -> str:
    """The shortest decimal that reads back as the double nearest `value` (exact round trip).

    Refuses (NonFiniteLiteral) a value whose double is not finite: inf, nan, or a number beyond
    the double range (which float() rounds to inf or cannot convert at all)."""
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise NonFiniteLiteral(f"cannot print {_describe(value)} as a floating-point literal: "
                               f"its double is {number!r}, and generated code holds finite numbers only")
    text = repr(number)
    return text if any(ch in text for ch in ".e") else text + ".0"
