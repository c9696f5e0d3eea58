"""halfcar.optimize and halfcar.pareto: optima against closed forms, prices against
re-optimisation, fronts against dense samples, on every declared model."""

from __future__ import annotations

import numpy as np
import pytest

import halfcar

MODELS = halfcar.models()
BOX = (50.0, 20000.0)


def _passive_box(m) -> dict:
    """Each damper passive (c_on = c_off tied) over BOX."""
    return {(d.c_on, d.c_off): BOX for d in m.dampers}


def _load_case(m) -> dict:
    """Class C at 20 m/s on the model's road; two starts (the default's robustness is
    not what these tests check, and each start is a search)."""
    return {"road": "C", "speed": 20.0, "input": m.road, "starts": 2}


@pytest.fixture(scope="module", params=MODELS)
def limited(request):
    """Every model: comfort over passive dampers, each travel limited to 0.9 of its
    RMS at the unconstrained comfort optimum, so that the limits bind."""
    m = halfcar.model(request.param)
    free = halfcar.optimize(m.name, m.comfort, over=_passive_box(m), **_load_case(m))
    limits = {d.travel: 0.9 * free.rms[d.travel] for d in m.dampers}
    result = halfcar.optimize(
        m.name, m.comfort, over=_passive_box(m), subject_to=limits, **_load_case(m)
    )
    return m, free, limits, result


def test_limits_hold_and_bind(limited):
    m, free, limits, result = limited
    assert free.success and result.success, (free.message, result.message)
    assert result.objective > free.objective
    for output, bound in limits.items():
        assert result.rms[output] <= bound * (1 + 1e-8)
    assert set(result.active) & set(limits)
    assert result.objective == pytest.approx(result.rms[m.comfort], rel=1e-14)


def test_prices_match_a_relaxed_limit(limited):
    """The KKT price of each active limit against re-optimising with it raised by 0.1%:
    the objective falls by price x the raise, to second order."""
    m, _, limits, result = limited
    assert result.multipliers, "the limits were set to bind"
    for output in result.multipliers:
        raised = {**limits, output: limits[output] * 1.001}
        again = halfcar.optimize(
            m.name, m.comfort, over=_passive_box(m), subject_to=raised, **_load_case(m)
        )
        change = (result.objective - again.objective) / (limits[output] * 0.001)
        assert result.multipliers[output] > 0
        assert change == pytest.approx(result.multipliers[output], rel=2e-2)


def test_the_same_call_gives_the_same_design(limited):
    m, _, limits, result = limited
    again = halfcar.optimize(
        m.name, m.comfort, over=_passive_box(m), subject_to=limits, **_load_case(m)
    )
    assert again.params == result.params and again.nit == result.nit


@pytest.mark.parametrize("name", [n for n in MODELS if halfcar.model(n).tyres])
def test_road_holding_against_static_load(name):
    m = halfcar.model(name)
    tyre = m.tyres[0]
    free = halfcar.optimize(m.name, m.comfort, over=_passive_box(m), **_load_case(m))
    static = float(m.static_loads()[tyre.name])
    ratio = 0.95 * free.rms[tyre.load] / static
    result = halfcar.optimize(
        m.name,
        m.comfort,
        over=_passive_box(m),
        subject_to={tyre.load: ("static", ratio)},
        **_load_case(m),
    )
    assert result.success, result.message
    assert result.limits[tyre.load] == pytest.approx(ratio * static, rel=1e-12)
    assert result.rms[tyre.load] <= ratio * static * (1 + 1e-8)
    assert tyre.load in result.active


@pytest.mark.parametrize("name", MODELS)
def test_pareto_front_is_not_dominated(name):
    """Comfort against the first damper's travel: no design of a dense random sample of
    the same box beats a point of the front in both by more than 1e-9."""
    m = halfcar.model(name)
    box = {d.c_on: BOX for d in m.dampers} | {d.c_off: BOX for d in m.dampers}
    objectives = (m.comfort, m.dampers[0].travel)
    front = halfcar.pareto(m.name, objectives, over=box, points=8, **_load_case(m))
    assert bool(front.success.all())
    assert front.sizes["point"] == 8
    assert front[objectives[0]].attrs["units"] == m.units[objectives[0]]
    first, second = front[objectives[0]].values, front[objectives[1]].values
    assert np.all(np.diff(first) > 0) and np.all(np.diff(second) < 0)
    rng = np.random.default_rng(3)
    sample = {k: np.exp(rng.uniform(*np.log(BOX), 20000)) for k in box}
    delayed = m.delayed(m.road)
    own = {p.name: 20.0 for p in delayed.parameters} if delayed else {}
    values = halfcar.rms(
        m.name,
        m.road,
        list(objectives),
        halfcar.road.iso8608("C", 20.0),
        errors="ignore",
        **sample,
        **own,
    )
    for a, b in zip(first, second, strict=True):
        beaten = (values[0] < a * (1 - 1e-9)) & (values[1] < b * (1 - 1e-9))
        assert not beaten.any(), (a, b)


def test_passive_and_semi_active_fronts_side_by_side():
    m = halfcar.model(MODELS[0])
    fronts = {
        "passive": _passive_box(m),
        "semi-active": {d.c_on: BOX for d in m.dampers} | {d.c_off: BOX for d in m.dampers},
    }
    objectives = (m.comfort, m.dampers[0].travel)
    both = halfcar.pareto(m.name, objectives, over=fronts, points=5, **_load_case(m))
    assert list(both.front.values) == ["passive", "semi-active"]
    passive = both.sel(front="passive")
    assert np.allclose(passive[m.dampers[0].c_on], passive[m.dampers[0].c_off], rtol=0)
    # freeing c_off from c_on can only help: the semi-active front's comfort at the
    # passive front's comfort-optimal end is no worse
    assert float(both.sel(front="semi-active")[m.comfort][0]) <= float(passive[m.comfort][0]) * (
        1 + 1e-9
    )


