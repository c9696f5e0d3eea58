"""Quarter-car 1-DOF model: one body on a spring and a linear skyhook damper.

The corner of the half car on its own (order 2), with the same damper law as
``half_car_2dof``: ``c_off`` on the relative velocity plus ``c_on - c_off`` on
the body's absolute velocity.  It shows the pipeline is not tied to order 4.
The default mass is the front axle's static share of Table 2's sprung mass,
``730 kg * l_r / (l_f + l_r)``; the paper gives no quarter-car numbers.
"""

from derive.declaration import (
    Case,
    Damper,
    InputType,
    Mass,
    Model,
    Output,
    Parameter,
    PhysicalInput,
    State,
)
from derive.models.half_car_2dof import HEAVE_ACCELERATION
from derive.models.half_car_2dof import MODEL as _HALF_CAR
from derive.weightings import weighted

# The half car's damping cases, front values, for a single corner (the
# quarter cars' c_on, c_off).
CORNER_CASES = tuple(
    Case(
        case.name, case.description, {"c_on": case.values["c_on1"], "c_off": case.values["c_off1"]}
    )
    for case in _HALF_CAR.cases
)

MODEL = Model(
    name="quarter_car_1dof",
    title="Quarter-car 1-DOF model, linearised semi-active suspension",
    source="the corner of Ihsan et al. (2009)'s half car, Table 2 front axle",
    order=2,
    parameters=(
        Parameter(
            "m_s",
            "m_s",
            "kg",
            "the corner's sprung mass: Table 2's front axle share",
            467.73,
            "positive",
        ),
        Parameter("k_s", "k_s", "N/m", "suspension stiffness", 17500.0),
        Parameter(
            "c_on",
            r"c_{\mathrm{on}}",
            "N s/m",
            "skyhook on-state damping (passive: c_s)",
            None,
            "nonnegative",
        ),
        Parameter(
            "c_off",
            r"c_{\mathrm{off}}",
            "N s/m",
            "off-state (relative) damping (passive: c_s)",
            None,
            "nonnegative",
        ),
    ),
    states=(
        State("x1", "x_1", "m/s", "sprung mass vertical velocity"),
        State("x2", "x_2", "m", "suspension deflection"),
    ),
    inputs=(PhysicalInput("v_in", r"v_{\mathrm{in}}", "m/s", "input velocity"),),
    input_types=(
        InputType("road", "the road's vertical velocity under the corner, v_in", {"v_in": 1}),
    ),
    outputs=(
        Output("heave_velocity", "x1", "x_1", "m/s", "sprung mass vertical velocity"),
        Output("deflection", "x2", "x_2", "m", "suspension deflection"),
        # Fed through by the damper, as on the half car: weighted only.
        weighted(HEAVE_ACCELERATION, "Wk"),
        weighted(HEAVE_ACCELERATION, "Wf"),
    ),
    definitions={"F": "k_s*x2 + c_on*x1 - c_off*v_in"},
    equations=(
        "m_s*dot(x1) = -F",
        "dot(x2) = x1 - v_in",
    ),
    cases=CORNER_CASES,
    dampers=(
        Damper(
            "corner",
            "c_on",
            "c_off",
            corner_velocity="x1",
            deflection="x2",
            spring="k_s",
            travel="deflection",
        ),
    ),
    masses=(Mass("body", "m_s", "x1"),),
    comfort="heave_acceleration_wk",
    road="road",
)
