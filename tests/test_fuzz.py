"""Fuzzing the public API: random shapes, strides, dtypes and hostile values.

Whatever it is given, a call returns an array of the broadcast shape whose
values are NaN, +inf or finite and >= 0, equal bit for bit to the same points
passed as plain contiguous float64, with NaN wherever a parameter is outside
the model's domain; or it raises a clear TypeError/ValueError.  It never
crashes or hangs.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from reference_models import TABLE2

import halfcar

MODEL = halfcar.model("half_car_2dof")
LOW, HIGH = MODEL.magnitude_range
HOSTILE = [
    0.0,
    -0.0,
    np.inf,
    -np.inf,
    np.nan,
    5e-324,
    -5e-324,
    1e-310,
    1e-300,
    1e300,
    -1e300,
    1e-16,
    1e16,
    np.finfo(float).max,
]
TYPICAL = TABLE2 | {"c_on1": 2000.0, "c_off1": 500.0, "c_on2": 2000.0, "c_off2": 500.0, "S0": 1.0}


def values(name: str) -> st.SearchStrategy[float]:
    typical = TYPICAL[name]
    return st.one_of(
        st.sampled_from(HOSTILE),
        st.floats(0.05, 20.0).map(lambda f: f * typical),  # plausible cars
        st.floats(-20.0, 20.0).map(lambda f: f * typical),  # any sign
        st.floats(allow_nan=True, allow_infinity=True, width=64),  # anything at all
    )


@st.composite
def arguments(draw):
    """Keyword arguments for mean_square: each omitted, a scalar or an odd array."""
    full_shape = draw(st.lists(st.integers(0, 4), min_size=0, max_size=3))
    kwargs = {}
    for name in (*MODEL.parameter_names, "S0"):
        required = name not in MODEL.defaults and name != "S0"
        form = draw(st.sampled_from(["scalar", "array"] + ([] if required else ["omit"])))
        if form == "omit":
            continue
        if form == "scalar":
            kwargs[name] = draw(values(name))
            continue
        ndim = draw(st.integers(0, len(full_shape)))
        shape = [draw(st.sampled_from([1, n])) for n in full_shape[len(full_shape) - ndim :]]
        size = int(np.prod(shape))
        data = np.array([draw(values(name)) for _ in range(size)], dtype=np.float64)
        kwargs[name] = _odd_layout(draw, data.reshape(shape))
    return kwargs


def _odd_layout(draw, array: np.ndarray) -> np.ndarray:
    layout = draw(
        st.sampled_from(["c", "fortran", "reversed", "strided", "float32", "big-endian", "int"])
    )
    if layout == "fortran":
        return np.asfortranarray(array)
    if layout == "reversed" and array.ndim:
        return np.ascontiguousarray(array[..., ::-1])[..., ::-1]
    if layout == "strided" and array.ndim:
        doubled = np.repeat(array, 2, axis=-1)
        return doubled[..., ::2]
    if layout == "float32":
        with np.errstate(over="ignore"):
            return array.astype(np.float32)
    if layout == "big-endian":
        return array.astype(">f8")
    if layout == "int" and np.all(np.isfinite(array)) and np.all(np.abs(array) < 2**62):
        return array.astype(np.int64)
    return array


def _plain(value) -> np.ndarray:
    """The same values as a C-contiguous float64 array (0-d stays 0-d)."""
    return np.array(value, dtype=np.float64, order="C")


def _outside(kwargs: dict, shape: tuple[int, ...]) -> np.ndarray:
    """Where the domain rules (halfcar.problems) say a point is outside the model."""
    outside = np.zeros(shape, bool)
    for p in MODEL.parameters:
        x = np.broadcast_to(_plain(kwargs.get(p.name, p.default)), shape)
        bad = ~np.isfinite(x) | ((x != 0) & ~((np.abs(x) >= LOW) & (np.abs(x) <= HIGH)))
        if p.domain == "positive":
            bad |= ~(x > 0)
        outside |= bad
    S0 = np.broadcast_to(_plain(kwargs.get("S0", 1.0)), shape)
    return outside | ~(np.isfinite(S0) & (S0 >= 0))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kwargs=arguments(), threads=st.integers(1, 3))
def test_any_input_gives_an_honest_answer(kwargs: dict, threads: int) -> None:
    result = np.asarray(
        halfcar.mean_square("half_car_2dof", errors="ignore", threads=threads, **kwargs)
    )
    shape = np.broadcast_shapes(*(np.shape(v) for v in kwargs.values()))
    assert result.shape == (2, 7, *shape)
    assert result.dtype == np.float64
    finite = np.isfinite(result)
    assert np.all(result[finite] >= 0)
    assert np.all(np.isnan(result) | finite | (result == np.inf))
    plain = halfcar.mean_square(
        "half_car_2dof", errors="ignore", threads=1, **{k: _plain(v) for k, v in kwargs.items()}
    )
    np.testing.assert_array_equal(result, plain)
    outside = _outside(kwargs, shape)
    assert np.all(np.isnan(result[:, :, outside]))
    assert not np.any(np.isposinf(result[:, :, outside]))


@settings(max_examples=100, deadline=None)
@given(kwargs=arguments())
def test_raise_mode_raises_a_value_error_or_returns(kwargs: dict) -> None:
    try:
        result = halfcar.mean_square("half_car_2dof", errors="raise", **kwargs)
    except ValueError as exc:
        assert "gives" in str(exc)
    else:
        assert np.all(np.isfinite(result))


@settings(max_examples=60, deadline=None)
@given(
    value=st.one_of(
        st.text(max_size=3),
        st.complex_numbers(allow_nan=False),
        st.none(),
        st.lists(st.text(max_size=2), min_size=1, max_size=3),
        st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
    )
)
def test_non_numbers_are_type_errors(value) -> None:
    try:
        halfcar.mean_square("half_car_2dof", c_on1=value, c_off1=1.0, c_on2=1.0, c_off2=1.0)
    except TypeError as exc:
        assert "c_on1" in str(exc)
    else:
        raise AssertionError(f"{value!r} was accepted")
