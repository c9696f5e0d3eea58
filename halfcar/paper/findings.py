"""The paper's findings, each checked against this run's numbers.

Each check returns a :class:`Finding`: what the paper reports (paraphrased,
with its section or figure), the numbers from this run, and whether they
confirm it.  Where the paper's words and the numbers disagree the finding
says so; nothing is tuned to agree.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from halfcar.catalogue import model
from halfcar.paper import analysis as an

Verdict = Literal["confirmed", "partly confirmed", "contradicted"]

# The paper's printed natural frequencies (Section 2) [rad/s], to two decimals:
# agreement within their last digit confirms them.
PAPER_NATURAL_FREQUENCIES = (5.06, 7.27)
PRINTED_DIGIT = 0.01
# Deflection |H| "converge" above the natural frequencies where they lie within
# this fraction of each other, and are "flat" below them within FLAT.
CONVERGED = 0.05
FLAT = 0.02
# Section 2, last paragraph: the stiffness ratios the paper calls a soft and a
# stiff spring (judged against the sweep by _r_k_words).
PAPER_SOFT_R_K = 5.0
PAPER_STIFF_R_K = 20.0


@dataclass(frozen=True)
class Finding:
    """One reported result of the paper and this run's verdict on it."""

    key: str
    source: str
    claim: str
    evidence: str
    verdict: Verdict

    @property
    def holds(self) -> bool:
        """True where the numbers confirm the claim without exception."""
        return self.verdict == "confirmed"

    def as_dict(self) -> dict[str, str]:
        return asdict(self)


def _verdict(good: int, total: int) -> Verdict:
    """All cases agree: confirmed; some: partly; none: contradicted."""
    if good == total:
        return "confirmed"
    return "partly confirmed" if good > 0 else "contradicted"


@dataclass(frozen=True)
class Data:
    """The computed data the findings are judged on."""

    zeta: np.ndarray
    sweeps: dict[str, np.ndarray]  # system -> (input, output, r_k, zeta) RMS
    crossovers: dict[str, dict[str, dict[str, float | None]]]
    optima: dict[str, dict[str, dict[str, dict[str, an.Optimum]]]]
    modes: an.Modes
    omega: np.ndarray
    responses: dict[str, dict[tuple[str, str, str], np.ndarray]]  # output -> ...
    # output -> (system, input, level) -> |H| at modes.undamped_rad_s
    resonances: dict[str, dict[tuple[str, str, str], np.ndarray]]
    limits: an.LimitMarks  # the RMS at each limiting damping ratio (Figs. 7-10's markers)


def _index(name: str) -> int:
    return an.SEED_OUTPUTS.index(name)


def _zeta_span(d: Data) -> str:
    return f"zeta_s {d.zeta[0]:g}-{d.zeta[-1]:g}"


def _r_k_list() -> str:
    return ", ".join(f"{r:g}" for r in an.R_K)


def _quoted() -> str:
    return f"r_k = {an.QUOTED_R_K:g}"


def _velocities_lower(d: Data) -> Finding:
    v = [_index(y) for y in an.VELOCITIES]
    ratio = d.sweeps["semi_active"][:, v] / d.sweeps["passive"][:, v]
    return Finding(
        "semi_active_lowers_velocities",
        "Section 3.2, Figs. 7, 9, 10; conclusion",
        "Semi-active control lowers the RMS body heave and pitch velocities at every damping.",
        f"Semi-active/passive RMS ratio of heave and pitch velocity over {_zeta_span(d)}, "
        f"r_k = {_r_k_list()}, both inputs: {ratio.min():.3f} to {ratio.max():.3f}.",
        _verdict(int(np.sum(ratio < 1.0)), ratio.size),
    )


def _deflection_limit(d: Data) -> Finding:
    parts, good, total, spread = [], 0, 0, 0.0
    for t, per_input in d.crossovers.items():
        for y, per_r_k in per_input.items():
            values = list(per_r_k.values())
            total += len(values)
            found = [z for z in values if z is not None]
            good += sum(an.ZETA_RANGE[0] < z < an.ZETA_RANGE[1] for z in found)
            if found:
                spread = max(spread, max(found) - min(found))
            z = per_r_k[an.r_k_key(an.QUOTED_R_K)]
            parts.append(f"{t}/{y} {z:.4f}" if z is not None else f"{t}/{y} none")
    note = (
        f" Each is the same for every r_k (spread {spread:.1e}): with c_s = 2 zeta_s "
        "sqrt(k_s m_i), changing k_s only rescales time."
        if spread < 1e-8
        else ""
    )
    return Finding(
        "deflection_limiting_damping",
        "Section 3.2, Figs. 8-10; abstract; conclusion",
        "For the suspension deflections, semi-active is better than passive at low-to-mid "
        "damping and worse beyond a limiting damping.",
        f"Limiting damping ratio, where the semi-active RMS equals the passive one, by root "
        f"finding ({_quoted()}): {'; '.join(parts)}.{note}",
        _verdict(good, total),
    )


