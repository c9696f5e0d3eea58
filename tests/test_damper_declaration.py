"""Damper declarations the pipeline refuses, and the rows it derives from good ones."""

from __future__ import annotations

from dataclasses import replace

import pytest
import sympy as sp

from derive.declaration import Damper
from derive.derivation import derive_model
from derive.models import HALF_CAR_2DOF, QUARTER_CAR_1DOF
from derive.simulation_context import damper_rows
from derive.state_space import ModelError


@pytest.fixture(scope="module")
def quarter_car():
    return derive_model(QUARTER_CAR_1DOF)


@pytest.fixture(scope="module")
def half_car():
    return derive_model(HALF_CAR_2DOF)


def _with(derived, *dampers: Damper):
    """``derived`` with other damper declarations (they do not change the state space)."""
    return replace(derived, model=replace(derived.model, dampers=dampers))


@pytest.mark.parametrize(
    ("damper", "match"),
    [
        # The equations' damper acts on x1; a corner velocity of -x1 or a
        # deflection other than x2 is not the law they are written with.
        (Damper("corner", "c_on", "c_off", "-x1", "x2"), "do not use it"),
        (Damper("corner", "c_on", "c_off", "x1", "-x2"), "do not use it"),
        # c_on and c_off swapped: the skyhook part would act on the input.
        (Damper("corner", "c_off", "c_on", "x1", "x2"), "do not use it"),
        (Damper("corner", "c_up", "c_off", "x1", "x2"), "'c_up' is not a parameter"),
        (Damper("corner", "c_on", "c_off", "x1 + v_in", "x2"), "linear in the states alone"),
        (Damper("corner", "c_on", "c_off", "x1", "x2*x1"), "linear in the states alone"),
        (Damper("corner", "c_on", "c_off", "0*x1", "x2"), "identically zero"),
        (Damper("corner", "c_on", "c_off", "x1", "y9"), "unknown names"),
    ],
)
def test_a_damper_the_equations_do_not_use_is_refused(
    quarter_car, damper: Damper, match: str
) -> None:
    with pytest.raises(ModelError, match=rf"'quarter_car_1dof', damper corner.*{match}"):
        damper_rows(_with(quarter_car, damper))


def test_duplicated_damper_names_are_refused(half_car) -> None:
    front, rear = HALF_CAR_2DOF.dampers
    with pytest.raises(ModelError, match="duplicated names"):
        damper_rows(_with(half_car, front, replace(rear, name="front")))


def test_the_half_cars_rows_follow_paper_eq_3_4(half_car) -> None:
    rows = damper_rows(half_car)
    l_f, l_r = sp.Symbol("l_f", real=True), sp.Symbol("l_r", real=True)
    assert [r.damper.name for r in rows] == ["front", "rear"]
    assert rows[0].relative == sp.Matrix([[1, -l_f, 0, 0]])
    assert rows[1].relative == sp.Matrix([[1, l_r, 0, 0]])
    assert rows[0].relative_input == sp.Matrix([[-1, 0]]) and rows[0].feeds_input
    assert rows[1].relative_input == sp.Matrix([[0, -1]]) and rows[1].feeds_input


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"spring": "k_s2"}, "damper front spring: the equations do not use k_s2"),
        ({"spring": "l_f"}, "damper front spring: the equations do not use l_f"),
        ({"travel": "rear_deflection"}, "damper front travel: the output 'rear_deflection' is not"),
        ({"travel": "heave_velocity"}, "damper front travel: the output 'heave_velocity' is not"),
    ],
)
def test_a_spring_or_travel_of_another_suspension_is_refused(half_car, change, match) -> None:
    front, rear = HALF_CAR_2DOF.dampers
    with pytest.raises(ModelError, match=match):
        damper_rows(_with(half_car, replace(front, **change), rear))


def test_the_shipped_springs_and_travels_are_their_dampers(half_car) -> None:
    rows = damper_rows(half_car)
    assert [(r.damper.spring, r.damper.travel) for r in rows] == [
        ("k_s1", "front_deflection"),
        ("k_s2", "rear_deflection"),
    ]
