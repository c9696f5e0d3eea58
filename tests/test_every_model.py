"""Every command and API entry on every model of the manifest, against independent references.

Generated from the manifest: nothing here names a model, a parameter or an
output.  A model's parameters come from its first declared case (else its
defaults, with the dampers its roles give at a damping ratio of 0.3); its
roles (road input, tyres, masses, dampers, comfort point) say what each
command reports.

The references are independent of the mean-square route under test (Eq. 16,
Astrom's recursion, the residues, the delayed road's exponential): a scipy
Lyapunov solve of the model's state space at the point (its compiled
``<model>_state_space``, which the per-model tests hold against matrices
typed in from the equations), with the road's delay by the matrix
exponential; a weighted output by that state space in series with the
ISO 2631-1 filter typed in as sections, solved at 30 digits; the static
loads by a numeric solve of that state matrix under gravity, and their sum
against gravity on every declared mass.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.linalg import expm, solve_continuous_lyapunov, solve_sylvester

import halfcar
from halfcar import cli, ride
from halfcar.arguments import resolve_parameters
from halfcar.expressions import evaluate
from halfcar.simulation import simulated_outputs, state_space
from halfcar.state_space import physical_inputs as state_inputs

MODELS = halfcar.models()
GRAVITY = 9.81  # m/s^2, as the ride references take it
SPEED = 20.0  # m/s
ROAD_CLASS = "C"


def point(name: str) -> dict[str, float]:
    """The test's car of model ``name``: its first case, else defaults and zeta = 0.3."""
    m = halfcar.model(name)
    if m.cases:
        return dict(m.cases[0].values)
    try:
        return {k: float(v) for k, v in ride.damping(m, 0.3, "passive").items()}
    except ValueError:  # no dampers, or none with a spring: the defaults are the car
        return {}


def matrices(name: str, params: dict) -> dict[str, np.ndarray]:
    """The compiled state space at ``params`` over the defaults."""
    m = halfcar.model(name)
    values = [float(v) for _, v in resolve_parameters(m, params)]
    return state_space(m, np.array(values))


def physical_inputs(name: str) -> list[str]:
    return state_inputs(halfcar.model(name))


def lyapunov_mean_squares(name: str, params: dict, input_name: str, S0: float) -> np.ndarray:
    """Mean squares of the simulated (raw) outputs under ``input_name``, by Lyapunov.

    An input type drives ``b = B pattern``; a delayed input two groups, the
    undelayed inputs ``b_f`` and those that lag by ``tau`` (``b_r``):
    ``E[y^2] = 2 pi S0 c (X_ff + X_rr + E X_fr + (E X_fr)^T) c^T`` with
    ``E = expm(A tau)`` and ``A X_ij + X_ij A^T + b_i b_j^T = 0``.
    """
    m = halfcar.model(name)
    s = matrices(name, params)
    A, B, C = s["A"], s["B"], s["C"]
    inputs = physical_inputs(name)
    road = m.delayed(input_name)
    if road is None:
        pattern = m.inputs[m.input_names.index(input_name)].pattern
        b = B @ np.array([pattern.get(u, 0) for u in inputs], dtype=float)
        X = solve_continuous_lyapunov(A, -np.outer(b, b))
    else:
        values = {**m.defaults, **params, m.speed_parameter(input_name): SPEED}
        delays = {u: float(evaluate(road.delay[u], values)) for u in road.delay}
        assert len(set(delays.values())) == 1, "the reference takes one delay"
        tau = next(iter(delays.values()))
        weight = {u: road.pattern.get(u, 0) for u in inputs}
        b_f = sum(weight[u] * B[:, k] for k, u in enumerate(inputs) if u not in delays)
        b_r = sum(weight[u] * B[:, k] for k, u in enumerate(inputs) if u in delays)
        X_ff = solve_continuous_lyapunov(A, -np.outer(b_f, b_f))
        X_rr = solve_continuous_lyapunov(A, -np.outer(b_r, b_r))
        X_fr = solve_sylvester(A, A.T, -np.outer(b_f, b_r))
        E = expm(A * tau)
        X = X_ff + X_rr + E @ X_fr + (E @ X_fr).T
    return 2.0 * np.pi * S0 * np.einsum("ij,jk,ik->i", C, X, C)


