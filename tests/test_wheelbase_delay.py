"""The road input: one road under both axles, the rear a wheelbase behind (docs/model.md).

The kernels against an independent route (:mod:`reference_road`: mpmath
Lyapunov/Sylvester solves and ``expm``, itself checked against quadrature of
``|H_f + H_r e^(-jw tau)|^2``), the limits the issue names, and the
NaN/+inf rules.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from reference_ride import HALF_CAR_4DOF_OUTPUTS, random_cars
from reference_road import (
    HALF_CAR_2DOF_OUTPUTS,
    mean_squares,
    quadrature,
    random_speeds,
    weighted_mean_squares,
)

import halfcar

HALF_CARS = ("half_car_2dof", "half_car_4dof")
TYRES = ("m_u1", "m_u2", "k_t1", "k_t2")


def _cars(model: str, rng: np.random.Generator, size: int) -> list[dict[str, float]]:
    """Random cars of ``model`` over reference_ride's wide domain (the 2-DOF car has no tyres)."""
    cars = random_cars("half_car_4dof", rng, size)
    if model == "half_car_2dof":
        cars = {k: v for k, v in cars.items() if k not in TYRES}
    return [{k: float(v[i]) for k, v in cars.items()} for i in range(size)]


def _outputs(model: str) -> list[str]:
    """The outputs the reference knows (the raw ones, in the model's order)."""
    known = HALF_CAR_2DOF_OUTPUTS if model == "half_car_2dof" else HALF_CAR_4DOF_OUTPUTS
    return [y for y in halfcar.model(model).output_names if y in known]


def _weighted(model: str) -> list[tuple[str, str]]:
    """(output, weighting) of every ISO 2631-1 weighted output of ``model``."""
    return [(y.name, y.weighting) for y in halfcar.model(model).outputs if y.weighting]


@pytest.mark.parametrize("model, cars", [("half_car_2dof", 2), ("half_car_4dof", 1)])
def test_the_reference_agrees_with_quadrature(model: str, cars: int) -> None:
    rng = np.random.default_rng(8608)
    for car in _cars(model, rng, cars):
        speeds = [1.0, 60.0]
        reference = mean_squares(model, car, speeds)
        for y in range(len(_outputs(model))):
            for k, speed in enumerate(speeds):
                assert quadrature(model, car, speed, y) == pytest.approx(reference[y, k], rel=1e-9)


@pytest.mark.parametrize("model, cars, speeds", [("half_car_2dof", 24, 4), ("half_car_4dof", 6, 4)])
def test_random_cars_and_speeds_match_the_reference(model: str, cars: int, speeds: int) -> None:
    rng = np.random.default_rng(12)
    outputs = _outputs(model)
    checked = 0
    for car in _cars(model, rng, cars):
        v = random_speeds(rng, speeds)
        reference = mean_squares(model, car, v)
        computed = halfcar.mean_square(model, "road", outputs, speed=v, errors="ignore", **car)
        if not np.all(np.isfinite(reference)):  # pragma: no cover - the domain is stable
            continue
        np.testing.assert_allclose(computed, reference, rtol=1e-10, atol=0)
        checked += 1
    assert checked >= cars - 1


@pytest.mark.parametrize("model", HALF_CARS)
def test_fast_roads_tend_to_heave(model: str) -> None:
    rng = np.random.default_rng(5)
    for car in _cars(model, rng, 4):
        heave = halfcar.mean_square(model, "heave", **car)
        speeds = 10.0 ** np.arange(2, 8)
        road = halfcar.mean_square(model, "road", speed=speeds, **car)
        gap = np.abs(road / heave[:, None] - 1).max(axis=0)
        # |H_f + H_r e^(-jw tau)|^2 leaves |H_f + H_r|^2 only where w tau is not
        # small, where |H|^2 falls at least as 1/w^2: the gap is O(tau) = O(1/speed).
        assert np.all(np.diff(gap) < 0)
        assert gap[-1] < 1e-4 and gap[-1] < 1e-3 * gap[0]


