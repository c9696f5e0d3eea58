"""quarter_car_2dof's own design test: its passive optima against the closed forms.

The comfort- and road-holding-optimal passive damping of the quarter car on a
tyre under white road velocity are classical results; here they are derived
from the Lyapunov equation of matrices typed in from docs/model.md, solved
symbolically, and :func:`halfcar.optimize` must find them to 1e-8.
"""

from __future__ import annotations

import pytest
import sympy as sp

import halfcar

BOX = (50.0, 20000.0)


@pytest.fixture(scope="module")
def quarter_car_optima():
    """The passive 2-DOF quarter car's comfort- and road-holding-optimal damping under
    white road velocity, from its Lyapunov equation solved symbolically (matrices
    typed in from docs/model.md): E[a^2] = (c^2 k_t + k_s^2 (m_s + m_u)) / (2 c m_s^2) pi S0."""
    ms, mu, ks, kt, c = sp.symbols("m_s m_u k_s k_t c", positive=True)
    force = [c, ks, -c, 0]  # F = k_s x2 + c (x1 - x3): body velocity, deflection, wheel, tyre
    A = sp.zeros(4, 4)
    for j in range(4):
        A[0, j], A[2, j] = -force[j] / ms, force[j] / mu
    A[2, 3] -= kt / mu
    A[1, 0], A[1, 2], A[3, 2] = 1, -1, 1
    B = sp.Matrix([0, 0, 0, -1])
    P = sp.Matrix(4, 4, lambda i, j: sp.Symbol(f"p{min(i, j)}{max(i, j)}"))
    equations = A * P + P * A.T + B * B.T
    unknowns = sorted(P.free_symbols, key=str)
    P = P.subs(sp.solve([equations[i, j] for i in range(4) for j in range(i, 4)], unknowns))
    values = {ms: 467.73, mu: 40.0, ks: 17500.0, kt: 175000.0}
    optima = {}
    for output, mean_square in (
        ("body_acceleration", (A[0, :] * P * A[0, :].T)[0]),
        ("tyre_load", kt**2 * P[3, 3]),
    ):
        stationary = sp.solve(sp.numer(sp.together(sp.diff(mean_square, c))), c)
        (optimum,) = [r for r in stationary if r.subs(values).is_positive]
        optima[output] = float(sp.N(optimum.subs(values), 30))
    return optima


@pytest.mark.parametrize("output", ["body_acceleration", "tyre_load"])
def test_quarter_car_optimum_is_the_closed_form(quarter_car_optima, output):
    # the optimum does not depend on the input's density: the paper's unit one
    result = halfcar.optimize("quarter_car_2dof", output, over={("c_on", "c_off"): BOX}, S0=1.0)
    assert result.success, result.message
    assert result.params["c_on"] == result.params["c_off"]
    assert result.params["c_on"] == pytest.approx(quarter_car_optima[output], rel=1e-8)
    assert result.active == ()
