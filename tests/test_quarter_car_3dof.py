"""quarter_car_3dof (a seated occupant on the quarter car) against references typed in.

The state matrices are typed in from docs/model.md (tests/reference_ride.py)
and solved at 50 digits; the seat's Wk-weighted mean square is that state
space in series with the filter typed in from ISO 2631-1
(tests/reference_weighted.py); the static tyre load is g (m_s + m_u + m_p).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from reference_ride import QUARTER_CAR_3DOF, QUARTER_CAR_3DOF_OUTPUTS, mean_squares
from reference_weighted import weighted_mean_square

import halfcar
from halfcar import cli

MODEL = "quarter_car_3dof"
DAMPING = {"c_on": 2156.0, "c_off": 196.0}


def test_every_raw_output_matches_50_digits_on_random_cars() -> None:
    rng = np.random.default_rng(33)
    for _ in range(12):
        car = {k: v * float(np.exp(rng.uniform(-1.0, 1.0))) for k, v in QUARTER_CAR_3DOF.items()}
        car |= {k: v * float(np.exp(rng.uniform(-1.0, 1.0))) for k, v in DAMPING.items()}
        computed = halfcar.mean_square(MODEL, "road", list(QUARTER_CAR_3DOF_OUTPUTS), **car)
        np.testing.assert_allclose(computed, mean_squares(MODEL, car)[0], rtol=1e-12)


def test_the_seats_wk_a_w_matches_the_typed_in_filter() -> None:
    car = {**QUARTER_CAR_3DOF, **DAMPING}
    computed = halfcar.mean_square(MODEL, "road", "seat_acceleration_wk", **car)
    reference = weighted_mean_square(MODEL, car, "road", "seat_acceleration", "Wk")
    assert computed == pytest.approx(float(reference), rel=1e-10)


def test_the_static_tyre_load_carries_the_occupant_too() -> None:
    m_p = np.array([30.0, 75.0, 110.0])
    loads = halfcar.model(MODEL).static_loads(m_p=m_p)
    np.testing.assert_allclose(loads["corner"], 9.81 * (467.73 + 40.0 + m_p), rtol=1e-14)
    carried = halfcar.model(MODEL).carried_masses()
    assert float(carried["corner"]) == pytest.approx(467.73 + 75.0, rel=1e-14)


def test_ride_reports_the_seats_a_w_and_road_holding_with_the_occupant(capsys) -> None:
    status = cli.main(["ride", MODEL, "--road", "C", "--speed", "20", "--json"])
    assert status == 0
    report = json.loads(capsys.readouterr().out)
    assert report["outputs"]["comfort"] == "seat_acceleration_wk"
    # ISO 8608 class C at 20 m/s, typed in: S0 = pi n0^2 G_d(n0) V, G_d(n0) = 256e-6 m^3.
    S0 = np.pi * 0.1**2 * 256e-6 * 20.0
    static = 9.81 * (467.73 + 40.0 + 75.0)
    for column in report["columns"].values():
        car = {**QUARTER_CAR_3DOF, **column["parameters"]}
        seat = weighted_mean_square(MODEL, car, "road", "seat_acceleration", "Wk")
        assert column["comfort"]["a_w"][0] == pytest.approx(np.sqrt(S0 * float(seat)), rel=1e-9)
        assert column["static_load"]["corner"] == pytest.approx(static, rel=1e-12)
        tyre = mean_squares(MODEL, car)[0][QUARTER_CAR_3DOF_OUTPUTS.index("tyre_load")]
        holding = np.sqrt(S0 * tyre) / static
        assert column["road_holding"]["corner"][0] == pytest.approx(holding, rel=1e-9)


def test_a_misspelt_parameter_is_refused_not_ignored() -> None:
    with pytest.raises(TypeError, match="unknown parameters m_S for model 'quarter_car_3dof'"):
        halfcar.model(MODEL).static_loads(m_S=1000.0)
