"""From a kernel's expressions to straight-line code: one canonical CSE and an op count.

Canonical means the result depends only on the expressions, never on hash order: SymPy's
`cse` with `order="canonical"` sorts by SymPy's own sort keys, and temporaries are numbered in
order of appearance.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from gantrytau.derive.kernel_expressions import Kernel, Output, safe_inverse, safe_sqrt


@dataclass(frozen=True)
class StraightLine:
    kernel: Kernel
    temporaries: tuple[tuple[sp.Symbol, sp.Expr], ...]
    outputs: tuple[Output, ...]   # the kernel's outputs, their values in terms of the temporaries
    op_count: int


def count_ops(expr) -> int:
    """Arithmetic operations as the generated code performs them (x**n is n-1 products)."""
    if expr.is_Atom:
        return 0
    own = 0
    if isinstance(expr, (sp.Add, sp.Mul)):
        own = len(expr.args) - 1
    elif isinstance(expr, sp.Pow):
        exponent = expr.exp
        if exponent.is_Integer:
            own = abs(int(exponent)) - 1 + (1 if exponent < 0 else 0)
            return own + count_ops(expr.base)
        own = 1
    elif isinstance(expr, (safe_inverse, safe_sqrt, sp.Function)):
        own = 1
    return own + sum(count_ops(a) for a in expr.args)


def straight_line(kernel: Kernel) -> StraightLine:
    flat = [e for _, values in kernel.outputs for e in values]
    temporaries, reduced = sp.cse(flat, symbols=sp.numbered_symbols("t"), order="canonical")
    outputs, start = [], 0
    for output in kernel.outputs:
        outputs.append(type(output)(output.name, tuple(reduced[start:start + len(output.values)])))
        start += len(output.values)
    ops = sum(count_ops(e) for _, e in temporaries) + sum(count_ops(e) for e in reduced)
    return StraightLine(kernel, tuple(temporaries), tuple(outputs), ops)
