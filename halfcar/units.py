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
