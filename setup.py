# Only the compiled extension lives here; everything else is in pyproject.toml.
from setuptools import setup

setup(cffi_modules=["csrc/build_extension.py:setuptools_ffibuilder"])
