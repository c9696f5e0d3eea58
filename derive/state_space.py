"""Equations of motion as text -> symbolic state space ``dx/dt = A x + B u``.

The equations are parsed with the model's own names, checked to be linear
(no products of states or inputs, no constant terms, no other functions of
them), and solved for the state derivatives.  Each input type then selects a
column ``B @ pattern`` and each output a row ``C`` (with feedthrough ``D``,
which must be zero for a strictly proper transfer function unless a strictly
proper frequency weighting follows).  An output may
use the definitions and ``dot(state)`` (an acceleration): the derivative is
replaced by its row of ``A x + B u``.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.parsing.sympy_parser import parse_expr

from derive.declaration import Model


class ModelError(ValueError):
    """A model declaration the pipeline cannot derive; the message names it."""

    def __init__(self, model: Model | str, what: str, reason: str):
        name = model if isinstance(model, str) else model.name
        super().__init__(f"model {name!r}, {what}: {reason}")


@dataclass(frozen=True)
class StateSpace:
    """Symbolic state space of a model.

    Attributes
    ----------
    parameters
        Parameter symbols in declaration order.
    A
        ``n x n`` state matrix.
    B
        ``n x 1`` input column per input type, by input-type name.
    B_physical
        ``n x 1`` column per physical input (``v_in1``...), by name; each input
        type's column is their combination by its pattern.
    C
        ``1 x n`` output row per output, by output name.
    D
        ``1 x inputs`` feed-through row per output, over the physical inputs:
        zero except for weighted outputs (``y = C x + D u``).
    """

    parameters: tuple[sp.Symbol, ...]
    A: sp.Matrix
    B: dict[str, sp.Matrix]
    B_physical: dict[str, sp.Matrix]
    C: dict[str, sp.Matrix]
    D: dict[str, sp.Matrix]


DOT = sp.Function("dot")


def namespace(model: Model) -> dict[str, sp.Basic]:
    """The names an equation of ``model`` may use: its symbols, and ``dot``."""
    names = [p.name for p in model.parameters] + [s.name for s in model.states]
    names += [u.name for u in model.inputs]
    symbols: dict[str, sp.Basic] = {n: sp.Symbol(n, real=True) for n in names}
    symbols["dot"] = DOT
    return symbols


def definitions(model: Model, ns: dict[str, sp.Basic]) -> dict[str, sp.Expr]:
    """``model``'s named definitions parsed in order, each able to use the earlier ones."""
    parsed: dict[str, sp.Expr] = {}
    for name, text in model.definitions.items():
        parsed[name] = parse(model, f"definition {name}", text, {**ns, **parsed})
    return parsed


def parse(model: Model, what: str, text: str, namespace: dict) -> sp.Expr:
    """``text`` as a SymPy expression in ``namespace``; ModelError naming ``what`` if not."""
    try:
        expr = parse_expr(text, local_dict=dict(namespace), evaluate=True)
    except (SyntaxError, TypeError, ValueError, sp.SympifyError) as exc:
        raise ModelError(model, what, f"cannot parse {text!r}: {exc}") from exc
    known = set(namespace.values())
    unknown = sorted(str(s) for s in expr.free_symbols if s not in known)
    if unknown:
        raise ModelError(model, what, f"unknown names {unknown} in {text!r}")
    return expr


def _linear_coefficients(
    model: Model, what: str, expr: sp.Expr, variables: list[sp.Expr]
) -> list[sp.Expr]:
    """Coefficients of ``expr`` in ``variables``; raise unless it is linear in them."""
    placeholders = sp.symbols(f"_v0:{len(variables)}")
    flat = expr.subs(dict(zip(variables, placeholders, strict=True)))
    if flat.atoms(sp.Function):
        bad = sorted(str(f) for f in flat.atoms(sp.Function))
        raise ModelError(model, what, f"not linear: {bad} of states or inputs")
    coefficients = [sp.diff(flat, v) for v in placeholders]
    linear_part = sum(c * v for c, v in zip(coefficients, placeholders, strict=True))
    remainder = sp.expand(flat - linear_part)
    depends = any(c.has(*placeholders) for c in coefficients)
    if depends or remainder != 0:
        raise ModelError(model, what, f"not linear in states and inputs: {sp.sstr(expr)}")
    return [sp.simplify(c) for c in coefficients]


