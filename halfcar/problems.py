"""Per-point problems: what gives NaN or +inf, and how a call reports them.

This is the one place the rules are written down; the kernels implement them
(``csrc/admissible.h``, ``csrc/hc_common.h``) and the tests check them.

Per point
---------
NaN, outside the model's domain:
    a parameter that is NaN or +-inf; a mass, inertia or length (a
    "positive" parameter) <= 0, -0 included; a damper's coefficient (a
    "nonnegative" parameter: it dissipates) < 0; a nonzero parameter whose
    magnitude lies outside the model's admissible range
    (``halfcar.model(name).magnitude_range``, about 1e-15 to 1e15 for
    ``half_car_2dof``), where the kernels cannot guarantee that no
    intermediate product overflows or underflows; ``S0`` < 0, NaN or inf.
    A delayed input's own parameter is held to the same rules: the ``road``
    input's ``speed`` <= 0 or not finite gives NaN.
+inf, not asymptotically stable:
    the denominator ``D(s)`` is not Hurwitz: zero damping, zero stiffness,
    or a negative (pushing) spring.
NaN, not representable:
    a stable point whose mean square overflows the double range (or that
    rounding would make negative); for an ISO 2631-1 weighted output of a
    closed-form model (order 4 or less), or of any model under the ``road``
    input, also a point that D's other test (its Routh-Hurwitz test, the
    Routh table of the raw outputs) calls stable but whose Routh elimination
    (``csrc/residues.h``) rounds a pivot to zero or below: a car on the edge
    of stability.
Otherwise a finite value >= 0 (possibly 0 or subnormal where ``S0`` is).

Per call
--------
``errors="warn"`` (default) issues one :class:`RuntimeWarning` per call with
the counts; ``errors="raise"`` raises :class:`ValueError` naming the first
offending point, its parameters and why; ``errors="ignore"`` says nothing.
:func:`causes` gives every reason for one point, which ``halfcar rms`` prints
one line each before exiting 1.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from halfcar.arguments import ArrayLike
from halfcar.catalogue import Model

Errors = Literal["warn", "raise", "ignore"]
ERRORS = ("warn", "raise", "ignore")


def check_errors(errors: str) -> None:
    """Raise ValueError unless ``errors`` is one of :data:`ERRORS`."""
    if errors not in ERRORS:
        raise ValueError(f"errors must be one of {', '.join(map(repr, ERRORS))}, got {errors!r}")


@dataclass(frozen=True)
class Cause:
    """One reason a point's results are NaN or +inf, by the rules above.

    Attributes
    ----------
    kind
        ``"domain"`` (NaN, a value outside the model's domain),
        ``"unstable"`` (+inf, not asymptotically stable) or ``"overflow"``
        (NaN, not representable).
    parameters
        The parameters (``"S0"`` included) the rule is about: the one value
        outside the domain, or for ``"unstable"`` those that are <= 0
        (possibly none: a destabilising damping law); empty for ``"overflow"``.
    rule
        What is wrong, e.g. ``"must be > 0"``.
    """

    kind: Literal["domain", "unstable", "overflow"]
    parameters: tuple[str, ...]
    rule: str

    @property
    def result(self) -> str:
        """``"NaN"`` or ``"+inf"``: what the cause gives."""
        return "+inf" if self.kind == "unstable" else "NaN"


def domain_rule(m: Model, name: str, x: float, domain: str) -> str | None:
    """What is wrong with parameter ``name`` = ``x`` of ``domain``, or None if it is admissible."""
    low, high = m.magnitude_range
    if not np.isfinite(x):
        return "is not finite"
    if domain == "positive" and not x > 0:
        return "must be > 0"
    if domain == "nonnegative" and not x >= 0:
        return "must be >= 0 (a damper dissipates)"
    if x != 0 and not low <= abs(x) <= high:
        return f"is outside the admissible magnitudes [{low:.3g}, {high:.3g}]"
    return None


def causes(m: Model, values: dict[str, float], results: ArrayLike) -> list[Cause]:
    """Every reason the ``results`` of one point are NaN or +inf; empty if all are finite.

    Parameters
    ----------
    m
        The model.
    values
        The point's value of every parameter, in its unit, and ``S0``
        (default 1) in :data:`halfcar.units.S0_UNIT`.
    results
        The point's results (any number of outputs).
    """
    results = np.asarray(results, dtype=np.float64)
    if np.all(np.isfinite(results)):
        return []
    found = []
    # A delayed input's own parameters (``speed`` of ``road``) where given.
    own = [p for d in m.delayed_inputs for p in d.parameters if p.name in values]
    for p in (*m.parameters, *own):
        rule = domain_rule(m, p.name, values[p.name], p.domain)
        if rule is not None:
            found.append(Cause("domain", (p.name,), rule))
    S0 = values.get("S0", 1.0)
    if not (np.isfinite(S0) and S0 >= 0):
        found.append(Cause("domain", ("S0",), "must be finite and >= 0"))
    if found:
        return found
    if np.any(results == np.inf):
        nonpositive = tuple(p.name for p in m.parameters if values[p.name] <= 0)
        found.append(
            Cause("unstable", nonpositive, "not asymptotically stable (D(s) is not Hurwitz)")
        )
    if np.any(np.isnan(results)):
        found.append(
            Cause(
                "overflow",
                (),
                "the mean square overflows the double range (a weighted output: or the "
                "car is too close to the edge of stability for its verdict)",
            )
        )
    return found


def _why(m: Model, values: dict[str, float], result: float) -> str:
    cause = causes(m, values, result)[0]
    if cause.kind == "domain":
        (name,) = cause.parameters
        return f"{name} = {values.get(name, 1.0)!r} {cause.rule}"
    if cause.kind == "unstable":
        return f"the system is {cause.rule}"
    return cause.rule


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
