"""A model's frequency responses: ``|H(jw)|``, ``H(jw)`` with its phase, and the output PSD.

- :func:`magnitude` broadcasts over the parameters.  For an input type and a
  raw output it needs nothing but the compiled coefficients:
  ``|H(jw)|^2 = (a_1 w^(2n-2) + ... + a_n) / |D(jw)|^2`` with
  ``D(s) = s^n + b_1 s^(n-1) + ... + b_n`` (paper Eq. 7).  A weighted output
  or a delayed input takes :func:`response`'s route, one point at a time.
- :func:`response` is the complex ``H(jw)`` at one parameter point, from the
  model's state space there (:mod:`halfcar.state_space`): ``c (jwI - A)^-1 b +
  d`` of the output's raw response, the input's columns combined by its
  pattern, a delayed input's lagging ones times ``e^(-jw tau)``, and a weighted
  output times its ISO 2631-1 weighting ``W(jw)``.  Its phase is
  ``numpy.angle``.
- :func:`psd` is the output's two-sided spectral density ``S0 |H(jw)|^2`` per
  rad/s, whose integral over all ``w`` is :func:`halfcar.mean_square`.
"""

from __future__ import annotations

import warnings

import numpy as np

from halfcar import problems
from halfcar.arguments import as_float64, resolve_parameters
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.comfort import weighting
from halfcar.evaluate import ArrayLike, coefficients, own_parameters
from halfcar.expressions import evaluate
from halfcar.state_space import physical_inputs, state_space


def magnitude(
    model: str | Model, input: str, output: str, omega: ArrayLike, **params: ArrayLike
) -> np.ndarray:
    """``|H(jw)|`` of one (input type, output) pair.

    Parameters
    ----------
    model, input, output
        As for :func:`halfcar.coefficients`.
    omega : array_like
        Angular frequency [rad/s]; broadcasts with the parameters.
    **params
        The model's parameters.

    Returns
    -------
    numpy.ndarray
        ``|H(jw)|`` over the broadcast of ``omega`` and the parameters, in the
        output's unit per m/s of input velocity (dimensionless for a velocity
        output; s for a deflection; rad/m for pitch velocity).  For a weighted
        output or a delayed input (``road`` with its ``speed``), the parameters
        must be one point and the shape is ``omega``'s.
    """
    m = find_model(model)
    if _takes_the_state_space(m, input, output):
        return np.abs(response(m, input, output, omega, **params))
    a, b = coefficients(model, input, output, **params)
    w = np.asarray(omega, dtype=np.float64)[..., None]
    n = a.shape[-1]
    numerator = np.sum(a * w ** (2 * np.arange(n - 1, -1, -1)), axis=-1)
    s = 1j * w[..., 0]
    denominator = np.ones(np.broadcast_shapes(s.shape, b.shape[:-1]), dtype=complex)
    for k in range(n):  # Horner's rule for D(jw)
        denominator = denominator * s + b[..., k]
    return np.sqrt(np.maximum(numerator, 0.0)) / np.abs(denominator)


def _takes_the_state_space(m: Model, input: str, output: str) -> bool:
    """True where |H| is not over D(s) alone: a weighted output or a delayed input."""
    if output not in m.output_names:
        return False  # coefficients() names the valid ones
    weighted = m.outputs[m.output_names.index(output)].weighting is not None
    return weighted or m.delayed(input) is not None


def _one_point(m: Model, input: str, params: dict) -> tuple[list[float], dict[str, float]]:
    """The point's parameters in argument order and its delayed input's own (speed)."""
    params = dict(params)
    own = {}
    for k, v in own_parameters(m, [input], params).items():
        array = as_float64(k, v)
        if array.ndim != 0:
            raise ValueError(f"response takes one parameter point: {k} has shape {array.shape}")
        own[k] = float(array)
    values = []
    for name, array in resolve_parameters(m, params):
        if array.ndim != 0:
            raise ValueError(
                f"response takes one parameter point: {name} has shape {array.shape} "
                "(magnitude() broadcasts over parameters for input types and raw outputs)"
            )
        values.append(float(array))
    return values, own


