"""Reproduction of Ihsan et al. (2009): figures, data, summary and report.

Needs matplotlib and scipy (``pip install 'halfcar-rms[paper]'``); imported
only by ``halfcar paper``, never by ``import halfcar``.
"""

from halfcar.paper.reproduce import reproduce

__all__ = ["reproduce"]
