"""The data behind each figure as CSV, in long (tidy) form, one row per point."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from halfcar.catalogue import model
from halfcar.paper import analysis as an


def _number(x: float) -> str:
    return f"{x:.12g}"


def write_frequency_csv(
    path: Path, output: str, omega: np.ndarray, responses: dict[tuple[str, str, str], np.ndarray]
) -> None:
    """Columns: system, input, damping, omega_rad_s, magnitude."""
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(["output", "system", "input", "damping", "omega_rad_s", "magnitude"])
        for (system, input_type, level), values in responses.items():
            for w, h in zip(omega, values, strict=True):
                writer.writerow([output, system, input_type, level, _number(w), _number(h)])


def write_rms_csv(
    path: Path, x: str, y: str, zeta: np.ndarray, sweeps: dict[str, np.ndarray]
) -> None:
    """Columns: system, input, r_k, zeta_s, and the two RMS values (in the outputs' units)."""
    m = model(an.MODEL)
    units = {o.name: o.unit for o in m.outputs}
    xi, yi = m.output_names.index(x), m.output_names.index(y)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(
            ["system", "input", "r_k", "zeta_s", f"rms_{x}_{units[x]}", f"rms_{y}_{units[y]}"]
        )
        for system, sweep in sweeps.items():
            for i, input_type in enumerate(m.input_names):
                for r, r_k in enumerate(an.R_K):
                    for k, z in enumerate(zeta):
                        writer.writerow(
                            [
                                system,
                                input_type,
                                _number(r_k),
                                _number(z),
                                _number(sweep[i, xi, r, k]),
                                _number(sweep[i, yi, r, k]),
                            ]
                        )
