"""halfcar: exact mean-square ride responses of suspension models, compiled.

The kernels are generated from SymPy derivations of each model (``derive/``)
and compiled with cffi; this package only loads and calls them, and imports
neither SymPy nor Jinja2.

>>> import halfcar
>>> halfcar.models()
('half_car_2dof', 'quarter_car_1dof')
>>> halfcar.rms("half_car_2dof", "heave", "heave_velocity",
...             c_on1=980, c_off1=980, c_on2=980, c_off2=980)  # doctest: +ELLIPSIS
np.float64(...)
"""

from halfcar.catalogue import Model, Parameter, model, models
from halfcar.evaluate import coefficients, mean_square, rms
from halfcar.parameterisation import paper_parameters

__all__ = [
    "Model",
    "Parameter",
    "coefficients",
    "mean_square",
    "model",
    "models",
    "paper_parameters",
    "rms",
]
