"""Quarter-car 2-DOF model: body and wheel on a suspension and a tyre, linear skyhook damper.

As ``docs/model.md`` fixes it: states body velocity, suspension deflection,
wheel velocity and tyre deflection, driven by the road's vertical velocity
under the tyre.  The damper law is the half car's (``docs/model.md``): ``c_off``
on the relative velocity plus ``c_on - c_off`` on the body's absolute
velocity; passive is ``c_on = c_off``.  The default body mass is the front
axle's share of Table 2's sprung mass, ``730 kg * l_r / (l_f + l_r)``; the
tyre stiffness is the seed's ``k_t`` behind its ``r_k``.
"""

from derive.declaration import (
    Damper,
    InputType,
    Mass,
    Model,
    Output,
    Parameter,
    PhysicalInput,
    State,
    Tyre,
)
from derive.models.quarter_car_1dof import CORNER_CASES
from derive.weightings import weighted

BODY_ACCELERATION = Output(
    "body_acceleration", "dot(x1)", r"\dot{x}_1", "m/s^2", "sprung mass vertical acceleration"
)

# The corner's suspension and the masses gravity loads it with, shared by
# the quarter cars on a tyre.
CORNER_DAMPER = Damper(
    "corner",
    "c_on",
    "c_off",
    corner_velocity="x1",
    deflection="x2",
    spring="k_s",
    travel="suspension_deflection",
)
CORNER_MASSES = (Mass("body", "m_s", "x1"), Mass("wheel", "m_u", "x3"))

MODEL = Model(
    name="quarter_car_2dof",
    title="Quarter-car 2-DOF model on a tyre, linearised semi-active suspension",
    source="a corner of Ihsan et al. (2009)'s half car (Table 2 front axle) on a tyre",
    order=4,
    parameters=(
        Parameter(
            "m_s",
            "m_s",
            "kg",
            "the corner's sprung mass: Table 2's front axle share",
            467.73,
            "positive",
        ),
        Parameter("m_u", "m_u", "kg", "unsprung (wheel) mass", 40.0, "positive"),
        Parameter("k_s", "k_s", "N/m", "suspension stiffness", 17500.0),
        Parameter("k_t", "k_t", "N/m", "tyre stiffness", 175000.0),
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
        State("x3", "x_3", "m/s", "unsprung (wheel) vertical velocity"),
        State("x4", "x_4", "m", "tyre deflection"),
    ),
    inputs=(
        PhysicalInput("v_in", r"v_{\mathrm{in}}", "m/s", "road vertical velocity under the tyre"),
    ),
    input_types=(InputType("road", "the road's vertical velocity under the tyre", {"v_in": 1}),),
    outputs=(
        Output("body_velocity", "x1", "x_1", "m/s", "sprung mass vertical velocity"),
        BODY_ACCELERATION,
        Output("suspension_deflection", "x2", "x_2", "m", "suspension deflection"),
        Output("tyre_load", "k_t*x4", "F_t", "N", "dynamic tyre force"),
        weighted(BODY_ACCELERATION, "Wk"),
        weighted(BODY_ACCELERATION, "Wf"),
    ),
    definitions={
        # Suspension force on the body, positive down (docs/model.md).
        "F": "k_s*x2 + c_on*x1 - c_off*x3",
    },
    equations=(
        "m_s*dot(x1) = -F",
        "dot(x2) = x1 - x3",
        "m_u*dot(x3) = F - k_t*x4",
        "dot(x4) = x3 - v_in",
    ),
    cases=CORNER_CASES,
    # The switching damper of paper Eq. 5 on the corner: v_12 = x1 - x3 is the
    # deflection's rate, a difference of states here (the wheel is a mass).
    dampers=(CORNER_DAMPER,),
    masses=CORNER_MASSES,
    tyres=(Tyre("corner", "tyre_load"),),
    comfort="body_acceleration_wk",
    road="road",
)
