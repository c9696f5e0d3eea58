"""Road inputs: the white input-velocity density ``S0`` of an ISO 8608 road.

ISO 8608 classifies road displacement profiles by their one-sided spatial
density at ``n0 = 0.1`` cycle/m with waviness 2, ``G_d(n) = G_d(n0) (n/n0)^-2``.
Driven at speed ``V``, the vertical input velocity of such a road is white in
time: its one-sided density per Hz is ``(2 pi)^2 n0^2 G_d(n0) V``, so the
two-sided density per rad/s the evaluator takes as ``S0`` is

    S0 = pi n0^2 G_d(n0) V            (docs/model.md)

in (m/s)^2 per rad/s.  The class values are the geometric means of the
standard's class bounds: A = 16e-6 m^3, each class 4 times the one before.
"""

from __future__ import annotations

import numpy as np

N0 = 0.1  # reference spatial frequency [cycle/m]
CLASSES = "ABCDEFGH"


def class_roughness(road_class: str) -> float:
    """``G_d(n0)`` [m^3] of ISO 8608 class ``road_class`` ("A" to "H"), geometric mean."""
    if not isinstance(road_class, str) or road_class.upper() not in CLASSES or len(road_class) != 1:
        raise ValueError(
            f"ISO 8608 road class must be one of {', '.join(CLASSES)}; got {road_class!r}"
        )
    return 16e-6 * 4.0 ** CLASSES.index(road_class.upper())


def iso8608(road_class: str, speed) -> np.ndarray | float:
    """``S0`` of an ISO 8608 road at a driving speed, for :func:`halfcar.mean_square`.

    Parameters
    ----------
    road_class : str
        "A" (very good) to "H" (very poor); case does not matter.
    speed : array_like
        Driving speed [m/s], >= 0 and finite; arrays (and xarray objects)
        broadcast.

    Returns
    -------
    float or numpy.ndarray
        Two-sided density of the input velocity per rad/s [(m/s)^2 / (rad/s)].

    Examples
    --------
    >>> round(iso8608("C", 20.0), 10)   # class C at 72 km/h
    0.0001608495
    """
    roughness = class_roughness(road_class)
    values = np.asarray(speed)
    if values.dtype.kind not in "iuf" or not np.all(np.isfinite(values)) or np.any(values < 0):
        raise ValueError(f"speed must be finite and >= 0 in m/s; got {speed!r}")
    return np.pi * N0**2 * roughness * speed
