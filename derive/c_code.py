"""SymPy expressions -> C99 source text for the kernels.

Small integer powers print as products (``x*x*x``) rather than ``pow``, so the
kernels do not depend on the compiler turning ``pow`` into multiplications.
One CSE pass per model shares the subexpressions of every transfer function.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp
from sympy.printing.c import C99CodePrinter

# Powers up to this are written as repeated products; beyond, pow() is kept.
_MAX_EXPANDED_POWER = 6


class KernelPrinter(C99CodePrinter):
    """C99 printer with small integer powers written as products.

    ``renames`` maps symbol names to the C names printed for them (the
    parameters' ``p_`` prefix).  Renaming at the leaves, rather than
    substituting symbols beforehand, keeps SymPy's ordering of terms and
    factors, and so the kernels' order of operations, that of the model's
    own names.
    """

    def __init__(self, settings=None, renames: dict[str, str] | None = None):
        super().__init__(settings)
        self.renames = renames or {}

    def _print_Symbol(self, expr: sp.Symbol) -> str:
        name = self.renames.get(expr.name)
        return name if name is not None else super()._print_Symbol(expr)

    def _print_Pow(self, expr: sp.Pow) -> str:
        exp = expr.exp
        if exp.is_Integer and 2 <= int(exp) <= _MAX_EXPANDED_POWER:
            base = self.parenthesize(expr.base, sp.printing.precedence.PRECEDENCE["Mul"])
            return "(" + "*".join([base] * int(exp)) + ")"
        return super()._print_Pow(expr)


class FusedPrinter(KernelPrinter):
    """Like :class:`KernelPrinter`, with every product in a sum fused: ``fma(a, b, c)``.

    C's ``fma`` rounds once and means exactly that on every code path, so a
    kernel printed this way gives the same bits in its vectorised body and in
    its scalar remainder, which compiler-contracted ``a*b + c`` does not
    promise.  It is used only where the machine has FMA instructions.  A term
    ``-x`` is subtracted instead (``c - x`` is ``fma(-1, x, c)`` exactly).
    """

    def _print_Add(self, expr: sp.Add, order=None) -> str:
        terms = list(expr.as_ordered_terms())
        products = [t for t in terms if _splits(t)]
        if not products:
            return super()._print_Add(expr)
        others = [t for t in terms if not _splits(t)]
        if others:
            accumulator = self._print(
                sp.Add(*others, evaluate=False) if len(others) > 1 else others[0]
            )
        else:
            accumulator = super()._print(products.pop())
        for term in reversed(products):
            first, rest = _split(term)
            if first == -1:
                # fma(-1, x, c) is c - x, bit for bit: a subtraction, which
                # runs in the adders and not in the pipes of the products.
                rest_text = self.parenthesize(rest, sp.printing.precedence.PRECEDENCE["Mul"])
                accumulator = f"{accumulator} - {rest_text}"
            else:
                accumulator = f"fma({self._print(first)}, {self._print(rest)}, {accumulator})"
        return accumulator


def _splits(term: sp.Expr) -> bool:
    """True for a product of at least two factors (a number counts)."""
    return term.is_Mul and len(term.args) >= 2


def _split(term: sp.Mul) -> tuple[sp.Expr, sp.Expr]:
    """``term`` as ``first * rest``, a numeric coefficient folded into ``first``."""
    coefficient, factors = term.as_coeff_mul()
    if coefficient == 1:
        return factors[0], sp.Mul(*factors[1:])
    if len(factors) == 1:
        return coefficient, factors[0]
    return coefficient * factors[0], sp.Mul(*factors[1:])


def c_expression(
    expr: sp.Expr,
    symbols: dict[sp.Symbol, str] | None = None,
    fused: bool = False,
    renames: dict[str, str] | None = None,
) -> str:
    """C text of ``expr``, with ``symbols`` renamed (e.g. ``d0`` -> ``d[0]``).

    ``fused`` prints each product-plus-term as ``fma``; see :class:`FusedPrinter`.
    ``renames`` renames symbols at print time only (see :class:`KernelPrinter`).
    """
    if symbols:
        expr = expr.xreplace({s: sp.Symbol(name) for s, name in symbols.items()})
    printer = (FusedPrinter if fused else KernelPrinter)(renames=renames)
    return printer.doprint(expr)


@dataclass(frozen=True)
class Assignment:
    """``target = expression`` in C, plain and with products fused (``fma``)."""

    target: str
    plain: str
    fused: str


def shared_subexpressions(
    groups: list[list[tuple[str, sp.Expr]]],
    prefix: str = "cse",
    renames: dict[str, str] | None = None,
) -> list[list[Assignment]]:
    """One CSE pass over every ``(target, expression)`` of every group, scheduled.

    Each common subexpression is placed in the first group that needs it, just
    before its first use, and each group's targets follow their own
    temporaries.  A kernel that evaluates the groups in order then keeps few
    values alive at once: a temporary or a target dies as soon as the group
    that last needs it is done, which spares the registers.
    """
    named = [item for group in groups for item in group]
    temporaries, reduced = sp.cse(
        [expr for _, expr in named], symbols=sp.numbered_symbols(prefix), order="canonical"
    )
    definitions = dict(temporaries)
    placed: set[sp.Symbol] = set()
    scheduled: list[list[Assignment]] = []
    position = 0
    for group in groups:
        statements: list[Assignment] = []
        for target, _ in group:
            expr = reduced[position]
            position += 1
            for symbol in _needed(expr, definitions, placed):
                value = definitions[symbol]
                statements.append(
                    Assignment(
                        str(symbol),
                        c_expression(value, renames=renames),
                        c_expression(value, fused=True, renames=renames),
                    )
                )
            statements.append(
                Assignment(
                    target,
                    c_expression(expr, renames=renames),
                    c_expression(expr, fused=True, renames=renames),
                )
            )
        scheduled.append(statements)
    return scheduled


def _needed(expr: sp.Expr, definitions: dict, placed: set) -> list[sp.Symbol]:
    """Temporaries ``expr`` needs that are not placed yet, dependencies first; marks them."""
    order: list[sp.Symbol] = []

    def visit(e: sp.Expr) -> None:
        for symbol in sorted(e.free_symbols & definitions.keys(), key=_cse_index):
            if symbol not in placed:
                placed.add(symbol)
                visit(definitions[symbol])
                order.append(symbol)

    visit(expr)
    return order


def _cse_index(symbol: sp.Symbol) -> int:
    return int(str(symbol).lstrip("abcdefghijklmnopqrstuvwxyz_"))


@functools.cache
def factored(polynomial: sp.Expr) -> sp.Expr:
    """``sp.factor(polynomial)``, remembered per process: the C kernels and the
    LaTeX documents factor the same polynomials, several times each.

    The key is the expression itself; SymPy >= 1.13 (pyproject.toml) keeps
    ``Float(2.0)`` and ``Integer(2)`` apart there, and the derivation's
    polynomials are exact (no Floats) in any case."""
    return sp.factor(polynomial)


@functools.cache
def cheapest_form(expr: sp.Expr) -> sp.Expr:
    """The form of a polynomial with the fewest operations: expanded, factored,
    Horner, or collected by parameter; ties keep the earlier (simpler) form.

    Fewer operations means fewer roundings as well as less work per point.
    Remembered per process: every kernel group and the road kernel of a
    model take the same denominator, and factoring it is most of the cost.
    """
    expanded = sp.expand(expr)
    symbols = sorted(expanded.free_symbols, key=str)
    candidates = [expanded, factored(expanded)]
    if symbols:
        candidates.append(sp.horner(expanded, *symbols))
        candidates.append(sp.factor_terms(sp.collect(expanded, symbols)))
    return min(candidates, key=sp.count_ops)
