"""halfcar.gradient: exact derivatives of the mean squares, on every declared model.

Two references, neither using halfcar.gradient's route:

- on every declared model, every input (the delayed road included) and every
  output (weighted ones included): Richardson-extrapolated central
  differences of the compiled mean squares, good to some 1e-9;
- on the models with typed-in matrices (docs/model.md), central differences
  of 50-digit mpmath mean squares (:mod:`reference_gradient`) over random cars
  of the wide domain: the issue's 1e-9 of the larger of |derivative| and
  mean square / |parameter|.
"""

from __future__ import annotations

import numpy as np
import pytest
import reference_gradient

import halfcar
from halfcar import expressions
from halfcar.arguments import resolve_parameters
from halfcar.mean_square_gradient import _compiled_gradient, _completed, gradient

MODELS = halfcar.models()


def random_car(name: str, rng: np.random.Generator) -> dict[str, float]:
    """A car of the wide domain, from the model's roles: every parameter with a
    default 0.2x..5x it (log-uniform), each damper at a damping ratio 0.01..3
    on its spring and carried mass, with c_on / c_off 1..20."""
    m = halfcar.model(name)
    car = {
        p.name: float(p.default * np.exp(rng.uniform(np.log(0.2), np.log(5.0))))
        for p in m.parameters
        if p.default is not None
    }
    for d in m.dampers:
        car.setdefault(d.c_on, 1.0)
        car.setdefault(d.c_off, 1.0)
    carried = m.carried_masses(**car)
    for d in m.dampers:
        c_s = 2.0 * np.exp(rng.uniform(np.log(0.01), np.log(3.0)))
        c_s *= np.sqrt(car[d.spring] * float(carried[d.name]))
        ratio = np.exp(rng.uniform(0.0, np.log(20.0)))
        car[d.c_on], car[d.c_off] = c_s * np.sqrt(ratio), c_s / np.sqrt(ratio)
    return car


def _inputs(name: str) -> list[tuple[str, dict]]:
    m = halfcar.model(name)
    return [(i, {}) for i in m.input_names] + [
        (d.name, {p.name: 13.0 for p in d.parameters}) for d in m.delayed_inputs
    ]


def _richardson(name, input_name, car, own, wrt, h=1e-4) -> np.ndarray:
    """Central differences of the compiled mean squares, extrapolated: (outputs, wrt)."""
    point = {**car, **own}

    def difference(step):
        columns = []
        for q in wrt:
            up, down = dict(point), dict(point)
            up[q], down[q] = point[q] * (1 + step), point[q] * (1 - step)
            columns.append(
                (
                    halfcar.mean_square(name, input_name, None, **up)
                    - halfcar.mean_square(name, input_name, None, **down)
                )
                / (2 * step * point[q])
            )
        return np.stack(columns, axis=-1)

    return (4 * difference(h) - difference(2 * h)) / 3


def _scale(values: np.ndarray, derivatives: np.ndarray, point: dict, wrt) -> np.ndarray:
    """The issue's yardstick: the larger of |derivative| and mean square / |parameter|."""
    per = np.array([abs(point[q]) for q in wrt])
    return np.maximum(abs(derivatives), values[:, None] / per[None, :])


@pytest.mark.parametrize("name", MODELS)
def test_every_model_against_differences_of_the_kernels(name):
    rng = np.random.default_rng(sum(map(ord, name)))
    car = random_car(name, rng)
    for input_name, own in _inputs(name):
        wrt = [*halfcar.model(name).parameter_names, *own]
        values = halfcar.mean_square(name, input_name, None, **car, **own)
        finite = np.isfinite(values)
        computed = gradient(name, input_name, None, wrt=wrt, **car, **own)
        assert computed.shape == (len(values), len(wrt))
        reference = _richardson(name, input_name, car, own, wrt)[finite]
        scale = _scale(values[finite], reference, {**car, **own}, wrt)
        error = np.max(abs(computed[finite] - reference) / scale)
        assert error < 1e-7, (input_name, error)


def _reference_cases():
    for name in reference_gradient.MODELS:
        if name not in MODELS:
            continue
        for input_name, own in _inputs(name):
            for plan in ("raw", "comfort"):
                yield pytest.param(name, input_name, own, plan, id=f"{name}-{input_name}-{plan}")


