# Only the compiled extension lives here; everything else is in pyproject.toml.
import importlib.util
from pathlib import Path

from setuptools import setup

# The build script is a file, not a package: loaded by path, as cffi_modules loads it.
_spec = importlib.util.spec_from_file_location(
    "halfcar_build_extension", Path(__file__).resolve().parent / "csrc" / "build_extension.py"
)
_build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_build)

setup(
    cffi_modules=["csrc/build_extension.py:setuptools_ffibuilder"],
    cmdclass={"build_ext": _build.ParallelBuildExt},
)
