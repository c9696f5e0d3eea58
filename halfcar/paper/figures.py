"""The paper's Figs. 3-10, drawn with matplotlib from the computed data.

Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot
state, no GUI backend) and saved without a software stamp, so the same data
gives the same PNG bytes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from halfcar.catalogue import model
from halfcar.paper import analysis as an

PANELS = (
    ("passive", "heave"),
    ("semi_active", "heave"),
    ("passive", "pitch"),
    ("semi_active", "pitch"),
)
SYSTEM_LABEL = {"passive": "passive", "semi_active": "semi-active"}
# |output / v_in| units for the frequency-response axes.
RATIO_UNIT = {"m/s": "-", "rad/s": "rad/m", "m": "s"}
LEVEL_COLOURS = {"light": "tab:blue", "typical": "tab:orange", "heavy": "tab:green"}
R_K_COLOURS = dict(zip(an.R_K, ("tab:blue", "tab:orange", "tab:green", "tab:red"), strict=True))


@dataclass(frozen=True)
class FrequencyFigure:
    number: int
    output: str


@dataclass(frozen=True)
class RmsFigure:
    number: int
    x: str
    y: str
    combined: bool  # two panels (heave, pitch) with both systems, as the paper's Figs. 9-10


FREQUENCY_FIGURES = (
    FrequencyFigure(3, "heave_velocity"),
    FrequencyFigure(4, "pitch_velocity"),
    FrequencyFigure(5, "front_deflection"),
    FrequencyFigure(6, "rear_deflection"),
)
RMS_FIGURES = (
    RmsFigure(7, "heave_velocity", "pitch_velocity", False),
    RmsFigure(8, "front_deflection", "rear_deflection", False),
    RmsFigure(9, "front_deflection", "heave_velocity", True),
    RmsFigure(10, "front_deflection", "pitch_velocity", True),
)


def _output(name: str):
    return next(y for y in model(an.MODEL).outputs if y.name == name)


def _case_label(system: str, level: str) -> str:
    values = an.case_parameters(system, level)
    if system == "passive":
        return f"{level}: c_s = {values['c_on1']:g} N s/m"
    return f"{level}: c_on = {values['c_on1']:g}, c_off = {values['c_off1']:g} N s/m"


def _save(fig: Figure, path: Path) -> None:
    fig.savefig(path, dpi=110, metadata={"Software": None})


def frequency_figure(
    spec: FrequencyFigure,
    omega: np.ndarray,
    responses: dict[tuple[str, str, str], np.ndarray],
    natural: tuple[float, ...],
    path: Path,
) -> None:
    """One of Figs. 3-6: |H| of one output, four panels, three damping cases each."""
    out = _output(spec.output)
    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(2, 2, sharex=True)
    for letter, ax, (system, input_type) in zip("abcd", axes.flat, PANELS, strict=True):
        for level in an.LEVELS:
            ax.loglog(
                omega,
                responses[(system, input_type, level)],
                color=LEVEL_COLOURS[level],
                label=_case_label(system, level),
            )
        for w in natural:
            ax.axvline(w, color="0.6", linestyle=":", linewidth=1)
        ax.set_title(f"({letter}) {SYSTEM_LABEL[system]}, {input_type} input")
        ax.set_ylabel(f"|{out.symbol.replace('_', '')} / v_in| [{RATIO_UNIT[out.unit]}]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, loc="lower left" if out.unit != "m" else "upper right")
    for ax in axes[1]:
        ax.set_xlabel("angular frequency ω [rad/s]  (dotted: undamped natural frequencies)")
    fig.suptitle(
        f"Fig. {spec.number}: transmissibility of {out.description} "
        f"({out.symbol.replace('_', '')}) per input velocity, Table 2's car"
    )
    _save(fig, path)


def _curve(ax, x: np.ndarray, y: np.ndarray, colour: str, style: str, label: str) -> None:
    ax.plot(x, y, color=colour, linestyle=style, label=label)
    ax.plot(x[0], y[0], marker="o", markerfacecolor="white", color=colour)
    k = len(x) // 3  # an arrowhead a third of the way along: the direction of rising zeta_s
    ax.annotate(
        "",
        xy=(x[k + 1], y[k + 1]),
        xytext=(x[k], y[k]),
        arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.5},
    )


def rms_figure(
    spec: RmsFigure, zeta: np.ndarray, sweeps: dict[str, np.ndarray], path: Path
) -> None:
    """One of Figs. 7-10: one RMS against another as zeta_s runs, one curve per r_k."""
    m = model(an.MODEL)
    xi, yi = m.output_names.index(spec.x), m.output_names.index(spec.y)
    ox, oy = _output(spec.x), _output(spec.y)
    if spec.combined:
        fig = Figure(figsize=(12, 5.2), layout="constrained")
        panels = [
            (ax, [("passive", t), ("semi_active", t)], t)
            for ax, t in zip(fig.subplots(1, 2), ("heave", "pitch"), strict=True)
        ]
    else:
        fig = Figure(figsize=(11, 8.5), layout="constrained")
        panels = [
            (ax, [(s, t)], f"{SYSTEM_LABEL[s]}, {t}")
            for ax, (s, t) in zip(fig.subplots(2, 2).flat, PANELS, strict=True)
        ]
    for letter, (ax, curves, title) in zip("abcd", panels, strict=False):
        i = m.input_names.index(curves[0][1])
        for system, _ in curves:
            style = "-" if system == "passive" else "--"
            for r, r_k in enumerate(an.R_K):
                label = f"r_k = {r_k:g}" + (f", {SYSTEM_LABEL[system]}" if spec.combined else "")
                _curve(
                    ax,
                    sweeps[system][i, xi, r],
                    sweeps[system][i, yi, r],
                    R_K_COLOURS[r_k],
                    style,
                    label,
                )
        ax.set_title(
            f"({letter}) {title} input"
            if not spec.combined
            else f"({letter}) {title} input, passive (solid) and semi-active (dashed)"
        )
        ax.set_xlabel(f"RMS {ox.description} [{ox.unit}]")
        ax.set_ylabel(f"RMS {oy.description} [{oy.unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, ncol=2 if spec.combined else 1)
    fig.suptitle(
        f"Fig. {spec.number}: RMS {oy.description} against RMS {ox.description}\n"
        f"zeta_s from {zeta[0]:g} (open circle) to {zeta[-1]:g}, arrows point to rising "
        f"zeta_s; Table 2's car with k_s = k_t / r_k; S0 = 1 (m/s)^2 per rad/s",
    )
    _save(fig, path)
