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
        coefficients of ``s^0..s^(n-1)``.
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
    """Derive ``b`` and every numerator ``c`` of ``model`` from its state space."""
    n = ss.A.shape[0]
    s = sp.Symbol("s")
    poly = ss.A.charpoly(s)
    if poly.degree() != model.order:
        raise ModelError(
            model, "order", f"declared {model.order}, but det(sI - A) has degree {poly.degree()}"
        )
    b = tuple(sp.cancel(coef) for coef in poly.all_coeffs()[1:])
    R = [sp.eye(n)]
    for k in range(1, n):
        R.append((ss.A * R[-1] + b[k - 1] * sp.eye(n)).applyfunc(sp.expand))
    c = {}
    for kind in model.input_types:
        for out in model.outputs:
            Cy, Bt = ss.C[out.name], ss.B[kind.name]
            numerator = [sp.cancel((Cy * R[n - 1 - j] * Bt)[0, 0]) for j in range(n)]
            if all(coef == 0 for coef in numerator):
                raise ModelError(
                    model, f"output {out.name}", f"identically zero response to input {kind.name}"
                )
            c[(kind.name, out.name)] = tuple(numerator)
    c_physical = {
        (u.name, out.name): tuple(
            sp.cancel((ss.C[out.name] * R[n - 1 - j] * ss.B_physical[u.name])[0, 0])
            for j in range(n)
        )
        for u in model.inputs
        for out in model.outputs
    }
    d, e, e_physical = _polynomial_form(model, b, c, c_physical)
    return TransferFunctions(b=b, c=c, d=d, e=e, e_physical=e_physical)


def _polynomial_form(model: Model, b, c, c_physical) -> tuple[tuple, dict, dict]:
    """Multiply through by the common denominator, which must be positive.

    The kernels test stability on ``d`` with ``d_0 > 0`` assumed, so ``d_0``
    must be a product of positive-domain parameters and a positive number.
    """
    everything = list(b) + [coef for coefs in (*c.values(), *c_physical.values()) for coef in coefs]
    common = sp.lcm_list([sp.fraction(sp.cancel(expr))[1] for expr in everything])
    positive = {sp.Symbol(p.name, real=True) for p in model.parameters if p.domain == "positive"}
    for factor in sp.Mul.make_args(sp.factor(common)):
        base = factor.base if factor.is_Pow else factor
        if not ((base.is_Number and base > 0) or base in positive):
            raise ModelError(
                model,
                "denominator",
                f"the common denominator {common} is not a product of positive-domain parameters",
            )
    d = (sp.expand(common), *(sp.expand(sp.cancel(coef * common)) for coef in b))

    def scaled(numerators: dict) -> dict:
        return {
            key: tuple(sp.expand(sp.cancel(coef * common)) for coef in coefs)
            for key, coefs in numerators.items()
        }

    return d, scaled(c), scaled(c_physical)
