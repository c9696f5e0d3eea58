"""The numbers behind the reproduction of Ihsan et al. (2009), all from the compiled kernels.

Frequency responses (paper Figs. 3-6) use the paper's damping cases, read from
the model's declared cases; RMS sweeps (Figs. 7-10) use the paper's
``r_k``/``zeta_s`` parameterisation (:mod:`halfcar.parameterisation`).  Root
finding and minimisation run on the closed form itself, not on a grid.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np
import scipy.optimize

from halfcar.arguments import ArrayLike
from halfcar.catalogue import Output, model
from halfcar.evaluate import coefficients, rms
from halfcar.frequency_response import magnitude
from halfcar.parameterisation import TYRE_STIFFNESS, System, paper_parameters

MODEL = "half_car_2dof"
SYSTEMS: tuple[System, ...] = ("passive", "semi_active")
LEVELS = ("light", "typical", "heavy")
# The paper's sweep (Figs. 7-10): stiffness ratios and the damping-ratio range.
R_K = (5.0, 10.0, 15.0, 20.0)
ZETA_RANGE = (0.05, 1.0)
# Input spectral density of every result here: the evaluator's default, read
# here only [unit("S0"), halfcar.units.S0_UNIT].
S0: float = inspect.signature(rms).parameters["S0"].default
# The dampers: the parameters without a Table 2 default, which every damping
# case sets (c_on1, c_off1, c_on2, c_off2; 1 front, 2 rear).
DAMPERS = tuple(p.name for p in model(MODEL).parameters if p.required)
# Table 2's car expressed as a stiffness ratio (k_t / k_s, 10 for the paper's
# numbers), and the swept r_k closest to it: single values are quoted there.
TABLE2_R_K = TYRE_STIFFNESS / model(MODEL).defaults["k_s1"]
QUOTED_R_K = min(R_K, key=lambda r: abs(r - TABLE2_R_K))
# Where a crossover or an optimum is searched: wider than the paper's range,
# so that one just outside it is found and reported as such.
ZETA_SEARCH = (0.01, 10.0)
DEFLECTIONS = ("front_deflection", "rear_deflection")
# The seed's four outputs, in the model's order: its raw ones.  The ISO 2631-1
# weighted ones the model also declares are beyond the paper (halfcar.comfort).
SEED_OUTPUTS = tuple(y.name for y in model(MODEL).outputs if y.weighting is None)
VELOCITIES = ("heave_velocity", "pitch_velocity")
# Unit of |y / v_in| by the unit of the output y, the input v_in being in m/s.
_PER_INPUT_VELOCITY = {"m/s": "-", "rad/s": "rad/m", "m": "s"}


def r_k_key(r_k: float) -> str:
    """The key of ``r_k`` in the per-r_k results (``summary.json``): ``"10"`` for 10.0."""
    return f"{r_k:g}"


def spring_rate(r_k: float) -> float:
    """Suspension stiffness ``k_s`` [N/m] that ``paper_parameters`` gives for ``r_k`` [-]."""
    return float(paper_parameters(r_k, 0.0)["k_s1"])


def declared_output(name: str) -> Output:
    """The model's declaration of output ``name``: its symbol and description."""
    return next(y for y in model(MODEL).outputs if y.name == name)


def unit(name: str) -> str:
    """The unit the model declares for parameter or output ``name`` (or ``"S0"``): ``"N s/m"``.

    Every unit the reproduction prints comes from here (or :func:`response_unit`).
    """
    return model(MODEL).units[name]


def response_unit(output: str) -> str:
    """Unit of ``|output / v_in|``, the input being a velocity in m/s: ``"s"`` for a deflection."""
    return _PER_INPUT_VELOCITY[unit(output)]


def omega_grid(points: int = 800) -> np.ndarray:
    """Angular frequencies of the frequency-response figures [rad/s]."""
    return np.logspace(np.log10(0.3), 2.0, points)


def zeta_grid(points: int = 96) -> np.ndarray:
    """Damping ratios of the RMS figures, the paper's 0.05 to 1 [-]."""
    return np.linspace(*ZETA_RANGE, points)


def case_parameters(system: System, level: str) -> dict[str, float]:
    """Damper values of the paper's ``level`` damping case (e.g. ``passive_typical``)."""
    return dict(model(MODEL).case(f"{system}_{level}").values)


