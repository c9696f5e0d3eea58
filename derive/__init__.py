"""Derivation stage of halfcar-rms: models -> coefficients -> generated C.

Needs SymPy and Jinja2, and only to regenerate; the runtime package
``halfcar`` never imports it.  Run ``python -m derive`` after editing a model
in ``derive/models/`` or a template in ``templates/``.
"""