def test_an_unreachable_limit_is_named():
    m = halfcar.model(MODELS[0])
    travel = m.dampers[0].travel
    result = halfcar.optimize(
        m.name, m.comfort, over=_passive_box(m), subject_to={travel: 1e-6}, **_load_case(m)
    )
    assert not result.success
    assert travel in result.message and "lowest" in result.message


def test_bad_design_problems_are_refused():
    m = halfcar.model(MODELS[0])
    d = m.dampers[0]
    with pytest.raises(ValueError, match="unknown parameter 'nope'"):
        halfcar.optimize(m.name, m.comfort, over={"nope": BOX}, **_load_case(m))
    with pytest.raises(ValueError, match="low < high"):
        halfcar.optimize(m.name, m.comfort, over={d.c_on: (5.0, 1.0)}, **_load_case(m))
    with pytest.raises(ValueError, match="unknown output"):
        halfcar.optimize(m.name, "nope", over=_passive_box(m), **_load_case(m))
    with pytest.raises(ValueError, match="is not one"):
        halfcar.optimize(
            m.name,
            m.comfort,
            over=_passive_box(m),
            subject_to={d.travel: ("static", 0.3)},
            **_load_case(m),
        )
    with pytest.raises(TypeError, match="designed"):
        halfcar.optimize(m.name, m.comfort, over=_passive_box(m), **{d.c_on: 1.0}, **_load_case(m))
    with pytest.raises(ValueError, match="two objectives"):
        halfcar.pareto(m.name, m.comfort, over=_passive_box(m), **_load_case(m))


def test_refusals_name_what_is_wrong():
    m = halfcar.model(MODELS[0])
    d, mass = m.dampers[0], m.masses[0].parameter
    case = _load_case(m)
    with pytest.raises(ValueError, match=f"{mass} .* must be > 0"):
        halfcar.optimize(m.name, m.comfort, over={**_passive_box(m), mass: (0.0, 10.0)}, **case)
    with pytest.raises(ValueError, match=f"{d.c_on} .* must be >= 0"):
        halfcar.optimize(m.name, m.comfort, over={d.c_on: (-5.0, 10.0), d.c_off: BOX}, **case)
    with pytest.raises(ValueError, match="its value is nan"):
        halfcar.optimize(m.name, m.comfort, over=_passive_box(m), **{mass: float("nan")}, **case)
    with pytest.raises(ValueError, match="not designed"):
        halfcar.optimize(m.name, m.comfort, over=_passive_box(m), start={mass: 1.0}, **case)
    with pytest.raises(ValueError, match="outside its box"):
        halfcar.optimize(m.name, m.comfort, over=_passive_box(m), start={d.c_on: 1e9}, **case)
    with pytest.raises(TypeError, match="start must be"):
        halfcar.optimize(m.name, m.comfort, over=_passive_box(m), start=3.0, **case)
    if m.input_names:
        with pytest.raises(TypeError, match="takes none"):
            halfcar.optimize(
                m.name, m.comfort, over=_passive_box(m), input=m.input_names[0], speed=20.0
            )


@pytest.mark.parametrize("name", MODELS)
def test_an_unstable_start_is_reported_not_raised(name):
    """A start whose spring pushes (+inf mean squares): the search cannot move, and says so."""
    m = halfcar.model(name)
    d = m.dampers[0]
    spring = m.defaults[d.spring]
    over = {**_passive_box(m), d.spring: (-2.0 * spring, 2.0 * spring)}
    result = halfcar.optimize(
        m.name,
        m.comfort,
        over=over,
        subject_to={d.travel: 0.05},
        start={d.spring: -1.5 * spring},
        **{**_load_case(m), "starts": 1},
    )
    assert not result.success
    assert "not asymptotically stable" in result.message and result.multipliers == {}


def test_careless_values_are_refused_not_garbled():
    m = halfcar.model(MODELS[0])
    d = m.dampers[0]
    case = _load_case(m)
    own = {m.speed_parameter(m.road): 20.0} if m.delayed(m.road) else {}
    with pytest.raises(TypeError, match="input's size"):
        halfcar.optimize(m.name, m.comfort, over=_passive_box(m), input=m.road, **own)
    with pytest.raises(TypeError, match="must be a real number, got '100'"):
        halfcar.optimize(
            m.name, m.comfort, over={**_passive_box(m), d.spring: ("100", 9e4)}, **case
        )
    with pytest.raises(TypeError, match="over must be"):
        halfcar.optimize(m.name, m.comfort, over=[(d.c_on, 1.0, 2.0)], **case)
    with pytest.raises(TypeError, match="minimize must be"):
        halfcar.optimize(m.name, [m.comfort, d.travel], over=_passive_box(m), **case)
    with pytest.raises(ValueError, match="two values"):
        halfcar.optimize(
            m.name, m.comfort, over=_passive_box(m), start={d.c_on: 500.0, d.c_off: 900.0}, **case
        )
    with pytest.raises(ValueError, match="integer"):
        halfcar.pareto(m.name, (m.comfort, d.travel), over=_passive_box(m), points=2.5, **case)


def test_a_box_of_unstable_cars_has_no_front():
    m = halfcar.model(MODELS[0])
    d = m.dampers[0]
    spring = m.defaults[d.spring]
    over = {**_passive_box(m), d.spring: (-3.0 * spring, -2.0 * spring)}
    with pytest.raises(ValueError, match="no design"):
        halfcar.pareto(m.name, (m.comfort, d.travel), over=over, points=3, **_load_case(m))
