"""How good is the seed's linearisation?  The on-off skyhook (paper Eq. 5), simulated.

The seed replaces the switching damper of its Eq. 5 by a linear law with
``c_on = 2.2 c_s``, ``c_off = 0.2 c_s`` and never checks it.  Here the on-off
car is simulated (:mod:`halfcar.simulation`, exact discretisation at
``dt = 1 ms``) over the paper's ``zeta_s`` range at ``r_k = 10`` (Table 2's
springs), and compared with the closed form of the linear law:

- the RMS ratio on-off / linearised per input and output, with its standard
  error across realisations;
- the linear pair ``(c_on/c_s, c_off/c_s)`` that matches the on-off mean
  squares best over the ``zeta_s`` range, per output (weighted least squares
  on log mean squares; the closed form is evaluated at every trial pair);
- where the 2.2/0.2 rule is within 10 % of the on-off RMS;
- the limiting damping ratios of Fig. 8 (semi-active deflection RMS equal to
  passive) with the on-off damper, beside the linear ones.

In this model the suspension stands on the input, so ``v_12`` holds the white
input velocity and is sampled as the deflection's increment over the last
step (see :mod:`halfcar.simulation`); the results are for a controller that
samples every 1 ms.  Writes ``linearisation.png`` and ``linearisation.csv``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.optimize
from matplotlib.figure import Figure

from halfcar import discretisation as dz
from halfcar import simulation as sim
from halfcar.catalogue import model
from halfcar.evaluate import mean_square, rms
from halfcar.paper import analysis as an
from halfcar.paper import figures
from halfcar.parameterisation import OFF_RATIO, ON_RATIO, paper_parameters

R_K = 10.0
ZETA = (0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)
DT = 1e-3  # s
S0 = 1.0  # (m/s)^2 per rad/s; every ratio here is independent of it
SEED = 2009
REALISATIONS = 16
# Seconds per realisation at zeta_s = 1; lighter damping needs longer runs for
# the same standard error (about 1 % of the RMS), since the responses'
# correlation times grow like 1 / zeta_s.
DURATION_AT_UNIT_ZETA = 26.0
TOLERANCE = 0.10
FILES = ("linearisation.png", "linearisation.svg", "linearisation.csv")
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red")


@dataclass(frozen=True)
class Sweep:
    """On-off simulations and closed forms over :data:`ZETA` for one input type.

    Arrays are (output, zeta); ``on_fraction`` is (damper, zeta).
    """

    on_off: np.ndarray
    on_off_se: np.ndarray
    linear: np.ndarray
    passive: np.ndarray
    on_fraction: np.ndarray
    durations: tuple[float, ...]

    @property
    def ratio(self) -> np.ndarray:
        return self.on_off / self.linear

    @property
    def ratio_se(self) -> np.ndarray:
        return self.on_off_se / self.linear


def _burn_in(values: dict[str, float]) -> float:
    """5 time constants of the car with each damper at its mean (c_on + c_off) / 2 [s].

    The on-off damper is on about half the time; the realisations start from
    the linear law's stationary state, which is near the on-off one.
    """
    m = model(an.MODEL)
    mean = dict(values)
    for corner in "12":
        c = 0.5 * (values[f"c_on{corner}"] + values[f"c_off{corner}"])
        mean[f"c_on{corner}"] = mean[f"c_off{corner}"] = c
    point = np.array([{**m.defaults, **mean}[name] for name in m.parameter_names])
    A = sim.state_space(m, point)["A"]
    return sim.BURN_IN_TIME_CONSTANTS * dz.slowest_time_constant(A)


def _values(zeta: float, system: str) -> dict[str, float]:
    return {k: float(v) for k, v in paper_parameters(R_K, zeta, system).items()}


def sweep(input_type: str, threads: int | None = None) -> Sweep:
    """Simulate the on-off car at every damping ratio of :data:`ZETA`."""
    m = model(an.MODEL)
    columns = []
    durations = []
    for k, zeta in enumerate(ZETA):
        values = _values(zeta, "semi_active")
        duration = DURATION_AT_UNIT_ZETA / zeta
        s = sim.setup(
            m,
            input_type,
            S0=S0,
            duration=duration,
            dt=DT,
            law="on_off",
            burn_in=_burn_in(values),
            params=values,
        )
        result = sim.run(s.modes, s.burn_in_steps, s.steps, SEED + k, REALISATIONS, threads)
        stats = sim.summary(result.mean_square)
        columns.append((stats["rms"], stats["rms_se"], result.on_fraction.mean(axis=0)))
        durations.append(s.steps * DT)
    zeta = np.asarray(ZETA)
    return Sweep(
        on_off=np.stack([c[0] for c in columns], axis=1),
        on_off_se=np.stack([c[1] for c in columns], axis=1),
        linear=rms(
            an.MODEL,
            input_type,
            list(an.SEED_OUTPUTS),
            S0=S0,
            **paper_parameters(R_K, zeta, "semi_active"),
        ),
        passive=rms(
            an.MODEL,
            input_type,
            list(an.SEED_OUTPUTS),
            S0=S0,
            **paper_parameters(R_K, zeta, "passive"),
        ),
        on_fraction=np.stack([c[2] for c in columns], axis=1),
        durations=tuple(durations),
    )


def _linear_mean_square(input_type: str, on: float, off: float) -> np.ndarray:
    """(output, zeta) mean squares of the linear law with ``c_on = on c_s``, ``c_off = off c_s``."""
    params = paper_parameters(R_K, np.asarray(ZETA), "semi_active", on_ratio=on, off_ratio=off)
    return mean_square(
        an.MODEL, input_type, list(an.SEED_OUTPUTS), S0=S0, errors="ignore", **params
    )


def equivalent_pair(sweeps: dict[str, Sweep], pairs: list[tuple[str, int]]) -> dict:
    """The ``(c_on/c_s, c_off/c_s)`` whose linear law best matches the on-off mean squares.

    Weighted least squares over :data:`ZETA` and the ``(input, output index)``
    ``pairs`` of ``log(linear MS / on-off MS)``, each weighted by the
    inverse of its standard error (``2 rms_se / rms``), starting from the
    seed's 2.2/0.2.  ``max_rms_error`` is the largest ``|linear RMS / on-off
    RMS - 1|`` left at the fit.
    """
    targets = {t: 2 * np.log(sweeps[t].on_off) for t, _ in pairs}
    weights = {t: sweeps[t].on_off / (2 * sweeps[t].on_off_se) for t, _ in pairs}

    def residuals(log_ratios: np.ndarray) -> np.ndarray:
        on, off = np.exp(log_ratios)
        parts = []
        for t in sorted({t for t, _ in pairs}):
            ms = _linear_mean_square(t, on, off)
            rows = [y for u, y in pairs if u == t]
            with np.errstate(divide="ignore", invalid="ignore"):
                r = (np.log(ms[rows]) - targets[t][rows]) * weights[t][rows]
            parts.append(np.where(np.isfinite(r), r, 1e6).ravel())
        return np.concatenate(parts)

    fit = scipy.optimize.least_squares(
        residuals, np.log([ON_RATIO, OFF_RATIO]), bounds=(np.log(0.01), np.log(20.0))
    )
    on, off = np.exp(fit.x)
    errors = [
        np.abs(np.sqrt(_linear_mean_square(t, on, off)[y]) / sweeps[t].on_off[y] - 1).max()
        for t, y in pairs
    ]
    return {
        "on_ratio": round(float(on), 4),
        "off_ratio": round(float(off), 4),
        "max_rms_error": round(float(max(errors)), 4),
    }


def within_tolerance(ratio: np.ndarray) -> list[list[float]]:
    """The runs of :data:`ZETA` where ``|ratio - 1| <= TOLERANCE``, as [first, last] pairs."""
    runs: list[list[float]] = []
    previous = False
    for zeta, r in zip(ZETA, ratio, strict=True):
        inside = abs(r - 1) <= TOLERANCE
        if inside and previous:
            runs[-1][1] = zeta
        elif inside:
            runs.append([zeta, zeta])
        previous = inside
    return runs


def on_off_crossover(s: Sweep, output: int) -> dict:
    """Where the on-off deflection RMS rises through the passive one, on the grid.

    Linear interpolation of ``log(on-off / passive)`` between the two grid
    points around the first sign change from below to above zero; the
    standard error is that of the log ratio over the slope there.  None
    where the on-off damper is worse (or better) over the whole range.
    """
    g = np.log(s.on_off[output] / s.passive[output])
    g_se = s.on_off_se[output] / s.on_off[output]
    zeta = np.asarray(ZETA)
    for k in range(len(ZETA) - 1):
        if g[k] < 0 <= g[k + 1]:
            slope = (g[k + 1] - g[k]) / (zeta[k + 1] - zeta[k])
            root = zeta[k] - g[k] / slope
            se = float(np.hypot(g_se[k], g_se[k + 1]) / slope)
            return {"zeta": round(float(root), 4), "se": round(se, 4)}
    worse = bool(np.all(g >= 0))
    return {"zeta": None, "se": None, "on_off_worse_everywhere": worse}


def compute(threads: int | None = None) -> tuple[dict[str, Sweep], dict]:
    """Every simulation and the ``linearisation`` entry of ``summary.json``."""
    m = model(an.MODEL)
    outputs = list(an.SEED_OUTPUTS)
    sweeps = {t: sweep(t, threads) for t in m.input_names}
    every = [(t, y) for t in m.input_names for y in range(len(outputs))]
    summary = {
        "model": an.MODEL,
        "r_k": R_K,
        "zeta_s": list(ZETA),
        "dt_s": DT,
        "S0": S0,
        "realisations": REALISATIONS,
        "seed": SEED,
        "duration_s_per_realisation": [round(d, 3) for d in sweeps[m.input_names[0]].durations],
        "on_off_law": (
            "paper Eq. 5: c = c_on where v_1 v_12 >= 0, else c_off; v_12 = the suspension "
            "deflection's increment over the last step / dt (it contains the white input)"
        ),
        "ratio_on_off_over_linearised": {
            t: {y: _rounded(sweeps[t].ratio[i]) for i, y in enumerate(outputs)}
            for t in m.input_names
        },
        "ratio_se": {
            t: {y: _rounded(sweeps[t].ratio_se[i]) for i, y in enumerate(outputs)}
            for t in m.input_names
        },
        "on_fraction": {
            t: {
                d["name"]: _rounded(sweeps[t].on_fraction[j])
                for j, d in enumerate(sim._entry(m)["simulation"]["dampers"])
            }
            for t in m.input_names
        },
        "within_10_percent": {
            t: {y: within_tolerance(sweeps[t].ratio[i]) for i, y in enumerate(outputs)}
            for t in m.input_names
        },
        "equivalent_linear_pair": {
            **{
                t: {y: equivalent_pair(sweeps, [(t, i)]) for i, y in enumerate(outputs)}
                for t in m.input_names
            },
            "all_outputs": equivalent_pair(sweeps, every),
        },
        "limiting_zeta": {
            t: {
                y: {
                    "linear": _round(an.crossover_zeta(t, y, R_K)),
                    "on_off": on_off_crossover(sweeps[t], outputs.index(y)),
                }
                for y in an.DEFLECTIONS
            }
            for t in m.input_names
        },
    }
    return sweeps, summary


def _rounded(values: np.ndarray) -> list[float]:
    return [round(float(v), 5) for v in values]


def _round(value: float | None) -> float | None:
    return None if value is None else round(float(value), 4)


def figure(sweeps: dict[str, Sweep], path: Path) -> list[Path]:
    """RMS ratio on-off / linearised against zeta_s, one panel per input, error bars 1 s.e."""
    m = model(an.MODEL)
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    axes = fig.subplots(1, len(m.input_names), sharey=True)
    zeta = np.asarray(ZETA)
    for ax, t in zip(np.atleast_1d(axes), m.input_names, strict=True):
        ax.axhspan(1 - TOLERANCE, 1 + TOLERANCE, color="0.9", label="within 10 %")
        ax.axhline(1.0, color="0.4", linewidth=0.8)
        for i, (y, colour) in enumerate(zip(an.SEED_OUTPUTS, COLOURS, strict=False)):
            ax.errorbar(
                zeta,
                sweeps[t].ratio[i],
                yerr=sweeps[t].ratio_se[i],
                color=colour,
                marker="o",
                markersize=3,
                capsize=2,
                label=m.outputs[m.output_names.index(y)].description,
            )
        ax.set_title(f"{t} input, r_k = {R_K:g}")
        ax.set_xlabel("damping ratio ζ_s")
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("RMS on-off (Eq. 5) / RMS linearised (2.2/0.2)")
    np.atleast_1d(axes)[-1].legend(fontsize=8)
    fig.suptitle(
        "The on-off damper (paper Eq. 5) simulated against its linearisation: "
        f"{m.name}, white input velocity S0 = {S0:g} (m/s)$^2$ per rad/s",
        fontsize=10,
    )
    return figures.save(fig, path)  # PNG and SVG, as every figure of the reproduction


def table(sweeps: dict[str, Sweep], path: Path) -> None:
    """The figure's data: one row per input, output and zeta_s."""
    m = model(an.MODEL)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            [
                "input",
                "output",
                "zeta_s",
                "on_off_rms",
                "on_off_rms_se",
                "linearised_rms",
                "passive_rms",
                "ratio",
                "ratio_se",
            ]
        )
        for t in m.input_names:
            s = sweeps[t]
            for i, y in enumerate(an.SEED_OUTPUTS):
                for k, zeta in enumerate(ZETA):
                    writer.writerow(
                        [t, y, f"{zeta:g}"]
                        + [
                            f"{v[i, k]:.6g}"
                            for v in (s.on_off, s.on_off_se, s.linear, s.passive, s.ratio)
                        ]
                        + [f"{s.ratio_se[i, k]:.3g}"]
                    )


