"""Code printers for C99 and Python: exact float literals, integer powers as products."""
from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter


def float_literal(value) -> str:
    """The shortest decimal that reads back as the double nearest `value` (exact round trip)."""
    text = repr(float(value))
    return text if any(ch in text for ch in ".en") else text + ".0"


class _LiteralsAndPowers:
    def _print_Rational(self, expr):
        text = float_literal(expr)
        return f"({text})" if expr < 0 else text

    _print_Integer = _print_Rational
    _print_Float = _print_Rational

    def _print_Pow(self, expr):
        base, exponent = expr.base, expr.exp
        if exponent.is_Integer and 0 < exponent <= 4:
            factor = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"] + 1)
            return "(" + "*".join([factor] * int(exponent)) + ")"
        if exponent == -1:
            return f"(1.0/{self.parenthesize(base, sp.printing.precedence.PRECEDENCE['Pow'])})"
        raise ValueError(f"unexpected power in a kernel: {expr}")

    def _print_safe_inverse(self, expr):
        return f"{self.safe_prefix}safe_inverse({self._print(expr.args[0])})"

    def _print_safe_sqrt(self, expr):
        return f"{self.safe_prefix}safe_sqrt({self._print(expr.args[0])})"


class CPrinter(_LiteralsAndPowers, C99CodePrinter):
    safe_prefix = "gt_"


class PythonPrinter(_LiteralsAndPowers, PythonCodePrinter):
    safe_prefix = "_"


def print_c(expr) -> str:
    return CPrinter().doprint(expr)


def print_python(expr) -> str:
    return PythonPrinter().doprint(expr)
