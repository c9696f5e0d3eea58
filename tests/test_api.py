"""The runtime API: metadata, shapes, selection, broadcasting, errors and the NaN/inf rules."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from conftest import TABLE2, half_car
from reference_models import half_car_matrices, random_half_cars
from reference_ride import (
    HALF_CAR_4DOF,
    HALF_CAR_4DOF_OUTPUTS,
    HALF_CAR_WEIGHTED,
    QUARTER_CAR_2DOF,
    QUARTER_CAR_2DOF_OUTPUTS,
    QUARTER_CAR_2DOF_WEIGHTED,
)

import halfcar
from derive.models import MODELS

TYPICAL = half_car("passive_typical")
DAMPING = {k: TYPICAL[k] for k in ("c_on1", "c_off1", "c_on2", "c_off2")}


def test_every_declared_model_is_compiled_in_order() -> None:
    assert halfcar.models() == tuple(declaration.name for declaration in MODELS)
    assert {"half_car_2dof", "quarter_car_1dof", "quarter_car_2dof", "half_car_4dof"} <= set(
        halfcar.models()
    )


def test_ride_models_metadata() -> None:
    # docs/model.md, typed in: orders, inputs, outputs and defaults.
    quarter = halfcar.model("quarter_car_2dof")
    assert quarter.order == 4 and quarter.input_names == ("road",)
    assert quarter.output_names == QUARTER_CAR_2DOF_OUTPUTS + QUARTER_CAR_2DOF_WEIGHTED
    assert quarter.defaults == QUARTER_CAR_2DOF
    half = halfcar.model("half_car_4dof")
    assert half.order == 8 and half.input_names == ("heave", "pitch")
    assert half.output_names == HALF_CAR_4DOF_OUTPUTS + HALF_CAR_WEIGHTED
    assert half.defaults == HALF_CAR_4DOF
    units = {y.name: y.unit for y in half.outputs}
    assert units["heave_acceleration"] == "m/s^2" and units["front_tyre_load"] == "N"
    # a_w is in the unweighted acceleration's unit (ISO 2631-1).
    assert units["heave_acceleration_wk"] == "m/s^2" == units["heave_acceleration_wf"]
    assert units["pitch_acceleration_we"] == "rad/s^2"
    weightings = {y.name: y.weighting for y in half.outputs}
    assert [weightings[y] for y in HALF_CAR_WEIGHTED] == ["Wk", "Wf", "We"]
    assert all(weightings[y] is None for y in HALF_CAR_4DOF_OUTPUTS)
    for m in (quarter, half):
        assert [p.name for p in m.parameters if p.required] == [
            n for n in m.parameter_names if n.startswith("c_")
        ]


def test_models_and_metadata(half_car_model: halfcar.Model) -> None:
    m = half_car_model
    assert m.order == 4
    assert m.parameter_names == (
        "m_s",
        "I_yy",
        "k_s1",
        "k_s2",
        "l_f",
        "l_r",
        "c_on1",
        "c_off1",
        "c_on2",
        "c_off2",
    )
    assert m.input_names == ("heave", "pitch")
    assert m.output_names == (
        "heave_velocity",
        "pitch_velocity",
        "front_deflection",
        "rear_deflection",
        *HALF_CAR_WEIGHTED,
    )
    assert m.defaults == TABLE2
    units = {p.name: p.unit for p in m.parameters}
    assert units["I_yy"] == "kg m^2" and units["c_on1"] == "N s/m" and units["k_s1"] == "N/m"
    assert all(p.description for p in m.parameters)
    assert [p.name for p in m.parameters if p.required] == ["c_on1", "c_off1", "c_on2", "c_off2"]
    assert halfcar.model("quarter_car_1dof").order == 2


def test_import_loads_neither_sympy_nor_jinja2() -> None:
    code = "import sys, halfcar; print(sorted({'sympy', 'jinja2'} & set(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_default_shape_is_inputs_by_outputs() -> None:
    assert halfcar.mean_square("half_car_2dof", **DAMPING).shape == (2, 7)
    assert halfcar.mean_square("quarter_car_1dof", c_on=1.0e3, c_off=1.0e3).shape == (1, 4)


def test_selection_by_name_drops_the_axis_and_by_list_keeps_it() -> None:
    full = halfcar.mean_square("half_car_2dof", **DAMPING)
    one = halfcar.mean_square("half_car_2dof", "pitch", "rear_deflection", **DAMPING)
    assert isinstance(one, np.float64) and one == full[1, 3]
    some = halfcar.mean_square(
        "half_car_2dof", ["pitch"], ["rear_deflection", "heave_velocity"], **DAMPING
    )
    assert some.shape == (1, 2)
    np.testing.assert_array_equal(some[0], full[1, [3, 0]])
    np.testing.assert_array_equal(
        halfcar.mean_square("half_car_2dof", None, "pitch_velocity", **DAMPING), full[:, 1]
    )


def test_broadcasting_follows_numpy() -> None:
    c = np.array([500.0, 980.0, 3000.0])[:, None]
    k = np.array([1.5e4, 1.75e4, 2.0e4, 2.5e4, 3.0e4])
    grid = halfcar.mean_square(
        "half_car_2dof", k_s1=k, k_s2=k, c_on1=c, c_off1=c, c_on2=c, c_off2=c
    )
    assert grid.shape == (2, 7, 3, 5)
    point = halfcar.mean_square(
        "half_car_2dof", k_s1=k[2], k_s2=k[2], c_on1=980.0, c_off1=980.0, c_on2=980.0, c_off2=980.0
    )
    np.testing.assert_array_equal(grid[:, :, 1, 2], point)


def test_rms_is_the_square_root_and_S0_scales() -> None:
    ms = halfcar.mean_square("half_car_2dof", **DAMPING)
    np.testing.assert_array_equal(halfcar.rms("half_car_2dof", **DAMPING), np.sqrt(ms))
    S0 = np.array([0.5, 2.0])
    scaled = halfcar.mean_square("half_car_2dof", S0=S0, **DAMPING)
    np.testing.assert_allclose(scaled, ms[..., None] * S0, rtol=1e-15)


def _front_damping_sweep(values) -> np.ndarray:
    return halfcar.mean_square(
        "half_car_2dof", c_on1=values, c_off1=values, c_on2=980.0, c_off2=980.0
    )


def test_odd_arrays_give_the_same_numbers() -> None:
    base = np.linspace(300.0, 4000.0, 12)
    expected = _front_damping_sweep(base)
    np.testing.assert_array_equal(_front_damping_sweep(base[::-1]), expected[..., ::-1])
    np.testing.assert_array_equal(_front_damping_sweep(np.repeat(base, 2)[::2]), expected)
    fortran = np.asfortranarray(base.reshape(3, 4))
    assert not fortran.flags.c_contiguous
    np.testing.assert_array_equal(_front_damping_sweep(fortran), expected.reshape(2, 7, 3, 4))
    integers = np.arange(300, 4000, 300)
    np.testing.assert_array_equal(
        _front_damping_sweep(integers), _front_damping_sweep(integers.astype(np.float64))
    )
    singles = base.astype(np.float32)
    np.testing.assert_array_equal(
        _front_damping_sweep(singles), _front_damping_sweep(singles.astype(np.float64))
    )
    assert _front_damping_sweep(np.float64(980.0)).shape == (2, 7)


def test_empty_input_gives_empty_result() -> None:
    empty = halfcar.mean_square(
        "half_car_2dof", c_on1=np.array([]), c_off1=980.0, c_on2=980.0, c_off2=980.0
    )
    assert empty.shape == (2, 7, 0)


def test_coefficients_shape_and_denominator_shared() -> None:
    c = np.array([196.0, 980.0, 3920.0])
    a, b = halfcar.coefficients(
        "half_car_2dof", "heave", "front_deflection", c_on1=c, c_off1=c, c_on2=c, c_off2=c
    )
    assert a.shape == (3, 4) and b.shape == (3, 4)
    _, b2 = halfcar.coefficients(
        "half_car_2dof", "pitch", "heave_velocity", c_on1=c, c_off1=c, c_on2=c, c_off2=c
    )
    np.testing.assert_array_equal(b, b2)
    # Deflection responds to v_in with -1 * s^3 / s^4 at high frequency: a_1 = 1.
    np.testing.assert_array_equal(a[:, 0], 1.0)


@pytest.mark.parametrize(
    "damping",
    [
        {"c_on1": 0.0, "c_off1": 0.0, "c_on2": 0.0, "c_off2": 0.0},
        # Springs that push (a damper below zero is outside the domain: NaN).
        {"c_on1": 980.0, "c_off1": 980.0, "c_on2": 980.0, "c_off2": 980.0, "k_s1": -20000.0},
        {"c_on1": 0.0, "c_off1": 0.0, "c_on2": 2156.0, "c_off2": 196.0, "k_s2": -5000.0},
    ],
)
def test_unstable_systems_are_infinite(damping: dict) -> None:
    A, _ = half_car_matrices(dict(TABLE2, **damping), "heave")
    assert np.linalg.eigvals(A).real.max() >= 0.0
    result = halfcar.mean_square("half_car_2dof", errors="ignore", **damping)
    assert np.all(np.isposinf(result))


def test_infinite_exactly_where_eigenvalues_say_unstable(rng: np.random.Generator) -> None:
    cars = random_half_cars(rng, 400)
    for key in ("k_s1", "k_s2"):  # make many springs push
        cars[key] = cars[key] * rng.uniform(-0.6, 1.0, 400)
    result = halfcar.mean_square(
        "half_car_2dof", "heave", "heave_velocity", errors="ignore", **cars
    )
    unstable = []
    for i in range(400):
        A, _ = half_car_matrices({k: v[i] for k, v in cars.items()}, "heave")
        unstable.append(np.linalg.eigvals(A).real.max() >= 0.0)
    unstable = np.array(unstable)
    assert 20 < unstable.sum() < 380  # both kinds are exercised
    assert np.all(np.isposinf(result[unstable]))
    assert np.all(np.isfinite(result[~unstable]) & (result[~unstable] > 0))


def test_zero_stiffness_is_infinite() -> None:
    result = halfcar.mean_square("half_car_2dof", k_s1=0.0, errors="ignore", **DAMPING)
    assert np.all(np.isposinf(result))


def test_argument_errors_are_clear() -> None:
    with pytest.raises(ValueError, match="unknown model 'full_car'.*half_car_2dof"):
        halfcar.mean_square("full_car", **DAMPING)
    with pytest.raises(ValueError, match="no case 'sporty'; valid cases: passive_light"):
        halfcar.model("half_car_2dof").case("sporty")
    with pytest.raises(TypeError, match="unknown parameter k_s3.*valid parameters: m_s"):
        halfcar.mean_square("half_car_2dof", k_s3=1.0, **DAMPING)
    with pytest.raises(TypeError, match="needs parameter c_off2"):
        halfcar.mean_square("half_car_2dof", c_on1=1.0, c_off1=1.0, c_on2=1.0)
    with pytest.raises(ValueError, match="unknown input 'roll'.*heave, pitch"):
        halfcar.mean_square("half_car_2dof", "roll", **DAMPING)
    with pytest.raises(ValueError, match="unknown output 'x1'.*heave_velocity"):
        halfcar.mean_square("half_car_2dof", output="x1", **DAMPING)
    with pytest.raises(TypeError, match="c_on1 is complex"):
        halfcar.mean_square("half_car_2dof", **dict(DAMPING, c_on1=980.0 + 1.0j))
    with pytest.raises(TypeError, match="m_s must be a real number"):
        halfcar.mean_square("half_car_2dof", m_s="730", **DAMPING)
    with pytest.raises(TypeError, match="m_s must be a real number"):
        halfcar.mean_square("half_car_2dof", m_s=[730.0, None], **DAMPING)
    with pytest.raises(ValueError, match=r"do not broadcast: k_s1 \(3,\), k_s2 \(4,\)"):
        halfcar.mean_square("half_car_2dof", k_s1=np.ones(3), k_s2=np.ones(4), **DAMPING)


def test_the_runtime_reads_kernels_and_layout_from_the_manifest() -> None:
    from halfcar.compiled import lib

    for name in halfcar.models():
        m = halfcar.model(name)
        assert all(hasattr(lib, kernel) for kernel in m.kernels.values())
        pairs = [(t, y) for t in m.input_names for y in m.output_names]
        assert sorted(m.pairs) == sorted(pairs) and len(set(m.pairs)) == len(pairs)
        layout = m.coefficient_layout
        assert layout["n"] == m.order and len(layout["a"]) == len(pairs)


def test_the_runtime_describes_models_with_the_declarations_classes() -> None:
    # Declared once, in derive/declaration.py: the runtime's classes take their
    # fields and docstrings from the manifest.
    import dataclasses
    import inspect

    from derive.render import RUNTIME_CLASSES
    from halfcar import catalogue

    for declared in RUNTIME_CLASSES:
        runtime = getattr(catalogue, declared.__name__)
        names = [f.name for f in dataclasses.fields(runtime)]
        assert names == [f.name for f in dataclasses.fields(declared)]
        assert runtime.__doc__ == inspect.getdoc(declared)
    parameter = halfcar.model("half_car_2dof").parameters[0]
    assert parameter.required is False and dataclasses.asdict(parameter)["unit"] == "kg"