def write(folder: Path, threads: int | None = None) -> tuple[dict, list[Path]]:
    """Simulate, draw and tabulate into ``folder``; the summary entry and the files."""
    sweeps, summary = compute(threads)
    png, _, data = (folder / name for name in FILES)
    drawn = figure(sweeps, png)  # and the SVG beside it
    table(sweeps, data)
    return summary, [*drawn, data]


def _span(runs: list[list[float]]) -> str:
    if not runs:
        return "nowhere"
    return ", ".join(f"{a:g}" if a == b else f"{a:g}-{b:g}" for a, b in runs)


def section(summary: dict) -> str:
    """The ``report.md`` section of the linearisation check."""
    m = model(an.MODEL)
    ratio, se = summary["ratio_on_off_over_linearised"], summary["ratio_se"]
    lines = [
        "## The on-off damper against its linearisation",
        "",
        "The seed replaces the on-off skyhook of its Eq. 5 by a linear law with "
        f"c_on = {ON_RATIO:g} c_s, c_off = {OFF_RATIO:g} c_s. Here the on-off car is simulated "
        f"(`halfcar.simulate`, law `on_off`, dt = {summary['dt_s'] * 1e3:g} ms, exact "
        f"discretisation, {summary['realisations']} realisations per point) at r_k = "
        f"{summary['r_k']:g} and compared with the linear law's closed form. In this model "
        "the suspension stands on the input, so the relative velocity v_12 contains the white "
        "input velocity: it is sampled as the deflection's increment over the last step, and "
        "the switching is nearly random (the dampers are on "
        + _on_share(summary)
        + " of the time). A ratio above 1 means the real damper does worse than the paper "
        "says.",
        "",
        "![On-off / linearised RMS](linearisation.png)",
        "",
        "Data: `linearisation.csv`.",
        "",
        "| input | output | ratio at zeta_s = "
        + f"{ZETA[0]:g} | at {ZETA[len(ZETA) // 2 - 1]:g} | at {ZETA[-1]:g} "
        + "| within 10 % for zeta_s | best linear c_on/c_s, c_off/c_s | its worst RMS error |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    middle = len(ZETA) // 2 - 1
    for t in m.input_names:
        for y in an.SEED_OUTPUTS:
            r, e = ratio[t][y], se[t][y]
            pair = summary["equivalent_linear_pair"][t][y]
            cells = [f"{r[k]:.3f} +- {e[k]:.3f}" for k in (0, middle, -1)]
            lines.append(
                f"| {t} | {y} | "
                + " | ".join(cells)
                + f" | {_span(summary['within_10_percent'][t][y])} | "
                f"{pair['on_ratio']:.3g}, {pair['off_ratio']:.3g} | "
                f"{100 * pair['max_rms_error']:.1f} % |"
            )
    joint = summary["equivalent_linear_pair"]["all_outputs"]
    lines += [
        "",
        "One linear pair for every output at once: c_on/c_s = "
        f"{joint['on_ratio']:.3g}, c_off/c_s = {joint['off_ratio']:.3g}, leaving RMS errors up "
        f"to {100 * joint['max_rms_error']:.1f} %.",
        "",
        "Limiting damping ratio of Fig. 8 (semi-active deflection RMS equal to passive), "
        f"r_k = {summary['r_k']:g}:",
        "",
        "| input | output | linearised | on-off |",
        "| --- | --- | --- | --- |",
    ]
    for t, per in summary["limiting_zeta"].items():
        for y, values in per.items():
            on_off = values["on_off"]
            if on_off["zeta"] is not None:
                text = f"{on_off['zeta']:.3f} +- {on_off['se']:.3f}"
            elif on_off["on_off_worse_everywhere"]:
                text = "none: on-off worse than passive at every zeta_s"
            else:
                text = "none: on-off better than passive at every zeta_s"
            linear = "none" if values["linear"] is None else f"{values['linear']:.4f}"
            lines.append(f"| {t} | {y} | {linear} | {text} |")
    return "\n".join(lines)


def _on_share(summary: dict) -> str:
    shares = [v for per in summary["on_fraction"].values() for d in per.values() for v in d]
    return f"{100 * min(shares):.0f}-{100 * max(shares):.0f} %"