@pytest.mark.parametrize("model", HALF_CARS)
def test_road_is_the_half_sum_of_heave_and_pitch_plus_a_bounded_cross_term(model: str) -> None:
    rng = np.random.default_rng(2631)
    size = 4000
    cars = random_cars("half_car_4dof", rng, size)
    if model == "half_car_2dof":
        cars = {k: v for k, v in cars.items() if k not in TYRES}
    speed = random_speeds(rng, size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        heave, pitch, road = halfcar.mean_square(
            model, ["heave", "pitch", "road"], speed=speed, errors="ignore", **cars
        )
    finite = np.isfinite(heave).all(axis=0)
    assert finite.mean() > 0.9
    half_sum = 0.5 * (heave + pitch)[:, finite]
    cross = road[:, finite] - half_sum
    # |cross| <= half sum (Cauchy-Schwarz), so 0 <= road <= heave + pitch.
    assert np.all(np.abs(cross) <= half_sum * (1 + 1e-12))
    assert np.all(road[:, finite] >= 0)
    assert np.all(road[:, finite] <= (heave + pitch)[:, finite] * (1 + 1e-12))
    # The cross term is there: speed decides which modes the road excites.
    assert np.abs(cross / half_sum).max() > 0.5


@pytest.mark.parametrize("speed", [0.0, -0.0, -3.0, np.nan, np.inf, -np.inf])
def test_speeds_outside_the_domain_give_nan_and_name_speed(speed: float) -> None:
    car = {"c_on1": 980.0, "c_off1": 980.0, "c_on2": 980.0, "c_off2": 980.0}
    for model in HALF_CARS:
        result = halfcar.mean_square(model, "road", speed=speed, errors="ignore", **car)
        assert np.all(np.isnan(result))
        with pytest.raises(ValueError, match=r"speed = .* (must be > 0|is not finite)"):
            halfcar.mean_square(model, "road", speed=speed, errors="raise", **car)
        with pytest.warns(RuntimeWarning, match="NaN"):
            halfcar.mean_square(model, "road", speed=speed, **car)


def test_an_unstable_car_is_inf_under_the_road_too() -> None:
    # Springs that push the body away (a damper below zero would be outside the domain).
    car = {"c_on1": 500.0, "c_off1": 500.0, "c_on2": 500.0, "c_off2": 500.0}
    car |= {"k_s1": -20000.0, "k_s2": -20000.0}
    for model in HALF_CARS:
        heave = halfcar.mean_square(model, "heave", errors="ignore", **car)
        road = halfcar.mean_square(model, "road", speed=20.0, errors="ignore", **car)
        assert np.all(heave == np.inf) and np.all(road == np.inf)
        with pytest.raises(ValueError, match="not asymptotically stable"):
            halfcar.mean_square(model, "road", speed=20.0, errors="raise", **car)


def test_S0_scales_and_a_bad_S0_is_nan() -> None:
    car = {"c_on1": 2156.0, "c_off1": 196.0, "c_on2": 2156.0, "c_off2": 196.0}
    one = halfcar.mean_square("half_car_4dof", "road", speed=20.0, **car)
    S0 = halfcar.road.iso8608("C", 20.0)
    scaled = halfcar.mean_square("half_car_4dof", "road", S0=S0, speed=20.0, **car)
    np.testing.assert_allclose(scaled, S0 * one, rtol=1e-15)
    bad = halfcar.mean_square("half_car_4dof", "road", S0=-1.0, speed=20.0, errors="ignore", **car)
    assert np.all(np.isnan(bad))


def test_results_do_not_depend_on_neighbours_or_threads() -> None:
    rng = np.random.default_rng(3)
    size = 70_000  # several threads' worth, with a short last block
    cars = random_cars("half_car_4dof", rng, size)
    speed = random_speeds(rng, size)
    common = {"speed": speed, "errors": "ignore", **cars}
    one = halfcar.mean_square("half_car_4dof", "road", threads=1, **common)
    two = halfcar.mean_square("half_car_4dof", "road", threads=2, **common)
    assert np.array_equal(one, two, equal_nan=True)
    for i in (0, 7, 8, 12345, size - 1):
        point = {k: v[i] for k, v in cars.items()}
        alone = halfcar.mean_square(
            "half_car_4dof", "road", speed=speed[i], errors="ignore", **point
        )
        assert np.array_equal(alone, one[:, i], equal_nan=True)


def test_selection_shapes_and_order() -> None:
    car = {"c_on1": 2156.0, "c_off1": 196.0, "c_on2": 2156.0, "c_off2": 196.0}
    speed = np.array([5.0, 20.0, 40.0])
    mixed = halfcar.mean_square("half_car_4dof", ["road", "heave", "road"], speed=speed, **car)
    m = halfcar.model("half_car_4dof")
    assert mixed.shape == (3, len(m.output_names), 3)
    heave = halfcar.mean_square("half_car_4dof", "heave", **car)
    assert np.array_equal(mixed[1], np.broadcast_to(heave[:, None], (len(heave), 3)))
    assert np.array_equal(mixed[0], mixed[2])
    one = halfcar.rms("half_car_4dof", "road", "front_tyre_load", speed=speed, **car)
    assert np.array_equal(one, np.sqrt(mixed[0, m.output_names.index("front_tyre_load")]))
    # input=None keeps to the input types, which take no speed.
    assert halfcar.mean_square("half_car_4dof", **car).shape == (2, len(m.output_names))


def test_speed_belongs_to_the_road_input() -> None:
    car = {"c_on1": 980.0, "c_off1": 980.0, "c_on2": 980.0, "c_off2": 980.0}
    with pytest.raises(TypeError, match="road input of model 'half_car_2dof' needs speed"):
        halfcar.mean_square("half_car_2dof", "road", **car)
    with pytest.raises(TypeError, match="speed is a parameter of the road input"):
        halfcar.mean_square("half_car_2dof", "heave", speed=20.0, **car)
    with pytest.raises(TypeError, match="speed is a parameter of the road input"):
        halfcar.mean_square("half_car_2dof", speed=20.0, **car)
    with pytest.raises(ValueError, match="not a ratio of polynomials"):
        halfcar.coefficients("half_car_2dof", "road", "heave_velocity", **car)


@pytest.mark.parametrize("model", ["quarter_car_1dof", "quarter_car_2dof"])
def test_a_quarter_car_s_road_is_its_single_input_and_takes_no_speed(model: str) -> None:
    m = halfcar.model(model)
    assert m.input_names == ("road",) and m.delayed_inputs == ()
    car = {"c_on": 2156.0, "c_off": 196.0}
    assert np.all(np.isfinite(halfcar.mean_square(model, "road", **car)))
    with pytest.raises(TypeError, match="unknown parameter speed"):
        halfcar.mean_square(model, "road", speed=20.0, **car)


@pytest.mark.parametrize("model", HALF_CARS)
def test_the_weighted_reference_agrees_with_quadrature(model: str) -> None:
    car = _cars(model, np.random.default_rng(31), 1)[0]
    for (output, weighting), speed in zip(_weighted(model), [2.0, 11.0, 30.0], strict=True):
        raw = output[: -len(weighting) - 1]
        (reference,) = weighted_mean_squares(model, car, [speed], output, weighting)
        assert quadrature(model, car, speed, raw, weighting) == pytest.approx(reference, rel=1e-8)


@pytest.mark.parametrize("model, cars", [("half_car_2dof", 3), ("half_car_4dof", 2)])
def test_weighted_outputs_match_the_reference(model: str, cars: int) -> None:
    rng = np.random.default_rng(2631)
    for car in _cars(model, rng, cars):
        v = random_speeds(rng, 2)
        for output, weighting in _weighted(model):
            reference = weighted_mean_squares(model, car, v, output, weighting)
            computed = halfcar.mean_square(model, "road", output, speed=v, errors="ignore", **car)
            np.testing.assert_allclose(computed, reference, rtol=1e-10, atol=0)


def _car_with_a_pole_on(target: complex) -> dict[str, float]:
    """The seed's car with both springs and dampers set so that an eigenvalue of A is ``target``."""
    import scipy.optimize
    from reference_road import axles

    base = {
        **{p.name: p.default for p in halfcar.model("half_car_2dof").parameters if p.default},
        "c_on1": 1500.0,
        "c_off1": 300.0,
        "c_on2": 1500.0,
        "c_off2": 300.0,
    }

    def car(x) -> dict[str, float]:
        k, c = x
        return {
            **base,
            "k_s1": k,
            "k_s2": k,
            "c_on1": c,
            "c_off1": 0.2 * c,
            "c_on2": c,
            "c_off2": 0.2 * c,
        }

    def gap(x) -> list[float]:
        A = np.array(axles("half_car_2dof", car(x), float)[0], dtype=float)
        eigenvalues = np.linalg.eigvals(A)
        nearest = eigenvalues[np.argmin(np.abs(eigenvalues - target))]
        return [nearest.real - target.real, nearest.imag - target.imag]

    x = scipy.optimize.fsolve(gap, [60000.0, 3000.0], xtol=1e-14)
    assert np.hypot(*gap(x)) < 1e-12 * abs(target)
    return car(x)


def test_a_vehicle_pole_on_a_filter_pole_takes_the_exact_route() -> None:
    # Wk's upward step has poles at 3.35 Hz, Q 0.91: put a body mode on one.  The
    # residues at the two then cancel, and the kernel takes them from Phi(p) b_f.
    w6 = 2 * np.pi * 3.35
    target = complex(-w6 / (2 * 0.91), w6 * np.sqrt(1 - 1 / (4 * 0.91**2)))
    car = _car_with_a_pole_on(target)
    speeds = np.array([3.0, 20.0])
    for nudge in (0.0, 1e-9, 1e-6, 1e-3):
        nearby = {**car, "k_s1": car["k_s1"] * (1 + nudge)}
        reference = weighted_mean_squares(
            "half_car_2dof", nearby, speeds, "heave_acceleration_wk", "Wk"
        )
        computed = halfcar.mean_square(
            "half_car_2dof", "road", "heave_acceleration_wk", speed=speeds, **nearby
        )
        np.testing.assert_allclose(computed, reference, rtol=1e-10, atol=0)


# The largest relative error a weighted road output may have on a lightly
# damped car, by model: the residue route forms nothing of order n + m, so
# no digits go like 1/zeta (before it, a Routh table of D W_den lost 100 % at
# 1e-12); half_car_4dof's Wk reaches 1e-8, as its heave and pitch inputs do.
LIGHT_DAMPING_TOLERANCE = {"half_car_2dof": 1e-12, "half_car_4dof": 3e-8}


@pytest.mark.parametrize("model", sorted(LIGHT_DAMPING_TOLERANCE))
@pytest.mark.parametrize("c", [1.0, 1e-6, 1e-12])
def test_a_lightly_damped_car_gives_weighted_road_results_that_hold(model: str, c: float) -> None:
    m = halfcar.model(model)
    car = dict(m.defaults, c_on1=c, c_off1=c, c_on2=c, c_off2=c)
    for output in (y for y in m.outputs if y.weighting):
        got = float(halfcar.mean_square(m, "road", output.name, speed=20.0, **car))
        (reference,) = weighted_mean_squares(
            m.name, car, [20.0], output.name, output.weighting, digits=40
        )
        assert abs(got - reference) <= LIGHT_DAMPING_TOLERANCE[model] * reference, (
            output.name,
            got,
            reference,
        )
