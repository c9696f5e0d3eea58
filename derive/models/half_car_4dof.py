"""Half-car 4-DOF model: the seed's half car on wheels and tyres.

The seed's future work (Ihsan et al. 2009), as ``docs/model.md`` fixes it:
the body of ``half_car_2dof`` (heave, pitch, Table 2), a wheel of mass
``m_u1``/``m_u2`` under each suspension and a tyre of stiffness
``k_t1``/``k_t2`` under each wheel, driven by the road velocity under each
tyre.  Damper law as in ``docs/model.md`` (linear skyhook; passive is
``c_on = c_off``).  With rigid, massless wheels it tends to ``half_car_2dof``.
"""

from derive.declaration import Mass, Model, Output, Parameter, PhysicalInput, State, Tyre
from derive.models.half_car_2dof import (
    BODY,
    DAMPERS,
    HEAVE_ACCELERATION,
    PITCH_ACCELERATION,
    ROAD,
)
from derive.models.half_car_2dof import MODEL as _HALF_CAR
from derive.weightings import weighted

_BODY = {p.name: p for p in _HALF_CAR.parameters}

MODEL = Model(
    name="half_car_4dof",
    title="Half-car 4-DOF model on tyres, linearised semi-active suspension",
    source="the future work of Ihsan et al. (2009): its half car (Fig. 1, Table 2) on tyres",
    order=8,
    parameters=(
        *(_BODY[name] for name in ("m_s", "I_yy", "k_s1", "k_s2", "l_f", "l_r")),
        Parameter("m_u1", "m_{u1}", "kg", "front unsprung (wheel) mass", 40.0, "positive"),
        Parameter("m_u2", "m_{u2}", "kg", "rear unsprung (wheel) mass", 40.0, "positive"),
        Parameter("k_t1", "k_{t1}", "N/m", "front tyre stiffness", 175000.0),
        Parameter("k_t2", "k_{t2}", "N/m", "rear tyre stiffness", 175000.0),
        *(_BODY[name] for name in ("c_on1", "c_off1", "c_on2", "c_off2")),
    ),
    states=(
        State("x1", "x_1", "m/s", "sprung mass vertical (heave) velocity"),
        State("x2", "x_2", "rad/s", "pitch angular velocity"),
        State("x3", "x_3", "m", "front suspension deflection"),
        State("x4", "x_4", "m", "rear suspension deflection"),
        State("x5", "x_5", "m/s", "front wheel vertical velocity"),
        State("x6", "x_6", "m/s", "rear wheel vertical velocity"),
        State("x7", "x_7", "m", "front tyre deflection"),
        State("x8", "x_8", "m", "rear tyre deflection"),
    ),
    inputs=(
        PhysicalInput("v_in1", r"v_{\mathrm{in}1}", "m/s", "road velocity under the front tyre"),
        PhysicalInput("v_in2", r"v_{\mathrm{in}2}", "m/s", "road velocity under the rear tyre"),
    ),
    input_types=_HALF_CAR.input_types,
    outputs=(
        Output("heave_velocity", "x1", "x_1", "m/s", "sprung mass vertical velocity"),
        Output("pitch_velocity", "x2", "x_2", "rad/s", "pitch angular velocity"),
        HEAVE_ACCELERATION,
        PITCH_ACCELERATION,
        Output("front_deflection", "x3", "x_3", "m", "front suspension deflection"),
        Output("rear_deflection", "x4", "x_4", "m", "rear suspension deflection"),
        Output("front_tyre_load", "k_t1*x7", "F_{t1}", "N", "front dynamic tyre force"),
        Output("rear_tyre_load", "k_t2*x8", "F_{t2}", "N", "rear dynamic tyre force"),
        weighted(HEAVE_ACCELERATION, "Wk"),
        weighted(HEAVE_ACCELERATION, "Wf"),
        weighted(PITCH_ACCELERATION, "We"),
    ),
    definitions={
        # Suspension forces on the body, positive down (docs/model.md).
        "F1": "k_s1*x3 + c_on1*(x1 - l_f*x2) - c_off1*x5",
        "F2": "k_s2*x4 + c_on2*(x1 + l_r*x2) - c_off2*x6",
    },
    equations=(
        "m_s*dot(x1) = -F1 - F2",
        "I_yy*dot(x2) = l_f*F1 - l_r*F2",
        "dot(x3) = x1 - l_f*x2 - x5",
        "dot(x4) = x1 + l_r*x2 - x6",
        "m_u1*dot(x5) = F1 - k_t1*x7",
        "m_u2*dot(x6) = F2 - k_t2*x8",
        "dot(x7) = x5 - v_in1",
        "dot(x8) = x6 - v_in2",
    ),
    cases=_HALF_CAR.cases,
    # The switching dampers of paper Eq. 5, as on the seed's half car; v_12 is
    # each deflection's rate, a difference of states here (the wheels are masses).
    dampers=DAMPERS,
    # The same road under the tyres (v_in1, v_in2 are the road's velocity there).
    delayed_inputs=(ROAD,),
    masses=(BODY, Mass("front wheel", "m_u1", "x5"), Mass("rear wheel", "m_u2", "x6")),
    tyres=(Tyre("front", "front_tyre_load"), Tyre("rear", "rear_tyre_load")),
    comfort="heave_acceleration_wk",
    road="road",
)
