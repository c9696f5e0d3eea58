"""Models the pipeline cannot derive fail with a message naming the model and the culprit."""

from __future__ import annotations

from dataclasses import replace

import pytest

from derive.declaration import Output
from derive.derivation import derive_model
from derive.models import HALF_CAR_2DOF, QUARTER_CAR_1DOF
from derive.state_space import ModelError


def test_nonlinear_equation() -> None:
    equations = ("m_s*dot(x1) = -F1 - F2 - k_s1*x3**3",) + HALF_CAR_2DOF.equations[1:]
    with pytest.raises(ModelError, match=r"model 'half_car_2dof', equation 1: not linear"):
        derive_model(replace(HALF_CAR_2DOF, equations=equations))


def test_nonlinear_function_of_a_state() -> None:
    equations = ("m_s*dot(x1) = -k_s*sin(x2) - c_on*x1 + c_off*v_in", "dot(x2) = x1 - v_in")
    with pytest.raises(ModelError, match=r"'quarter_car_1dof', equation 1: not linear"):
        derive_model(replace(QUARTER_CAR_1DOF, equations=equations))


def test_affine_equation_is_not_linear() -> None:
    equations = ("m_s*dot(x1) = -F + 1",) + QUARTER_CAR_1DOF.equations[1:]
    with pytest.raises(ModelError, match="equation 1: not linear"):
        derive_model(replace(QUARTER_CAR_1DOF, equations=equations))


def test_output_with_feedthrough_is_not_strictly_proper() -> None:
    outputs = QUARTER_CAR_1DOF.outputs + (
        Output("relative_velocity", "x1 - v_in", "v_r", "m/s", "x1 minus the input"),
    )
    with pytest.raises(
        ModelError,
        match=r"'quarter_car_1dof', output relative_velocity: "
        r"not strictly proper",
    ):
        derive_model(replace(QUARTER_CAR_1DOF, outputs=outputs))


def test_declared_order_differs_from_the_equations() -> None:
    with pytest.raises(ModelError, match=r"'half_car_2dof', order: declared 3"):
        derive_model(replace(HALF_CAR_2DOF, order=3))


def test_unknown_name_in_an_output() -> None:
    outputs = (Output("speed", "x9", "x_9", "m/s", "no such state"),)
    with pytest.raises(ModelError, match=r"output speed: unknown names \['x9'\]"):
        derive_model(replace(QUARTER_CAR_1DOF, outputs=outputs))


def test_equations_that_cannot_be_solved_for_derivatives() -> None:
    equations = ("0 = -F", "dot(x2) = x1 - v_in")
    with pytest.raises(ModelError, match="cannot be solved for the state derivatives"):
        derive_model(replace(QUARTER_CAR_1DOF, equations=equations))


def test_parameter_named_like_a_c_keyword() -> None:
    parameters = tuple(
        replace(p, name="double") if p.name == "k_s" else p for p in QUARTER_CAR_1DOF.parameters
    )
    with pytest.raises(ModelError, match="reserved"):
        derive_model(replace(QUARTER_CAR_1DOF, parameters=parameters))