def _raw_row(name: str, params: dict, expression: str, s: dict) -> tuple[np.ndarray, np.ndarray]:
    """``(c, d)`` of ``y = c x + d u`` for an output expression of states, definitions,
    inputs and ``dot(state)``, at ``params``: each ``dot(x_k)`` is row k of the compiled
    ``A x + B u``."""
    from halfcar.simulation import _entry

    entry = _entry(halfcar.model(name))
    names = [p["name"] for p in entry["parameters"]]
    states = [x["name"] for x in entry["states"]]
    inputs = [u["name"] for u in entry["inputs"]]
    scope = {n: sp.Symbol(n) for n in (*names, *states, *inputs)}
    dots = [sp.Symbol(f"_dot_{x}") for x in states]
    scope["dot"] = lambda x: dots[states.index(str(x))]
    for key, text in entry["definitions"].items():
        scope[key] = sp.sympify(text, locals=scope)
    expr = sp.sympify(expression, locals=scope)
    values = {scope[n]: v for n, v in {**halfcar.model(name).defaults, **params}.items()}
    expr = expr.xreplace(values)
    c = np.array([float(expr.diff(scope[x])) for x in states])
    d = np.array([float(expr.diff(scope[u])) for u in inputs])
    by_dot = np.array([float(expr.diff(v)) for v in dots])
    return c + by_dot @ s["A"], d + by_dot @ s["B"]


def weighted_reference(name: str, params: dict, input_name: str, output: str, S0: float) -> float:
    """The mean square of a weighted output under an input type: the compiled state space
    in series with the ISO 2631-1 filter typed in as second-order sections
    (tests/reference_weighted.py), its Lyapunov equation solved at 30 digits."""
    import mpmath
    from reference_weighted import block_lyapunov, filter_sections, series

    m = halfcar.model(name)
    y = m.outputs[m.output_names.index(output)]
    s = matrices(name, params)
    c, d = _raw_row(name, params, y.expression, s)
    pattern = m.inputs[m.input_names.index(input_name)].pattern
    weights = np.array([pattern.get(u, 0) for u in physical_inputs(name)], dtype=float)
    b = s["B"] @ weights
    with mpmath.workdps(30):
        A = mpmath.matrix(s["A"].tolist())
        big, column, row = series(
            A,
            mpmath.matrix(b.tolist()),
            mpmath.matrix([c.tolist()]),
            mpmath.mpf(float(d @ weights)),
            filter_sections(y.weighting),
        )
        n = A.rows
        P = block_lyapunov(big, column, n)
        cz = row[0, n:]
        total = mpmath.fsum(cz[i] * P[i, j] * cz[j] for i in range(P.rows) for j in range(P.rows))
        return float(2 * mpmath.pi * S0 * total)


def static_reference(name: str, params: dict) -> dict[str, float]:
    """Each tyre's static load [N]: the compiled ``A`` solved at rest with ``-g`` on the
    derivative of each declared mass's velocity state."""
    m = halfcar.model(name)
    s = matrices(name, params)
    from halfcar.simulation import _entry

    states = [x["name"] for x in _entry(m)["states"]]
    gravity = np.zeros(m.order)
    for mass in m.masses:
        gravity[states.index(mass.velocity)] = -GRAVITY
    x = np.linalg.solve(s["A"], -gravity)
    rows = dict(zip(simulated_outputs(m), s["C"], strict=True))
    return {t.name: abs(float(rows[t.load] @ x)) for t in m.tyres}


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        status = cli.main(list(argv))
    except SystemExit as exc:
        status = exc.code if isinstance(exc.code, int) else 2
    captured = capsys.readouterr()
    return status, captured.out, captured.err


@pytest.mark.parametrize("name", MODELS)
def test_every_input_and_raw_output_matches_a_lyapunov_solve(name: str) -> None:
    m = halfcar.model(name)
    params = point(name)
    outputs = simulated_outputs(m)
    for input_name in m.input_names:
        computed = halfcar.mean_square(name, input_name, outputs, S0=0.7, **params)
        reference = lyapunov_mean_squares(name, params, input_name, 0.7)
        np.testing.assert_allclose(computed, reference, rtol=1e-9, err_msg=input_name)


