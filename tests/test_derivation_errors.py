"""Models the pipeline cannot derive fail with a message naming the model and the culprit."""

from __future__ import annotations

from dataclasses import replace

import pytest

from derive.declaration import InputType, Mass, Output, Tyre
from derive.derivation import derive_model
from derive.models import HALF_CAR_2DOF, QUARTER_CAR_1DOF, QUARTER_CAR_2DOF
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
        match=r"'quarter_car_1dof', output relative_velocity: feed-through from the input "
        r"v_in .*mean square is infinite",
    ):
        derive_model(replace(QUARTER_CAR_1DOF, outputs=outputs))


def test_acceleration_with_feedthrough_is_refused() -> None:
    # The seed's dampers feed v_in straight into the body force (docs/model.md):
    # its body acceleration under white velocity input has no finite mean square.
    outputs = HALF_CAR_2DOF.outputs + (
        Output("heave_acceleration", "dot(x1)", r"\dot{x}_1", "m/s^2", "acceleration"),
    )
    with pytest.raises(
        ModelError,
        match=r"'half_car_2dof', output heave_acceleration: feed-through from the input "
        r"v_in1, v_in2 .*\|H\(jw\)\|\^2 tends to a nonzero constant.*infinite",
    ):
        derive_model(replace(HALF_CAR_2DOF, outputs=outputs))


def test_acceleration_without_feedthrough_is_its_state_row() -> None:
    outputs = QUARTER_CAR_1DOF.outputs + (
        Output("relative_deflection_rate", "dot(x2)", "r", "m/s", "dx2/dt = x1 - v_in"),
    )
    with pytest.raises(ModelError, match="relative_deflection_rate: feed-through"):
        derive_model(replace(QUARTER_CAR_1DOF, outputs=outputs))
    derived = derive_model(QUARTER_CAR_2DOF)
    ss = derived.state_space
    assert ss.C["body_acceleration"] == ss.A[0, :]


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


@pytest.mark.parametrize("keyword", ["out", "threads", "errors", "input", "output", "model", "S0"])
def test_parameter_named_like_an_api_keyword(keyword: str) -> None:
    parameters = tuple(
        replace(p, name=keyword) if p.name == "k_s" else p for p in QUARTER_CAR_1DOF.parameters
    )
    equations = tuple(e.replace("k_s", keyword) for e in QUARTER_CAR_1DOF.equations)
    definitions = {k: v.replace("k_s", keyword) for k, v in QUARTER_CAR_1DOF.definitions.items()}
    model = replace(
        QUARTER_CAR_1DOF, parameters=parameters, equations=equations, definitions=definitions
    )
    with pytest.raises(
        ModelError,
        match=rf"parameter '{keyword}': collides with the keyword argument {keyword}= of "
        r"halfcar.mean_square",
    ):
        derive_model(model)


@pytest.mark.parametrize(
    "change, message",
    [
        ({"road": "nowhere"}, r"road: 'nowhere' is not an input type or a delayed input"),
        ({"comfort": "heave_velocity"}, r"comfort: 'heave_velocity' is not a Wk-weighted output"),
        ({"masses": (Mass("body", "m_x", "x1"),)}, r"mass 'body': 'm_x' is not a parameter"),
        ({"masses": (Mass("body", "m_s", "F"),)}, r"mass 'body' velocity: 'F' is not a state"),
        (
            {"tyres": (Tyre("corner", "heave_acceleration_wk"),)},
            r"tyre 'corner' load: 'heave_acceleration_wk' is not an unweighted output",
        ),
        (
            {"input_types": (InputType("road", "a road", {"v_in1": 1}),)},
            r"\['road'\] name both an input type and a delayed input",
        ),
        ({"name": "astrom"}, r"name: is a header's name"),
    ],
)
def test_roles_that_name_nothing_of_the_model_are_refused(change: dict, message: str) -> None:
    base = QUARTER_CAR_1DOF if "input_types" not in change else HALF_CAR_2DOF
    with pytest.raises(ModelError, match=message):
        derive_model(replace(base, **change))


def test_a_spring_or_tyre_with_no_mass_to_load_it_is_refused() -> None:
    from derive.statics import statics

    with pytest.raises(ModelError, match="masses: none declared"):
        statics(derive_model(replace(QUARTER_CAR_1DOF, masses=())))
