"""Exact partial derivatives of the mean squares with respect to the parameters.

The compiled gradient loops (``<model>_<input>_gradient``, templates/
gradient_kernel.c.j2 and road_gradient_kernel.c.j2) differentiate the mean
square's own computation backwards and give the mean squares with every
derivative in one call (docs/numerics.md, "Gradients").  Where they decline
a point (NaN: a car on the edge of stability by its own rounded Routh
table, a weighted output's pole terms that cancel under the road, an
exponential beyond its tape) the state-space route below fills it in.

That route: the mean square of an output under white noise is
``2 pi S0 c P c^T``, with ``A P + P A^T + b b^T = 0``.  Differentiating the
Lyapunov equation and taking its adjoint ``A^T Q + Q A + c^T c = 0``,

    d(c P c^T) = 2 dc P c^T + 2 tr(Q dA P) + 2 b^T Q db,

so one more Lyapunov solve gives the derivatives with respect to every
parameter at once.  ``dA``, ``db`` and ``dc`` are exact: SymPy differentiates
the state space and ``<model>_state_space_derivatives`` evaluates them in C.
A weighted output carries its ISO 2631-1 filter's states beside the car's
(the cascade of :mod:`halfcar.weighting_states`, which has no parameters).

Under a delayed input (a road under both axles, the rear one ``tau`` behind)
the mean square gains the cross term ``2 c expm(A tau) X c^T``,
``A X + X A^T + b_f b_r^T = 0``.  Its derivative takes the Frechet derivative
of the exponential by its adjoint, ``<L(A tau, E), K> = <E, L(A^T tau, K)>``
(one block exponential of order 2n, Van Loan's, which gives ``expm(A tau)``
too), and the adjoint of the Sylvester equation, again once for every parameter;
``tau``'s own derivatives come from the manifest's delay by a complex step
(exact: no difference is taken).

The matrices are balanced first (a diagonal similarity of powers of two,
exact), which keeps the solves accurate for stiff tyres under a soft body.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg

from halfcar import dispatch, expressions, problems
from halfcar.arguments import ArrayLike, as_float64, broadcast_shape, resolve_parameters, select
from halfcar.catalogue import Model
from halfcar.catalogue import model as find_model
from halfcar.compiled import ffi, lib
from halfcar.evaluate import _point_values, mean_square, own_parameters
from halfcar.state_space import _entry, physical_inputs, state_space
from halfcar.weighting_states import cascade


def state_space_derivatives(m: Model, values: np.ndarray) -> dict[str, np.ndarray]:
    """d/d(parameter) of ``A``, ``B``, ``output_C`` and ``output_D`` at one point.

    Returns each as an array with a leading axis over the model's parameters
    (in argument order): ``A`` is (p, n, n), ``B`` (p, n, inputs), ``output_C``
    (p, outputs, n), ``output_D`` (p, outputs, inputs).
    """
    n, p = m.order, len(m.parameters)
    n_in, n_out = len(physical_inputs(m)), len(m.outputs)
    shapes = {
        "A": (p, n, n),
        "B": (p, n, n_in),
        "output_C": (p, n_out, n),
        "output_D": (p, n_out, n_in),
    }
    arrays = {name: np.zeros(shape) for name, shape in shapes.items()}
    params = np.ascontiguousarray(values, dtype=np.float64)
    function = getattr(lib, _entry(m)["simulation"]["state_space"] + "_derivatives")
    pointers = [ffi.cast("double *", a.ctypes.data) for a in arrays.values()]
    function(ffi.cast("const double *", params.ctypes.data), *pointers)
    return arrays


class _Input:
    """An input at one point: the undelayed column pattern and, for a delayed input,
    the delayed one with its delay and the delay's derivatives."""

    def __init__(self, m: Model, name: str, own: dict[str, float], params: dict[str, float]):
        inputs = physical_inputs(m)
        road = m.delayed(name)
        if road is None:
            pattern = next(t for t in m.inputs if t.name == name).pattern
            self.front = np.array([float(pattern.get(u, 0)) for u in inputs])
            self.rear = None
            return
        delayed = set(road.delay)
        self.front = np.array(
            [float(road.pattern.get(u, 0)) if u not in delayed else 0.0 for u in inputs]
        )
        self.rear = np.array(
            [float(road.pattern.get(u, 0)) if u in delayed else 0.0 for u in inputs]
        )
        (text,) = road.delay.values()  # derive/road_context.py: one delayed physical input
        values = {**params, **own}
        self.tau = float(expressions.evaluate(text, values))
        self.tau_derivative = expressions.derivatives(text, values, expressions.names(text))