@pytest.mark.parametrize("name", MODELS)
def test_the_road_input_matches_lyapunov_and_the_exponential(name: str) -> None:
    m = halfcar.model(name)
    if m.road is None:
        pytest.skip(f"{name} declares no road input")
    params = point(name)
    own = {} if m.delayed(m.road) is None else {m.speed_parameter(m.road): SPEED}
    outputs = simulated_outputs(m)
    computed = halfcar.mean_square(name, m.road, outputs, S0=1.3, **own, **params)
    reference = lyapunov_mean_squares(name, params, m.road, 1.3)
    np.testing.assert_allclose(computed, reference, rtol=1e-9)


@pytest.mark.parametrize("name", MODELS)
def test_every_weighted_output_matches_the_typed_in_filter_in_series(name: str) -> None:
    m = halfcar.model(name)
    params = point(name)
    weighted = [y.name for y in m.outputs if y.weighting is not None]
    if not weighted:
        pytest.skip(f"{name} has no weighted outputs")
    for input_name in m.input_names:
        computed = halfcar.mean_square(name, input_name, weighted, S0=0.9, **params)
        reference = [weighted_reference(name, params, input_name, y, 0.9) for y in weighted]
        np.testing.assert_allclose(computed, reference, rtol=1e-9, err_msg=input_name)


@pytest.mark.parametrize("name", MODELS)
def test_static_tyre_loads_solve_the_statics_and_balance_gravity(name: str) -> None:
    m = halfcar.model(name)
    if not m.tyres:
        assert m.static_loads() == {}
        pytest.skip(f"{name} has no tyres")
    params = point(name)
    loads = {k: float(v) for k, v in m.static_loads(**params).items()}
    reference = static_reference(name, params)
    assert loads == pytest.approx(reference, rel=1e-12)
    values = {**m.defaults, **params}
    total = GRAVITY * sum(values[mass.parameter] for mass in m.masses)
    assert sum(loads.values()) == pytest.approx(total, rel=1e-12)


@pytest.mark.parametrize("name", MODELS)
def test_halfcar_rms_prints_the_mean_squares_of_every_input(name: str, capsys) -> None:
    m = halfcar.model(name)
    status, out, err = run_cli(capsys, "rms", name, "--road", ROAD_CLASS, "--speed", str(SPEED))
    assert status == 0, err
    S0 = halfcar.road.iso8608(ROAD_CLASS, SPEED)
    rows = list(m.input_names)
    if m.road is not None and m.delayed(m.road) is not None:
        rows.append(m.road)
    params = dict(m.cases[0].values) if m.cases else {}
    outputs = simulated_outputs(m)
    for input_name in rows:
        expected = np.sqrt(lyapunov_mean_squares(name, params, input_name, S0))
        for output, value in zip(outputs, expected, strict=True):
            line = next(
                line for line in out.splitlines() if line.split()[:2] == [input_name, output]
            )
            printed = float(line.split()[3])  # the first case's column
            assert printed == pytest.approx(value, rel=1e-5), line


@pytest.mark.parametrize("name", MODELS)
def test_halfcar_ride_reports_the_declared_roles(name: str, capsys) -> None:
    m = halfcar.model(name)
    status, out, err = run_cli(
        capsys, "ride", name, "--road", ROAD_CLASS, "--speed", str(SPEED), "--json"
    )
    if m.road is None:
        assert status == 2 and "declares no road input" in err
        return
    if not m.dampers:
        assert status == 2 and "declares no dampers" in err
        return
    assert status == 0, err
    report = json.loads(out)
    assert report["road_input"] == m.road
    assert report["outputs"]["comfort"] == m.comfort
    S0 = halfcar.road.iso8608(ROAD_CLASS, SPEED)
    raw = simulated_outputs(m)
    for column in report["columns"].values():
        params = column["parameters"]
        reference = dict(zip(raw, lyapunov_mean_squares(name, params, m.road, S0), strict=True))
        statics = static_reference(name, params)
        assert column["static_load"] == pytest.approx(statics, rel=1e-12)
        for tyre in m.tyres:
            expected = math.sqrt(reference[tyre.load]) / statics[tyre.name]
            assert column["road_holding"][tyre.name][0] == pytest.approx(expected, rel=1e-9)
        for damper in m.dampers:
            if damper.travel is not None:
                expected = math.sqrt(reference[damper.travel])
                got = column["travel"][damper.name]["rms"][0]
                assert got == pytest.approx(expected, rel=1e-9)
        if m.comfort is not None and m.delayed(m.road) is None:
            a_w = math.sqrt(weighted_reference(name, params, m.road, m.comfort, S0))
            assert column["comfort"]["a_w"][0] == pytest.approx(a_w, rel=1e-9)
            assert column["comfort"]["reaction"][0] == halfcar.comfort.reaction(a_w)


