"""Derived models -> the plain data the C templates render.

Everything symbolic ends here: the templates receive C text and numbers only.
"""

from __future__ import annotations

import sympy as sp

from derive import spectral
from derive.c_code import c_expression, shared_subexpressions
from derive.derivation import DerivedModel


def model_context(derived: DerivedModel) -> dict:
    """Template context of one model's kernel file."""
    model, n = derived.model, derived.order
    targets: list[tuple[str, sp.Expr]] = [
        (f"b[{i}]", coef) for i, coef in enumerate(derived.transfer.b)
    ]
    for k, pair in enumerate(derived.pairs):
        targets += [(f"c[{k * n + j}]", coef) for j, coef in enumerate(derived.transfer.c[pair])]
    temporaries, assignments = shared_subexpressions(targets)
    by_target = {a.target: a.expression for a in assignments}
    return {
        "name": model.name,
        "title": model.title,
        "source": model.source,
        "order": n,
        "parameters": [
            {"name": p.name, "unit": p.unit, "index": i, "positive": p.domain == "positive"}
            for i, p in enumerate(model.parameters)
        ],
        "n_args": len(model.parameters) + 1,
        "pairs": [
            {
                "index": k,
                "input": t,
                "output": y,
                "c": [by_target[f"c[{k * n + j}]"] for j in range(n)],
                "first_c": k * n,
            }
            for k, (t, y) in enumerate(derived.pairs)
        ],
        "b": [by_target[f"b[{i}]"] for i in range(n)],
        "temporaries": temporaries,
    }


def order_context(n: int) -> dict:
    """Template context of the order-``n`` spectral formulas (Eq. 7 and 16)."""
    a, b, c = spectral.a_symbols(n), spectral.b_symbols(n), spectral.c_symbols(n)
    names = {s: f"a[{i}]" for i, s in enumerate(a)}
    names |= {s: f"b[{i}]" for i, s in enumerate(b)}
    names |= {s: f"c[{i}]" for i, s in enumerate(c)}
    P, Q = spectral.integral(a, b)
    return {
        "order": n,
        "formula": (
            "paper Eq. 16" if n == 4 else "the Hurwitz-determinant formula of order " + str(n)
        ),
        "a_from_c": [c_expression(expr, names) for expr in spectral.a_from_c(c)],
        "numerator": c_expression(P, names),
        "denominator": c_expression(Q, names),
    }
