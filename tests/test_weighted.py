"""ISO 2631-1 weighted outputs: the weightings, the exact a_w, and its edges.

The references are independent of the derivation: the standard's printed
check values for |Wk|, and the 50-digit series-Lyapunov solve of
:mod:`reference_weighted` (itself checked here against quadrature of
``|W(jw) H(jw)|^2`` of the typed-in state spaces).
"""

from __future__ import annotations

from dataclasses import replace

import mpmath
import numpy as np
import pytest
from conftest import TABLE2, raw_outputs
from reference_exact import wide_domain
from reference_ride import HALF_CAR_WEIGHTED, QUARTER_CAR_2DOF_WEIGHTED, random_cars
from reference_weighted import WEIGHTED_OUTPUTS, filter_sections, vehicle, weighted_mean_square
from scipy import integrate
from test_ride_models import SCALE_MODEL, TRUCK

import halfcar
from derive.declaration import Output
from derive.derivation import derive_model
from derive.models import HALF_CAR_2DOF, QUARTER_CAR_2DOF
from derive.models.half_car_2dof import HEAVE_ACCELERATION
from derive.state_space import ModelError
from derive.weightings import WEIGHTINGS, weighted
from halfcar.comfort import BANDS, reaction, weighting

# ISO 2631-1 Table 3, as docs/model.md prints it: |Wk| at f [Hz], 3 digits.
WK_CHECK_VALUES = {0.5: 0.418, 1.0: 0.482, 4.0: 0.967, 6.3: 1.054, 16.0: 0.769, 63.0: 0.186}
TOLERANCE = 1e-10

WEIGHTED = WEIGHTED_OUTPUTS


def _section_response(sections, s: complex) -> complex:
    """The typed-in cascade of :func:`reference_weighted.filter_sections` at ``s``."""
    total = 1.0 + 0.0j
    for A, B, C, D in sections:
        a = np.array(A.tolist(), dtype=complex)
        b = np.array(B.tolist(), dtype=complex).ravel()
        c = np.array(C.tolist(), dtype=complex).ravel()
        total *= c @ np.linalg.solve(s * np.eye(len(b)) - a, b) + complex(D)
    return total


@pytest.mark.parametrize("f, expected", WK_CHECK_VALUES.items())
def test_wk_magnitude_is_the_standards_check_values(f: float, expected: float) -> None:
    s = 2j * np.pi * f
    assert float(WEIGHTINGS["Wk"].magnitude(f)) == pytest.approx(expected, abs=5e-4)
    assert float(weighting("Wk").magnitude(f)) == pytest.approx(expected, abs=5e-4)
    assert abs(_section_response(filter_sections("Wk"), s)) == pytest.approx(expected, abs=5e-4)


@pytest.mark.parametrize("name", ["Wk", "Wd", "We", "Wf"])
def test_every_weighting_agrees_with_its_typed_in_factors(name: str) -> None:
    # The manifest's polynomials (what the kernels use) against the standard's
    # factors typed in as state spaces, from 0.01 Hz to 1 kHz.
    f = np.logspace(-2, 3, 41)
    typed = [abs(_section_response(filter_sections(name), 2j * np.pi * x)) for x in f]
    np.testing.assert_allclose(weighting(name).magnitude(f), typed, rtol=1e-12)


def test_the_reference_is_the_integral_of_the_weighted_spectrum() -> None:
    # The 50-digit Lyapunov route against quadrature of |W H|^2 on the
    # typed-in state spaces, for the seed's car (feed-through D != 0).
    car = dict(TABLE2, c_on1=2156.0, c_off1=196.0, c_on2=980.0, c_off2=980.0)
    A, B, C, D = (np.array(m.tolist(), dtype=float) for m in _vehicle("half_car_2dof", car))
    sections = filter_sections("Wk")

    def spectrum(omega: float) -> float:
        s = 1j * omega
        h = (C @ np.linalg.solve(s * np.eye(len(A)) - A, B)).item() + D.item()
        return abs(_section_response(sections, s) * h) ** 2

    edges = np.logspace(-3, 7, 41)
    quadrature = 2 * sum(
        integrate.quad(spectrum, lo, hi, limit=200, epsrel=1e-12)[0]
        for lo, hi in zip(edges[:-1], edges[1:], strict=True)
    )
    reference = weighted_mean_square("half_car_2dof", car, "heave", "heave_acceleration", "Wk")
    assert float(reference) == pytest.approx(quadrature, rel=1e-8)


