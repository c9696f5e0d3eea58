"""``report.md``: the figures, and each finding of the paper with this run's numbers."""

from __future__ import annotations

from halfcar.catalogue import model
from halfcar.paper import analysis as an
from halfcar.paper.figures import FREQUENCY_FIGURES, RMS_FIGURES
from halfcar.paper.findings import Finding
from halfcar.parameterisation import OFF_RATIO, ON_RATIO, TYRE_STIFFNESS


def _cell(text: str) -> str:
    """Text safe inside a Markdown table cell."""
    return text.replace("|", "\\|")


def _findings_table(findings: list[Finding]) -> list[str]:
    lines = [
        "| # | the paper reports | source | this run | verdict |",
        "| --- | --- | --- | --- | --- |",
    ]
    for k, f in enumerate(findings, 1):
        verdict = f.verdict if f.holds else f"**{f.verdict}**"
        lines.append(
            f"| {k} | {_cell(f.claim)} | {_cell(f.source)} | {_cell(f.evidence)} | {verdict} |"
        )
    return lines


def _crossover_table(summary: dict) -> list[str]:
    r_ks = [f"{r:g}" for r in an.R_K]
    lines = [
        "| input | output | " + " | ".join(f"r_k = {r}" for r in r_ks) + " |",
        "| --- | --- | " + " | ".join("---" for _ in r_ks) + " |",
    ]
    for t, per_input in summary["crossover_zeta"].items():
        for y, per_output in per_input.items():
            cells = [f"{per_output[r]:.4f}" if per_output[r] is not None else "none" for r in r_ks]
            lines.append(f"| {t} | {y} | " + " | ".join(cells) + " |")
    return lines


def _optimum_table(summary: dict) -> list[str]:
    lines = [
        f"| input | output | optimal zeta_s (r_k = {an.QUOTED_R_K:g}) | RMS there |",
        "| --- | --- | --- | --- |",
    ]
    for t, per_input in summary["passive_optimal_zeta"].items():
        for y, per_output in per_input.items():
            o = per_output[an.r_k_key(an.QUOTED_R_K)]
            where = f"{o['zeta_s']:.4f}" if o["interior"] else f"{o['zeta_s']:g} (range end)"
            lines.append(f"| {t} | {y} | {where} | {o['rms']:.4g} |")
    return lines


def _typical_table(summary: dict) -> list[str]:
    m = model(an.MODEL)
    lines = [
        "| input | output | unit | passive | semi-active | semi-active / passive |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    table = summary["rms_typical"]
    for t in m.input_names:
        for y in an.SEED_OUTPUTS:
            p, s = table["passive"][t][y], table["semi_active"][t][y]
            lines.append(f"| {t} | {y} | {an.unit(y)} | {p:.4g} | {s:.4g} | {s / p:.3f} |")
    return lines


def _car_text() -> str:
    """Table 2's car as the model declares it: ``m_s = 730 kg, ...``."""
    m = model(an.MODEL)
    return ", ".join(f"{name} = {value:g} {an.unit(name)}" for name, value in m.defaults.items())


def _damping_text(values: dict[str, float]) -> str:
    """Damper values with equal ones joined: ``c_on1 = c_on2 = 2156, c_off1 = ... N s/m``."""
    (unit,) = {an.unit(name) for name in values}  # every damper's, N s/m
    groups: dict[float, list[str]] = {}
    for name, value in values.items():
        groups.setdefault(value, []).append(name)
    return ", ".join(f"{' = '.join(names)} = {v:g}" for v, names in groups.items()) + f" {unit}"


def render(summary: dict, findings: list[Finding]) -> str:
    """The report as Markdown text."""
    modes = summary["natural_frequencies_rad_s"]
    typical = summary["conventions"]["typical_damping"]
    counts = {
        v: sum(f.verdict == v for f in findings)
        for v in ("confirmed", "partly confirmed", "contradicted")
    }
    lines = [
        "# Reproduction of Ihsan et al. (2009), half-car 2-DOF, passive vs semi-active",
        "",
        "S. I. Ihsan, M. Ahmadian, W. F. Faris, E. D. Blanchard, *Ride performance analysis "
        "of half-car model for semi-active system using RMS as performance criteria*, "
        "Shock and Vibration 16 (2009) 593-605. Every number below comes from the compiled "
        "closed-form kernels of `halfcar` (`half_car_2dof`), with the paper's Eq. 2 and "
        "Eq. 7 typos corrected.",
        "",
        f"Conventions: Table 2's car ({_car_text()}); white input velocity of two-sided "
        f"density S0 = {an.S0:g} {an.unit('S0')}; "
        f"tyre stiffness k_t = {TYRE_STIFFNESS:g} N/m and r_k = k_t / k_s, the same front "
        "and rear; c_s = 2 zeta_s sqrt(k_s m_i) per corner with m_i the static axle share "
        f"of the sprung mass; semi-active c_on = {ON_RATIO:g} c_s, c_off = {OFF_RATIO:g} c_s.",
        "",
        f"Of the paper's {len(findings)} findings checked here, this run's numbers confirm "
        f"{counts['confirmed']}, partly confirm {counts['partly confirmed']} and contradict "
        f"{counts['contradicted']}; each is stated below with its numbers.",
        "",
        "## Natural frequencies",
        "",
        f"Undamped: {modes['undamped'][0]:.4f} and {modes['undamped'][1]:.4f} rad/s. "
        f"Damped at the typical damping: passive {modes['damped_typical']['passive'][0]:.4f} "
        f"and {modes['damped_typical']['passive'][1]:.4f} rad/s; semi-active "
        f"{modes['damped_typical']['semi_active'][0]:.4f} and "
        f"{modes['damped_typical']['semi_active'][1]:.4f} rad/s.",
        "",
        "## Findings",
        "",
        *_findings_table(findings),
        "",
        "## Limiting damping ratio of the deflections",
        "",
        "The damping ratio zeta_s at which the semi-active RMS deflection equals the passive "
        "one (found by Brent's method on the closed form); below it semi-active is better.",
        "",
        *_crossover_table(summary),
        "",
        "## Damping ratio minimising each passive RMS",
        "",
        *_optimum_table(summary),
        "",
        f"## RMS at the typical damping (Table 2's car, r_k = {an.TABLE2_R_K:g})",
        "",
        f"Passive {_damping_text(typical['passive'])}; semi-active "
        f"{_damping_text(typical['semi_active'])}.",
        "",
        *_typical_table(summary),
        "",
        "## Figures",
        "",
    ]
    for spec in FREQUENCY_FIGURES:
        out = an.declared_output(spec.output)
        lines += [
            f"### Fig. {spec.number}: frequency response of {out.description}",
            "",
            f"![Fig. {spec.number}](fig{spec.number}.png)",
            "",
            f"Vector version: `fig{spec.number}.svg`. Data: `fig{spec.number}.csv`.",
            "",
        ]
    for spec in RMS_FIGURES:
        lines += [
            f"### Fig. {spec.number}: RMS {spec.y} against RMS {spec.x}",
            "",
            f"![Fig. {spec.number}](fig{spec.number}.png)",
            "",
            f"Vector version: `fig{spec.number}.svg`. Data: `fig{spec.number}.csv`.",
            "",
        ]
    return "\n".join(lines)
