"""The paper's findings, each checked against this run's numbers.

Each check returns a :class:`Finding`: what the paper reports (paraphrased,
with its section or figure), the numbers from this run, and whether they
confirm it.  Where the paper's words and the numbers disagree the finding
says so; nothing is tuned to agree.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np

from halfcar.catalogue import model
from halfcar.frequency_response import magnitude
from halfcar.paper import analysis as an

Verdict = Literal["confirmed", "partly confirmed", "contradicted"]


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

    def as_dict(self) -> dict:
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


def _index(name: str) -> int:
    return model(an.MODEL).output_names.index(name)


def _velocities_lower(d: Data) -> Finding:
    v = [_index(y) for y in an.VELOCITIES]
    ratio = d.sweeps["semi_active"][:, v] / d.sweeps["passive"][:, v]
    return Finding(
        "semi_active_lowers_velocities",
        "Section 3.2, Figs. 7, 9, 10; conclusion",
        "Semi-active control lowers the RMS body heave and pitch velocities at every damping.",
        f"Semi-active/passive RMS ratio of heave and pitch velocity over zeta_s 0.05-1, "
        f"r_k 5-20, both inputs: {ratio.min():.3f} to {ratio.max():.3f}.",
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
            z = per_r_k["10"]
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
        f"finding (r_k = 10): {'; '.join(parts)}.{note}",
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
        f"Across r_k = 5, 10, 15, 20 at each of {d.zeta.size} damping ratios, both inputs and "
        f"both systems: {total - violations} of {total} steps go the stated way.",
        _verdict(total - violations, total),
    )


def _r_k_words(d: Data) -> Finding:
    k_soft, k_stiff = 175000.0 / 5.0, 175000.0 / 20.0
    return Finding(
        "r_k_words_contradict_numbers",
        "Section 2, last paragraph",
        "The paper calls r_k = 5 a soft spring and r_k = 20 a stiff one.",
        f"With r_k = k_t/k_s (the convention every reported trend fits), r_k = 5 is "
        f"k_s = {k_soft:.0f} N/m, the stiffest spring of the sweep, and r_k = 20 is "
        f"{k_stiff:.0f} N/m, the softest. The paper's words contradict its own trends.",
        "contradicted",
    )


def _optimum_list(d: Data, system: str, outputs: tuple[str, ...]) -> list[tuple[str, an.Optimum]]:
    return [(f"{t}/{y}", d.optima[system][t][y]["10"]) for t in d.optima[system] for y in outputs]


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
        f"Damping ratio minimising each passive RMS velocity in 0.05-1 (r_k = 10): "
        f"{_describe(items)}.",
        _verdict(sum(o.interior for _, o in items), len(items)),
    )


def _falls_with_damping(key: str, source: str, claim: str, system: str, outputs: tuple[str, ...]):
    """A check that ``outputs`` of ``system`` fall at every step up in zeta_s."""

    def check(d: Data) -> Finding:
        idx = [_index(y) for y in outputs]
        falls = np.diff(d.sweeps[system][:, idx], axis=-1) < 0
        good, total = int(falls.sum()), falls.size
        return Finding(
            key,
            source,
            claim,
            f"{good} of {total} steps in zeta_s (0.05-1, every r_k and input) lower the RMS.",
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
        f"Damping ratio minimising each semi-active RMS deflection (r_k = 10): {_describe(items)}.",
        _verdict(sum(o.interior for _, o in items), len(items)),
    )


def _natural_frequencies(d: Data) -> Finding:
    w1, w2 = d.modes.undamped_rad_s
    # The paper prints two decimals; agreement within its last digit confirms it.
    good = int(abs(w1 - 5.06) <= 0.01) + int(abs(w2 - 7.27) <= 0.01)
    damped = ", ".join(f"{s} {a:.3f} and {b:.3f}" for s, (a, b) in d.modes.damped_rad_s.items())
    return Finding(
        "natural_frequencies",
        "Section 2",
        "The natural frequencies are 5.06 and 7.27 rad/s for both passive and semi-active.",
        f"Undamped: {w1:.4f} and {w2:.4f} rad/s, the same for both systems since damping "
        f"does not enter them ({w2:.4f} rounds to {w2:.2f}, the paper prints 7.27). "
        f"Damped, at the typical "
        f"damping: {damped} rad/s, so the two systems differ once damping is counted.",
        _verdict(good, 2),
    )


def _damping_lowers_resonance(d: Data) -> Finding:
    good, total, misses = 0, 0, []
    for y in model(an.MODEL).output_names:
        for t in model(an.MODEL).input_names:
            for system in an.SYSTEMS:
                values = np.array(
                    [
                        magnitude(
                            an.MODEL,
                            t,
                            y,
                            d.modes.undamped_rad_s,
                            **an.case_parameters(system, level),
                        )
                        for level in an.LEVELS
                    ]
                )
                falls = np.diff(values, axis=0) < 0
                good += int(falls.sum())
                total += falls.size
                if not falls.all():
                    misses.append(f"{system} {t}/{y}")
    return Finding(
        "damping_lowers_resonance",
        "Section 3.1, Figs. 3-6",
        "Raising the damping lowers the response at the natural frequencies.",
        f"|H| at the two undamped natural frequencies falls from light to typical to heavy "
        f"damping in {good} of {total} steps"
        + (f"; it rises in: {', '.join(misses)}." if misses else "."),
        _verdict(good, total),
    )


def _semi_active_peaks(d: Data) -> Finding:
    lower, total, misses = 0, 0, []
    for y, responses in d.responses.items():
        for t in model(an.MODEL).input_names:
            for level in an.LEVELS:
                semi = responses[("semi_active", t, level)].max()
                passive = responses[("passive", t, level)].max()
                total += 1
                if semi < passive:
                    lower += 1
                else:
                    misses.append(f"{t}/{y} {level} ({semi:.3f} vs {passive:.3f})")
    return Finding(
        "semi_active_lower_peaks",
        "Section 3.1",
        "In all cases the peak response is lower with semi-active control, for heave and "
        "pitch input.",
        f"Peak |H| over 0.3-100 rad/s is lower with semi-active in {lower} of {total} "
        f"(output, input, damping) cases"
        + (
            f"; not in: {'; '.join(misses)}. There the semi-active peak is the "
            f"low-frequency plateau of the deflection, not a resonance."
            if misses
            else "."
        ),
        _verdict(lower, total),
    )


def _deflection_low_frequency(d: Data) -> Finding:
    plateaus, passive_low = [], []
    for y in an.DEFLECTIONS:
        for t in model(an.MODEL).input_names:
            semi = [d.responses[y][("semi_active", t, lv)][0] for lv in an.LEVELS]
            passive = [d.responses[y][("passive", t, lv)][0] for lv in an.LEVELS]
            plateaus.append(semi)
            passive_low.append(passive)
    rising = all(np.all(np.diff(p) > 0) for p in plateaus)
    passive_flat = all(max(p) - min(p) < 0.02 * max(p) for p in passive_low)
    high = [d.responses[y][key][-1] for y in an.DEFLECTIONS for key in d.responses[y]]
    converge = (max(high) - min(high)) / max(high)
    low_w = d.omega[0]
    return Finding(
        "deflection_frequency_limits",
        "Section 3.1, Figs. 5-6",
        "Above the natural frequencies the deflection responses converge for every damping; "
        "below them the passive ones converge while the semi-active ones approach a constant "
        "that grows with damping.",
        f"At {d.omega[-1]:.0f} rad/s every deflection |H| lies within {converge:.1%} of each "
        f"other. At {low_w:.1f} rad/s passive |H| is {min(map(min, passive_low)):.4f}-"
        f"{max(map(max, passive_low)):.4f} s whatever the damping, and semi-active |H| is "
        f"light/typical/heavy {plateaus[0][0]:.3f}/{plateaus[0][1]:.3f}/{plateaus[0][2]:.3f} s "
        f"(heave input, front).",
        _verdict(int(rising) + int(passive_flat) + int(converge < 0.05), 3),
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
