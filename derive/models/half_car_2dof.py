"""Half-car 2-DOF model with linearised semi-active (skyhook) dampers.

Ihsan et al. (2009), Fig. 1, Eq. 1-4 and Table 2, as restated and corrected in
``docs/model.md``: paper Eq. 2 writes ``kr1`` for the rear stiffness, which is
``k_s2``.  Passive suspension is the special case ``c_on = c_off``.
"""

from derive.declaration import (
    Case,
    Damper,
    DelayedInput,
    InputType,
    Mass,
    Model,
    Output,
    Parameter,
    PhysicalInput,
    State,
)
from derive.weightings import weighted

# The body's accelerations, declared once for every half car: as outputs of
# their own where the model gives them a finite mean square, and weighted.
HEAVE_ACCELERATION = Output(
    "heave_acceleration", "dot(x1)", r"\dot{x}_1", "m/s^2", "sprung mass vertical acceleration"
)
PITCH_ACCELERATION = Output(
    "pitch_acceleration", "dot(x2)", r"\dot{x}_2", "rad/s^2", "pitch angular acceleration"
)

# The sprung mass, shared by every half car: x1 is its centre's vertical velocity.
BODY = Mass("body", "m_s", "x1")

# The paper's frequency-response damping cases (Section 2): passive c_s and
# semi-active c_on = 2.2 c_s, c_off = 0.2 c_s, the same front and rear.
_DAMPING_LEVELS = (("light", 196.0), ("typical", 980.0), ("heavy", 3920.0))


def _damping_cases() -> tuple[Case, ...]:
    cases = []
    for level, c_s in _DAMPING_LEVELS:
        cases.append(
            Case(
                name=f"passive_{level}",
                description=f"passive, c_on = c_off = c_s = {c_s:g} N s/m",
                values={"c_on1": c_s, "c_off1": c_s, "c_on2": c_s, "c_off2": c_s},
            )
        )
    for level, c_s in _DAMPING_LEVELS:
        c_on, c_off = round(2.2 * c_s, 6), round(0.2 * c_s, 6)
        cases.append(
            Case(
                name=f"semi_active_{level}",
                description=(
                    f"semi-active, c_on = 2.2 c_s = {c_on:g}, c_off = 0.2 c_s = {c_off:g} N s/m"
                ),
                values={"c_on1": c_on, "c_off1": c_off, "c_on2": c_on, "c_off2": c_off},
            )
        )
    return tuple(cases)


# A real road (docs/model.md, "The wheelbase delay"): the rear axle meets the
# profile the front met a wheelbase earlier.
ROAD = DelayedInput(
    "road",
    "one road under both axles: v_in1 = w(t), v_in2 = w(t - tau), tau = (l_f + l_r)/speed",
    {"v_in1": 1, "v_in2": 1},
    {"v_in2": "(l_f + l_r)/speed"},
    (Parameter("speed", "V", "m/s", "driving speed (the road input's)", None, "positive"),),
)

# The switching dampers of paper Eq. 5, front and rear, shared by every half car:
# v_1 is the body corner's velocity, v_12 the rate of the suspension deflection.
DAMPERS = (
    Damper(
        "front",
        "c_on1",
        "c_off1",
        corner_velocity="x1 - l_f*x2",
        deflection="x3",
        spring="k_s1",
        travel="front_deflection",
    ),
    Damper(
        "rear",
        "c_on2",
        "c_off2",
        corner_velocity="x1 + l_r*x2",
        deflection="x4",
        spring="k_s2",
        travel="rear_deflection",
    ),
)