@pytest.mark.parametrize("name", MODELS)
def test_halfcar_equations_prints_the_models_document(name: str, capsys) -> None:
    m = halfcar.model(name)
    status, out, _ = run_cli(capsys, "equations", name)
    assert status == 0
    assert m.title in out
    for output in m.outputs:  # each output's equation or its weighting's line
        assert output.name.replace("_", " ") in out or f"`{output.name}`" in out, output.name


def test_halfcar_models_lists_every_model_and_its_parameters(capsys) -> None:
    status, out, _ = run_cli(capsys, "models")
    assert status == 0
    for name in MODELS:
        m = halfcar.model(name)
        assert f"{name} (order {m.order})" in out
        for p in m.parameters:
            assert f"  {p.name:8s} [{p.unit}]" in out


@pytest.mark.parametrize("name", MODELS)
def test_frequency_response_matches_the_state_space(name: str) -> None:
    m = halfcar.model(name)
    params = point(name)
    s = matrices(name, params)
    omega = np.array([0.7, 3.0, 11.0, 40.0])
    pattern = m.inputs[0].pattern
    b = s["B"] @ np.array([pattern.get(u, 0) for u in physical_inputs(name)], dtype=float)
    for output, c in zip(simulated_outputs(m), s["C"], strict=True):
        expected = [abs(c @ np.linalg.solve(1j * w * np.eye(m.order) - s["A"], b)) for w in omega]
        gain = halfcar.frequency_response.magnitude(name, m.input_names[0], output, omega, **params)
        np.testing.assert_allclose(gain, expected, rtol=1e-9, err_msg=output)


@pytest.mark.parametrize("name", MODELS)
def test_a_linear_simulation_agrees_with_the_exact_mean_square(name: str) -> None:
    m = halfcar.model(name)
    params = point(name)
    result = halfcar.simulate(
        name,
        m.input_names[0],
        duration=20.0,
        dt=2e-3,
        realisations=16,
        seed=1,
        weighted=True,
        **params,
    )
    # The raw outputs, then the weighted ones through their filters' states.
    weighted = [y.name for y in m.outputs if y.weighting is not None]
    assert list(result.output.values) == [*simulated_outputs(m), *weighted]
    exact = np.concatenate(
        [
            lyapunov_mean_squares(name, params, m.input_names[0], 1.0),
            [weighted_reference(name, params, m.input_names[0], y, 1.0) for y in weighted],
        ]
    )
    estimate, se = result.mean_square.values, result.mean_square_se.values
    assert np.all(np.abs(estimate - exact) <= 5.0 * se + 2e-2 * exact)


@pytest.mark.parametrize("name", MODELS)
def test_a_sweep_labels_every_parameter_with_its_unit(name: str) -> None:
    m = halfcar.model(name)
    params = point(name)
    swept = m.parameters[0]
    base = {**m.defaults, **params}[swept.name]
    grid = np.array([0.8, 1.25]) * base
    ds = halfcar.sweep(name, input=m.input_names[0], **{**params, swept.name: grid})
    assert ds[swept.name].attrs["units"] == swept.unit
    outputs = simulated_outputs(m)
    for k, value in enumerate(grid):
        reference = lyapunov_mean_squares(
            name, {**params, swept.name: value}, m.input_names[0], 1.0
        )
        got = ds.mean_square.sel(output=outputs).isel({swept.name: k}).values
        np.testing.assert_allclose(got, reference, rtol=1e-9)


