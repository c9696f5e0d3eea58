"""Derived models -> the gradient kernels' template context (templates/gradient_kernel.c.j2).

A mean square is ``S0`` times Astrom's integral of ``N(s)/D(s)``, and its
derivative with respect to a parameter ``p`` is, by the chain rule,

    S0 (sum_k dI/dd_k dd_k/dp + sum_j dI/de_j de_j/dp).

The integral's partials come from the recursion's adjoint in C
(``csrc/routh_gradient.h``); ``dd_k/dp`` and ``de_j/dp`` are SymPy's
derivatives of the coefficient polynomials, one CSE pass per pair with the
coefficients themselves.  A weighted output's integral is of
``W_num (N + f D) / (W_den D)``: the products with the weighting's fixed
polynomials are formed per point, and their adjoints are correlations with
the same constants.
"""

from __future__ import annotations

import sympy as sp

from derive.c_code import cheapest_form, shared_subexpressions
from derive.derivation import C_DOMAINS, C_PARAMETER_PREFIX, DerivedModel
from derive.kernel_context import magnitude_literals
from derive.state_space import ModelError
from derive.weighting_poles import hex_literal

# The strided loop's group mask has one bit per output (csrc/strided_loop.inc).
MAX_OUTPUTS = 32
# csrc/astrom.h: HC_ASTROM_MAX_ORDER, the largest order of the recursion.
MAX_ORDER = 32


def _weighting_constants(derived: DerivedModel, name: str) -> dict:
    """The weighting's numerator (ascending, as long as its denominator's degree) and
    denominator (descending, monic) as C literals."""
    weighting = next(w for w in derived.weightings if w.name == name)
    numerator, denominator = weighting.polynomials()
    m = len(denominator) - 1
    ascending = [*numerator, *[sp.Integer(0)] * (m - len(numerator))]
    return {
        "name": name,
        "order": m,
        "numerator": [hex_literal(c) for c in ascending],
        "denominator": [hex_literal(c) for c in reversed(denominator)],
    }


def _jacobian(prefix: str, coefficients, symbols) -> list[tuple[str, sp.Expr]]:
    """``(name, expression)`` of every coefficient not identically 0, then of each
    nonzero ``d coefficient / d parameter`` as ``<prefix>d<j>_<parameter index>``."""
    values = [(f"{prefix}{j}", cheapest_form(c)) for j, c in enumerate(coefficients) if c != 0]
    slopes = []
    for j, c in enumerate(coefficients):
        for i, s in enumerate(symbols):
            slope = sp.diff(c, s)
            if slope != 0:
                slopes.append((f"{prefix}d{j}_{i}", cheapest_form(sp.expand(slope))))
    return values + slopes


def _terms(prefix: str, size: int, present: set[str], parameters: int) -> list[list[tuple]]:
    """Per parameter, the ``(j, slope name)`` of the coefficients that depend on it."""
    return [
        [(j, f"{prefix}d{j}_{i}") for j in range(size) if f"{prefix}d{j}_{i}" in present]
        for i in range(parameters)
    ]


def _pair(derived: DerivedModel, kind: str, y: int, symbols, renames, rows: list[str]) -> dict:
    """One (input type, output) pair's code and chain rule; ``rows`` are the names of
    ``D``'s coefficients and slopes, which every pair shares (one pass per block)."""
    n, out = derived.order, derived.model.outputs[y]
    numerator = derived.transfer.e[(kind, out.name)]
    weighted = out.weighting is not None
    size = n + 1 if weighted else n
    assignments = _jacobian("e", numerator[:size], symbols)
    (code,) = shared_subexpressions([assignments], prefix="cse", renames=renames)
    present = set(rows) | {name for name, _ in assignments}
    p = len(symbols)
    d_terms = _terms("d", n + 1, present, p)
    used = {f"d{k}" for k in range(n + 1)} | {slope for terms in d_terms for _, slope in terms}
    return {
        "output": out.name,
        "index": y,
        "rows": [(r, name) for r, name in enumerate(rows) if name in used],
        "code": code,
        "d": [f"d{k}" if f"d{k}" in present else "0.0" for k in range(n + 1)],
        "e": [f"e{j}" if f"e{j}" in present else "0.0" for j in range(size)],
        "d_terms": d_terms,
        "e_terms": _terms("e", size, present, p),
        "weighting": _weighting_constants(derived, out.weighting) if weighted else None,
    }


def gradient_context(derived: DerivedModel) -> dict:
    """Template context of ``<model>_gradient.c``: per undelayed input type, one
    kernel whose results are, per output, the mean square then its derivative with
    respect to each parameter in argument order."""
    model, n = derived.model, derived.order
    if len(model.outputs) > MAX_OUTPUTS:
        raise ModelError(
            model,
            "outputs",
            f"{len(model.outputs)} outputs; the gradient kernels take at most {MAX_OUTPUTS}",
        )
    symbols = list(derived.state_space.parameters)
    renames = {str(s): C_PARAMETER_PREFIX + str(s) for s in symbols}
    if [str(s) for s in symbols] != [p.name for p in model.parameters]:
        raise ModelError(model, "parameters", "the state space's symbols are not in argument order")
    denominator = _jacobian("d", derived.transfer.d, symbols)
    (denominator_code,) = shared_subexpressions([denominator], prefix="cse", renames=renames)
    rows = [name for name, _ in denominator]
    kernels = []
    for kind in model.input_types:
        pairs = [
            _pair(derived, kind.name, y, symbols, renames, rows)
            for y in range(len(model.outputs))
        ]
        for pair in pairs:
            order = n + (pair["weighting"]["order"] if pair["weighting"] else 0)
            if order > MAX_ORDER:
                raise ModelError(
                    model,
                    f"output {pair['output']}",
                    f"order {order} with its weighting exceeds {MAX_ORDER} (csrc/astrom.h)",
                )
        kernels.append({"input": kind.name, "pairs": pairs})
    parameters = [
        {
            "name": p.name,
            "c_name": C_PARAMETER_PREFIX + p.name,
            "unit": p.unit,
            "index": i,
            "c_domain": C_DOMAINS[p.domain],
        }
        for i, p in enumerate(model.parameters)
    ]
    return {
        "name": model.name,
        "order": n,
        "parameters": parameters,
        "n_args": len(parameters) + 1,
        "kernels": kernels,
        "denominator_code": denominator_code,
        "rows": rows,
        "magnitude": magnitude_literals(derived),
    }


def gradient_manifest(derived: DerivedModel) -> dict:
    """The manifest's entry: each undelayed input type's gradient kernel."""
    name = derived.model.name
    return {kind.name: f"{name}_{kind.name}_gradient" for kind in derived.model.input_types}
