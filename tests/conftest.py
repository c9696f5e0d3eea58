"""Shared fixtures: Table 2's car, the paper's damping cases, random cars."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from reference_models import TABLE2

import halfcar
from derive import step_cache
from derive.declaration import Model
from derive.derivation import DerivedModel, derive_model

__all__ = ["TABLE2", "PAPER_DAMPING", "derived_model", "half_car"]


_DERIVED: dict[str, DerivedModel] = {}


def derived_model(declaration: Model) -> DerivedModel:
    """``derive_model(declaration)``, derived once per test session (order 8 takes seconds).

    Through the session's step cache (:func:`derive_caches`), so the regeneration
    tests' copies of the tree find it derived too, and it them.
    """
    key = declaration.definition_hash()
    if key not in _DERIVED:
        compute = lambda: derive_model(declaration)  # noqa: E731
        _DERIVED[key] = step_cache.cached("derivation", declaration, compute)
    return _DERIVED[key]


# The paper's damping cases (Section 2), typed in: passive c_s, and
# semi-active c_on = 2.2 c_s, c_off = 0.2 c_s, the same front and rear.
# The seed's four outputs of half_car_2dof (the paper's Section 2), before the
# ISO 2631-1 weighted ones the model also declares.
SEED_OUTPUTS = ["heave_velocity", "pitch_velocity", "front_deflection", "rear_deflection"]


def raw_outputs(model: str) -> list[str]:
    """The outputs of ``model`` no ISO 2631-1 weighting follows, in the model's order."""
    return [y.name for y in halfcar.model(model).outputs if y.weighting is None]


PAPER_DAMPING = {
    "passive_light": (196.0, 196.0),
    "passive_typical": (980.0, 980.0),
    "passive_heavy": (3920.0, 3920.0),
    "semi_active_light": (431.2, 39.2),
    "semi_active_typical": (2156.0, 196.0),
    "semi_active_heavy": (8624.0, 784.0),
}


def half_car(case: str, **overrides: float) -> dict[str, float]:
    """Table 2's car with one of the paper's damping cases."""
    c_on, c_off = PAPER_DAMPING[case]
    params = dict(TABLE2, c_on1=c_on, c_off1=c_off, c_on2=c_on, c_off2=c_off)
    params.update(overrides)
    return params


def _seed(folder: Path) -> None:
    """Copy the user's derivation steps and compiled objects into the session's cache,
    once per run (the first worker, under a lock; a lock file marks it done).

    Both caches are keyed by the SHA-256 of everything their entries depend on
    (derive/step_cache.py, derive/build_cache.py), so a copied entry is used
    only where it is exactly what would be computed: a seed changes no result,
    only how much of a run's deriving and compiling is repeated.  Without a
    user's cache (a new machine) the session computes everything itself."""
    import fcntl
    import shutil

    from derive import step_cache

    with open(folder / ".seed.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        marker = folder / ".seeded"
        if marker.exists():
            return
        for kind in ("derive", "objects"):
            mine = step_cache.folder(kind)
            if mine is not None and mine.is_dir() and mine.resolve() != (folder / kind).resolve():
                shutil.copytree(mine, folder / kind, dirs_exist_ok=True)
        marker.touch()


@pytest.fixture(scope="session", autouse=True)
def derive_caches(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One cache folder for the session (derive.step_cache, derive.build_cache), never the
    user's own.

    The regeneration tests derive and build the same things many times over in
    copies of the tree; each distinct derivation step and build is done once.
    Set in the environment, so `python -m derive` in a subprocess uses it too.
    Under pytest-xdist every worker of the run shares it (the caches write each
    entry atomically), so a model derived or an object compiled by one worker
    is not redone by the other.
    """
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the run's folder, above each worker's own
    folder = base / "halfcar-cache"
    folder.mkdir(exist_ok=True)
    _seed(folder)
    previous = os.environ.get("HALFCAR_CACHE")
    os.environ["HALFCAR_CACHE"] = str(folder)
    yield folder
    if previous is None:
        del os.environ["HALFCAR_CACHE"]
    else:
        os.environ["HALFCAR_CACHE"] = previous


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20090624)


@pytest.fixture(scope="session")
def half_car_model() -> halfcar.Model:
    return halfcar.model("half_car_2dof")


@pytest.fixture(scope="session")
def warm_objects(derive_caches: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The session's object cache holding every object of the committed tree, compiled once.

    The tests that build copies of the tree then take the shipped models'
    objects from the cache instead of each compiling them; the first worker to
    ask builds under a lock while the others wait, so no object is compiled
    twice at once.  Returns the cache folder.
    """
    import fcntl
    import shutil
    import subprocess
    import sys

    root = Path(__file__).resolve().parent.parent
    marker = derive_caches / ".objects-warm"
    with open(derive_caches / ".objects.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not marker.exists():
            copy = tmp_path_factory.mktemp("warm-objects")
            for name in ("derive", "templates", "generated", "csrc"):
                shutil.copytree(
                    root / name, copy / name, ignore=shutil.ignore_patterns("__pycache__")
                )
            (copy / "halfcar").mkdir()
            result = subprocess.run(
                [sys.executable, "-m", "derive"],
                cwd=copy,
                capture_output=True,
                text=True,
                timeout=900,
            )
            assert result.returncode == 0, result.stdout + result.stderr
            marker.touch()
    return derive_caches