def test_a_model_without_roles_gets_messages_not_tracebacks() -> None:
    from dataclasses import replace

    from halfcar.ride_figures import comfort_figure

    shipped = halfcar.model(MODELS[0])
    bare = replace(shipped, dampers=(), tyres=(), comfort=None, road=None, cases=())
    with pytest.raises(ValueError, match="declares no road input"):
        ride.road_input(bare)
    with pytest.raises(ValueError, match="declares no dampers"):
        ride.damping(bare, 0.3, "passive")
    springless = replace(shipped, dampers=tuple(replace(d, spring=None) for d in shipped.dampers))
    with pytest.raises(ValueError, match="declares no spring beside it"):
        ride.corners(springless)
    # A road but nothing to report on it: an empty report, no figure panels asked for.
    quiet = replace(bare, road=shipped.road)
    params = point(shipped.name)
    report = ride.evaluate(quiet, ROAD_CLASS, [SPEED], [("given", params)])
    assert report.roles.comfort is None and report.columns[0].road_holding == {}
    assert report.roles.outputs == list(report.roles.rotational)
    if report.roles.rotational:
        assert comfort_figure(report, report.speeds).axes


@pytest.mark.parametrize("name", MODELS)
def test_a_name_selected_twice_gives_its_value_twice(name: str) -> None:
    # numpy's fancy indexing: the same on every model, raw and weighted outputs alike.
    m = halfcar.model(name)
    params = point(name)
    every = halfcar.mean_square(name, None, None, **params)
    for j, output in enumerate(m.output_names):
        twice = halfcar.mean_square(name, m.input_names[0], [output, output], **params)
        np.testing.assert_array_equal(twice, [every[0, j], every[0, j]])
    inputs = [m.input_names[-1], m.input_names[0], m.input_names[-1]]
    rows = halfcar.mean_square(name, inputs, m.output_names[0], **params)
    expected = every[[len(m.input_names) - 1, 0, len(m.input_names) - 1], 0]
    np.testing.assert_array_equal(rows, expected)
    grid = {k: np.full(3, v) for k, v in params.items()}
    if m.road is not None and (speed := m.speed_parameter(m.road)) is not None:
        outputs = [m.output_names[-1], m.output_names[-1]]
        twice = halfcar.mean_square(name, m.road, outputs, **{speed: SPEED}, **grid)
        np.testing.assert_array_equal(twice[0], twice[1])


@pytest.mark.parametrize("name", MODELS)
def test_a_masked_array_is_refused_not_unmasked(name: str) -> None:
    m = halfcar.model(name)
    first = m.parameters[0]
    value = {**m.defaults, **point(name)}[first.name]
    masked = np.ma.array([value, 2 * value], mask=[False, True])
    params = {**point(name), first.name: masked}
    with pytest.raises(TypeError, match=f"{first.name} is a masked array"):
        halfcar.mean_square(name, **params)
    with pytest.raises(TypeError, match="S0 is a masked array"):
        halfcar.rms(name, S0=np.ma.array([1.0], mask=[True]), **point(name))


@pytest.mark.parametrize("name", MODELS)
def test_a_damper_below_zero_is_outside_the_model(name: str) -> None:
    m = halfcar.model(name)
    params = point(name)
    for damper in m.dampers:
        for coefficient in (damper.c_on, damper.c_off):
            bad = {**params, coefficient: -100.0}
            result = halfcar.mean_square(name, errors="ignore", **bad)
            assert np.all(np.isnan(result)), coefficient
            with pytest.raises(ValueError, match=f"{coefficient} = -100.0 must be >= 0"):
                halfcar.mean_square(name, errors="raise", **bad)
            zero = halfcar.mean_square(name, errors="ignore", **{**params, coefficient: 0.0})
            assert not np.any(np.isnan(zero)), coefficient  # 0 is inside: a pure skyhook


@pytest.mark.parametrize("name", MODELS)
def test_halfcar_rms_json_and_csv_carry_the_tables_numbers(name: str, capsys) -> None:
    import csv
    import io

    m = halfcar.model(name)
    argv = ("rms", name, "--road", ROAD_CLASS, "--speed", str(SPEED))
    status, out, err = run_cli(capsys, *argv, "--json")
    assert status == 0, err
    data = json.loads(out)
    assert data["outputs"] == list(m.output_names) and data["comfort_point"] == m.comfort
    assert data["units"] == {y.name: y.unit for y in m.outputs}
    S0 = halfcar.road.iso8608(ROAD_CLASS, SPEED)
    assert data["S0"] == pytest.approx(S0, rel=1e-15)
    first = m.cases[0].name if m.cases else "given"
    for input_name in data["inputs"]:
        expected = np.sqrt(lyapunov_mean_squares(name, point(name), input_name, S0))
        got = [data["cases"][first]["values"][input_name][y] for y in simulated_outputs(m)]
        np.testing.assert_allclose(got, expected, rtol=1e-9)
    status, out, err = run_cli(capsys, *argv, "--csv")
    assert status == 0, err
    table = list(csv.DictReader(io.StringIO(out)))
    assert len(table) == len(data["inputs"]) * len(m.outputs)
    for row in table:
        value = data["cases"][first]["values"][row["input"]][row["output"]]
        assert float(row[first]) == value and row["unit"] == data["units"][row["output"]]


