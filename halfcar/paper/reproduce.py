"""``halfcar paper``: compute, draw and write the reproduction of the paper."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from halfcar.catalogue import model
from halfcar.paper import analysis as an
from halfcar.paper import design_fronts, figures, linearisation, report, tables
from halfcar.paper.findings import Data, Finding, check_all
from halfcar.parameterisation import OFF_RATIO, ON_RATIO, TYRE_STIFFNESS
from halfcar.staging import staged_folder
from halfcar.status import step

WRITER = "halfcar paper"
"""The command named in the output folder's marker and in refusals."""


def compute() -> Data:
    """Every number the figures, the summary and the findings need."""
    m = model(an.MODEL)
    omega = an.omega_grid()
    zeta = an.zeta_grid()
    r_keys = [an.r_k_key(r) for r in an.R_K]
    crossovers = {
        t: {
            y: {key: an.crossover_zeta(t, y, r) for key, r in zip(r_keys, an.R_K, strict=True)}
            for y in an.DEFLECTIONS
        }
        for t in m.input_names
    }
    optima = {
        system: {
            t: {
                y: {
                    key: an.optimal_zeta(system, t, y, r)
                    for key, r in zip(r_keys, an.R_K, strict=True)
                }
                for y in an.SEED_OUTPUTS
            }
            for t in m.input_names
        }
        for system in an.SYSTEMS
    }
    modes = an.natural_frequencies()
    r_k = np.asarray(an.R_K)[:, None]  # the sweeps' (r_k, zeta) grid
    return Data(
        zeta=zeta,
        sweeps={system: an.paper_rms(system, r_k, zeta[None, :]) for system in an.SYSTEMS},
        crossovers=crossovers,
        optima=optima,
        modes=modes,
        omega=omega,
        responses={
            f.output: an.frequency_responses(f.output, omega) for f in figures.FREQUENCY_FIGURES
        },
        resonances=an.resonance_responses(modes),
        limits=an.limit_marks(crossovers),
    )


def summarise(d: Data, findings: list[Finding]) -> dict[str, object]:
    """The content of ``summary.json``."""

    def optima(system: str) -> dict:
        return {
            t: {
                y: {r: o.as_dict() for r, o in per_output.items()}
                for y, per_output in per_input.items()
            }
            for t, per_input in d.optima[system].items()
        }

    return {
        "model": an.MODEL,
        "conventions": {
            "S0": f"{an.S0:g} {an.unit('S0')}, two-sided white input velocity",
            "r_k": "k_t / k_s, the same front and rear",
            "k_t_N_per_m": TYRE_STIFFNESS,
            "damping": "c_s = 2 zeta_s sqrt(k_s m_i), m_i the static axle share of m_s",
            "semi_active": {"c_on_over_c_s": ON_RATIO, "c_off_over_c_s": OFF_RATIO},
            "zeta_s_range": list(an.ZETA_RANGE),
            "typical_damping": {
                "passive": an.case_parameters("passive", "typical"),
                "semi_active": an.case_parameters("semi_active", "typical"),
            },
        },
        "natural_frequencies_rad_s": {
            "undamped": list(d.modes.undamped_rad_s),
            "damped_typical": {s: list(v) for s, v in d.modes.damped_rad_s.items()},
            "mode_damping_ratio_typical": {s: list(v) for s, v in d.modes.damping_ratio.items()},
        },
        "crossover_zeta": d.crossovers,
        "passive_optimal_zeta": optima("passive"),
        "semi_active_optimal_zeta": optima("semi_active"),
        "rms_typical": an.typical_rms_table(),
        "findings": [f.as_dict() for f in findings],
    }


def write(d: Data, findings: list[Finding], folder: Path) -> list[Path]:
    """Write every file into ``folder``; return their paths in writing order."""
    step("drawing the figures")
    written = figures.draw_all(d, folder)  # PNG and SVG of every figure
    for spec in figures.FREQUENCY_FIGURES:
        csv = folder / f"fig{spec.number}.csv"
        tables.write_frequency_csv(csv, spec.output, d.omega, d.responses[spec.output])
        written.append(csv)
    for spec in figures.RMS_FIGURES:
        csv = folder / f"fig{spec.number}.csv"
        tables.write_rms_csv(csv, spec.x, spec.y, d.zeta, d.sweeps)
        written.append(csv)
    summary = summarise(d, findings)
    # The on-off damper simulated against the linearisation (issue 15).
    step("simulating the on-off damper")
    summary["linearisation"], simulated = linearisation.write(folder)
    written += simulated
    # The seed's question answered: the best trade of comfort for travel.
    step("tracing the Pareto fronts")
    summary["pareto_fronts"], traced = design_fronts.write(folder)
    written += traced
    (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    text = "\n\n".join(
        [
            report.render(summary, findings),
            linearisation.section(summary["linearisation"]),
            design_fronts.section(summary["pareto_fronts"]),
        ]
    )
    (folder / "report.md").write_text(text + "\n")
    return written + [folder / "summary.json", folder / "report.md"]


def reproduce(out: Path | str = "halfcar-paper", overwrite: bool = False) -> list[Path]:
    """Reproduce the paper into the folder ``out``; return the files written there.

    ``out`` gets :data:`halfcar.staging.MARKER` too, the record that
    lets a later ``overwrite`` replace it (and nothing else).

    Raises
    ------
    halfcar.staging.OutputError
        If ``out`` exists (without ``overwrite``), holds anything this command
        did not write, is the current or home folder or one of their ancestors,
        its parent folder is missing, or it cannot be written (the rules:
        :mod:`halfcar.staging`).  Nothing is changed then, and nothing is
        left half-written: the files appear together or not at all.
    """
    target = Path(out)
    with staged_folder(target, WRITER, overwrite) as folder:
        step("computing the sweeps, optima and frequency responses")
        d = compute()
        names = [p.name for p in write(d, check_all(d), folder)]
    return [target / name for name in names]
