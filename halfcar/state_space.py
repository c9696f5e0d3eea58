"""A model's state space at one parameter point, from its compiled ``<model>_state_space``.

What the time-domain simulator discretises and :mod:`halfcar.frequency_response`
evaluates ``H(jw)`` from; the matrices are those the derivation found
(``derive/simulation_context.py``), filled in C at the point.  Needs numpy only.
"""

from __future__ import annotations

import numpy as np

from halfcar.catalogue import Model
from halfcar.compiled import MANIFEST, ffi, lib


def _entry(m: Model) -> dict:
    return MANIFEST["models"][m.name]


def simulated_outputs(m: Model) -> list[str]:
    """The outputs the simulation gives: every unweighted one (``C`` rows of the states).

    ISO 2631-1 weighted outputs are not simulated: their filters have states
    the simulator does not carry; their exact mean squares come from
    :func:`halfcar.mean_square`.
    """
    return list(_entry(m)["simulation"]["outputs"])


def state_space(m: Model, values: np.ndarray) -> dict[str, np.ndarray]:
    """The model's matrices at one parameter point (``values`` in argument order).

    Returns ``A`` (n x n), ``B`` (n x physical inputs), ``C`` (simulated
    outputs x n), per damper the rows ``corner``, ``deflection``, ``relative``
    (d x n) and ``relative_input`` (d x physical inputs), and for every output
    its raw response ``y = output_C x + output_D u`` (a weighted output's
    before the weighting).
    """
    entry = _entry(m)
    sim = entry["simulation"]
    n, n_in, n_out, d = m.order, sim["n_inputs"], sim["n_outputs"], len(sim["dampers"])
    shapes = {
        "A": (n, n),
        "B": (n, n_in),
        "C": (n_out, n),
        "corner": (d, n),
        "deflection": (d, n),
        "relative": (d, n),
        "relative_input": (d, n_in),
        "output_C": (len(m.outputs), n),
        "output_D": (len(m.outputs), n_in),
    }
    arrays = {name: np.zeros(shape) for name, shape in shapes.items()}
    params = np.ascontiguousarray(values, dtype=np.float64)
    function = getattr(lib, sim["state_space"])
    pointers = [ffi.cast("double *", a.ctypes.data) for a in arrays.values()]
    function(ffi.cast("const double *", params.ctypes.data), *pointers)
    return arrays


def physical_inputs(m: Model) -> list[str]:
    """The names of the model's physical inputs, the columns of ``B``."""
    return [u["name"] for u in _entry(m)["inputs"]]