@pytest.mark.parametrize(("name", "input_name", "own", "plan"), list(_reference_cases()))
def test_against_50_digit_references(name, input_name, own, plan):
    """Raw outputs with respect to every parameter on the first input type, and
    to a damper, its spring and a mass (and speed and the delay's lengths under
    the road) otherwise; the comfort output with respect to a damper and its spring."""
    m = halfcar.model(name)
    rng = np.random.default_rng(7 + sum(map(ord, name + input_name)))
    car = random_car(name, rng)
    damper = m.dampers[0]
    few = [damper.c_on, damper.c_off, damper.spring, m.masses[0].parameter]
    if own:
        own = {q: float(rng.uniform(5.0, 40.0)) for q in own}
        # the speed, and the model's parameters the delay depends on (the wheelbase)
        (delay,) = m.delayed(input_name).delay.values()
        few = [*few, *own, *sorted(expressions.names(delay) - set(own))]
    if plan == "raw":
        first = input_name == m.input_names[0] if m.input_names else False
        outputs = [y.name for y in m.outputs if y.weighting is None]
        wrt = list(m.parameter_names) if first else few
    else:
        outputs, wrt = [m.comfort], [damper.c_on, damper.spring]
    speed = next(iter(own.values()), None)
    values = np.asarray(halfcar.mean_square(name, input_name, outputs, **car, **own))
    finite = np.isfinite(values)
    assert finite.any()
    outputs = [y for y, ok in zip(outputs, finite, strict=True) if ok]
    exact = np.array(reference_gradient.gradients(name, input_name, outputs, car, wrt, speed))
    computed = gradient(name, input_name, outputs, wrt=wrt, **car, **own)
    scale = _scale(values[finite], exact, {**car, **own}, wrt)
    error = np.max(abs(computed - exact) / scale)
    assert error < 1e-9, (outputs, wrt, error)


@pytest.fixture(scope="module")
def seed_car():
    m = halfcar.model(MODELS[0])
    car = dict(m.defaults)
    for d in m.dampers:
        car[d.c_on], car[d.c_off] = 1500.0, 800.0
    return m, car


def test_axes_follow_the_selections(seed_car):
    m, car = seed_car
    damper = m.dampers[0]
    y = m.output_names[0]
    one = gradient(m.name, m.input_names[0], y, wrt=damper.c_on, **car)
    assert np.ndim(one) == 0
    both = gradient(m.name, m.input_names[0], y, wrt=[damper.c_on, damper.spring], **car)
    assert both.shape == (2,) and both[0] == one
    grid = gradient(
        m.name,
        m.input_names[0],
        [y, m.output_names[1]],
        wrt=[damper.spring, damper.c_on],
        **{**car, damper.c_on: np.array([[1000.0], [2000.0]]), damper.spring: np.ones(3) * 2e4},
    )
    assert grid.shape == (2, 2, 3, 2)
    single = gradient(
        m.name,
        m.input_names[0],
        m.output_names[1],
        wrt=damper.c_on,
        **{**car, damper.c_on: 2000.0, damper.spring: 2e4},
    )
    assert grid[1, 1, 2, 1] == pytest.approx(single, rel=1e-12)


def test_scales_with_S0(seed_car):
    m, car = seed_car
    damper = m.dampers[0]
    g1 = gradient(m.name, m.input_names[0], m.comfort, wrt=damper.c_on, **car)
    g3 = gradient(m.name, m.input_names[0], m.comfort, 3.0, wrt=damper.c_on, **car)
    assert g3 == pytest.approx(3.0 * g1, rel=1e-13)


def test_nan_outside_and_inf_where_unstable(seed_car):
    m, car = seed_car
    damper = m.dampers[0]
    mass = m.masses[0].parameter
    with pytest.warns(RuntimeWarning):
        outside = gradient(
            m.name, m.input_names[0], m.output_names[0], wrt=[damper.c_on], **{**car, mass: -1.0}
        )
    assert np.isnan(outside).all()
    with pytest.warns(RuntimeWarning):
        unstable = gradient(
            m.name,
            m.input_names[0],
            m.output_names[0],
            wrt=[damper.c_on],
            **{**car, damper.spring: -5e4},
        )
    assert np.isposinf(unstable).all()


