"""Compiled a, b and mean squares against SymPy's exact values at rational points.

The points are dyadic rationals, so the float64 the kernel receives is exactly
the rational SymPy evaluates at.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from conftest import derived_model

import halfcar
from derive import spectral
from derive.models import MODELS


def _base_point(model) -> dict[str, sp.Rational]:
    """Each parameter at its default, a damper at its value in the model's first case (or
    1000 N s/m), nudged off round numbers and rounded to a short binary fraction, so that
    the float64 the kernel receives is exactly the rational SymPy evaluates at."""
    values = {p.name: p.default for p in model.parameters}
    values |= model.cases[0].values if model.cases else {}
    point = {}
    for k, p in enumerate(model.parameters):
        value = 1000.0 if values[p.name] is None else values[p.name]
        nudged = value * (1.0 + 0.01 * ((k % 5) - 2))
        point[p.name] = sp.Rational(round(nudged * 1024), 1024)
    return point


def _exact_points(derived):
    """(SymPy substitutions, float keyword arguments) of two exact points."""
    base = _base_point(derived.model)
    scaled = {name: value * sp.Rational(3, 4) for name, value in base.items()}
    for point in (base, scaled):
        subs = {derived.symbols[name]: value for name, value in point.items()}
        yield subs, {name: float(value) for name, value in point.items()}


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_coefficients_equal_exact_values(declaration) -> None:
    derived = derived_model(declaration)
    for subs, floats in _exact_points(derived):
        b_exact = np.array([float(e.xreplace(subs)) for e in derived.transfer.b])
        for input_type, output in derived.unweighted_pairs:
            a, b = halfcar.coefficients(declaration.name, input_type, output, **floats)
            a_exact = np.array([float(e.xreplace(subs)) for e in derived.a((input_type, output))])
            scale = np.max(np.abs(a_exact))
            np.testing.assert_allclose(a, a_exact, rtol=1e-13, atol=1e-14 * scale)
            np.testing.assert_allclose(b, b_exact, rtol=1e-13, atol=0)


def _exact_integral(derived, pair, subs) -> sp.Expr:
    """The closed form (order <= 4), or Astrom's recursion in exact rational arithmetic."""
    if derived.closed_form:
        return derived.integral(pair).xreplace(subs)
    d = [coef.xreplace(subs) for coef in derived.transfer.d]
    return spectral.astrom_integral(d, [coef.xreplace(subs) for coef in derived.transfer.e[pair]])


@pytest.mark.parametrize("declaration", MODELS, ids=lambda m: m.name)
def test_mean_squares_equal_exact_values(declaration) -> None:
    derived = derived_model(declaration)
    for subs, floats in _exact_points(derived):
        computed = halfcar.mean_square(declaration.name, S0=0.5, **floats)
        outputs = [y.name for y in declaration.outputs]
        inputs = [t.name for t in declaration.input_types]
        # The weighted pairs' filters have pi in their coefficients: they are
        # checked against a 50-digit reference in test_weighted.py instead.
        for pair in derived.unweighted_pairs:
            exact = sp.Rational(1, 2) * _exact_integral(derived, pair, subs)
            i, j = inputs.index(pair[0]), outputs.index(pair[1])
            assert computed[i, j] == pytest.approx(float(sp.N(exact, 30)), rel=1e-13)


def test_eq16_is_the_general_formula_at_order_4() -> None:
    a, b = spectral.a_symbols(4), spectral.b_symbols(4)
    P16, Q16 = spectral.eq16_integral(a, b)
    P, Q = spectral.general_integral(a, b)
    assert sp.simplify(P16 / Q16 - P / Q) == 0


@pytest.mark.parametrize(
    "n, expected",
    [
        # Textbook low orders: 1/|s+b1|^2 -> pi/b1, and the standard order-2 result.
        (1, lambda a, b: sp.pi * a[0] / b[0]),
        (2, lambda a, b: sp.pi * (a[0] * b[1] + a[1]) / (b[0] * b[1])),
    ],
)
def test_general_formula_low_orders(n: int, expected) -> None:
    a, b = spectral.a_symbols(n), spectral.b_symbols(n)
    P, Q = spectral.general_integral(a, b)
    assert sp.simplify(sp.pi * P / Q - expected(a, b)) == 0


@pytest.mark.parametrize("n", [3, 5])
def test_general_formula_against_residues(n: int) -> None:
    # An independent route for other orders: exact residues of a stable
    # example with known poles -1, -2, ..., -n and numerator 1 + s + ... .
    s = sp.Symbol("s")
    D = sp.prod([s + k for k in range(1, n + 1)])
    N = sum(s**j for j in range(n))
    b = tuple(sp.Poly(D, s).all_coeffs()[1:])
    c = tuple(reversed(sp.Poly(N, s).all_coeffs()))
    P, Q = spectral.general_integral(spectral.a_from_c(c), b)
    # integral |H(jw)|^2 dw = 2 pi * sum of residues of H(s)H(-s) in the left half-plane.
    F = sp.cancel(N * N.subs(s, -s) / (D * D.subs(s, -s)))
    residues = sum(sp.residue(F, s, -k) for k in range(1, n + 1))
    assert sp.simplify(sp.pi * P / Q - 2 * sp.pi * residues) == 0


def test_a_from_c_matches_eq7() -> None:
    c0, c1, c2, c3 = spectral.c_symbols(4)
    assert spectral.a_from_c((c0, c1, c2, c3)) == (
        c3**2,
        sp.expand(c2**2 - 2 * c1 * c3),
        sp.expand(c1**2 - 2 * c0 * c2),
        c0**2,
    )
