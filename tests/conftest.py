"""Shared fixtures: Table 2's car, the paper's damping cases, random cars."""

from __future__ import annotations

import numpy as np
import pytest
from reference_models import TABLE2

import halfcar
from derive.declaration import Model
from derive.derivation import DerivedModel, derive_model

__all__ = ["TABLE2", "PAPER_DAMPING", "derived_model", "half_car"]

_DERIVED: dict[str, DerivedModel] = {}


def derived_model(declaration: Model) -> DerivedModel:
    """``derive_model(declaration)``, derived once per test session (order 8 takes seconds)."""
    key = declaration.definition_hash()
    if key not in _DERIVED:
        _DERIVED[key] = derive_model(declaration)
    return _DERIVED[key]


# The paper's damping cases (Section 2), typed in: passive c_s, and
# semi-active c_on = 2.2 c_s, c_off = 0.2 c_s, the same front and rear.
PAPER_DAMPING = {
    "passive_light": (196.0, 196.0),
    "passive_typical": (980.0, 980.0),
    "passive_heavy": (3920.0, 3920.0),
    "semi_active_light": (431.2, 39.2),
    "semi_active_typical": (2156.0, 196.0),
    "semi_active_heavy": (8624.0, 784.0),
}


def half_car(case: str, **overrides: float) -> dict[str, float]:
    """Table 2's car with one of the paper's damping cases."""
    c_on, c_off = PAPER_DAMPING[case]
    params = dict(TABLE2, c_on1=c_on, c_off1=c_off, c_on2=c_on, c_off2=c_off)
    params.update(overrides)
    return params


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20090624)


@pytest.fixture(scope="session")
def half_car_model() -> halfcar.Model:
    return halfcar.model("half_car_2dof")
