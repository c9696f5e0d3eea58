"""The residue route of the weighted outputs (csrc/residues.h) where it differs from before.

The weighted mean squares come from the residues at each weighting's fixed
poles and D's Hurwitz matrix factored by elimination without pivoting, not
from a Routh table of D(s) W_den(s) of order n + m.  What is new: its
accuracy on cars damped far more lightly than any real one (where the old
route lost digits like 1/zeta and answered NaN), and D's verdict taken from
its own pivots.  (That the elimination makes no fill-in, which the
unrolled C relies on, follows from the Hurwitz matrix's pattern and needs no
test of its own: the accuracy tests here would fail without it.)
The references are the 50-digit series-Lyapunov solves of
:mod:`reference_weighted`, which share nothing with the kernels.
"""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from reference_ride import HALF_CAR_WEIGHTED, random_cars
from reference_weighted import WEIGHTED_OUTPUTS, weighted_mean_square

import halfcar

# The route's error on Table 2's cars with every damper at c (measured down
# to damping ratios near 1e-13, benchmarks/accuracy.py --weighted): at most
# 3e-8 for Wk on the car on tyres, whose 100 Hz band limit is furthest from
# the body modes, and it does not grow as the damping falls.
LIGHT_TOLERANCE = 1e-7


def _table2(model: str, c: float) -> dict:
    return dict(halfcar.model(model).defaults, c_on1=c, c_off1=c, c_on2=c, c_off2=c)


@pytest.mark.parametrize("model", ["half_car_4dof", "half_car_2dof"])
@pytest.mark.parametrize("c", [1.0, 1e-6, 1e-12])
def test_a_car_damped_far_too_lightly_keeps_its_digits(model: str, c: float) -> None:
    # Damping ratios near 2e-4, 2e-10 and 2e-16 (Table 2's car has c = 57 N s/m
    # at a ratio of 0.01): the old route's Routh table of D W_den was off by
    # 5e-4 at 1e-6 (and said NaN); here every weighted output of both inputs
    # holds 7 digits and more against 50, and stays finite.
    car = _table2(model, c)
    names = [name for name, _, _ in WEIGHTED_OUTPUTS[model]]
    computed = halfcar.mean_square(model, None, names, errors="raise", **car)
    for t, input_type in enumerate(halfcar.model(model).input_names):
        for j, (name, base, w) in enumerate(WEIGHTED_OUTPUTS[model]):
            exact = weighted_mean_square(model, car, input_type, base, w, digits=60)
            error = abs(mpmath.mpf(float(computed[t, j])) - exact) / exact
            assert error <= LIGHT_TOLERANCE, (input_type, name, float(error))


def test_the_weighted_verdict_is_the_raw_outputs_verdict() -> None:
    # half_car_4dof (order 8) takes D's verdict for its weighted groups from the
    # pivots of the Hurwitz matrix's factors, the raw group from D's Routh
    # table: the same operations on the same numbers.  Over random cars with
    # springs of either sign and some dampers at zero (many unstable, some on the
    # edge), +inf falls on exactly the same points, and a finite weighted result
    # where D is stable.  (A damper below zero is outside the domain: NaN.)
    rng = np.random.default_rng(5)
    cars = random_cars("half_car_4dof", rng, 400)
    for name in ("k_s1", "k_s2"):
        cars[name] = cars[name] * rng.choice([1.0, -0.05, 0.0, -1.0], 400, p=[0.7, 0.1, 0.1, 0.1])
    for name in ("c_on1", "c_off1", "c_on2", "c_off2"):
        cars[name] = cars[name] * rng.choice([1.0, 0.0], 400, p=[0.9, 0.1])
    raw = halfcar.mean_square("half_car_4dof", None, "heave_velocity", errors="ignore", **cars)
    weighted = halfcar.mean_square(
        "half_car_4dof", None, list(HALF_CAR_WEIGHTED), errors="ignore", **cars
    )
    unstable = np.isposinf(raw)
    assert 40 < unstable[0].sum() < 360  # both verdicts occur
    for j in range(len(HALF_CAR_WEIGHTED)):
        assert np.array_equal(np.isposinf(weighted[:, j]), unstable)
        assert np.all(np.isfinite(weighted[:, j][~unstable]))