def state_space(model: Model) -> StateSpace:
    """Build the symbolic state space of ``model`` from its equations of motion.

    Raises
    ------
    ModelError
        If an equation does not parse, uses unknown names, is not linear, the
        number of equations or the declared order does not match the states,
        the derivatives cannot be solved for, or an output is not strictly
        proper.
    """
    ns = namespace(model)
    states = [ns[s.name] for s in model.states]
    inputs = [ns[u.name] for u in model.inputs]
    dots = [DOT(x) for x in states]
    if model.order != len(states):
        raise ModelError(
            model, "order", f"declared {model.order}, but the equations have {len(states)} states"
        )
    if len(model.equations) != len(states):
        raise ModelError(
            model, "equations", f"{len(model.equations)} equations for {len(states)} states"
        )

    n = len(states)
    defined = definitions(model, ns)
    rows_m, rows_k, rows_l = [], [], []
    for i, text in enumerate(model.equations):
        what = f"equation {i + 1}"
        lhs, sep, rhs = text.partition("=")
        if not sep or "=" in rhs:
            raise ModelError(model, what, f"expected one '=' in {text!r}")
        scope = {**ns, **defined}
        residual = parse(model, what, lhs, scope) - parse(model, what, rhs, scope)
        coeffs = _linear_coefficients(model, what, residual, dots + states + inputs)
        rows_m.append(coeffs[:n])
        rows_k.append([-c for c in coeffs[n : 2 * n]])
        rows_l.append([-c for c in coeffs[2 * n :]])
    M, K, L = sp.Matrix(rows_m), sp.Matrix(rows_k), sp.Matrix(rows_l)
    if sp.simplify(M.det()) == 0:
        raise ModelError(model, "equations", "cannot be solved for the state derivatives")
    M_inv = M.inv()
    A = (M_inv * K).applyfunc(sp.cancel)
    B_phys = (M_inv * L).applyfunc(sp.cancel)

    B = {}
    for kind in model.input_types:
        unknown = sorted(set(kind.pattern) - {u.name for u in model.inputs})
        if unknown:
            raise ModelError(model, f"input type {kind.name}", f"unknown inputs {unknown}")
        pattern = sp.Matrix([kind.pattern.get(u.name, 0) for u in model.inputs])
        B[kind.name] = B_phys * pattern

    derivatives = {
        DOT(x): sum(A[i, j] * states[j] for j in range(n))
        + sum(B_phys[i, k] * inputs[k] for k in range(len(inputs)))
        for i, x in enumerate(states)
    }
    C, D = {}, {}
    for out in model.outputs:
        what = f"output {out.name}"
        expr = parse(model, what, out.expression, {**ns, **defined}).xreplace(derivatives)
        coeffs = _linear_coefficients(model, what, expr, states + inputs)
        fed = [u.name for u, coef in zip(model.inputs, coeffs[n:], strict=True) if coef != 0]
        if fed and out.weighting is None:
            raise ModelError(
                model,
                what,
                f"feed-through from the input {', '.join(fed)} (D != 0): under white-noise "
                "input velocity |H(jw)|^2 tends to a nonzero constant as w grows, so its mean "
                "square is infinite (not strictly proper); only a weighted version of it "
                "(derive.weightings.weighted) has a finite one",
            )
        C[out.name] = sp.Matrix([coeffs[:n]])
        D[out.name] = sp.Matrix([coeffs[n:]])
    parameters = tuple(ns[p.name] for p in model.parameters)
    physical = {u.name: B_phys[:, k] for k, u in enumerate(model.inputs)}
    return StateSpace(parameters=parameters, A=A, B=B, B_physical=physical, C=C, D=D)
