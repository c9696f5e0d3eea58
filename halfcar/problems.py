"""Per-point problems: what gives NaN or +inf, and how a call reports them.

This is the one place the rules are written down; the kernels implement them
(``csrc/admissible.h``, ``csrc/hc_common.h``) and the tests check them.

Per point
---------
NaN, outside the model's domain:
    a parameter that is NaN or +-inf; a mass, inertia or length (a
    "positive" parameter) <= 0, -0 included; a nonzero parameter whose
    magnitude lies outside the model's admissible range
    (``halfcar.model(name).magnitude_range``, about 1e-15 to 1e15 for
    ``half_car_2dof``), where the kernels cannot guarantee that no
    intermediate product overflows or underflows; ``S0`` < 0, NaN or inf.
+inf, not asymptotically stable:
    the denominator ``D(s)`` is not Hurwitz: zero or negative damping, zero
    stiffness, or a semi-active law that destabilises the body.
NaN, not representable:
    a stable point whose mean square overflows the double range (or that
    rounding would make negative).
Otherwise a finite value >= 0 (possibly 0 or subnormal where ``S0`` is).

Per call
--------
``errors="warn"`` (default) issues one :class:`RuntimeWarning` per call with
the counts; ``errors="raise"`` raises :class:`ValueError` naming the first
offending point, its parameters and why; ``errors="ignore"`` says nothing.
"""

from __future__ import annotations

import warnings
from typing import Literal

import numpy as np

from halfcar.catalogue import Model

Errors = Literal["warn", "raise", "ignore"]
ERRORS = ("warn", "raise", "ignore")


def check_errors(errors: str) -> None:
    """Raise ValueError unless ``errors`` is one of :data:`ERRORS`."""
    if errors not in ERRORS:
        raise ValueError(f"errors must be one of {', '.join(map(repr, ERRORS))}, got {errors!r}")


def _why(m: Model, values: dict[str, float], result: float) -> str:
    low, high = m.magnitude_range
    for p in m.parameters:
        x = values[p.name]
        if not np.isfinite(x):
            return f"{p.name} = {x} is not finite"
        if p.domain == "positive" and not x > 0:
            return f"{p.name} = {x!r} must be > 0"
        if x != 0 and not low <= abs(x) <= high:
            return f"{p.name} = {x!r} is outside the admissible magnitudes [{low:.3g}, {high:.3g}]"
    S0 = values.get("S0", 1.0)
    if not (np.isfinite(S0) and S0 >= 0):
        return f"S0 = {S0!r} must be finite and >= 0"
    if result == np.inf:
        return "the system is not asymptotically stable (D(s) is not Hurwitz)"
    return "the mean square overflows the double range"


def first_problem(
    m: Model, arrays: list[tuple[str, np.ndarray]], shape: tuple[int, ...], result: np.ndarray
) -> str:
    """A sentence naming the first point whose result is NaN or +inf, and why."""
    points = int(np.prod(shape, dtype=np.int64))
    flat = np.asarray(result).reshape(-1, points)
    bad = ~np.isfinite(flat)
    k = int(np.argmax(bad.any(axis=0)))
    index = np.unravel_index(k, shape) if shape else ()
    values = {name: float(np.broadcast_to(a, shape)[index]) for name, a in arrays}
    value = float(flat[np.argmax(bad[:, k]), k])
    where = f"point {tuple(int(i) for i in index)}" if shape else "the point"
    given = ", ".join(f"{name}={v:.6g}" for name, v in values.items())
    return f"{where} ({given}) gives {value}: {_why(m, values, value)}"


def report(
    m: Model, function: str, errors: str, nan: int, inf: int, total: int, explain, stacklevel: int
) -> None:
    """Warn or raise about ``nan`` NaN and ``inf`` +inf results among ``total``.

    ``explain`` is called only when raising, to name the first offending point;
    ``stacklevel`` points the warning at the caller of the public function.
    """
    if errors == "ignore" or nan + inf == 0:
        return
    if errors == "raise":
        raise ValueError(f"halfcar.{function}({m.name!r}): {explain()}")
    parts = []
    if nan:
        parts.append(f"{nan} NaN (outside the model's domain or not representable)")
    if inf:
        parts.append(f"{inf} +inf (not asymptotically stable)")
    warnings.warn(
        f"halfcar.{function}({m.name!r}): of {total} results, {' and '.join(parts)}; "
        "see halfcar.problems for the rules, errors='raise' to stop at the first, "
        "errors='ignore' to silence this",
        RuntimeWarning,
        stacklevel=stacklevel,
    )
