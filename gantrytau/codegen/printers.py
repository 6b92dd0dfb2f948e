"""Code printers for C99 and Python: exact float literals, integer powers as products.

No non-finite number is ever printed: a value that is (or rounds to) inf or nan, and SymPy's
oo, -oo, zoo and nan, raise NonFiniteLiteral naming the value. The geometry checks
(gantrytau/model/geometry.py, gantrytau/derive/geometry_check.py) refuse such geometries first; this is the
last line of defence, so that no `inf` (undeclared in C) or `nan` reaches generated code.
"""
from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter

from gantrytau.codegen.literals import NonFiniteLiteral, float_literal


class _LiteralsAndPowers:
    def _print_Rational(self, expr):
        text = float_literal(expr)
        return f"({text})" if expr < 0 else text

    _print_Integer = _print_Rational
    _print_Float = _print_Rational

    def _print_non_finite(self, expr):
        raise NonFiniteLiteral(f"cannot print {expr} in generated code: generated code holds finite numbers only")

    _print_Infinity = _print_non_finite
    _print_NegativeInfinity = _print_non_finite
    _print_ComplexInfinity = _print_non_finite
    _print_NaN = _print_non_finite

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
