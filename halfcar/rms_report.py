"""``halfcar rms --json`` and ``--csv``: the table's numbers for a program to read.

The same numbers as the printed table: per damping case (column), per input
row and output, the RMS (or with ``--mean-square`` the mean square) in the
output's unit (squared for a mean square); NaN and +inf are ``null`` in JSON
and ``nan``/``inf`` in CSV, and the causes go to stderr as for the table.
"""

from __future__ import annotations

import csv
import io

import numpy as np

from halfcar.catalogue import Model
from halfcar.comfort import verdict
from halfcar.units import S0_UNIT, squared


def _value(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _values(results: list[np.ndarray], square: bool) -> list[np.ndarray]:
    """Each column's (input row, output) table, as mean squares or RMS."""
    return [np.asarray(v, dtype=float) if square else np.sqrt(v) for v in results]


def as_json(
    m: Model,
    rows: list[str],
    columns: list[tuple[str, dict]],
    results: list[np.ndarray],
    S0: float,
    road: dict | None,
    square: bool,
) -> dict:
    """The table as JSON-ready data.

    Parameters
    ----------
    rows
        The input of each result row (input types, then a delayed road input).
    columns
        ``(label, parameters)`` of each damping case.
    results
        Per column, the mean squares, shape (rows, outputs).
    S0
        Two-sided input velocity density [(m/s)^2 per rad/s].
    road
        ``{"class": ..., "speed": ...}`` where S0 is an ISO 8608 road's, else None.
    square
        Mean squares instead of RMS.
    """
    tables = _values(results, square)
    units = {y.name: squared(y.unit) if square else y.unit for y in m.outputs}
    cases = {}
    for (label, params), table in zip(columns, tables, strict=True):
        values = {
            t: {y.name: _value(table[i, j]) for j, y in enumerate(m.outputs)}
            for i, t in enumerate(rows)
        }
        cases[label] = {"parameters": {k: float(v) for k, v in params.items()}, "values": values}
    report = {
        "model": m.name,
        "quantity": "mean_square" if square else "rms",
        "S0": S0,
        "S0_unit": S0_UNIT,
        "road": road,
        "inputs": list(rows),
        "outputs": list(m.output_names),
        "units": units,
        "comfort_point": m.comfort,
        "cases": cases,
    }
    if road is not None and not square:  # Annex C judges an a_w under a real road
        wk = [y.name for y in m.outputs if y.weighting == "Wk"]

        def reaction(a_w: float | None) -> str | None:
            return None if a_w is None else verdict(a_w)

        report["comfort"] = {
            label: {t: {y: reaction(entry["values"][t][y]) for y in wk} for t in rows}
            for label, entry in cases.items()
        }
    return report


def as_csv(
    m: Model, rows: list[str], columns: list[tuple[str, dict]], results: list[np.ndarray], square
) -> str:
    """The table as CSV: ``input, output, unit``, then one column per damping case."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["input", "output", "unit", *(label for label, _ in columns)])
    tables = _values(results, square)
    for i, t in enumerate(rows):
        for j, y in enumerate(m.outputs):
            unit = squared(y.unit) if square else y.unit
            writer.writerow([t, y.name, unit, *(repr(float(v[i, j])) for v in tables)])
    return buffer.getvalue()