def frequency_responses(output: str, omega: np.ndarray) -> dict[tuple[str, str, str], np.ndarray]:
    """``|H(jw)|`` of ``output`` by (system, input, level) on Table 2's car (Figs. 3-6)."""
    result = {}
    for input_type in model(MODEL).input_names:
        for system in SYSTEMS:
            for level in LEVELS:
                params = case_parameters(system, level)
                result[(system, input_type, level)] = magnitude(
                    MODEL, input_type, output, omega, **params
                )
    return result


def resonance_responses(modes: Modes) -> dict[str, dict[tuple[str, str, str], np.ndarray]]:
    """``|H|`` of every output at the undamped natural frequencies, keyed as above."""
    omega = np.asarray(modes.undamped_rad_s, dtype=np.float64)
    return {y: frequency_responses(y, omega) for y in SEED_OUTPUTS}


def paper_rms(
    system: System,
    r_k: ArrayLike,
    zeta_s: ArrayLike,
    input_type: str | None = None,
    output: str | None = None,
) -> np.ndarray:
    """RMS responses of Table 2's car in the paper's ``r_k``, ``zeta_s`` parameterisation.

    Every RMS of the sweeps here comes from this one evaluator call: the data
    of Figs. 7-10, the scans, and each step of the root finding and
    minimisation below.

    Parameters
    ----------
    system : {"passive", "semi_active"}
        Damper setting from ``c_s`` (:func:`halfcar.paper_parameters`).
    r_k : array_like
        Stiffness ratio ``k_t / k_s`` [-].
    zeta_s : array_like
        Damping ratio [-]; broadcast against ``r_k`` by numpy's rules.
    input_type, output : str, optional
        One input and one output; None (default): every input, and the
        seed's outputs (:data:`SEED_OUTPUTS`), as leading axes.

    Returns
    -------
    numpy.ndarray
        RMS in each output's unit (m/s, rad/s or m) for S0 = :data:`S0`
        (m/s)^2 per rad/s, shape ``(input, output, *broadcast)`` without the
        axes of the named input and output (0-d for one pair at one point).
    """
    params = paper_parameters(r_k, zeta_s, system)
    outputs = list(SEED_OUTPUTS) if output is None else output
    return np.asarray(rms(MODEL, input_type, outputs, S0=S0, **params))


def _log_advantage(input_type: str, output: str, r_k: float, zeta: ArrayLike) -> np.ndarray:
    """log(semi-active RMS / passive RMS): negative where semi-active is better."""
    semi = paper_rms("semi_active", r_k, zeta, input_type, output)
    passive = paper_rms("passive", r_k, zeta, input_type, output)
    return np.log(semi / passive)


def crossover_zeta(input_type: str, output: str, r_k: float) -> float | None:
    """Damping ratio [-] where semi-active stops beating passive at ``r_k`` [-], by root finding.

    Returns the first sign change of ``log(RMS_semi / RMS_passive)`` from
    negative to positive in ``ZETA_SEARCH`` (bracketed on a coarse scan, then
    refined by Brent's method on the closed form to 1e-12), or None if
    semi-active is better (or worse) throughout.
    """
    scan = np.geomspace(*ZETA_SEARCH, 41)
    values = _log_advantage(input_type, output, r_k, scan)
    for k in range(len(scan) - 1):
        if values[k] < 0.0 <= values[k + 1]:
            return float(
                scipy.optimize.brentq(
                    lambda z: float(_log_advantage(input_type, output, r_k, z)),
                    scan[k],
                    scan[k + 1],
                    xtol=1e-12,
                    rtol=4 * np.finfo(float).eps,
                )
            )
    return None


@dataclass(frozen=True)
class LimitMarks:
    """Where the curves of Figs. 7-10 reach a deflection's limiting damping ratio.

    ``zeta[input][output]`` holds the limiting ``zeta_s`` [-] per r_k of
    :data:`R_K` (NaN where there is none); ``rms[system][input][output]`` the
    RMS of every output there [each output's unit], shape (output, r_k).
    """

    zeta: dict[str, dict[str, np.ndarray]]
    rms: dict[str, dict[str, dict[str, np.ndarray]]]


