"""Mean square of a strictly proper ``N(s)/D(s)`` driven by white noise.

With ``N(s) = sum_j c_j s^j`` (``j < n``) and monic Hurwitz ``D(s)`` of order
``n``, ``|N(jw)|^2 = a_1 w^(2n-2) + a_2 w^(2n-4) + ... + a_n`` (paper Eq. 7,
with the sign erratum of ``docs/model.md`` to its denominator) and

    integral over w in (-inf, inf) of |N(jw)/D(jw)|^2 dw = pi * P(a, b) / Q(b).

For ``n = 4`` that is paper Eq. 16, which the kernels of order <= 4 evaluate
as a closed form (:data:`CLOSED_FORM_MAX_ORDER`).  Beyond that the kernels run
Astrom's recursion (``csrc/astrom.h``, :func:`astrom_integral` here), O(n^2)
per point with divisions, and nothing of order n is formed symbolically.  For
any ``n`` the integral is also the ratio of two Hurwitz determinants: ``Q`` is
the determinant of the Hurwitz matrix of ``D`` and ``P`` the same determinant
with its first row replaced by
``(a_1, -a_2, a_3, -a_4, ...)`` (the alternating signs come from ``w^2 = -s^2``).
Everything here works on generic symbols ``a_i``, ``b_i``; models substitute
their own.
"""

from __future__ import annotations

import sympy as sp

# Orders whose kernels evaluate a closed form (paper Eq. 16 at 4); above it,
# the closed form grows too fast to derive, print or evaluate accurately.
CLOSED_FORM_MAX_ORDER = 4


def closed_form(n: int) -> bool:
    """True where order ``n``'s kernels evaluate the closed form, else Astrom's recursion."""
    return n <= CLOSED_FORM_MAX_ORDER


def astrom_integral(d: list, e: list):
    """``integral |N(jw)/D(jw)|^2 dw`` by Astrom's recursion, the algorithm of ``csrc/astrom.h``.

    ``d`` holds ``d_0..d_n`` of ``D(s) = d_0 s^n + ... + d_n`` and ``e`` the
    coefficients ``e_0..e_(n-1)`` of ``s^0..s^(n-1)`` in ``N``.  Works on any
    field (floats, ``Fraction``, ``mpmath``, SymPy); returns ``pi`` (SymPy's)
    times the sum, or raises ``ValueError`` where a pivot is not positive
    (``D`` not Hurwitz) when the signs are decidable.
    """
    n = len(d) - 1
    a = list(d)  # A_k: a[i] multiplies s^(k - i)
    b = [e[n - 1 - i] for i in range(n)]  # B_k: b[i] multiplies s^(k - 1 - i)
    total = 0
    for k in range(n, 0, -1):
        if a[1] <= 0:
            raise ValueError("not Hurwitz: a Routh pivot is not positive")
        alpha, beta = a[0] / a[1], b[0] / a[1]
        total += beta * beta / alpha
        padded = [*a, 0]
        b = [b[i + 1] - beta * padded[i + 2] if i % 2 else b[i + 1] for i in range(k - 1)]
        a = [
            padded[i + 1] if i % 2 == 0 else padded[i + 1] - alpha * padded[i + 2] for i in range(k)
        ]
    return sp.pi * total


def a_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Generic ``a_1..a_n``."""
    return sp.symbols(f"a1:{n + 1}", real=True)


def b_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Generic ``b_1..b_n``."""
    return sp.symbols(f"b1:{n + 1}", real=True)


