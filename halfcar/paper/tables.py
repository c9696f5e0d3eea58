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
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(
            ["output", "system", "input", "damping"]
            + [_heading(name, an.unit(name)) for name in an.DAMPERS]
            + [_heading("omega", "rad/s"), _heading("magnitude", an.response_unit(output))]
        )
        for (system, input_type, level), values in responses.items():
            case = an.case_parameters(system, level)
            fixed = [output, system, input_type, level] + [_number(case[n]) for n in an.DAMPERS]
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
    xi, yi = an.SEED_OUTPUTS.index(x), an.SEED_OUTPUTS.index(y)
    r_k_column = np.asarray(an.R_K)[:, None]
    settings = {system: paper_parameters(r_k_column, zeta[None, :], system) for system in sweeps}
    # The parameters set from (r_k, zeta_s), the springs and dampers; the car's
    # others are Table 2's whatever the point.
    swept = [name for name, value in settings["passive"].items() if np.ndim(value) > 0]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(
            ["system", "input", _heading("r_k", "-"), _heading("zeta_s", "-")]
            + [_heading(name, an.unit(name)) for name in swept]
            + [_heading(f"rms {x}", an.unit(x)), _heading(f"rms {y}", an.unit(y))]
        )
        for system, sweep in sweeps.items():
            values = np.broadcast_arrays(*(settings[system][name] for name in swept))
            for i, input_type in enumerate(m.input_names):
                for r, r_k in enumerate(an.R_K):
                    for k, z in enumerate(zeta):
                        writer.writerow(
                            [system, input_type, _number(r_k), _number(z)]
                            + [_number(v[r, k]) for v in values]
                            + [_number(sweep[i, xi, r, k]), _number(sweep[i, yi, r, k])]
                        )
