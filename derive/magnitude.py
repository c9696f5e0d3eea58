"""The parameter magnitudes a model's kernels evaluate without overflow or underflow.

Closed-form kernels (order <= 4): every quantity they form is a polynomial
in the parameters of total degree at most ``D``: the denominator ``d``, the
numerators, the closed form's weights and denominator, and the fraction-free
Routh pivots.  If every nonzero parameter magnitude lies in
``[2^(-1000/D), 2^(1000/D)]``, every monomial lies in ``[2^-1000, 2^1000]``,
well inside the double range, so no intermediate overflows or underflows.

Astrom kernels (higher orders): the only polynomials are ``d`` and the
numerators ``e``, of degree ``D``; the recursion works on them rescaled by
exact powers of two (``csrc/astrom.h``), so it needs every ``d`` and ``e``
within ``2^-330 .. 2^330`` for every scale factor to be a normal double:
monomials within ``2^(+-ASTROM_EXPONENT)``, a margin left for the sums.
The range then no longer shrinks with the order, only with ``D``.

Outside the range the kernels give NaN rather than a number they cannot
vouch for.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from derive import spectral
from derive.derivation import DerivedModel

# Monomials stay within 2^-EXPONENT .. 2^EXPONENT; doubles reach 2^1023.
EXPONENT = 1000
# The same for the d and e of Astrom kernels (see csrc/astrom.h).
ASTROM_EXPONENT = 300


@dataclass(frozen=True)
class MagnitudeRange:
    """Admissible magnitudes ``[low, high]`` of nonzero parameters and the degree behind them."""

    degree: int
    low: float
    high: float


def _degree(expr: sp.Expr, symbols) -> int:
    expr = sp.expand(expr)
    return 0 if expr == 0 else sp.Poly(expr, *symbols).total_degree()


def routh_pivots(n: int) -> list[sp.Expr]:
    """First-column entries of the fraction-free Routh array of generic ``d`` (hurwitz.h)."""
    d = spectral.d_symbols(n)
    width = n // 2 + 1
    upper = [d[2 * j] if 2 * j <= n else sp.Integer(0) for j in range(width)]
    lower = [d[2 * j + 1] if 2 * j + 1 <= n else sp.Integer(0) for j in range(width)]
    pivots = []
    for _ in range(n):
        pivot, lead = lower[0], upper[0]
        pivots.append(pivot)
        nxt = [sp.expand(pivot * upper[j + 1] - lead * lower[j + 1]) for j in range(width - 1)]
        upper, lower = lower, nxt + [sp.Integer(0)]
    return pivots


def magnitude_range(derived: DerivedModel) -> MagnitudeRange:
    """The admissible parameter magnitudes of ``derived``'s kernels."""
    n, symbols = derived.order, derived.state_space.parameters
    d_degree = [_degree(coef, symbols) for coef in derived.transfer.d]
    e_degree = max(
        _degree(coef, symbols) for coefs in derived.transfer.e_physical.values() for coef in coefs
    )

    if not spectral.closed_form(n):
        degree = max(*d_degree, e_degree)
        high = 2.0 ** (ASTROM_EXPONENT // degree)
        return MagnitudeRange(degree=degree, low=1.0 / high, high=high)

    def in_parameters(expr_in_d: sp.Expr) -> int:
        """Degree in the parameters of a polynomial in ``d``, from the degrees of each ``d_k``."""
        poly = sp.Poly(sp.expand(expr_in_d), *spectral.d_symbols(n))
        return max(
            sum(k * d_degree[i] for i, k in enumerate(monomial)) for monomial in poly.monoms()
        )

    weights, denominator = spectral.homogeneous_integral(n)
    degree = max(
        max(d_degree),
        in_parameters(denominator),
        max(in_parameters(w) for w in weights) + 2 * e_degree,
        max(in_parameters(p) for p in routh_pivots(n)),
    )
    high = 2.0 ** (EXPONENT // degree)
    return MagnitudeRange(degree=degree, low=1.0 / high, high=high)
