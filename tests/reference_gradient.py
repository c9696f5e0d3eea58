"""50-digit derivatives of the mean squares: central differences of the typed-in references.

Nothing here uses the derivation, the kernels or :func:`halfcar.gradient`: the
mean square of one (input, output) pair at a car is computed in mpmath from
the state matrices typed in from docs/model.md (:mod:`reference_ride`,
:mod:`reference_road`, :mod:`reference_exact`, the ISO filters of
:mod:`reference_weighted`), and differentiated by a central difference of
relative step 1e-16 at 50 digits: its truncation error is some 1e-32 and its
rounding 1e-34 of the mean square, far below the double precision checked.
"""

from __future__ import annotations

import mpmath
import reference_ride
import reference_road
import reference_weighted
from reference_exact import _mp_matrices

DIGITS = 50
STEP = "1e-16"

# Each model's raw outputs as rows of its typed-in states, and its weighted
# outputs as (raw acceleration, weighting).
_UNIT = {
    "half_car_2dof": ("heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection"),
    "quarter_car_1dof": ("heave_velocity", "deflection"),
}
_WEIGHTED = {
    model: {name: (raw, weighting) for name, raw, weighting in outputs}
    for model, outputs in reference_weighted.WEIGHTED_OUTPUTS.items()
}
_WEIGHTED["quarter_car_3dof"] = {
    **_WEIGHTED["quarter_car_2dof"],
    "seat_acceleration_wk": ("seat_acceleration", "Wk"),
}
_RIDE_OUTPUTS = {
    "half_car_4dof": reference_ride.HALF_CAR_4DOF_OUTPUTS,
    "quarter_car_2dof": reference_ride.QUARTER_CAR_2DOF_OUTPUTS,
    "quarter_car_3dof": reference_ride.QUARTER_CAR_3DOF_OUTPUTS,
}
MODELS = (*_UNIT, *_RIDE_OUTPUTS)


def _raw_system(model: str, car: dict, input_type: str, output: str):
    """(A, B column, output row) of a raw output, in mpmath."""
    if model == "half_car_2dof":
        A, B = _mp_matrices(car, input_type)
        row = [1 if k == _UNIT[model].index(output) else 0 for k in range(4)]
        return A, mpmath.matrix(B), row
    if model == "quarter_car_1dof":
        m, k = mpmath.mpf(car["m_s"]), mpmath.mpf(car["k_s"])
        con, coff = mpmath.mpf(car["c_on"]), mpmath.mpf(car["c_off"])
        A = mpmath.matrix([[-con / m, -k / m], [1, 0]])
        row = [1 if j == _UNIT[model].index(output) else 0 for j in range(2)]
        return A, mpmath.matrix([coff / m, -1]), row
    matrices, _ = reference_ride.MODELS[model]
    A, B, rows = matrices(car, input_type)
    return mpmath.matrix(A), mpmath.matrix(B), rows[_RIDE_OUTPUTS[model].index(output)]


def _quadratic(c, X) -> mpmath.mpf:
    n = X.rows
    return mpmath.fsum(c[i] * X[i, j] * c[j] for i in range(n) for j in range(n))


def _road(model: str, car: dict, output: str, speed) -> mpmath.mpf:
    """The delayed road's ``2 pi c (X_ff + X_rr + E X_fr + (E X_fr)^T) c^T``."""
    tau = (mpmath.mpf(car["l_f"]) + mpmath.mpf(car["l_r"])) / mpmath.mpf(speed)
    if output in _WEIGHTED[model]:
        raw, weighting = _WEIGHTED[model][output]
        sections = reference_weighted.filter_sections(weighting)
        vehicle = reference_weighted.vehicle
        A, B_front, C, D_front = reference_road._axle_vehicle(model, car, raw, 1, 0, vehicle)
        _, B_rear, _, D_rear = reference_road._axle_vehicle(model, car, raw, 0, 1, vehicle)
        Z, b_f, c = reference_weighted.series(A, B_front, C, D_front, sections)
        _, b_r, _ = reference_weighted.series(A, B_rear, C, D_rear, sections)
        n, size = A.rows, Z.rows
        G, F = Z[n:size, 0:n], Z[n:size, n:size]
        outer = reference_road._outer
        both = reference_road._block_sylvester(A, G, F, outer(b_f, b_f) + outer(b_r, b_r))
        cross = reference_road._block_sylvester(A, G, F, outer(b_f, b_r))
        row = [c[0, j] for j in range(size)]
    else:
        A, b_f, b_r, rows = reference_road.axles(model, car)
        Z = mpmath.matrix(A)
        n = Z.rows
        outer = reference_road._outer
        both = reference_road.sylvester(Z, outer(b_f, b_f) + outer(b_r, b_r))
        cross = reference_road.sylvester(Z, outer(b_f, b_r))
        row = rows[reference_road.MODELS[model][1].index(output)]
    M = mpmath.expm(Z * tau) * cross
    return 2 * mpmath.pi * _quadratic(row, both + M + M.T)


def mean_squares(model: str, input_type: str, outputs, car: dict, speed=None) -> list:
    """``integral |H|^2 dw`` (S0 = 1) of each output under one input, at the working
    precision; the raw outputs share one Lyapunov solve."""
    if input_type == "road" and speed is not None:
        return [_road(model, car, output, speed) for output in outputs]
    raw = [y for y in outputs if y not in _WEIGHTED.get(model, {})]
    values = {}
    if raw:
        A, B, _ = _raw_system(model, car, input_type, raw[0])
        P = reference_ride.lyapunov(A, B)
        for y in raw:
            values[y] = 2 * mpmath.pi * _quadratic(_raw_system(model, car, input_type, y)[2], P)
    for y in outputs:
        if y not in values:
            source, weighting = _WEIGHTED[model][y]
            values[y] = reference_weighted.weighted_mean_square(
                model, car, input_type, source, weighting, digits=mpmath.mp.dps
            )
    return [values[y] for y in outputs]


def gradients(model: str, input_type: str, outputs, car: dict, wrt, speed=None) -> list:
    """d(mean square)/d(name), (outputs, wrt), for the names of a car or ``speed``; 50 digits."""
    columns = []
    with mpmath.workdps(DIGITS):
        point = {k: mpmath.mpf(v) for k, v in car.items()}
        if speed is not None:
            point["speed"] = mpmath.mpf(speed)
        for name in wrt:
            h = mpmath.mpf(STEP) * abs(point[name])
            values = []
            for sign in (1, -1):
                moved = dict(point)
                moved[name] = point[name] + sign * h
                own = moved.pop("speed", None)
                values.append(mean_squares(model, input_type, outputs, moved, own))
            columns.append([float((u - d) / (2 * h)) for u, d in zip(*values, strict=True)])
    return [list(row) for row in zip(*columns, strict=True)]