def _softer_spring(d: Data) -> Finding:
    v = [_index(y) for y in an.VELOCITIES]
    x = [_index(y) for y in an.DEFLECTIONS]
    violations = 0
    total = 0
    for sweep in d.sweeps.values():
        dv = np.diff(sweep[:, v], axis=2)  # along increasing r_k
        dx = np.diff(sweep[:, x], axis=2)
        violations += int(np.sum(dv >= 0) + np.sum(dx <= 0))
        total += dv.size + dx.size
    return Finding(
        "softer_spring_trend",
        "Section 3.2, Figs. 7-10",
        "A larger r_k (a softer spring, r_k = k_t/k_s) lowers the RMS velocities and raises "
        "the RMS deflections, passive and semi-active.",
        f"Across r_k = {_r_k_list()} at each of {d.zeta.size} damping ratios, both inputs and "
        f"both systems: {total - violations} of {total} steps go the stated way.",
        _verdict(total - violations, total),
    )


def _r_k_words(d: Data) -> Finding:
    """Whether the r_k the paper calls soft behaves as the softer spring in the sweep.

    At the same damping ratio a softer spring gives lower body velocities and
    larger suspension deflections (the trend of :func:`_softer_spring`), so the
    verdict counts the cases where the paper's "soft" r_k does that against its
    "stiff" one, and the evidence says what it does instead.
    """
    soft, stiff = an.R_K.index(PAPER_SOFT_R_K), an.R_K.index(PAPER_STIFF_R_K)
    v = [_index(y) for y in an.VELOCITIES]
    x = [_index(y) for y in an.DEFLECTIONS]
    as_softer, as_stiffer, total = 0, 0, 0
    for sweep in d.sweeps.values():
        velocity = sweep[:, v, soft] - sweep[:, v, stiff]  # soft minus stiff, per case
        deflection = sweep[:, x, soft] - sweep[:, x, stiff]
        as_softer += int(np.sum(velocity < 0) + np.sum(deflection > 0))
        as_stiffer += int(np.sum(velocity > 0) + np.sum(deflection < 0))
        total += velocity.size + deflection.size
    cases = f"(system, input, output, zeta_s) cases against r_k = {PAPER_STIFF_R_K:g}"
    spring_unit = an.unit("k_s1")
    lower = "the lower RMS velocities and the larger RMS deflections"
    if as_stiffer == total:
        behaviour = (
            f"has the higher RMS velocities and the smaller RMS deflections in all {total} "
            f"{cases}, as the stiffer spring does; so the numbers make r_k = "
            f"{PAPER_SOFT_R_K:g} the stiff spring and the paper's words contradict its own trends."
        )
    elif as_softer == total:
        behaviour = f"has {lower} in all {total} {cases}, as the softer spring does."
    else:
        behaviour = (
            f"has {lower}, as the softer spring does, in {as_softer} of {total} {cases}, "
            f"and the opposite in {as_stiffer}."
        )
    return Finding(
        "r_k_soft_and_stiff",
        "Section 2, last paragraph",
        f"The paper calls r_k = {PAPER_SOFT_R_K:g} a soft spring and r_k = "
        f"{PAPER_STIFF_R_K:g} a stiff one.",
        f"With r_k = k_t/k_s, r_k = {PAPER_SOFT_R_K:g} is k_s = "
        f"{an.spring_rate(PAPER_SOFT_R_K):.0f} {spring_unit} and r_k = {PAPER_STIFF_R_K:g} is "
        f"{an.spring_rate(PAPER_STIFF_R_K):.0f} {spring_unit}. In the sweep r_k = "
        f"{PAPER_SOFT_R_K:g} {behaviour}",
        _verdict(as_softer, total),
    )