def response(
    model: str | Model, input: str, output: str, omega: ArrayLike, **params: float
) -> np.ndarray:
    """``H(jw)`` (complex) of one output under one input at one parameter point.

    Parameters
    ----------
    model
        Model name.
    input
        An input type, or a delayed input (``road``, with its ``speed`` [m/s]
        among ``params``): its lagging physical inputs are multiplied by
        ``e^(-jw tau)``.
    output
        Any output; a weighted one includes its ISO 2631-1 weighting.
    omega : array_like
        Angular frequency [rad/s].
    **params
        The model's parameters (scalars), over its defaults.

    Returns
    -------
    numpy.ndarray
        Complex ``H(jw)`` of ``omega``'s shape, in the output's unit per m/s of
        input velocity; ``numpy.angle`` gives its phase [rad].  NaN where a
        parameter is outside the model's domain (:mod:`halfcar.problems`).
    """
    m = find_model(model)
    if not isinstance(input, str) or input not in (*m.input_names, *m.delayed_names):
        valid = ", ".join((*m.input_names, *m.delayed_names))
        raise ValueError(f"unknown input {input!r} for model {m.name!r}; valid inputs: {valid}")
    if not isinstance(output, str) or output not in m.output_names:
        valid = ", ".join(m.output_names)
        raise ValueError(f"unknown output {output!r} for model {m.name!r}; valid: {valid}")
    values, own = _one_point(m, input, params)
    w = np.asarray(as_float64("omega", omega))
    named = dict(zip(m.parameter_names, values, strict=True))
    road_parameters = m.delayed(input).parameters if m.delayed(input) is not None else ()
    point = {**named, **own}
    causes = [
        f"{p.name} = {point[p.name]:g} {p.unit}: {rule}"
        for p in (*m.parameters, *road_parameters)
        if (rule := problems.domain_rule(m, p.name, point[p.name], p.domain)) is not None
    ]
    if causes:  # outside the model, as for mean_square: NaN, and why
        warnings.warn(f"{'; '.join(causes)}: H(jw) is NaN", RuntimeWarning, stacklevel=2)
        return np.full(w.shape, np.nan + 0j)
    s = state_space(m, np.array(values))
    j = m.output_names.index(output)
    c, d = s["output_C"][j], s["output_D"][j]
    jw = 1j * w.reshape(-1)
    # (jwI - A)^-1 B for every frequency: one batched solve.
    X = np.linalg.solve(jw[:, None, None] * np.eye(m.order) - s["A"], s["B"])
    per_input = X.transpose(0, 2, 1) @ c + d  # (frequencies, physical inputs)
    inputs = physical_inputs(m)
    road = m.delayed(input)
    pattern = road.pattern if road is not None else m.inputs[m.input_names.index(input)].pattern
    weights = np.tile(np.array([pattern.get(u, 0) for u in inputs], dtype=complex), (jw.size, 1))
    if road is not None:  # a lagging input meets the road tau later: e^(-jw tau)
        point = {**named, **own}
        for k, u in enumerate(inputs):
            if u in road.delay:
                weights[:, k] *= np.exp(-jw * float(evaluate(road.delay[u], point)))
    H = np.sum(per_input * weights, axis=-1)
    name = m.outputs[j].weighting
    if name is not None:
        H = H * weighting(name).response(w.reshape(-1) / (2 * np.pi))
    return H.reshape(w.shape)


def psd(
    model: str | Model,
    input: str,
    output: str,
    omega: ArrayLike,
    S0: float = 1.0,
    **params: float,
) -> np.ndarray:
    """The output's two-sided power spectral density ``S0 |H(jw)|^2`` [unit^2 per rad/s].

    ``S0`` is the input velocity's two-sided density [(m/s)^2 per rad/s], from
    an ISO 8608 road by :func:`halfcar.road.iso8608`; the integral of the PSD
    over ``-inf < w < inf`` is :func:`halfcar.mean_square`.  Other arguments
    as for :func:`response`.
    """
    S0 = float(as_float64("S0", S0))
    if not (np.isfinite(S0) and S0 >= 0):
        warnings.warn(f"S0 = {S0:g}: must be finite and >= 0; the PSD is NaN", RuntimeWarning, 2)
        S0 = np.nan
    return S0 * np.abs(response(model, input, output, omega, **params)) ** 2