@pytest.mark.parametrize("name", MODELS)
def test_halfcar_ride_csv_carries_the_json_numbers(name: str, capsys) -> None:
    import csv
    import io

    m = halfcar.model(name)
    if m.road is None or not m.dampers:
        pytest.skip(f"{name} has no road or no dampers to ride on")
    argv = ("ride", name, "--road", ROAD_CLASS, "--speed", "10:30:3")
    status, out, err = run_cli(capsys, *argv, "--json")
    assert status == 0, err
    data = json.loads(out)
    status, out, err = run_cli(capsys, *argv, "--csv")
    assert status == 0, err
    table = list(csv.DictReader(io.StringIO(out)))
    assert [float(row["speed [m/s]"]) for row in table] == data["speeds"]
    for label, column in data["columns"].items():
        for tyre, load in column["static_load"].items():
            assert float(table[0][f"{label}: {tyre} static tyre load [N]"]) == load
        for tyre, values in column["road_holding"].items():
            header = f"{label}: {tyre} RMS dynamic / static tyre load [-]"
            assert [float(row[header]) for row in table] == values
        if m.comfort is not None:
            header = f"{label}: a_w ({m.comfort}) [m/s^2]"
            assert [float(row[header]) for row in table] == column["comfort"]["a_w"]


@pytest.mark.parametrize("name", MODELS)
def test_the_complex_response_has_the_coefficients_magnitude(name: str) -> None:
    # Two routes: the state space at the point, and |N|^2 / |D|^2 from the kernels.
    m = halfcar.model(name)
    params = point(name)
    omega = np.geomspace(0.3, 300.0, 9)
    for input_name in m.input_names:
        for output in simulated_outputs(m):
            H = halfcar.frequency_response.response(name, input_name, output, omega, **params)
            gain = halfcar.frequency_response.magnitude(name, input_name, output, omega, **params)
            np.testing.assert_allclose(np.abs(H), gain, rtol=1e-9, err_msg=output)


@pytest.mark.parametrize("name", MODELS)
def test_the_psd_integrates_to_the_mean_square_of_every_output(name: str) -> None:
    import warnings

    from scipy.integrate import IntegrationWarning, quad

    m = halfcar.model(name)
    params = point(name)
    inputs = [m.input_names[0]]
    if m.road is not None and m.delayed(m.road) is not None:
        inputs.append(m.road)
    for input_name in inputs:
        own = {} if m.delayed(input_name) is None else {m.speed_parameter(input_name): SPEED}
        exact = halfcar.mean_square(name, input_name, None, S0=0.6, **own, **params)
        for j, output in enumerate(m.output_names):

            def density(w, output=output, input_name=input_name, own=own):
                one = np.array([w])
                return halfcar.frequency_response.psd(
                    name, input_name, output, one, S0=0.6, **own, **params
                )[0]

            # Short pieces where the delayed road's e^(-jw tau) makes it oscillate, to
            # 1e7 rad/s; beyond, at most a 1/w^2 tail (a deflection's): W psd(W).
            edges = [0.0, *np.geomspace(1.0, 1e7, 57)]
            with warnings.catch_warnings():
                # Far up, the delayed road's ripple is thousands of periods of a
                # negligible amplitude per piece; the assertion judges the sum.
                warnings.simplefilter("ignore", IntegrationWarning)
                total = sum(
                    quad(density, a, b, limit=200)[0]
                    for a, b in zip(edges, edges[1:], strict=False)
                )
            total = 2.0 * (total + edges[-1] * density(edges[-1]))
            assert total == pytest.approx(exact[j], rel=1e-6), (input_name, output)


