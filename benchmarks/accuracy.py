"""Accuracy of the compiled mean squares over wide parameter domains.

Run from the repository root: ``python benchmarks/accuracy.py``.  Prints the
relative error of ``half_car_2dof`` against exact rational arithmetic
(tests/reference_exact.py) for random cars and every corner of the domain of
the reliability issue, the worst point, and how the error grows as the
damping ratio approaches the stability boundary; then, for the ride models
on tyres (``quarter_car_2dof``, order 4, and ``half_car_4dof``, order 8),
the error against a 50-digit Lyapunov solve of typed-in state matrices
(tests/reference_ride.py) on random cars of the any-order issue's domain;
then the ISO 2631-1 weighted outputs against a 50-digit series-Lyapunov
solve (tests/reference_weighted.py) as the car's modes move against the
filters' fixed corner frequencies (``--weighted`` runs only that part).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from reference_exact import ExactHalfCar, corners, relative_errors, wide_domain  # noqa: E402
from reference_ride import mean_squares, random_cars  # noqa: E402
from reference_weighted import WEIGHTED_OUTPUTS, weighted_mean_square  # noqa: E402

import halfcar  # noqa: E402

SEED_OUTPUTS = [y.name for y in halfcar.model("half_car_2dof").outputs if y.weighting is None]
# The half cars' weighted outputs: (name, the raw acceleration it weights, weighting).
WEIGHTED = WEIGHTED_OUTPUTS["half_car_4dof"]


def seed_mean_squares(cars: dict) -> np.ndarray:
    return halfcar.mean_square("half_car_2dof", None, SEED_OUTPUTS, **cars)


def summary(label: str, cars: dict, exact: ExactHalfCar) -> None:
    errors = relative_errors(seed_mean_squares(cars), cars, exact)
    k, i = np.unravel_index(np.argmax(errors), errors.shape)
    pairs = [(t, y) for t in halfcar.model("half_car_2dof").input_names for y in SEED_OUTPUTS]
    car = ", ".join(f"{name}={v[i]:.4g}" for name, v in cars.items())
    print(
        f"{label}: {errors.size} values, median {np.median(errors):.1e}, "
        f"99th percentile {np.percentile(errors, 99):.1e}, max {errors.max():.1e}"
    )
    print(f"  worst: {pairs[k][0]} -> {pairs[k][1]} at {car}")


def ride_summary(model: str, size: int) -> None:
    """Random cars (damping ratios 0.01..3, c_on/c_off 1..20, the rest 0.2x..5x the
    defaults) against 50 digits: median and worst relative error, and where."""
    cars = random_cars(model, np.random.default_rng(2009), size)
    m = halfcar.model(model)
    raw = [y.name for y in m.outputs if y.weighting is None]
    computed = halfcar.mean_square(model, None, raw, **cars)
    reference = np.stack(
        [mean_squares(model, {k: float(v[i]) for k, v in cars.items()}) for i in range(size)],
        axis=-1,
    )
    errors = np.abs(computed - reference) / reference
    t, y, i = np.unravel_index(np.argmax(errors), errors.shape)
    print(
        f"{model} (order {m.order}), {size} random cars: {errors.size} values, "
        f"median {np.median(errors):.1e}, 99th percentile {np.percentile(errors, 99):.1e}, "
        f"max {errors.max():.1e}"
    )
    car = ", ".join(f"{name}={v[i]:.4g}" for name, v in cars.items())
    print(f"  worst: {m.input_names[t]} -> {raw[y]} at {car}")


def _scaled(cars: dict, frequency: float) -> dict:
    """The cars with every natural frequency times ``frequency``: springs and tyres by its
    square, dampers by it (the damping ratios stay), masses, inertia and lengths kept."""
    factor = {"k": frequency**2, "c": frequency}
    return {name: v * factor.get(name[0], 1.0) for name, v in cars.items()}


def _body_heave_hz(model: str, cars: dict, i: int) -> float:
    """The undamped heave frequency of the sprung mass on its springs [Hz] (tyres rigid)."""
    springs = cars["k_s1"][i] + cars["k_s2"][i]
    return float(np.sqrt(springs / cars["m_s"][i]) / (2 * np.pi))


def weighted_spread(model: str, cars_per_step: int = 3) -> None:
    """Worst relative error of the weighted mean squares as the car's modes move from 1/100
    to 100 times their place, against the filters' fixed corners (Wk's band limit 100 Hz)."""
    m = halfcar.model(model)
    base = (
        wide_domain(np.random.default_rng(3).uniform(-0.5, 0.5, (cars_per_step, 10)))
        if model == "half_car_2dof"
        else random_cars(model, np.random.default_rng(3), cars_per_step)
    )
    print(f"\n{model}: weighted outputs, {cars_per_step} random cars per step, both inputs")
    print("| modes x | body heave [Hz] | 100 Hz / body heave | worst relative error | where |")
    print("| --- | --- | --- | --- | --- |")
    for frequency in 10.0 ** np.arange(-2.0, 2.1, 0.5):
        cars = _scaled(base, frequency)
        names = [name for name, _, _ in WEIGHTED]
        computed = halfcar.mean_square(model, None, names, errors="ignore", **cars)
        worst, where = 0.0, ""
        for i in range(cars_per_step):
            car = {k: float(v[i]) for k, v in cars.items()}
            for t, input_type in enumerate(m.input_names):
                for j, (name, base_output, w) in enumerate(WEIGHTED):
                    exact = weighted_mean_square(model, car, input_type, base_output, w)
                    error = float(abs(computed[t, j, i] - exact) / exact)
                    if not error <= worst:
                        worst, where = error, f"car {i}, {input_type} -> {name}"
        heave = np.median([_body_heave_hz(model, cars, i) for i in range(cars_per_step)])
        print(f"| {frequency:.3g} | {heave:.3g} | {100 / heave:.3g} | {worst:.1e} | {where} |")


def weighted_low_damping() -> None:
    """Relative error of each weighted output of Table 2's car (heave input) with every
    damper at ``c``, for both half cars, down to damping ratios near 1e-16."""
    print("\nTable 2's car, heave input, every damper at c [N s/m]: relative error")
    models = ("half_car_4dof", "half_car_2dof")
    head = " | ".join(f"`{m}` {name[-2:].capitalize()}" for m in models for name, _, _ in WEIGHTED)
    print(f"| c | {head} |")
    print("|" + " --- |" * (1 + len(models) * len(WEIGHTED)))
    for c in (100.0, 10.0, 1.0, 0.1, 0.01, 1e-4, 1e-6, 1e-9, 1e-12):
        cells = []
        for model in models:
            car = dict(halfcar.model(model).defaults, c_on1=c, c_off1=c, c_on2=c, c_off2=c)
            names = [name for name, _, _ in WEIGHTED]
            computed = halfcar.mean_square(model, "heave", names, errors="ignore", **car)
            for value, (_, base, w) in zip(computed, WEIGHTED, strict=True):
                if np.isnan(value):
                    cells.append("NaN")
                    continue
                exact = weighted_mean_square(model, car, "heave", base, w)
                cells.append(f"{float(abs(value - exact) / exact):.1e}")
        print(f"| {c:g} | " + " | ".join(cells) + " |")


def main() -> int:
    if "--weighted" in sys.argv[1:]:
        weighted_spread("half_car_4dof")
        weighted_spread("half_car_2dof")
        weighted_low_damping()
        return 0
    ride_summary("quarter_car_2dof", 2000)
    ride_summary("half_car_4dof", 500)
    print()
    exact = ExactHalfCar()
    summary("random cars", wide_domain(np.random.default_rng(7).uniform(-1, 1, (3000, 10))), exact)
    summary("corners", wide_domain(corners()), exact)
    print("\nTable 2's car, both damping ratios equal, c_on = c_off * 10:")
    print("| zeta_s | heave velocity RMS, heave input [m/s] | max relative error |")
    print("| --- | --- | --- |")
    for zeta in 10.0 ** -np.arange(1, 10):
        x = (np.log10(zeta) + 1) / 2
        cars = wide_domain(np.array([[0, 0, 0, 0, 0, 0, x, x, 0, 0]], dtype=float))
        errors = relative_errors(seed_mean_squares(cars), cars, exact)
        rms = float(halfcar.rms("half_car_2dof", "heave", "heave_velocity", **cars)[0])
        print(f"| {zeta:.0e} | {rms:.4g} | {errors.max():.1e} |")
    weighted_spread("half_car_4dof")
    weighted_spread("half_car_2dof")
    weighted_low_damping()
    return 0


if __name__ == "__main__":
    sys.exit(main())
