"""Per-point problems (halfcar.problems): NaN, +inf, warnings and errors='raise'."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import half_car

import halfcar

TYPICAL = half_car("passive_typical")
DAMPING = {k: TYPICAL[k] for k in ("c_on1", "c_off1", "c_on2", "c_off2")}
SUBNORMAL = 5e-324


def _one(**params):
    return halfcar.mean_square("half_car_2dof", errors="ignore", **{**DAMPING, **params})


@pytest.mark.parametrize(
    "params",
    [
        {"m_s": np.nan},
        {"m_s": np.inf},
        {"k_s1": -np.inf},
        {"c_on1": np.nan},
        {"m_s": 0.0},
        {"m_s": -0.0},
        {"I_yy": -1.0},
        {"l_f": 0.0},
        {"l_r": -1.8},
        {"m_s": 1e300},
        {"k_s2": 1e300},
        {"c_off1": -1e300},  # beyond the magnitude range
        {"m_s": SUBNORMAL},
        {"c_on2": SUBNORMAL},
        {"l_f": 1e-310},  # below it
        {"S0": -1.0},
        {"S0": np.nan},
        {"S0": np.inf},
    ],
)
def test_outside_the_domain_is_nan(params: dict) -> None:
    assert np.all(np.isnan(_one(**params)))


def test_the_admissible_range_edges() -> None:
    low, high = halfcar.model("half_car_2dof").magnitude_range
    assert low < 1e-14 and high > 1e14  # every physical car fits
    assert np.all(np.isfinite(_one(c_off1=high, c_off2=high)))
    assert np.all(np.isnan(_one(c_off1=np.nextafter(high, np.inf))))
    assert np.all(np.isfinite(_one(c_off1=low)))
    assert np.all(np.isnan(_one(c_off1=np.nextafter(low, 0.0))))


def test_exact_zeros_are_admissible() -> None:
    # c_off = 0 is a pure skyhook; zero damping is unstable, not outside the domain.
    assert np.all(np.isfinite(_one(c_off1=0.0, c_off2=0.0)))
    assert np.all(np.isposinf(_one(c_on1=0.0, c_off1=0.0, c_on2=0.0, c_off2=0.0)))
    assert np.all(np.isposinf(_one(c_on1=-0.0, c_off1=-0.0, c_on2=-0.0, c_off2=-0.0)))
    assert np.all(_one(S0=0.0) == 0.0)
    # -0 is the +0 it means: no mean square or RMS is -0.
    assert not np.any(np.signbit(_one(S0=-0.0)))
    assert not np.any(np.signbit(halfcar.rms("half_car_2dof", S0=np.array([-0.0, 0.0]), **DAMPING)))


def test_a_result_beyond_the_double_range_is_nan() -> None:
    ms = _one()
    assert np.all(np.isfinite(_one(S0=1e300)))
    overflow = _one(S0=1e308)
    beyond = ms > np.finfo(float).max / 1e308
    assert beyond.any()
    assert np.all(np.isnan(overflow[beyond]))
    assert np.all(np.isfinite(overflow[~beyond]))


def test_one_bad_point_poisons_nothing_else() -> None:
    c = np.full(1000, 980.0)
    c[3] = np.nan
    k = np.full(1000, 17500.0)
    k[500] = -50000.0  # a spring that pushes: unstable
    result = halfcar.mean_square(
        "half_car_2dof", c_on1=c, c_off1=980.0, c_on2=980.0, c_off2=980.0, k_s1=k, errors="ignore"
    )
    good = np.ones(1000, bool)
    good[[3, 500]] = False
    np.testing.assert_array_equal(
        result[..., good], np.broadcast_to(_one()[..., None], (2, 7, 998))
    )
    assert np.all(np.isnan(result[..., 3])) and np.all(np.isposinf(result[..., 500]))


def test_warn_once_per_call_with_the_counts() -> None:
    c = np.array([980.0, np.nan, 0.0])
    with pytest.warns(RuntimeWarning) as caught:
        halfcar.mean_square("half_car_2dof", c_on1=c, c_off1=c, c_on2=c, c_off2=c)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert "of 42 results, 14 NaN" in message and "14 +inf" in message
    assert caught[0].filename == __file__  # points at the caller


def test_ignore_is_silent_and_clean_calls_never_warn() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        halfcar.mean_square(
            "half_car_2dof", c_on1=0.0, c_off1=0.0, c_on2=0.0, c_off2=0.0, errors="ignore"
        )
        halfcar.mean_square("half_car_2dof", **DAMPING)


@pytest.mark.parametrize(
    "params, why",
    [
        ({"m_s": [730.0, -1.0]}, r"point \(1,\) \(m_s=-1, .*\) gives nan: m_s = -1.0 must be > 0"),
        ({"k_s2": [1.0, 1e300]}, r"point \(1,\).*k_s2 = 1e\+300 is outside the admissible"),
        (
            {"c_on1": [980.0, 0.0], "c_off1": 0.0, "c_on2": 0.0, "c_off2": 0.0},
            r"point \(1,\).*gives inf: the system is not asymptotically stable",
        ),
        ({"S0": [1.0, 1e308]}, r"point \(1,\).*overflows the double range"),
        ({"S0": -2.0}, r"the point \(.*\) gives nan: S0 = -2.0 must be finite and >= 0"),
    ],
)
def test_raise_names_the_first_offending_point(params: dict, why: str) -> None:
    with pytest.raises(ValueError, match=why):
        halfcar.mean_square("half_car_2dof", errors="raise", **{**DAMPING, **params})


def test_coefficients_report_nan_too() -> None:
    with pytest.raises(ValueError, match="l_f = nan is not finite"):
        halfcar.coefficients(
            "half_car_2dof", "heave", "heave_velocity", l_f=np.nan, errors="raise", **DAMPING
        )
    a, b = halfcar.coefficients(
        "half_car_2dof", "heave", "heave_velocity", l_f=np.nan, errors="ignore", **DAMPING
    )
    assert np.all(np.isnan(a)) and np.all(np.isnan(b))


def test_bad_errors_value() -> None:
    with pytest.raises(ValueError, match="errors must be one of"):
        halfcar.mean_square("half_car_2dof", errors="loud", **DAMPING)