def limit_marks(crossovers: dict[str, dict[str, dict[str, float | None]]]) -> LimitMarks:
    """The RMS of both systems at each limiting damping ratio of ``crossovers``.

    ``crossovers[input][output][r_k_key(r_k)]`` is :func:`crossover_zeta`'s
    result; where it is None the RMS is evaluated at ``ZETA_RANGE[0]`` instead,
    and the NaN in ``zeta`` says not to use it.
    """
    keys = [r_k_key(r) for r in R_K]
    zeta = {
        t: {
            y: np.array([np.nan if per_r_k[k] is None else per_r_k[k] for k in keys])
            for y, per_r_k in per_input.items()
        }
        for t, per_input in crossovers.items()
    }
    rms_there = {
        system: {
            t: {
                y: paper_rms(system, R_K, np.nan_to_num(z, nan=ZETA_RANGE[0]), input_type=t)
                for y, z in per_input.items()
            }
            for t, per_input in zeta.items()
        }
        for system in SYSTEMS
    }
    return LimitMarks(zeta, rms_there)


@dataclass(frozen=True)
class Optimum:
    """The damping ratio [-] minimising an RMS [the output's unit] within the paper's range."""

    zeta_s: float
    rms: float
    interior: bool  # False: the minimum is at an end of ZETA_RANGE

    def as_dict(self) -> dict[str, float | bool]:
        return {"zeta_s": self.zeta_s, "rms": self.rms, "interior": self.interior}


def optimal_zeta(system: System, input_type: str, output: str, r_k: float) -> Optimum:
    """Minimise one pair's RMS at ``r_k`` [-] over ``ZETA_RANGE`` (bounded Brent, closed form)."""
    scan = zeta_grid(64)
    values = paper_rms(system, r_k, scan, input_type, output)
    k = int(np.argmin(values))
    if k in (0, len(scan) - 1):
        return Optimum(float(scan[k]), float(values[k]), interior=False)
    found = scipy.optimize.minimize_scalar(
        lambda z: float(paper_rms(system, r_k, z, input_type, output)),
        bounds=(scan[k - 1], scan[k + 1]),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return Optimum(float(found.x), float(found.fun), interior=True)


@dataclass(frozen=True)
class Modes:
    """Natural frequencies of the two modes [rad/s], and their damping ratios [-]."""

    undamped_rad_s: tuple[float, float]
    damped_rad_s: dict[str, tuple[float, ...]]
    damping_ratio: dict[str, tuple[float, ...]]


def _poles(system: System, level: str) -> np.ndarray:
    """Roots of the denominator ``D(s)`` of the ``level`` case [rad/s]."""
    _, b = coefficients(MODEL, "heave", "heave_velocity", **case_parameters(system, level))
    return np.roots(np.concatenate([[1.0], b]))


def natural_frequencies() -> Modes:
    """Undamped natural frequencies, and damped ones at the typical damping cases.

    Undamped: ``D(s) = s^4 + b_2 s^2 + b_4`` when every damper is zero.  Damped:
    the imaginary parts of the roots of ``D(s)``, with each mode's damping ratio.
    """
    _, b = coefficients(MODEL, "heave", "heave_velocity", **dict.fromkeys(DAMPERS, 0.0))
    squares = np.roots([1.0, -b[1], b[3]]).real
    undamped = tuple(float(w) for w in np.sort(np.sqrt(squares)))
    damped, ratios = {}, {}
    for system in SYSTEMS:
        poles = _poles(system, "typical")
        upper = sorted((p for p in poles if p.imag > 0), key=lambda p: p.imag)
        damped[system] = tuple(float(p.imag) for p in upper)
        ratios[system] = tuple(float(-p.real / abs(p)) for p in upper)
    return Modes(undamped, damped, ratios)


def typical_rms_table() -> dict[str, dict[str, dict[str, float]]]:
    """RMS of every seed pair [the output's unit] for Table 2's car at the typical damping."""
    m = model(MODEL)
    table = {}
    for system in SYSTEMS:
        values = rms(MODEL, None, list(SEED_OUTPUTS), **case_parameters(system, "typical"))
        table[system] = {
            t: {y: float(values[i, j]) for j, y in enumerate(SEED_OUTPUTS)}
            for i, t in enumerate(m.input_names)
        }
    return table
