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
    """All transfer functions of a model.

    Attributes
    ----------
    b
        ``b_1..b_n`` of the monic denominator (paper Eq. 7).
    c
        By ``(input type, output)``: ``c_0..c_(n-1)``, the numerator
        coefficients of ``s^0..s^(n-1)``.
    """

    b: tuple[sp.Expr, ...]
    c: dict[tuple[str, str], tuple[sp.Expr, ...]]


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
    return TransferFunctions(b=b, c=c)
