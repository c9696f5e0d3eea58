"""How halfcar writes units: the one unit the models do not declare, and squares.

Every parameter and output declares its own SI unit in its model
(``halfcar.model(name).units``); the input density ``S0`` belongs to the
evaluator, not to a model, so its unit is here.
"""

from __future__ import annotations

S0_UNIT = "(m/s)^2 per rad/s"
"""Unit of ``S0``, the two-sided spectral density of the input velocity."""


def squared(unit: str) -> str:
    """The square of ``unit``, the unit of a mean square: ``m^2``, ``(m/s)^2``, ``(kg m^2)^2``."""
    compound = any(c in unit for c in " /*^")
    return f"({unit})^2" if compound else f"{unit}^2"


def output_units(units: list[str], square: bool = False) -> str:
    """The ``units`` attribute of results for outputs whose units are ``units``.

    The output's unit where every selected output has the same one.  An
    xarray attribute cannot vary along the ``output`` dimension, so otherwise
    it lists the units and points to the ``output_unit`` coordinate, which
    holds them one by one: ``"m/s, rad/s or m (by output: output_unit)"``, a
    plot label short enough to read and that cannot be misread.  Select the
    outputs in :func:`halfcar.sweep` itself to have their one unit.
    """

    def shown(unit: str) -> str:
        return squared(unit) if square else unit

    distinct = [shown(unit) for unit in dict.fromkeys(units)]
    if len(distinct) == 1:
        return distinct[0]
    return f"{', '.join(distinct[:-1])} or {distinct[-1]} (by output: output_unit)"
