"""Quarter-car 3-DOF model: ``quarter_car_2dof`` with a seat cushion and its occupant.

ISO 2631-1 measures seated comfort at the seat pan, not at the body.  This
adds to the quarter car on a tyre an occupant of mass ``m_p`` on a cushion
(spring ``k_p``, damper ``c_p``; near 4 Hz, damping ratio about 0.26), as
``docs/model.md`` fixes it: states ``x1``..``x4`` as the quarter car's,
``x5`` the occupant's vertical velocity and ``x6`` the seat deflection
(occupant minus body position).  The comfort figure is the seat's Wk ``a_w``.
"""

from dataclasses import replace

from derive.declaration import Mass, Output, Parameter, State
from derive.models.quarter_car_2dof import CORNER_MASSES
from derive.models.quarter_car_2dof import MODEL as _QUARTER_CAR
from derive.weightings import weighted

SEAT_ACCELERATION = Output(
    "seat_acceleration",
    "dot(x5)",
    r"\dot{x}_5",
    "m/s^2",
    "occupant (seat pan) vertical acceleration",
)

MODEL = replace(
    _QUARTER_CAR,
    name="quarter_car_3dof",
    title="Quarter-car 3-DOF model: a seated occupant, semi-active suspension",
    source="a corner of Ihsan et al. (2009)'s half car (Table 2 front axle) on a tyre, "
    "with a seat cushion and its occupant",
    order=6,
    parameters=(
        *_QUARTER_CAR.parameters,
        Parameter("m_p", "m_p", "kg", "occupant mass on the seat", 75.0, "positive"),
        Parameter("k_p", "k_p", "N/m", "seat cushion stiffness", 50000.0),
        Parameter("c_p", "c_p", "N s/m", "seat cushion damping", 1000.0, "nonnegative"),
    ),
    states=(
        *_QUARTER_CAR.states,
        State("x5", "x_5", "m/s", "occupant (seat) vertical velocity"),
        State("x6", "x_6", "m", "seat deflection: occupant minus body position"),
    ),
    outputs=(
        *_QUARTER_CAR.outputs,
        SEAT_ACCELERATION,
        weighted(SEAT_ACCELERATION, "Wk"),
        Output("seat_deflection", "x6", "x_6", "m", "seat deflection"),
    ),
    definitions={
        # Suspension force on the body and seat force on the occupant, both
        # positive down (docs/model.md).
        "F": "k_s*x2 + c_on*x1 - c_off*x3",
        "Fp": "k_p*x6 + c_p*(x5 - x1)",
    },
    equations=(
        "m_s*dot(x1) = -F + Fp",
        "dot(x2) = x1 - x3",
        "m_u*dot(x3) = F - k_t*x4",
        "dot(x4) = x3 - v_in",
        "m_p*dot(x5) = -Fp",
        "dot(x6) = x5 - x1",
    ),
    masses=(*CORNER_MASSES, Mass("occupant", "m_p", "x5")),
    # ISO 2631-1 measures at the seat pan.
    comfort="seat_acceleration_wk",
)
