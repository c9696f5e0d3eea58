"""ISO 8608 roads as S0."""

from __future__ import annotations

import numpy as np
import pytest

import halfcar
from halfcar.road import class_roughness, iso8608

# ISO 8608 Table: geometric mean G_d(n0) per class at n0 = 0.1 cycle/m, in 1e-6 m^3.
TABLE = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384, "G": 65536, "H": 262144}


@pytest.mark.parametrize("road_class, roughness", TABLE.items())
def test_class_values_match_the_standard(road_class: str, roughness: int) -> None:
    assert class_roughness(road_class) == pytest.approx(roughness * 1e-6, rel=1e-15)
    assert class_roughness(road_class.lower()) == class_roughness(road_class)


def test_S0_from_the_displacement_spectrum() -> None:
    # Independent route: numerically differentiate the road spectrum.  The
    # displacement PSD G_d(n) = G_d(n0) (n0/n)^2 per cycle/m seen at speed V
    # is G_d(f/V)/V per Hz; velocity multiplies it by (2 pi f)^2; two-sided
    # per rad/s divides by 2 * 2 pi.
    n0, speed, f = 0.1, 25.0, np.array([0.5, 3.0, 20.0])
    displacement = 256e-6 * (n0 / (f / speed)) ** 2 / speed
    velocity_one_sided_hz = (2 * np.pi * f) ** 2 * displacement
    expected = velocity_one_sided_hz / (2 * 2 * np.pi)
    np.testing.assert_allclose(iso8608("C", speed), expected, rtol=1e-14)


def test_arrays_and_use_as_S0() -> None:
    speeds = np.array([0.0, 10.0, 30.0])
    S0 = iso8608("B", speeds)
    assert S0.shape == (3,) and S0[0] == 0.0
    ms = halfcar.mean_square(
        "half_car_2dof",
        "heave",
        "heave_velocity",
        S0=S0,
        c_on1=980.0,
        c_off1=980.0,
        c_on2=980.0,
        c_off2=980.0,
    )
    unit = halfcar.mean_square(
        "half_car_2dof",
        "heave",
        "heave_velocity",
        c_on1=980.0,
        c_off1=980.0,
        c_on2=980.0,
        c_off2=980.0,
    )
    np.testing.assert_allclose(ms, unit * S0, rtol=1e-15)


@pytest.mark.parametrize("road_class", ["I", "", "AB", 3, None])
def test_bad_classes(road_class) -> None:
    with pytest.raises(ValueError, match="road class must be one of A, B, C"):
        iso8608(road_class, 10.0)


@pytest.mark.parametrize("speed", [-1.0, np.nan, np.inf, "fast", [10.0, -2.0]])
def test_bad_speeds(speed) -> None:
    with pytest.raises(ValueError, match="speed must be finite and >= 0 in m/s"):
        iso8608("A", speed)