def c_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Generic numerator coefficients ``c_0..c_(n-1)``."""
    return sp.symbols(f"c0:{n}", real=True)


def a_from_c(c: tuple[sp.Expr, ...]) -> tuple[sp.Expr, ...]:
    """``a_1..a_n`` of ``|N(jw)|^2`` from the numerator coefficients ``c_0..c_(n-1)``.

    The coefficient of ``w^(2m)`` is ``(-1)^m sum_(i+j=2m) (-1)^j c_i c_j``;
    for ``n = 4`` this gives ``a_1 = c_3^2``, ``a_2 = c_2^2 - 2 c_1 c_3``,
    ``a_3 = c_1^2 - 2 c_0 c_2``, ``a_4 = c_0^2`` (paper Eq. 7 / ``docs/model.md``).
    """
    n = len(c)
    a = []
    for m in range(n - 1, -1, -1):
        total = sum((-1) ** j * c[i] * c[j] for i in range(n) for j in range(n) if i + j == 2 * m)
        a.append(sp.expand((-1) ** m * total))
    return tuple(a)


def hurwitz_matrix(b: tuple[sp.Expr, ...]) -> sp.Matrix:
    """Hurwitz matrix of the monic ``s^n + b_1 s^(n-1) + ... + b_n``."""
    n = len(b)
    coefficients = (sp.Integer(1), *b)

    def entry(i: int, j: int) -> sp.Expr:
        k = 2 * (j + 1) - (i + 1)
        return coefficients[k] if 0 <= k <= n else sp.Integer(0)

    return sp.Matrix(n, n, entry)


def general_integral(a: tuple[sp.Expr, ...], b: tuple[sp.Expr, ...]) -> tuple[sp.Expr, sp.Expr]:
    """``(P, Q)`` with the integral equal to ``pi * P / Q``, for any order.

    Valid where ``D`` is Hurwitz; ``Q`` is then positive.
    """
    H = hurwitz_matrix(b)
    M = H.copy()
    for j, a_j in enumerate(a):
        M[0, j] = (-1) ** j * a_j
    return sp.expand(M.det()), sp.expand(H.det())


def eq16_integral(a: tuple[sp.Expr, ...], b: tuple[sp.Expr, ...]) -> tuple[sp.Expr, sp.Expr]:
    """``(P, Q)`` of paper Eq. 16, the fourth-order case, as printed."""
    a1, a2, a3, a4 = a
    b1, b2, b3, b4 = b
    P = a1 * b4 * (b2 * b3 - b1 * b4) + a2 * b3 * b4 + a3 * b1 * b4 + a4 * (b1 * b2 - b3)
    Q = b4 * (b1 * b2 * b3 - b3**2 - b1**2 * b4)
    return P, Q


def integral(a: tuple[sp.Expr, ...], b: tuple[sp.Expr, ...]) -> tuple[sp.Expr, sp.Expr]:
    """``(P, Q)`` for the model's order: paper Eq. 16 at ``n = 4``, else the general form."""
    if len(a) != len(b):
        raise ValueError(f"{len(a)} a-coefficients for order {len(b)}")
    if len(b) == 4:
        return eq16_integral(a, b)
    return general_integral(a, b)


def d_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Generic ``d_0..d_n`` of a non-monic ``D(s) = d_0 s^n + ... + d_n``."""
    return sp.symbols(f"d0:{n + 1}", real=True)


def scaled_a_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Generic ``A_1..A_n = d_0^2 a_1..d_0^2 a_n``, the ``a`` of a non-monic pair."""
    return sp.symbols(f"A1:{n + 1}", real=True)


def homogeneous_integral(n: int) -> tuple[tuple[sp.Expr, ...], sp.Expr]:
    """``(w, Q)`` with ``integral |N(jw)/D(jw)|^2 dw = pi * sum_k A_k w_k(d) / Q(d)``.

    The same closed form as :func:`integral` (paper Eq. 16 at ``n = 4``),
    written for ``D(s) = d_0 s^n + ... + d_n`` and ``N`` with coefficients
    ``d_0 c``, so ``A_k = d_0^2 a_k``: every term is a polynomial and the
    kernels never normalise by the leading coefficient.  The result is linear
    in ``A``, so the weights ``w_k`` are shared by every transfer function of
    a model.  Signs are chosen so that ``Q > 0`` wherever ``D`` is Hurwitz.
    """
    a, b = a_symbols(n), b_symbols(n)
    d, A = d_symbols(n), scaled_a_symbols(n)
    P, Q = integral(a, b)
    substitution = {b[k]: d[k + 1] / d[0] for k in range(n)}
    substitution |= {a[k]: A[k] / d[0] ** 2 for k in range(n)}
    numerator, denominator = sp.fraction(sp.cancel((P / Q).xreplace(substitution)))
    # (s + 1)^n is Hurwitz; orient Q to be positive there.
    binomial = {d[k]: sp.binomial(n, k) for k in range(n + 1)}
    sign = 1 if denominator.xreplace(binomial) > 0 else -1
    weights = tuple(sp.factor(sign * sp.diff(numerator, A_k)) for A_k in A)
    rest = sp.expand(numerator - sum(w * A_k for w, A_k in zip(weights, A, strict=True)) * sign)
    if rest != 0:
        raise ValueError(f"order {n}: the mean square is not linear in the a coefficients")
    return weights, sp.factor(sign * denominator)


def quadratic_form(n: int) -> dict[tuple[int, int], sp.Expr]:
    """``sum_k w_k A_k`` as a quadratic form in ``c``: ``{(i, j): coefficient}``, ``i <= j``.

    With ``A_k`` from :func:`a_from_c`, ``sum_k w_k A_k = sum_(i<=j) q_ij c_i c_j``
    where ``q_ij`` is a signed ``w`` (doubled off the diagonal) and zero unless
    ``i + j`` is even.  Evaluating it as ``sum_i c_i (q_ii c_i + sum_(j>i) q_ij c_j)``
    costs ``n`` fewer products per transfer function than forming every ``A_k``.
    """
    c, w = c_symbols(n), sp.symbols(f"w1:{n + 1}")
    total = sp.expand(sum(w_k * A_k for w_k, A_k in zip(w, a_from_c(c), strict=True)))
    poly = sp.Poly(total, *c)
    form = {}
    for i in range(n):
        for j in range(i, n):
            monomial = [0] * n
            monomial[i] += 1
            monomial[j] += 1
            coefficient = poly.coeff_monomial(tuple(monomial))
            if coefficient != 0:
                form[(i, j)] = coefficient
    return form