def _optimum_list(d: Data, system: str, outputs: tuple[str, ...]) -> list[tuple[str, an.Optimum]]:
    key = an.r_k_key(an.QUOTED_R_K)
    return [(f"{t}/{y}", d.optima[system][t][y][key]) for t in d.optima[system] for y in outputs]


def _describe(items: list[tuple[str, an.Optimum]]) -> str:
    return "; ".join(
        f"{label} zeta_s = {o.zeta_s:.3f}" + ("" if o.interior else " (range end)")
        for label, o in items
    )


def _passive_velocity_optimum(d: Data) -> Finding:
    items = _optimum_list(d, "passive", an.VELOCITIES)
    return Finding(
        "passive_velocity_optimum",
        "Section 3.2, Fig. 7(a), 7(c)",
        "Passive: raising damping from low to mid lowers both RMS velocities; raising it "
        "further raises them again, so each has an optimum damping.",
        f"Damping ratio minimising each passive RMS velocity in "
        f"{an.ZETA_RANGE[0]:g}-{an.ZETA_RANGE[1]:g} ({_quoted()}): "
        f"{_describe(items)}.",
        _verdict(sum(o.interior for _, o in items), len(items)),
    )


def _falls_with_damping(
    key: str, source: str, claim: str, system: str, outputs: tuple[str, ...]
) -> Callable[[Data], Finding]:
    """A check that ``outputs`` of ``system`` fall at every step up in zeta_s."""

    def check(d: Data) -> Finding:
        idx = [_index(y) for y in outputs]
        falls = np.diff(d.sweeps[system][:, idx], axis=-1) < 0
        good, total = int(falls.sum()), falls.size
        return Finding(
            key,
            source,
            claim,
            f"{good} of {total} steps in zeta_s ({d.zeta[0]:g}-{d.zeta[-1]:g}, every r_k and "
            "input) lower the RMS.",
            _verdict(good, total),
        )

    return check


_semi_velocities_fall = _falls_with_damping(
    "semi_active_velocities_fall",
    "Section 3.2, Fig. 7(b), 7(d)",
    "Semi-active: raising damping lowers both RMS velocities throughout.",
    "semi_active",
    an.VELOCITIES,
)
_passive_deflections_fall = _falls_with_damping(
    "passive_deflections_fall",
    "Section 3.2, Fig. 8(a), 8(c)",
    "Passive: raising damping lowers both RMS suspension deflections.",
    "passive",
    an.DEFLECTIONS,
)


def _semi_deflection_optimum(d: Data) -> Finding:
    items = _optimum_list(d, "semi_active", an.DEFLECTIONS)
    return Finding(
        "semi_active_deflection_optimum",
        "Section 3.2, Fig. 8(b), 8(d)",
        "Semi-active: raising damping from low to mid lowers the RMS deflections, beyond "
        "that they rise.",
        f"Damping ratio minimising each semi-active RMS deflection ({_quoted()}): "
        f"{_describe(items)}.",
        _verdict(sum(o.interior for _, o in items), len(items)),
    )


def _natural_frequencies(d: Data) -> Finding:
    computed, printed = d.modes.undamped_rad_s, PAPER_NATURAL_FREQUENCIES
    good = sum(abs(w - p) <= PRINTED_DIGIT for w, p in zip(computed, printed, strict=True))
    rounding = "; ".join(
        f"{w:.4f} rounds to {w:.2f}, the paper prints {p:.2f}"
        for w, p in zip(computed, printed, strict=True)
    )
    damped = ", ".join(f"{s} {a:.3f} and {b:.3f}" for s, (a, b) in d.modes.damped_rad_s.items())
    return Finding(
        "natural_frequencies",
        "Section 2",
        f"The natural frequencies are {printed[0]:.2f} and {printed[1]:.2f} rad/s for both "
        "passive and semi-active.",
        f"Undamped: {computed[0]:.4f} and {computed[1]:.4f} rad/s, the same for both systems "
        f"since damping does not enter them ({rounding}). Damped, at the typical damping: "
        f"{damped} rad/s, so the two systems differ once damping is counted.",
        _verdict(good, len(printed)),
    )


