"""The data behind each figure as CSV, in long (tidy) form, one row per point.

Every column holding a quantity is headed ``name [unit]`` (``[-]`` for a
ratio), with the units the model declares; each row carries the damper
values it was computed with, not only the name of its damping case.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from halfcar.catalogue import model
from halfcar.paper import analysis as an
from halfcar.parameterisation import paper_parameters


def _number(x: float) -> str:
    return f"{x:.12g}"


def _unit(name: str) -> str:
    """The unit the model declares for parameter or output ``name``."""
    m = model(an.MODEL)
    return next(p.unit for p in (*m.parameters, *m.outputs) if p.name == name)


def _heading(name: str, unit: str) -> str:
    return f"{name} [{unit}]"


def write_frequency_csv(
    path: Path, output: str, omega: np.ndarray, responses: dict[tuple[str, str, str], np.ndarray]
) -> None:
    """Write one of Figs. 3-6's data.

    Columns: output, system, input, damping (the case's name), every damper
    of the case [N s/m], omega [rad/s] and the magnitude ``|output / v_in|``
    in its unit.
    """
    dampers = list(dict.fromkeys(n for s, _, lv in responses for n in an.case_parameters(s, lv)))
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(
            ["output", "system", "input", "damping"]
            + [_heading(name, _unit(name)) for name in dampers]
            + [_heading("omega", "rad/s"), _heading("magnitude", an.response_unit(output))]
        )
        for (system, input_type, level), values in responses.items():
            case = an.case_parameters(system, level)
            fixed = [output, system, input_type, level] + [_number(case[n]) for n in dampers]
            for w, h in zip(omega, values, strict=True):
                writer.writerow(fixed + [_number(w), _number(h)])


def write_rms_csv(
    path: Path, x: str, y: str, zeta: np.ndarray, sweeps: dict[str, np.ndarray]
) -> None:
    """Write one of Figs. 7-10's data.

    Columns: system, input, r_k [-], zeta_s [-], the springs [N/m] and
    dampers [N s/m] they give (:func:`halfcar.paper_parameters`), and the
    RMS of ``x`` and ``y`` in the outputs' units.
    """
    m = model(an.MODEL)
    xi, yi = m.output_names.index(x), m.output_names.index(y)
    springs_dampers = ["k_s1", "k_s2", "c_on1", "c_off1", "c_on2", "c_off2"]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(
            ["system", "input", _heading("r_k", "-"), _heading("zeta_s", "-")]
            + [_heading(name, _unit(name)) for name in springs_dampers]
            + [_heading(f"rms {x}", _unit(x)), _heading(f"rms {y}", _unit(y))]
        )
        for system, sweep in sweeps.items():
            params = paper_parameters(np.asarray(an.R_K)[:, None], zeta[None, :], system)
            settings = np.broadcast_arrays(*(params[name] for name in springs_dampers))
            for i, input_type in enumerate(m.input_names):
                for r, r_k in enumerate(an.R_K):
                    for k, z in enumerate(zeta):
                        writer.writerow(
                            [system, input_type, _number(r_k), _number(z)]
                            + [_number(s[r, k]) for s in settings]
                            + [_number(sweep[i, xi, r, k]), _number(sweep[i, yi, r, k])]
                        )