def test_refuses_names_it_cannot_differentiate(seed_car):
    m, car = seed_car
    with pytest.raises(ValueError, match="unknown parameter 'nope'"):
        gradient(m.name, m.input_names[0], wrt="nope", **car)
    with pytest.raises(TypeError, match="wrt"):
        gradient(m.name, m.input_names[0], **car)
    with pytest.raises(TypeError, match="one input"):
        gradient(m.name, list(m.input_names), wrt=m.dampers[0].c_on, **car)
    if m.delayed_inputs:
        own = m.delayed_inputs[0].parameters[0].name
        with pytest.raises(ValueError, match=f"unknown parameter '{own}'"):
            gradient(m.name, m.input_names[0], wrt=own, **car)


@pytest.mark.parametrize("name", MODELS)
def test_compiled_values_agree_with_the_mean_square_kernels(name):
    """The gradient kernels' own mean squares (Routh on W_den D for a weighted output,
    bilinear forms of the mixed numerator under the road) against the mean-square
    kernels' (residues, Sylvester columns): two routes, over wide-domain cars."""
    m = halfcar.model(name)
    rng = np.random.default_rng(11)
    cars = [random_car(name, rng) for _ in range(24)]
    grid = {k: np.array([c[k] for c in cars]) for k in cars[0]}
    outputs = list(range(len(m.outputs)))
    for input_name, own in _inputs(name):
        own_grid = {k: np.full(len(cars), v) for k, v in own.items()}
        named = resolve_parameters(m, dict(grid))
        values, _ = _compiled_gradient(
            m,
            input_name,
            outputs,
            [0],
            [a for _, a in named],
            own_grid,
            np.ones(1),
            (len(cars),),
            1,
        )
        expected = halfcar.mean_square(name, input_name, None, errors="ignore", **grid, **own)
        finite = np.isfinite(expected)
        taken = np.isfinite(values)
        assert taken[finite].mean() > 0.9, (input_name, taken.mean())
        both = finite & taken
        assert np.all(abs(values[both] / expected[both] - 1) < 1e-10), input_name


def test_the_state_space_route_where_the_compiled_one_declines(seed_car):
    """The points the compiled route declines are filled by the state-space route:
    forced here at every point, it must agree with the compiled derivatives."""
    m, car = seed_car
    rng = np.random.default_rng(5)
    cars = [random_car(m.name, rng) for _ in range(4)]
    grid = {k: np.array([c[k] for c in cars]) for k in cars[0]}
    wanted = list(range(len(m.parameters)))
    outputs = list(range(len(m.outputs)))
    for input_name, own in _inputs(m.name):
        own_grid = {k: np.full(len(cars), v) for k, v in own.items()}
        arguments = [a for _, a in resolve_parameters(m, dict(grid))]
        case = (m, input_name, outputs, wanted, arguments, own_grid, np.ones(1), (len(cars),))
        values, compiled = _compiled_gradient(*case, 1)
        declined = np.full_like(compiled, np.nan)
        _completed(*case, values.copy(), declined)
        finite = np.isfinite(compiled).all(axis=-1)
        assert finite.mean() > 0.9
        per = np.array([[car[q] for q in m.parameter_names] for car in cars])
        scale = np.maximum(abs(compiled), abs(values)[:, :, None] / per[None])
        assert np.max((abs(declined - compiled) / scale)[finite]) < 1e-9, input_name


def test_a_grid_across_the_edge_of_stability(seed_car):
    """One call over cars on both sides of the edge: finite derivatives where the car
    is stable, +inf where it is not, each point as it would be alone."""
    m, car = seed_car
    spring = m.dampers[0].spring
    springs = np.array([car[spring], -5e4, car[spring] * 2])
    wrt = m.dampers[0].c_on
    with pytest.warns(RuntimeWarning):
        grid = gradient(m.name, m.input_names[0], m.comfort, wrt=wrt, **{**car, spring: springs})
    assert np.isposinf(grid[1]) and np.isfinite(grid[[0, 2]]).all()
    alone = gradient(m.name, m.input_names[0], m.comfort, wrt=wrt, **{**car, spring: springs[2]})
    assert grid[2] == pytest.approx(alone, rel=1e-13)