def _damping_lowers_resonance(d: Data) -> Finding:
    good, total, misses = 0, 0, []
    for y, at_modes in d.resonances.items():
        for t in model(an.MODEL).input_names:
            for system in an.SYSTEMS:
                values = np.array([at_modes[(system, t, level)] for level in an.LEVELS])
                falls = np.diff(values, axis=0) < 0
                good += int(falls.sum())
                total += falls.size
                if not falls.all():
                    misses.append(f"{system} {t}/{y}")
    return Finding(
        "damping_lowers_resonance",
        "Section 3.1, Figs. 3-6",
        "Raising the damping lowers the response at the natural frequencies.",
        f"|H| at the two undamped natural frequencies falls from "
        f"{' to '.join(an.LEVELS)} damping in {good} of {total} steps"
        + (f"; it rises in: {', '.join(misses)}." if misses else "."),
        _verdict(good, total),
    )


def _semi_active_peaks(d: Data) -> Finding:
    lower, total, misses, plateaus = 0, 0, [], 0
    for y, responses in d.responses.items():
        for t in model(an.MODEL).input_names:
            for level in an.LEVELS:
                semi = responses[("semi_active", t, level)]
                passive = responses[("passive", t, level)].max()
                total += 1
                if semi.max() < passive:
                    lower += 1
                else:
                    misses.append(f"{t}/{y} {level} ({semi.max():.3f} vs {passive:.3f})")
                    plateaus += int(np.argmax(semi) == 0)
    if not misses:
        exceptions = "."
    else:
        exceptions = f"; not in: {'; '.join(misses)}."
        if plateaus:
            exceptions += (
                f" In {plateaus} of these {len(misses)} the semi-active maximum is at the "
                f"lowest frequency, {d.omega[0]:g} rad/s: a low-frequency plateau, not a "
                "resonance."
            )
    return Finding(
        "semi_active_lower_peaks",
        "Section 3.1",
        "In all cases the peak response is lower with semi-active control, for heave and "
        "pitch input.",
        f"Peak |H| over {d.omega[0]:g}-{d.omega[-1]:g} rad/s is lower with semi-active in "
        f"{lower} of {total} (output, input, damping) cases{exceptions}",
        _verdict(lower, total),
    )


def _deflection_low_frequency(d: Data) -> Finding:
    """Deflection |H| at the grid ends: converging above; passive flat, semi-active rising below."""
    plateaus, passive_low, labels = [], [], []
    for y in an.DEFLECTIONS:
        for t in model(an.MODEL).input_names:
            plateaus.append([d.responses[y][("semi_active", t, lv)][0] for lv in an.LEVELS])
            passive_low.append([d.responses[y][("passive", t, lv)][0] for lv in an.LEVELS])
            labels.append(f"{t} input, {y}")
    rising = all(np.all(np.diff(p) > 0) for p in plateaus)
    passive_spread = max((max(p) - min(p)) / max(p) for p in passive_low)
    high = [d.responses[y][key][-1] for y in an.DEFLECTIONS for key in d.responses[y]]
    converge = (max(high) - min(high)) / max(high)
    unit = an.response_unit(an.DEFLECTIONS[0])
    levels = "/".join(an.LEVELS)
    semi_text = "; ".join(
        f"{label} {'/'.join(f'{v:.3f}' for v in p)}"
        for label, p in zip(labels, plateaus, strict=True)
    )
    checks = (rising, passive_spread < FLAT, converge < CONVERGED)
    return Finding(
        "deflection_frequency_limits",
        "Section 3.1, Figs. 5-6",
        "Above the natural frequencies the deflection responses converge for every damping; "
        "below them the passive ones converge while the semi-active ones approach a constant "
        "that grows with damping.",
        f"At {d.omega[-1]:g} rad/s every deflection |H| lies within {converge:.1%} of each "
        f"other. At {d.omega[0]:g} rad/s passive |H| is {min(map(min, passive_low)):.4f}-"
        f"{max(map(max, passive_low)):.4f} {unit} (within {passive_spread:.1%} for each "
        f"output and input) whatever the damping, and semi-active |H| ({levels}, {unit}) is "
        f"{semi_text}.",
        _verdict(sum(checks), len(checks)),
    )


CHECKS = (
    _natural_frequencies,
    _damping_lowers_resonance,
    _semi_active_peaks,
    _deflection_low_frequency,
    _velocities_lower,
    _deflection_limit,
    _softer_spring,
    _r_k_words,
    _passive_velocity_optimum,
    _semi_velocities_fall,
    _passive_deflections_fall,
    _semi_deflection_optimum,
)


def check_all(d: Data) -> list[Finding]:
    """Every finding, in the paper's order (Section 2, 3.1, 3.2)."""
    return [check(d) for check in CHECKS]
