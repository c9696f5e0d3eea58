"""SymPy expressions -> C99 source text for the kernels.

Small integer powers print as products (``x*x*x``) rather than ``pow``, so the
kernels do not depend on the compiler turning ``pow`` into multiplications.
One CSE pass per model shares the subexpressions of every transfer function.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.printing.c import C99CodePrinter

# Powers up to this are written as repeated products; beyond, pow() is kept.
_MAX_EXPANDED_POWER = 6


class KernelPrinter(C99CodePrinter):
    """C99 printer with small integer powers written as products."""

    def _print_Pow(self, expr: sp.Pow) -> str:
        exp = expr.exp
        if exp.is_Integer and 2 <= int(exp) <= _MAX_EXPANDED_POWER:
            base = self.parenthesize(expr.base, sp.printing.precedence.PRECEDENCE["Mul"])
            return "(" + "*".join([base] * int(exp)) + ")"
        return super()._print_Pow(expr)


_PRINTER = KernelPrinter()


def c_expression(expr: sp.Expr, symbols: dict[sp.Symbol, str] | None = None) -> str:
    """C text of ``expr``, with ``symbols`` renamed (e.g. ``a1`` -> ``a[0]``)."""
    if symbols:
        expr = expr.xreplace({s: sp.Symbol(name) for s, name in symbols.items()})
    return _PRINTER.doprint(expr)


@dataclass(frozen=True)
class Assignment:
    """``target = expression`` in C."""

    target: str
    expression: str


def shared_subexpressions(
    named: list[tuple[str, sp.Expr]], prefix: str = "cse"
) -> tuple[list[Assignment], list[Assignment]]:
    """One CSE pass over all ``(target, expression)`` pairs.

    Returns the temporaries (``const double cse0 = ...``) and the final
    assignments, both as C text, in a deterministic order.
    """
    exprs = [expr for _, expr in named]
    temporaries, reduced = sp.cse(exprs, symbols=sp.numbered_symbols(prefix), order="canonical")
    temps = [Assignment(str(sym), c_expression(value)) for sym, value in temporaries]
    finals = [
        Assignment(target, c_expression(expr))
        for (target, _), expr in zip(named, reduced, strict=True)
    ]
    return temps, finals
