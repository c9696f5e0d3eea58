"""Arithmetic expressions of a model's parameters, from the manifest, evaluated over numpy arrays.

``python -m derive`` solves some quantities once, symbolically (a tyre's
static load, ``derive/statics.py``), and writes each into the manifest as
text such as ``9.81*(l_r*m_s + m_u1*(l_f + l_r))/(l_f + l_r)``.  This module
evaluates such text with numpy broadcasting, without SymPy: it admits
numbers, parameter names, ``+ - * / **`` and parentheses, nothing else (no
calls, no attributes), so a manifest cannot run code.
"""

from __future__ import annotations

import ast
import operator
from collections.abc import Mapping
from functools import cache

import numpy as np

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


@cache
def _parsed(text: str) -> ast.expr:
    """The checked syntax tree of ``text``; ValueError for anything but arithmetic."""
    try:
        tree = ast.parse(text, mode="eval").body
    except SyntaxError as exc:
        raise ValueError(f"not an expression: {text!r} ({exc.msg})") from None
    for node in ast.walk(tree):
        allowed = (ast.BinOp, ast.UnaryOp, ast.Name, ast.Constant, ast.Load)
        allowed += tuple(_BINARY) + tuple(_UNARY)
        if not isinstance(node, allowed):
            raise ValueError(f"not plain arithmetic: {type(node).__name__} in {text!r}")
        if isinstance(node, ast.Constant) and not isinstance(node.value, int | float):
            raise ValueError(f"not a number: {node.value!r} in {text!r}")
    return tree


@cache
def names(text: str) -> frozenset[str]:
    """The names ``text`` uses."""
    return frozenset(node.id for node in ast.walk(_parsed(text)) if isinstance(node, ast.Name))


def evaluate(text: str, values: Mapping[str, object], dtype: type = float) -> np.ndarray:
    """``text`` at ``values`` (name -> number or array), broadcast as numpy does.

    ``dtype=complex`` evaluates it at complex values (a complex step gives
    its exact derivative, :mod:`halfcar.mean_square_gradient`).

    Raises
    ------
    KeyError
        Naming a name ``text`` uses that ``values`` lacks.
    """

    missing = sorted(names(text) - set(values))
    if missing:
        raise KeyError(f"no value for {', '.join(missing)} in {text!r}")
    namespace = {name: np.asarray(values[name], dtype=dtype) for name in names(text)}
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # The tree holds numbers, names and arithmetic only (_parsed checked it), so
        # its compiled form can do nothing else; compiled once, it runs at numpy's pace.
        found = eval(_compiled(text), {"__builtins__": {}}, namespace)  # noqa: S307
    return np.asarray(found, dtype=dtype)


@cache
def _compiled(text: str):
    """``text``'s checked tree as a code object."""
    tree = ast.fix_missing_locations(ast.Expression(_parsed(text)))
    return compile(tree, "<manifest expression>", "eval")


# A complex step's size relative to the value stepped: its error is of order
# step^2 of the derivative, far below one rounding, and no difference is taken.
_COMPLEX_STEP = 1e-100


def derivatives(text: str, values: Mapping[str, float], wrt) -> dict[str, float]:
    """d(text)/d(name) at one point for each name of ``wrt`` (0 for names ``text`` lacks).

    Exact to rounding: ``Im f(x + i h) / h`` with ``h`` = 1e-100 ``|x|``, a
    complex step, which subtracts nothing.
    """
    used = names(text)
    result = {}
    for name in wrt:
        if name not in used:
            result[name] = 0.0
            continue
        step = _COMPLEX_STEP * max(abs(float(values[name])), 1.0)
        stepped = {**values, name: values[name] + 1j * step}
        result[name] = float(evaluate(text, stepped, dtype=complex).imag / step)
    return result
