"""State space -> transfer functions ``N(s)/D(s)`` with ``D`` monic of order n.

``D(s) = det(sI - A) = s^n + b_1 s^(n-1) + ... + b_n`` is shared by every
(input type, output) pair.  The numerators come from the Faddeev-LeVerrier
recursion for the adjugate, ``adj(sI - A) = sum_k R_k s^(n-1-k)`` with
``R_0 = I`` and ``R_k = A R_(k-1) + b_k I``, so ``N(s) = C adj(sI - A) B`` is
built from matrix products alone, with no symbolic inverse.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.polys.matrices import DomainMatrix

from derive.declaration import Model
from derive.state_space import ModelError, StateSpace


@dataclass(frozen=True)
class TransferFunctions:
    """All transfer functions of a model, monic and in polynomial form.

    Attributes
    ----------
    b
        ``b_1..b_n`` of the monic denominator (paper Eq. 7).
    c
        By ``(input type, output)``: ``c_0..c_(n-1)``, the numerator
        coefficients of ``s^0..s^(n-1)``; for a weighted output
        ``c_0..c_n``, of the raw response ``N(s) + D det(sI - A)``, which
        may have feed-through ``D`` (:func:`_with_feed_through`).
    d
        ``d_0..d_n``: the denominator multiplied by the common denominator
        ``d_0`` of every ``b`` and ``c``, so all are polynomials in the
        parameters (``b_k = d_k / d_0``).
    e
        By pair: ``e_j = d_0 c_j``, polynomials too.
    e_physical
        By (physical input, output): the same for one physical input alone.
        An input type's ``e`` is their combination by its pattern, which is
        how the kernels compute it: the physical numerators are simpler, and
        shared by every input type.
    """

    b: tuple[sp.Expr, ...]
    c: dict[tuple[str, str], tuple[sp.Expr, ...]]
    d: tuple[sp.Expr, ...]
    e: dict[tuple[str, str], tuple[sp.Expr, ...]]
    e_physical: dict[tuple[str, str], tuple[sp.Expr, ...]]


def transfer_functions(model: Model, ss: StateSpace) -> TransferFunctions:
    """Derive ``b`` and every numerator ``c`` of ``model`` from its state space.

    The arithmetic runs in SymPy's field of rational functions of the
    parameters (``DomainMatrix`` over ``QQ(parameters)``), whose sparse
    polynomials keep every entry cancelled as it goes: an order-8 model takes
    about a second, where general expressions and ``cancel`` took a minute.
    """
    n = ss.A.shape[0]
    field = sp.QQ.frac_field(*ss.parameters)

    def in_field(matrix: sp.Matrix) -> DomainMatrix:
        return DomainMatrix.from_Matrix(matrix).convert_to(field)

    A = in_field(ss.A)
    poly = A.charpoly()
    if len(poly) - 1 != model.order:
        raise ModelError(
            model, "order", f"declared {model.order}, but det(sI - A) has degree {len(poly) - 1}"
        )
    b = list(poly[1:])
    identity = DomainMatrix.eye(n, field)
    R = [identity]
    for k in range(1, n):
        R.append(A * R[-1] + identity * b[k - 1])
    outputs = {out.name: in_field(ss.C[out.name]) for out in model.outputs}
    c_physical = {}
    for k, u in enumerate(model.inputs):
        column = in_field(ss.B_physical[u.name])
        responses = [R[n - 1 - j] * column for j in range(n)]
        for out in model.outputs:
            row = outputs[out.name]
            numerator = [(row * r)[0, 0].element for r in responses]
            if out.weighting is not None:
                numerator = _with_feed_through(numerator, b, field.from_sympy(ss.D[out.name][0, k]))
            c_physical[(u.name, out.name)] = numerator
    c = {}
    for kind in model.input_types:
        for out in model.outputs:
            size = len(c_physical[(model.inputs[0].name, out.name)])
            numerator = [field.zero] * size
            for u_name, weight in kind.pattern.items():
                for j in range(size):
                    numerator[j] += c_physical[(u_name, out.name)][j] * weight
            if all(not coef for coef in numerator):
                raise ModelError(
                    model, f"output {out.name}", f"identically zero response to input {kind.name}"
                )
            c[(kind.name, out.name)] = numerator
    d, e, e_physical = _polynomial_form(model, b, c, c_physical)
    return TransferFunctions(
        b=tuple(_expr(coef) for coef in b),
        c={key: tuple(_expr(coef) for coef in coefs) for key, coefs in c.items()},
        d=d,
        e=e,
        e_physical=e_physical,
    )


def _with_feed_through(numerator: list, b: list, feed: object) -> list:
    """``N(s) + D det(sI - A)``: the numerator of ``C (sI - A)^-1 B + D``, n + 1 coefficients.

    Weighted outputs keep ``s^n``'s coefficient (``D``), which is zero unless
    the response feeds the input through; the weighting then makes the whole
    strictly proper.
    """
    n = len(numerator)
    monic = [*reversed(b), 1]  # coefficients of s^0 .. s^n of det(sI - A)
    return [*(numerator[j] + feed * monic[j] for j in range(n)), feed * monic[n]]


def _expr(element) -> sp.Expr:
    """A rational function of the parameters as a SymPy expression, numerator over denominator."""
    return element.numer.as_expr() / element.denom.as_expr()


def _polynomial_form(model: Model, b, c, c_physical) -> tuple[tuple, dict, dict]:
    """Multiply through by the common denominator, which must be positive.

    The kernels test stability on ``d`` with ``d_0 > 0`` assumed, so ``d_0``
    must be a product of positive-domain parameters and a positive number.
    """
    everything = list(b) + [coef for coefs in (*c.values(), *c_physical.values()) for coef in coefs]
    common = everything[0].denom
    for coef in everything[1:]:
        common = common.lcm(coef.denom)
    common_expr = common.as_expr()
    positive = {sp.Symbol(p.name, real=True) for p in model.parameters if p.domain == "positive"}
    for factor in sp.Mul.make_args(sp.factor(common_expr)):
        base = factor.base if factor.is_Pow else factor
        if not ((base.is_Number and base > 0) or base in positive):
            raise ModelError(
                model,
                "denominator",
                f"the common denominator {common_expr} is not a product of "
                "positive-domain parameters",
            )

    def scaled(coef) -> sp.Expr:
        return (coef.numer * common.exquo(coef.denom)).as_expr()

    d = (common_expr, *(scaled(coef) for coef in b))

    def scaled_all(numerators: dict) -> dict:
        return {key: tuple(scaled(coef) for coef in coefs) for key, coefs in numerators.items()}

    return d, scaled_all(c), scaled_all(c_physical)