@pytest.mark.parametrize("name", MODELS)
def test_a_delayed_road_is_the_front_response_plus_the_rear_one_delayed(name: str) -> None:
    m = halfcar.model(name)
    road = m.delayed(m.road) if m.road is not None else None
    patterns = {tuple(t.pattern.get(u, 0) for u in physical_inputs(name)): t.name for t in m.inputs}
    if road is None or len(physical_inputs(name)) != 2 or set(patterns) != {(1, 1), (1, -1)}:
        pytest.skip(f"{name} has no delayed road over an in-phase and an anti-phase input")
    params = point(name)
    omega = np.geomspace(0.5, 200.0, 11)
    values = {**m.defaults, **params, m.speed_parameter(m.road): SPEED}
    (lagging,) = road.delay
    tau = float(evaluate(road.delay[lagging], values))
    for output in m.output_names:
        both, opposed = (
            halfcar.frequency_response.response(name, patterns[p], output, omega, **params)
            for p in ((1, 1), (1, -1))
        )
        front, rear = (both + opposed) / 2, (both - opposed) / 2
        if physical_inputs(name).index(lagging) == 0:
            front, rear = rear, front
        expected = front + rear * np.exp(-1j * omega * tau)
        H = halfcar.frequency_response.response(
            name, m.road, output, omega, **{m.speed_parameter(m.road): SPEED}, **params
        )
        np.testing.assert_allclose(H, expected, rtol=1e-10, atol=1e-14 * np.abs(expected).max())


def test_a_response_takes_one_point_and_its_roads_speed() -> None:
    name = next(n for n in MODELS if halfcar.model(n).road and halfcar.model(n).delayed_inputs)
    m = halfcar.model(name)
    params = point(name)
    first = m.parameters[0].name
    with pytest.raises(ValueError, match="response takes one parameter point"):
        halfcar.frequency_response.response(
            name, m.input_names[0], m.output_names[0], 1.0, **{**params, first: [1.0, 2.0]}
        )
    with pytest.raises(TypeError, match=f"needs {m.speed_parameter(m.road)}"):
        halfcar.frequency_response.response(name, m.road, m.output_names[0], 1.0, **params)
    bad = {**params, first: -1.0}
    with pytest.warns(RuntimeWarning, match=f"{first} = -1 .*: must be > 0: H\\(jw\\) is NaN"):
        H = halfcar.frequency_response.response(
            name, m.input_names[0], m.output_names[0], 1.0, **bad
        )
    assert np.isnan(H)
    speed = {m.speed_parameter(m.road): -20.0}
    with pytest.warns(RuntimeWarning, match="must be > 0"):
        H = halfcar.frequency_response.response(
            name, m.road, m.output_names[0], 1.0, **speed, **params
        )
    assert np.isnan(H)
    with pytest.warns(RuntimeWarning, match="S0 = -1: must be finite and >= 0"):
        G = halfcar.frequency_response.psd(
            name, m.input_names[0], m.output_names[0], 1.0, S0=-1.0, **params
        )
    assert np.isnan(G)


@pytest.mark.parametrize("name", MODELS)
def test_a_simulation_on_the_delayed_road_agrees_with_its_exact_mean_square(name: str) -> None:
    m = halfcar.model(name)
    if m.road is None or m.delayed(m.road) is None:
        pytest.skip(f"{name} has no delayed road")
    params = point(name)
    own = {m.speed_parameter(m.road): SPEED}
    result = halfcar.simulate(
        name,
        m.road,
        duration=30.0,
        dt=2e-3,
        realisations=16,
        seed=5,
        weighted=True,
        **own,
        **params,
    )
    tau = float(evaluate(next(iter(m.delayed(m.road).delay.values())), {**m.defaults, **own}))
    assert tau / result.attrs["dt"] == pytest.approx(round(tau / 2e-3), abs=1e-9)
    exact = halfcar.mean_square(name, m.road, list(result.output.values), **own, **params)
    raw = len(simulated_outputs(m))  # the kernels' raw values are checked by Lyapunov above
    np.testing.assert_allclose(exact[:raw], lyapunov_mean_squares(name, params, m.road, 1.0))
    estimate, se = result.mean_square.values, result.mean_square_se.values
    assert np.all(np.abs(estimate - exact) <= 5.0 * se), (estimate - exact) / se
    with pytest.raises(ValueError, match="the on-off law is simulated under input types"):
        halfcar.simulate(
            name, m.road, duration=1.0, realisations=2, seed=1, law="on_off", **own, **params
        )
