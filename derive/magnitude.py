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
The range then no longer shrinks with the order, only with ``D``.  Weighted
outputs (ISO 2631-1) run the recursion on the vehicle's polynomials times the
weighting's numbers, whose binary exponents are taken off that margin.

Outside the range the kernels give NaN rather than a number they cannot
vouch for.
"""

from __future__ import annotations

import math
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


def weighting_exponent(derived: DerivedModel) -> int:
    """The largest ``|log2|`` of a nonzero coefficient of the weightings' polynomials.

    A weighted output's polynomials are the vehicle's times these numbers,
    so its ``d`` and ``e`` may lie this many binary orders beyond the
    vehicle's own.
    """
    exponents = [0]
    for w in derived.weightings:
        for polynomial in w.polynomials():
            exponents += [abs(math.log2(abs(float(c)))) for c in polynomial if c != 0]
    return math.ceil(max(exponents))


def magnitude_range(derived: DerivedModel) -> MagnitudeRange:
    """The admissible parameter magnitudes of ``derived``'s kernels.

    The narrower of the two routes' ranges where both are used: the closed
    form for the raw outputs and Astrom's recursion for the weighted ones.
    """
    n, symbols = derived.order, derived.state_space.parameters
    d_degree = [_degree(coef, symbols) for coef in derived.transfer.d]
    raw_e, weighted_e = [0], [0]
    for (_, output), coefs in derived.transfer.e_physical.items():
        bucket = raw_e if derived.weighting(output) is None else weighted_e
        bucket.extend(_degree(coef, symbols) for coef in coefs)
    e_degree = max(raw_e)

    ranges = []
    if derived.weightings:
        degree = max(*d_degree, max(weighted_e))
        high = 2.0 ** ((ASTROM_EXPONENT - weighting_exponent(derived)) // degree)
        ranges.append(MagnitudeRange(degree=degree, low=1.0 / high, high=high))
    if not spectral.closed_form(n):
        degree = max(*d_degree, e_degree)
        high = 2.0 ** (ASTROM_EXPONENT // degree)
        ranges.append(MagnitudeRange(degree=degree, low=1.0 / high, high=high))
        return min(ranges, key=lambda r: r.high)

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
    ranges.append(MagnitudeRange(degree=degree, low=1.0 / high, high=high))
    return min(ranges, key=lambda r: r.high)
