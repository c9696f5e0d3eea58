"""The paper's parameterisation of the half car: stiffness ratio and damping ratio.

Ihsan et al. (2009), Section 2, sweep the suspension by a stiffness ratio
``r_k`` against a tyre stiffness ``k_t`` and a damping ratio ``zeta_s``, with
semi-active dampers set from the passive ``c_s`` by fixed ratios.  The paper
leaves the conventions open; ``docs/model.md`` pins them and they are arguments here:

- ``r_k = k_t / k_s``, the same front and rear, so a larger ``r_k`` is a
  softer spring: ``k_s1 = k_s2 = k_t / r_k``.
- ``c_si = 2 zeta_s sqrt(k_si m_i)`` per corner, ``m_i`` the static share of
  the sprung mass on that axle: ``m_1 = m_s l_r / (l_f + l_r)`` (front),
  ``m_2 = m_s l_f / (l_f + l_r)`` (rear).
- Passive: ``c_on = c_off = c_s``.  Semi-active: ``c_on = on_ratio c_s``,
  ``c_off = off_ratio c_s`` (the paper's 2.2 and 0.2).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from halfcar.catalogue import model

# Paper Section 2 and docs/model.md: tyre stiffness and the semi-active ratios.
TYRE_STIFFNESS = 175000.0  # N/m
ON_RATIO = 2.2
OFF_RATIO = 0.2

System = Literal["passive", "semi_active"]
_HALF_CAR = "half_car_2dof"


def axle_masses(m_s, l_f, l_r) -> tuple[np.ndarray, np.ndarray]:
    """Static shares of the sprung mass on the front and rear axle [kg].

    Parameters
    ----------
    m_s : array_like
        Sprung mass [kg].
    l_f, l_r : array_like
        Distances from the centre of gravity to the front and rear axle [m].
    """
    m_s, l_f, l_r = (_number(x) for x in (m_s, l_f, l_r))
    wheelbase = l_f + l_r
    return m_s * l_r / wheelbase, m_s * l_f / wheelbase


def _number(value):
    """A float64 array, or an xarray object as it is (so its dimensions survive)."""
    if hasattr(value, "dims"):  # xarray.DataArray / Variable, without importing xarray
        return value
    return np.asarray(value, dtype=np.float64)


def _ratios(system, on_ratio, off_ratio):
    """(c_on / c_s, c_off / c_s) for "passive", "semi_active", or a labelled array of them."""
    if isinstance(system, str):
        if system not in ("passive", "semi_active"):
            raise ValueError(f"system must be 'passive' or 'semi_active', got {system!r}")
        return (1.0, 1.0) if system == "passive" else (on_ratio, off_ratio)
    names = np.asarray(system.values if hasattr(system, "values") else system)
    unknown = sorted(set(names.ravel().tolist()) - {"passive", "semi_active"})
    if unknown:
        raise ValueError(f"system must be 'passive' or 'semi_active', got {unknown}")
    passive = system == "passive"
    on = passive * 1.0 + (1 - passive) * on_ratio
    off = passive * 1.0 + (1 - passive) * off_ratio
    return on, off


def paper_parameters(
    r_k,
    zeta_s,
    system="passive",
    *,
    k_t=TYRE_STIFFNESS,
    on_ratio=ON_RATIO,
    off_ratio=OFF_RATIO,
    m_s=None,
    l_f=None,
    l_r=None,
) -> dict:
    """``half_car_2dof`` parameters from the paper's stiffness and damping ratios.

    Every argument broadcasts by numpy's rules, or by dimension names where it
    is an :class:`xarray.DataArray` (then so are the results, ready for
    :func:`halfcar.sweep`).

    Parameters
    ----------
    r_k : array_like
        Stiffness ratio ``k_t / k_s`` [-], the same front and rear.
    zeta_s : array_like
        Damping ratio of each corner on its axle's mass share [-].
    system : {"passive", "semi_active"} or array of them
        Passive ``c_on = c_off = c_s``, or semi-active ``c_on = on_ratio c_s``,
        ``c_off = off_ratio c_s``; a labelled array of the two names sweeps both.
    k_t : array_like
        Tyre stiffness [N/m]; default the paper's 175000.
    on_ratio, off_ratio : array_like
        Semi-active ``c_on / c_s`` and ``c_off / c_s`` [-]; default 2.2 and 0.2.
    m_s, l_f, l_r : array_like, optional
        Sprung mass [kg] and axle distances [m]; default the model's (Table 2).

    Returns
    -------
    dict
        ``k_s1, k_s2`` [N/m], ``c_on1, c_off1, c_on2, c_off2`` [N s/m], and
        ``m_s, l_f, l_r``; pass it on as
        ``halfcar.mean_square("half_car_2dof", **params)`` or to ``halfcar.sweep``.
    """
    on, off = _ratios(system, on_ratio, off_ratio)
    defaults = model(_HALF_CAR).defaults
    m_s = _number(defaults["m_s"] if m_s is None else m_s)
    l_f = _number(defaults["l_f"] if l_f is None else l_f)
    l_r = _number(defaults["l_r"] if l_r is None else l_r)
    k_s = _number(k_t) / _number(r_k)
    zeta_s = _number(zeta_s)
    m_1, m_2 = axle_masses(m_s, l_f, l_r)
    c_1 = 2.0 * zeta_s * np.sqrt(k_s * m_1)
    c_2 = 2.0 * zeta_s * np.sqrt(k_s * m_2)
    return {
        "m_s": m_s,
        "l_f": l_f,
        "l_r": l_r,
        "k_s1": k_s,
        "k_s2": k_s,
        "c_on1": on * c_1,
        "c_off1": off * c_1,
        "c_on2": on * c_2,
        "c_off2": off * c_2,
    }