MODEL = Model(
    name="half_car_2dof",
    title="Half-car 2-DOF model, linearised semi-active suspension",
    source="Ihsan et al. (2009), Shock and Vibration 16, 593-605: Fig. 1, Eq. 1-4, Table 2",
    order=4,
    parameters=(
        Parameter("m_s", "m_s", "kg", "sprung mass", 730.0, "positive"),
        Parameter("I_yy", "I_{yy}", "kg m^2", "pitch moment of inertia", 2460.0, "positive"),
        Parameter("k_s1", "k_{s1}", "N/m", "front suspension stiffness", 17500.0),
        Parameter("k_s2", "k_{s2}", "N/m", "rear suspension stiffness", 17500.0),
        Parameter(
            "l_f",
            "l_f",
            "m",
            "distance from the centre of gravity to the front axle",
            1.011,
            "positive",
        ),
        Parameter(
            "l_r",
            "l_r",
            "m",
            "distance from the centre of gravity to the rear axle",
            1.803,
            "positive",
        ),
        Parameter(
            "c_on1",
            r"c_{\mathrm{on}1}",
            "N s/m",
            "front skyhook on-state damping (passive: c_s)",
            None,
            "nonnegative",
        ),
        Parameter(
            "c_off1",
            r"c_{\mathrm{off}1}",
            "N s/m",
            "front off-state (relative) damping (passive: c_s)",
            None,
            "nonnegative",
        ),
        Parameter(
            "c_on2",
            r"c_{\mathrm{on}2}",
            "N s/m",
            "rear skyhook on-state damping (passive: c_s)",
            None,
            "nonnegative",
        ),
        Parameter(
            "c_off2",
            r"c_{\mathrm{off}2}",
            "N s/m",
            "rear off-state (relative) damping (passive: c_s)",
            None,
            "nonnegative",
        ),
    ),
    states=(
        State("x1", "x_1", "m/s", "sprung mass vertical velocity"),
        State("x2", "x_2", "rad/s", "pitch angular velocity"),
        State("x3", "x_3", "m", "front suspension deflection"),
        State("x4", "x_4", "m", "rear suspension deflection"),
    ),
    inputs=(
        PhysicalInput("v_in1", r"v_{\mathrm{in}1}", "m/s", "front input velocity"),
        PhysicalInput("v_in2", r"v_{\mathrm{in}2}", "m/s", "rear input velocity"),
    ),
    input_types=(
        InputType(
            "heave",
            "both corners in phase: v_in1 = v_in2 = v_in (paper Fig. 2a)",
            {"v_in1": 1, "v_in2": 1},
        ),
        InputType(
            "pitch",
            "corners in anti-phase: v_in1 = v_in, v_in2 = -v_in (paper Fig. 2b)",
            {"v_in1": 1, "v_in2": -1},
        ),
    ),
    outputs=(
        Output("heave_velocity", "x1", "x_1", "m/s", "sprung mass vertical velocity"),
        Output("pitch_velocity", "x2", "x_2", "rad/s", "pitch angular velocity"),
        Output("front_deflection", "x3", "x_3", "m", "front suspension deflection"),
        Output("rear_deflection", "x4", "x_4", "m", "rear suspension deflection"),
        # The raw accelerations feed v_in through the dampers (paper Eq. 1-2),
        # so only their ISO 2631-1 weighted versions have a finite mean square.
        weighted(HEAVE_ACCELERATION, "Wk"),
        weighted(HEAVE_ACCELERATION, "Wf"),
        weighted(PITCH_ACCELERATION, "We"),
    ),
    definitions={
        # Suspension forces on the body, positive down (docs/model.md; paper Eq. 1-2):
        # spring, skyhook part on the corner's absolute velocity, and the
        # passive part's direct feed of the input velocity.
        "F1": "k_s1*x3 + c_on1*(x1 - l_f*x2) - c_off1*v_in1",
        "F2": "k_s2*x4 + c_on2*(x1 + l_r*x2) - c_off2*v_in2",
    },
    equations=(
        "m_s*dot(x1) = -F1 - F2",
        "I_yy*dot(x2) = l_f*F1 - l_r*F2",
        "dot(x3) = x1 - l_f*x2 - v_in1",  # paper Eq. 3
        "dot(x4) = x1 + l_r*x2 - v_in2",  # paper Eq. 4
    ),
    cases=_damping_cases(),
    # The switching dampers of paper Eq. 5: v_1 is the body corner's velocity,
    # v_12 the rate of the suspension deflection (paper Eq. 3-4).
    dampers=DAMPERS,
    delayed_inputs=(ROAD,),
    masses=(BODY,),
    # No seat: comfort is the body's, at its centre of gravity.
    comfort="heave_acceleration_wk",
    road="road",
)
