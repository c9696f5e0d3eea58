"""halfcar: exact mean-square ride responses of suspension models, compiled.

The kernels are generated from SymPy derivations of each model (``derive/``)
and compiled with cffi; this package only loads and calls them, and imports
neither SymPy nor Jinja2.

>>> import halfcar
>>> halfcar.models()
('half_car_2dof', 'quarter_car_1dof', 'quarter_car_2dof', 'half_car_4dof', 'quarter_car_3dof')
>>> halfcar.rms("half_car_2dof", "heave", "heave_velocity",
...             c_on1=980, c_off1=980, c_on2=980, c_off2=980)  # doctest: +ELLIPSIS
np.float64(...)
"""

from halfcar import comfort, frequency_response, road
from halfcar.catalogue import Model, Parameter, model, models
from halfcar.evaluate import coefficients, mean_square, rms
from halfcar.parameterisation import paper_parameters

# Sweeps need xarray (and dask), simulation and design scipy and xarray: imported on first
# use, so that `import halfcar` stays fast and works without them.
_LAZY = {
    "sweep": "halfcar.sweeps",
    "axis": "halfcar.sweeps",
    "simulate": "halfcar.simulation",
    "gradient": "halfcar.mean_square_gradient",
    "optimize": "halfcar.design",
    "pareto": "halfcar.pareto_front",
}
_EXTRA = {
    "halfcar.sweeps": "sweep",
    "halfcar.simulation": "simulate",
    "halfcar.mean_square_gradient": "design",
    "halfcar.design": "design",
    "halfcar.pareto_front": "design",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        try:
            module = importlib.import_module(_LAZY[name])
        except ModuleNotFoundError as exc:
            from halfcar.extras import install_hint, needs

            if not needs(_EXTRA[_LAZY[name]], exc.name):
                raise
            raise ImportError(
                f"halfcar.{name} needs {exc.name}, which is not installed: "
                + install_hint(_EXTRA[_LAZY[name]])
            ) from None
        return getattr(module, name)
    raise AttributeError(f"module 'halfcar' has no attribute {name!r}")


__all__ = [
    "Model",
    "Parameter",
    "axis",
    "coefficients",
    "comfort",
    "frequency_response",
    "gradient",
    "mean_square",
    "model",
    "models",
    "optimize",
    "paper_parameters",
    "pareto",
    "rms",
    "road",
    "simulate",
    "sweep",
]