class _Dynamics:
    """``dx/dt = Z x + sum_i b_i u_i`` at a point and its derivatives over the wanted
    parameters: the car, or the car with one weighted output's filter states.

    Balanced (a diagonal similarity of powers of two, exact) and Schur-factored
    once; every Lyapunov and Sylvester equation on ``Z`` then costs two
    triangular solves (LAPACK's trsyl).  The solutions every output shares
    (``P``, and under a delayed input ``X`` and ``expm(Z tau)``) are kept.
    """

    def __init__(self, Z, dZ, columns, d_columns, tau=None):
        _, (scale, _) = scipy.linalg.matrix_balance(Z, permute=False, separate=True)
        self.scale, inverse = scale, 1.0 / scale
        self.Z = Z * inverse[:, None] * scale[None, :]
        self.dZ = dZ * inverse[None, :, None] * scale[None, None, :]
        self.columns = [b * inverse for b in columns]
        self.d_columns = [db * inverse[None, :] for db in d_columns]
        self.T, self.U = scipy.linalg.schur(self.Z, output="real", check_finite=False)
        b = self.columns
        self.P = self.solve(sum(np.outer(v, v) for v in b))
        self.E = None  # expm(Z tau), from the first output's exponential (frechet_adjoint)
        if tau is not None:
            self.tau = tau
            self.X = self.solve(np.outer(b[0], b[1]))  # Z X + X Z^T + b_f b_r^T = 0

    def frechet_adjoint(self, W: np.ndarray) -> np.ndarray:
        """``L(Z^T tau, W)``, the adjoint of expm's Frechet derivative at ``Z tau``.

        The top-right block of ``expm([[Z^T tau, W], [0, Z^T tau]])`` (Van Loan),
        whose diagonal block is ``expm(Z tau)^T``: kept as ``E`` on first use.
        """
        n = self.Z.shape[0]
        M = self.Z.T * self.tau
        # L is linear in W: scaled to M's size, W cannot change how expm scales
        # and squares the block, so the diagonal blocks keep expm(M)'s accuracy
        size = np.max(np.abs(W))
        scale = np.max(np.abs(M)) / size if size > 0 else 1.0
        block = np.zeros((2 * n, 2 * n))
        block[:n, :n] = block[n:, n:] = M
        block[:n, n:] = W * scale
        exponential = scipy.linalg.expm(block)
        if self.E is None:
            self.E = exponential[:n, :n].T.copy()
        return exponential[:n, n:] / scale

    def _trsyl(self, C: np.ndarray, transposed: bool) -> np.ndarray:
        F = self.U.T @ C @ self.U
        trana, tranb = ("T", "N") if transposed else ("N", "T")
        Y, scale, _ = _TRSYL(self.T, self.T, -F, trana=trana, tranb=tranb)
        return self.U @ (Y / scale) @ self.U.T

    def solve(self, C: np.ndarray) -> np.ndarray:
        """X with ``Z X + X Z^T + C = 0``."""
        return self._trsyl(C, transposed=False)

    def solve_adjoint(self, C: np.ndarray) -> np.ndarray:
        """X with ``Z^T X + X Z + C = 0``."""
        return self._trsyl(C, transposed=True)

    def row(self, c: np.ndarray, dc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """An output row over the original states, over the balanced ones."""
        return c * self.scale, dc * self.scale[None, :]


_TRSYL = scipy.linalg.lapack.get_lapack_funcs("trsyl", dtype=np.float64)


def _independent(s: _Dynamics, c: np.ndarray, dc: np.ndarray) -> np.ndarray:
    """d(c P c^T) over the wanted parameters, one input column."""
    (b,), (db,) = s.columns, s.d_columns
    Q = s.solve_adjoint(np.outer(c, c))
    return 2.0 * dc @ (s.P @ c) + 2.0 * np.einsum("kij,ji->k", s.dZ, s.P @ Q) + 2.0 * db @ (Q @ b)


def _delayed(s: _Dynamics, c: np.ndarray, dc: np.ndarray, d_tau: np.ndarray) -> np.ndarray:
    """d(c (P_ff + P_rr) c^T + 2 c expm(Z tau) X c^T) over the wanted parameters."""
    (bf, br), (dbf, dbr) = s.columns, s.d_columns
    Z, X, tau = s.Z, s.X, s.tau
    # the exponential: <L(Z tau, dZ tau + Z dtau), W>, W = c^T c X^T, by L's adjoint
    K = s.frechet_adjoint(np.outer(c, c) @ X.T)
    E = s.E
    exponential = tau * np.einsum("kij,ij->k", s.dZ, K) + d_tau * np.sum(Z * K)
    Q = s.solve_adjoint(np.outer(c, c))
    direct = (
        2.0 * dc @ (s.P @ c)
        + 2.0 * np.einsum("kij,ji->k", s.dZ, s.P @ Q)
        + 2.0 * dbf @ (Q @ bf)
        + 2.0 * dbr @ (Q @ br)
    )
    cE = c @ E
    # the rows: dc E X c^T + c E X dc^T
    rows = dc @ (E @ (X @ c)) + dc @ (X.T @ cE)
    # the Sylvester solution: c E dX c^T = tr(G R), Z^T G + G Z + c^T (c E) = 0
    G = s.solve_adjoint(np.outer(c, cE))
    sylvester = (
        np.einsum("kij,ji->k", s.dZ, X @ G)
        + np.einsum("kij,ij->k", s.dZ, G @ X)
        + dbf @ (G.T @ br)
        + dbr @ (G @ bf)
    )
    return direct + 2.0 * (rows + exponential + sylvester)


def _weighted(m: Model, j: int, ss: dict, dss: dict, columns, wanted, tau) -> tuple:
    """The car with output j's filter states: its dynamics and output row."""
    A, c, d = ss["A"], ss["output_C"][j], ss["output_D"][j]
    dA, dc, dd = dss["A"][wanted], dss["output_C"][wanted, j], dss["output_D"][wanted, j]
    F, G, H, J = cascade(m.outputs[j].weighting)
    if J[0, 0] != 0:  # pragma: no cover - every ISO 2631-1 weighting is strictly proper
        raise ValueError(f"the weighting of {m.outputs[j].name} has feed-through")
    n, k, g = A.shape[0], F.shape[0], G[:, 0]
    Z = np.block([[A, np.zeros((n, k))], [g[:, None] * c[None, :], F]])
    dZ = np.zeros((len(wanted), n + k, n + k))
    dZ[:, :n, :n] = dA
    dZ[:, n:, :n] = g[None, :, None] * dc[:, None, :]
    # the raw response's feed-through d u drives the filter too
    b = [np.concatenate([ss["B"] @ w, g * (d @ w)]) for w in columns]
    db = [
        np.concatenate([dss["B"][wanted] @ w, g[None, :] * (dd @ w)[:, None]], axis=1)
        for w in columns
    ]
    dynamics = _Dynamics(Z, dZ, b, db, tau)
    row = dynamics.row(np.concatenate([np.zeros(n), H[0]]), np.zeros((len(wanted), n + k)))
    return dynamics, row


def _point(m, input_name, outputs, wanted, values, own, names) -> np.ndarray:
    """(outputs, wanted) derivatives of ``integral |H|^2 dw / (2 pi)`` at one point."""
    params = dict(zip(m.parameter_names, values, strict=True))
    source = _Input(m, input_name, own, params)
    ss = state_space(m, values)
    # The input's own parameters (speed) come after the model's: the state
    # space does not depend on them.
    extra = len(names) - len(m.parameters)
    dss = {
        k: np.concatenate([v, np.zeros((extra, *v.shape[1:]))])
        for k, v in state_space_derivatives(m, values).items()
    }
    columns = [source.front] if source.rear is None else [source.front, source.rear]
    tau = None if source.rear is None else source.tau
    d_tau = (
        np.array([source.tau_derivative.get(names[k], 0.0) for k in wanted])
        if tau is not None
        else None
    )
    car = None
    result = np.zeros((len(outputs), len(wanted)))
    for row, j in enumerate(outputs):
        if m.outputs[j].weighting is None:
            if car is None:  # every raw output shares the car's solves
                car = _Dynamics(
                    ss["A"],
                    dss["A"][wanted],
                    [ss["B"] @ w for w in columns],
                    [dss["B"][wanted] @ w for w in columns],
                    tau,
                )
            dynamics = car
            c, dc = car.row(ss["output_C"][j], dss["output_C"][wanted, j])
        else:
            dynamics, (c, dc) = _weighted(m, j, ss, dss, columns, wanted, tau)
        if tau is None:
            result[row] = _independent(dynamics, c, dc)
        else:
            result[row] = _delayed(dynamics, c, dc, d_tau)
    return result


def _kernel_name(m: Model, input_name: str) -> str:
    """The compiled gradient loop of an input: ``<model>_<input>_gradient``
    (templates/gradient_kernel.c.j2, and road_gradient_kernel.c.j2 for a delayed one)."""
    return _entry(m)["gradient"][input_name]


def _selection(
    m: Model, input_name: str, outputs: list[int], wanted: list[int], values: bool = False
) -> list[int]:
    """The compiled loop's results for ``outputs`` x ``wanted``: per output, the mean
    square (where ``values``) then a derivative per argument (the model's parameters,
    then the input's)."""
    road = m.delayed(input_name)
    stride = len(m.parameters) + (len(road.parameters) if road is not None else 0) + 1
    first = [0] if values else []
    return [j * stride + r for j in outputs for r in [*first, *(1 + k for k in wanted)]]


def point_gradient(
    m: Model,
    input_name: str,
    outputs: list[int],
    wanted: list[int],
    values: np.ndarray,
    own: dict[str, float],
    S0: float,
) -> tuple[np.ndarray, np.ndarray]:
    """The mean squares (outputs,) at one point and their derivatives (outputs,
    wanted), with the rules of :func:`gradient`, by one call of the compiled loop's
    one-point form.

    ``outputs`` are output indices, ``wanted`` indices into the model's parameter
    names followed by the input's own (``speed``); ``values`` the model's
    parameters in argument order.  For callers that evaluate one point many
    times (:mod:`halfcar.design`): no argument checks.
    """
    point = np.concatenate([np.asarray(values, dtype=np.float64), list(own.values()), [S0]])
    sel = _selection(m, input_name, outputs, wanted, values=True)
    found = np.empty(len(sel))
    kernel_point = getattr(lib, _kernel_name(m, input_name) + "_point")
    kernel_point(
        ffi.cast("const double *", point.ctypes.data),
        len(sel),
        ffi.new("int64_t[]", sel),
        ffi.cast("double *", found.ctypes.data),
    )
    found = found.reshape(len(outputs), len(wanted) + 1)
    mean_squares, result = found[:, 0].copy(), found[:, 1:].copy()
    if not np.isfinite(found).all():  # where the compiled route does not apply
        arguments = [np.array([v]) for v in values]
        mine = {k: np.array([v]) for k, v in own.items()}
        view = (mean_squares[:, None], result[:, None, :])
        _completed(m, input_name, outputs, wanted, arguments, mine, np.array([S0]), (1,), *view)
    return mean_squares, result


def _lyapunov(m: Model, input_name: str, outputs, wanted, values, own, S0: float) -> np.ndarray:
    """The derivatives at one point by the state-space route (Lyapunov, Sylvester and
    the exponential's adjoints): (outputs, wanted)."""
    names = [*m.parameter_names, *own]
    return 2.0 * np.pi * S0 * _point(m, input_name, outputs, wanted, values, own, names)


def _compiled_gradient(
    m: Model,
    input_name: str,
    outputs: list[int],
    wanted: list[int],
    arguments: list[np.ndarray],
    own: dict[str, np.ndarray],
    S0: np.ndarray,
    shape: tuple[int, ...],
    threads: int | None,
) -> tuple[np.ndarray, np.ndarray]:
    """The mean squares (outputs, points) and their derivatives (outputs, points,
    wanted) by the compiled loop over the broadcast ``shape``, as NaN at the points it
    does not take (outside the model, D not Hurwitz by its own pivots, a weighted
    output's pole terms that cancel under the road)."""
    points = int(np.prod(shape, dtype=np.int64))
    stride = len(wanted) + 1
    sel = _selection(m, input_name, outputs, wanted, values=True)
    out = np.empty((len(sel), *shape))
    kernel = getattr(lib, _kernel_name(m, input_name))
    dispatch.run(kernel, [*arguments, *own.values(), S0], shape, sel, out, points, 1, threads)
    found = out.reshape(len(outputs), stride, points)
    return found[:, 0, :], found[:, 1:, :].transpose(0, 2, 1).copy()


def _completed(
    m: Model,
    input_name: str,
    outputs: list[int],
    wanted: list[int],
    arguments: list[np.ndarray],
    own: dict[str, np.ndarray],
    S0: np.ndarray,
    shape: tuple[int, ...],
    values: np.ndarray,
    result: np.ndarray,
) -> None:
    """At the points the compiled loop did not take, the mean squares from the kernels
    and, where they are finite, the derivatives by the state-space route; where they
    are not, the derivatives are the mean squares (NaN or +inf).  In place."""
    missing = ~np.isfinite(values) | ~np.isfinite(result).all(axis=-1)
    columns = np.flatnonzero(missing.any(axis=0))
    if columns.size == 0:
        return
    points = int(np.prod(shape, dtype=np.int64))
    flat = [np.broadcast_to(a, shape).reshape(points)[columns] for a in arguments]
    own_flat = {k: np.broadcast_to(v, shape).reshape(points)[columns] for k, v in own.items()}
    densities = np.broadcast_to(S0, shape).reshape(points)[columns]
    names = [m.output_names[j] for j in outputs]
    params = dict(zip(m.parameter_names, flat, strict=True))
    exact = np.asarray(
        mean_square(m, input_name, names, densities, errors="ignore", **params, **own_flat)
    ).reshape(len(outputs), columns.size)
    values[:, columns] = exact
    for c, i in enumerate(columns):
        finite = np.isfinite(exact[:, c])
        result[~finite, i, :] = exact[~finite, c][:, None]
        rows = np.flatnonzero(finite & missing[:, i])
        if rows.size:
            point = np.array([a[c] for a in flat])
            mine = {k: float(v[c]) for k, v in own_flat.items()}
            chosen = [outputs[r] for r in rows]
            result[rows, i, :] = _lyapunov(
                m, input_name, chosen, wanted, point, mine, float(densities[c])
            )


def _wrt(m: Model, input_name: str, wrt) -> tuple[list[int], bool, list[str]]:
    """Indices of the ``wrt`` names among the model's parameters and the input's own."""
    road = m.delayed(input_name)
    own = [p.name for p in road.parameters] if road is not None else []
    names = list(m.parameter_names) + own
    if wrt is None:
        raise TypeError("gradient needs wrt: a parameter name or a sequence of them")
    indices, axis = select("parameter", tuple(names), wrt, m.name)
    return indices, axis, names


def gradient(
    model: str | Model,
    input: str,
    output: str | Sequence[str] | None = None,
    S0: ArrayLike = 1.0,
    *,
    wrt: str | Sequence[str],
    threads: int | None = None,
    errors: problems.Errors = "warn",
    **params: ArrayLike,
) -> np.ndarray:
    """Exact partial derivatives of :func:`halfcar.mean_square` with respect to ``wrt``.

    Parameters
    ----------
    model
        Model name (see :func:`halfcar.models`).
    input
        One input type or delayed input (``"road"``) by name.
    output
        An output name (its axis dropped), a sequence of names (an axis, in
        that order) or None (every output).
    S0
        Two-sided spectral density of the input velocity per rad/s, as for
        :func:`halfcar.mean_square`; broadcasts like a parameter.
    wrt
        A parameter name (its axis dropped) or a sequence of them (a last
        axis, in that order).  Under a delayed input its own parameters
        (``speed``) are valid too.
    threads
        Threads to use, as for :func:`halfcar.mean_square` (default: every core,
        for grids large enough to share).
    errors
        What to do about NaN and +inf mean squares, as for
        :func:`halfcar.mean_square`.
    **params
        The model's parameters, as for :func:`halfcar.mean_square`.

    Returns
    -------
    numpy.ndarray
        ``d(mean square) / d(parameter)`` in the output's unit squared per
        the parameter's unit, of shape ``(outputs, *broadcast shape, wrt)``
        with the axes of single names dropped.  Where the mean square is NaN
        (outside the model) every derivative is NaN; where it is +inf (not
        asymptotically stable, or a white input fed through) every
        derivative is +inf: there is no finite mean square to differentiate.

    Raises
    ------
    ValueError, TypeError
        As :func:`halfcar.mean_square`; also an unknown name in ``wrt`` or an
        input that is not one name.
    """
    m = find_model(model)
    problems.check_errors(errors)
    if not isinstance(input, str):
        raise TypeError(f"gradient takes one input by name, got {input!r}")
    wanted, wrt_axis, names = _wrt(m, input, wrt)
    output_indices, output_axis = select("output", m.output_names, output, m.name)
    output_names = [m.output_names[j] for j in output_indices]
    rest = dict(params)
    given = own_parameters(m, [input], rest)
    point = _point_values(m, rest, S0)
    if point is not None and all(type(v) in (float, int, np.float64) for v in given.values()):
        # one point of plain numbers: the compiled loop's one-point form, no arrays
        own_point = {k: float(v) for k, v in given.items()}
        values, result = point_gradient(
            m, input, output_indices, wanted, np.array(point[:-1]), own_point, point[-1]
        )
        shape: tuple[int, ...] = ()
    else:
        own = {k: as_float64(k, v) for k, v in given.items()}
        named = resolve_parameters(m, rest)
        arguments = [a for _, a in named]
        S0_array = as_float64("S0", S0) + 0.0
        shape = broadcast_shape([*named, *own.items(), ("S0", S0_array)])
        case = (m, input, output_indices, wanted, arguments, own, S0_array, shape)
        values, result = _compiled_gradient(*case, threads)
        _completed(*case, values, result)
    if not np.isfinite(values).all():
        # the kernels' own warning or error for the NaN and +inf mean squares
        mean_square(m, input, output_names, S0, errors=errors, **params)
    return _shaped(result.reshape(len(output_names), *shape, len(wanted)), output_axis, wrt_axis)


def _shaped(result: np.ndarray, output_axis: bool, wrt_axis: bool) -> np.ndarray:
    """(outputs, *shape, wrt) with the axes of single names dropped."""
    if not wrt_axis:
        result = result[..., 0]
    if not output_axis:
        result = result[0]
    return result[()] if result.ndim == 0 else result