def _vehicle(model: str, car: dict):
    A, B, C, D = vehicle(model, car, "heave", "heave_acceleration")
    return A, B, C, mpmath.matrix([[D]])


def _cars(model: str, size: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    if model == "half_car_2dof":
        return wide_domain(rng.uniform(-1.0, 1.0, (size, 10)))
    if model == "quarter_car_1dof":
        m_s, k_s = 467.0 * 10 ** rng.uniform(-1, 1, size), 17500.0 * 10 ** rng.uniform(-1, 1, size)
        c_s = 2.0 * 10 ** rng.uniform(-2, 0.5, size) * np.sqrt(k_s * m_s)
        ratio = 10 ** rng.uniform(0, 1.3, size)
        return {"m_s": m_s, "k_s": k_s, "c_on": c_s * np.sqrt(ratio), "c_off": c_s / np.sqrt(ratio)}
    return random_cars(model, rng, size)


def _relative_errors(model: str, cars: dict[str, np.ndarray]) -> list[tuple[float, str]]:
    m = halfcar.model(model)
    names = [name for name, _, _ in WEIGHTED[model]]
    computed = halfcar.mean_square(model, None, names, S0=1.0, errors="raise", **cars)
    points = len(next(iter(cars.values())))
    errors = []
    for k in range(points):
        car = {name: float(v[k]) for name, v in cars.items()}
        for i, input_type in enumerate(m.input_names):
            for j, (name, base, w) in enumerate(WEIGHTED[model]):
                exact = weighted_mean_square(model, car, input_type, base, w)
                relative = abs(mpmath.mpf(float(computed[i, j, k])) - exact) / exact
                errors.append((float(relative), f"car {k} {input_type} {name}"))
    return errors


@pytest.mark.parametrize(
    "model, size",
    [("half_car_2dof", 4), ("half_car_4dof", 2), ("quarter_car_2dof", 4), ("quarter_car_1dof", 4)],
)
def test_random_cars_over_the_wide_domain_match_50_digits(model: str, size: int) -> None:
    worst = max(_relative_errors(model, _cars(model, size, 11)))
    assert worst[0] <= TOLERANCE, worst


@pytest.mark.parametrize("car", [TRUCK, SCALE_MODEL], ids=["truck", "scale_model"])
def test_a_truck_and_a_scale_model_match_50_digits(car: dict) -> None:
    # Body modes far below (truck) and near a quarter of the way up to (scale
    # model) Wk's 100 Hz band limit.
    worst = max(_relative_errors("half_car_4dof", {k: np.array([v]) for k, v in car.items()}))
    assert worst[0] <= TOLERANCE, worst


def test_rms_is_a_w_under_an_iso_8608_road() -> None:
    # The issue's call: a_w of Table 2's car on tyres, semi-active, class C at 20 m/s.
    m = halfcar.model("half_car_4dof")
    params = m.case("semi_active_typical").values
    S0 = np.pi * 0.1**2 * 256e-6 * 20.0  # ISO 8608 class C, typed in
    a_w = halfcar.rms("half_car_4dof", "heave", "heave_acceleration_wk", S0=S0, **params)
    exact = S0 * weighted_mean_square(
        "half_car_4dof", dict(m.defaults, **params), "heave", "heave_acceleration", "Wk"
    )
    assert isinstance(a_w, np.float64)
    assert float(a_w) == pytest.approx(float(mpmath.sqrt(exact)), rel=1e-12)


def test_a_car_without_damping_is_infinite_not_large() -> None:
    # At c = 0 the car is marginally stable: its weighted mean square is
    # infinite, though rounding may leave some of D's Routh pivots not quite 0.
    for c, k_s in ((0.0, 17500.0), (0.0, -0.0), (980.0, -1.0)):  # the last: a pushing spring
        result = halfcar.mean_square(
            "quarter_car_1dof", c_on=c, c_off=0.0, k_s=k_s, errors="ignore"
        )
        assert np.all(np.isposinf(result)), result
    zero = {name: 0.0 for name in ("c_on1", "c_off1", "c_on2", "c_off2")}
    for model in ("half_car_2dof", "half_car_4dof"):  # closed form, and Routh verdict on D
        ms = halfcar.mean_square(model, None, list(HALF_CAR_WEIGHTED), errors="ignore", **zero)
        assert np.all(np.isposinf(ms)), model


def test_a_w_is_in_the_accelerations_unit() -> None:
    for name in ("half_car_2dof", "half_car_4dof", "quarter_car_2dof", "quarter_car_1dof"):
        m = halfcar.model(name)
        units = {y.name: y.unit for y in m.outputs}
        for output, _, w in WEIGHTED[name]:
            assert units[output] == ("rad/s^2" if output.startswith("pitch") else "m/s^2")
            y = next(y for y in m.outputs if y.name == output)
            assert y.weighting == w and f"ISO 2631-1 {w}-weighted" in y.description
    assert tuple(y for y in halfcar.model("quarter_car_2dof").output_names if "_w" in y) == (
        QUARTER_CAR_2DOF_WEIGHTED
    )


def test_coefficients_refuse_a_weighted_output() -> None:
    with pytest.raises(ValueError, match="Wk-weighted.*halfcar.mean_square"):
        halfcar.coefficients(
            "half_car_2dof",
            "heave",
            "heave_acceleration_wk",
            **halfcar.model("half_car_2dof").case("passive_typical").values,
        )


def test_the_simulator_keeps_to_the_raw_outputs() -> None:
    from halfcar.simulation import simulated_outputs

    for name in halfcar.models():
        assert simulated_outputs(halfcar.model(name)) == raw_outputs(name)


def test_raw_feed_through_stays_refused_and_a_weighting_must_be_known() -> None:
    with pytest.raises(ModelError, match="heave_acceleration: feed-through from the input"):
        derive_model(replace(HALF_CAR_2DOF, outputs=HALF_CAR_2DOF.outputs + (HEAVE_ACCELERATION,)))
    unknown = Output("body_acceleration_wz", "dot(x1)", "a", "m/s^2", "a", weighting="Wz")
    with pytest.raises(ModelError, match="unknown weighting 'Wz'; ISO 2631-1 gives Wk, Wd"):
        derive_model(replace(QUARTER_CAR_2DOF, outputs=QUARTER_CAR_2DOF.outputs + (unknown,)))
    with pytest.raises(ValueError, match="unknown ISO 2631-1 weighting 'Wz'"):
        weighted(HEAVE_ACCELERATION, "Wz")
    with pytest.raises(ValueError, match="unknown ISO 2631-1 weighting 'wk'"):
        weighting("wk")


@pytest.mark.parametrize(
    "a_w, words",
    [
        (0.0, "not uncomfortable"),
        (0.2, "not uncomfortable"),
        # Annex C's words at the ends: "less than 0.315", "0.315 to 0.63",
        # "0.5 to 1", ..., "greater than 2".
        (0.315, "a little uncomfortable"),
        (0.5, "a little uncomfortable to fairly uncomfortable"),
        (0.63, "a little uncomfortable to fairly uncomfortable"),
        (1.0, "fairly uncomfortable to uncomfortable"),
        (2.0, "very uncomfortable"),
        (2.5, "very uncomfortable to extremely uncomfortable"),
        (0.4, "a little uncomfortable"),
        (0.55, "a little uncomfortable to fairly uncomfortable"),
        (0.7, "fairly uncomfortable"),
        (0.9, "fairly uncomfortable to uncomfortable"),
        (1.1, "uncomfortable"),
        (1.5, "uncomfortable to very uncomfortable"),
        (2.2, "very uncomfortable to extremely uncomfortable"),
        (3.0, "extremely uncomfortable"),
        (np.inf, "extremely uncomfortable"),
    ],
)
def test_comfort_reaction_follows_annex_c(a_w: float, words: str) -> None:
    assert reaction(a_w) == words
    assert reaction(np.array([[a_w, 0.2]]))[0, 0] == words


@pytest.mark.parametrize("bad", [np.nan, -0.1, "loud"])
def test_comfort_reaction_refuses_what_no_band_holds(bad) -> None:
    with pytest.raises(ValueError):
        reaction(bad)


def test_comfort_bands_are_the_standards() -> None:
    # ISO 2631-1 Annex C as docs/model.md prints it, typed in.
    assert [(lo, hi) for lo, hi, _ in BANDS] == [
        (0.0, 0.315),
        (0.315, 0.63),
        (0.5, 1.0),
        (0.8, 1.6),
        (1.25, 2.5),
        (2.0, np.inf),
    ]
