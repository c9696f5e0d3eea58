"""A new model, end to end: one declaration file and a line in the models list, nothing else.

In a scratch copy of the tree the test writes a model none of the shipped
ones is (a tractor corner: the axle on its tyre, a suspended cab with
semi-active dampers, the driver on a seat suspension), runs ``python -m
derive``, which builds it, imports the result, and runs ``halfcar rms`` and
``halfcar ride`` on it.  One output is checked against a Lyapunov solve of
matrices typed in here from the equations, the static tyre load against
gravity on the three masses, and the build against the promise that a new
model compiles only its own sources and the files that list every model.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import solve_continuous_lyapunov

ROOT = Path(__file__).resolve().parent.parent
TREE = ("derive", "templates", "generated", "csrc", "halfcar")

DECLARATION = '''"""A tractor corner: the axle on its tyre, a suspended cab, a seat suspension."""

from derive.declaration import (
    Case, Damper, InputType, Mass, Model, Output, Parameter, PhysicalInput, State, Tyre
)
from derive.weightings import weighted

SEAT = Output("seat_acceleration", "dot(x5)", r"\\dot{x}_5", "m/s^2", "driver's acceleration")

MODEL = Model(
    name="tractor_cab_3dof",
    title="Tractor corner with a suspended cab and a seat suspension",
    source="a test of the project's pipeline",
    order=6,
    parameters=(
        Parameter("m_a", "m_a", "kg", "axle and chassis mass", 800.0, "positive"),
        Parameter("k_t", "k_t", "N/m", "tyre stiffness", 400000.0),
        Parameter("m_c", "m_c", "kg", "cab mass", 400.0, "positive"),
        Parameter("k_c", "k_c", "N/m", "cab suspension stiffness", 40000.0),
        Parameter("c_on", "c_{on}", "N s/m", "cab skyhook on-state damping", None, "nonnegative"),
        Parameter("c_off", "c_{off}", "N s/m", "cab off-state damping", None, "nonnegative"),
        Parameter("m_p", "m_p", "kg", "driver mass", 75.0, "positive"),
        Parameter("k_p", "k_p", "N/m", "seat suspension stiffness", 30000.0),
        Parameter("c_p", "c_p", "N s/m", "seat suspension damping", 800.0, "nonnegative"),
    ),
    states=(
        State("x1", "x_1", "m/s", "axle vertical velocity"),
        State("x2", "x_2", "m", "tyre deflection"),
        State("x3", "x_3", "m/s", "cab vertical velocity"),
        State("x4", "x_4", "m", "cab suspension deflection"),
        State("x5", "x_5", "m/s", "driver vertical velocity"),
        State("x6", "x_6", "m", "seat suspension deflection"),
    ),
    inputs=(PhysicalInput("v_in", "v_{in}", "m/s", "road velocity under the tyre"),),
    input_types=(InputType("road", "the road under the tyre", {"v_in": 1}),),
    outputs=(
        Output("cab_velocity", "x3", "x_3", "m/s", "cab vertical velocity"),
        SEAT,
        weighted(SEAT, "Wk"),
        Output("cab_deflection", "x4", "x_4", "m", "cab suspension deflection"),
        Output("tyre_load", "k_t*x2", "F_t", "N", "dynamic tyre force"),
    ),
    definitions={"F": "k_c*x4 + c_on*x3 - c_off*x1", "Fp": "k_p*x6 + c_p*(x5 - x3)"},
    equations=(
        "m_a*dot(x1) = F - k_t*x2",
        "dot(x2) = x1 - v_in",
        "m_c*dot(x3) = -F + Fp",
        "dot(x4) = x3 - x1",
        "m_p*dot(x5) = -Fp",
        "dot(x6) = x5 - x3",
    ),
    cases=(Case("semi_active", "c_on 3000, c_off 300 N s/m", {"c_on": 3000.0, "c_off": 300.0}),),
    dampers=(
        Damper("cab", "c_on", "c_off", corner_velocity="x3", deflection="x4",
               spring="k_c", travel="cab_deflection"),
    ),
    masses=(Mass("axle", "m_a", "x1"), Mass("cab", "m_c", "x3"), Mass("driver", "m_p", "x5")),
    tyres=(Tyre("axle", "tyre_load"),),
    comfort="seat_acceleration_wk",
    road="road",
)
'''

CAR = {"m_a": 800.0, "k_t": 4e5, "m_c": 400.0, "k_c": 4e4, "c_on": 3000.0, "c_off": 300.0}
CAR |= {"m_p": 75.0, "k_p": 3e4, "c_p": 800.0}


def typed_in_mean_squares(p: dict, S0: float) -> dict[str, float]:
    """The cab deflection's and tyre load's mean squares from matrices typed in here."""
    ma, kt, mc, kc, con, coff = (p[k] for k in ("m_a", "k_t", "m_c", "k_c", "c_on", "c_off"))
    mp, kp, cp = p["m_p"], p["k_p"], p["c_p"]
    dF = np.array([-coff, 0, con, kc, 0, 0])  # F = k_c x4 + c_on x3 - c_off x1
    dFp = np.array([0, 0, -cp, 0, cp, kp])  # Fp = k_p x6 + c_p (x5 - x3)
    A = np.zeros((6, 6))
    A[0] = (dF - kt * np.eye(6)[1]) / ma
    A[1, 0] = 1.0
    A[2] = (-dF + dFp) / mc
    A[3, 2], A[3, 0] = 1.0, -1.0
    A[4] = -dFp / mp
    A[5, 4], A[5, 2] = 1.0, -1.0
    b = np.array([0.0, -1.0, 0, 0, 0, 0])
    X = solve_continuous_lyapunov(A, -np.outer(b, b))
    rows = {"cab_deflection": np.eye(6)[3], "tyre_load": kt * np.eye(6)[1]}
    return {name: 2 * np.pi * S0 * float(c @ X @ c) for name, c in rows.items()}


def run(root: Path, *argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(root))
    return subprocess.run(
        [sys.executable, *argv], cwd=root, env=env, capture_output=True, text=True, timeout=600
    )


@pytest.fixture
def scratch(tmp_path: Path, warm_objects: Path) -> Path:
    """A copy of the tree whose extension is built there from the session's object cache."""
    for name in TREE:
        shutil.copytree(ROOT / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    for built in (tmp_path / "halfcar").glob("_kernels*.so"):
        built.unlink()
    # Built anew here, so that the shipped models' objects are in the object cache.
    result = run(tmp_path, "-m", "derive")
    assert result.returncode == 0, result.stdout + result.stderr
    return tmp_path


def compiled_objects(stdout: str) -> tuple[int, int]:
    found = re.search(r"compiled (\d+) of (\d+) objects", stdout)
    assert found, stdout
    return int(found.group(1)), int(found.group(2))


def test_a_new_model_works_everywhere_with_one_file_and_the_models_list(scratch: Path) -> None:
    (scratch / "derive" / "models" / "tractor_cab_3dof.py").write_text(DECLARATION)
    listing = scratch / "derive" / "models" / "__init__.py"
    text = listing.read_text()
    text = text.replace(
        "\n\nMODELS", "\nfrom derive.models.tractor_cab_3dof import MODEL as TRACTOR\n\nMODELS", 1
    )
    listing.write_text(text.replace("\n)\n", "\n    TRACTOR,\n)\n"))

    result = run(scratch, "-m", "derive")
    assert result.returncode == 0, result.stdout + result.stderr
    compiled, total = compiled_objects(result.stdout)
    # Its kernel, gradient kernel, state space and document (its order's
    # gradient algorithms are the shipped models' already); documents.c and
    # manifest.c, which list every model; the cffi module, which wraps every
    # entry point.
    assert compiled == 7, result.stdout

    code = (
        "import json, halfcar; print(json.dumps(halfcar.mean_square('tractor_cab_3dof', "
        "'road', ['cab_deflection', 'tyre_load'], S0=0.4, "
        f"**{CAR!r}).tolist()))"
    )
    computed = run(scratch, "-c", code)
    assert computed.returncode == 0, computed.stderr
    reference = typed_in_mean_squares(CAR, 0.4)
    np.testing.assert_allclose(json.loads(computed.stdout), list(reference.values()), rtol=1e-10)

    # Its exact gradient, against central differences of the typed-in mean squares.
    wrt = ["c_on", "k_c", "m_p"]
    code = (
        "import json, halfcar; print(json.dumps(halfcar.gradient('tractor_cab_3dof', "
        f"'road', ['cab_deflection', 'tyre_load'], 0.4, wrt={wrt!r}, **{CAR!r}).tolist()))"
    )
    computed = run(scratch, "-c", code)
    assert computed.returncode == 0, computed.stderr
    for k, name in enumerate(wrt):
        step = 1e-6 * CAR[name]
        up = typed_in_mean_squares({**CAR, name: CAR[name] + step}, 0.4)
        down = typed_in_mean_squares({**CAR, name: CAR[name] - step}, 0.4)
        slopes = [(up[y] - down[y]) / (2 * step) for y in up]
        found = [row[k] for row in json.loads(computed.stdout)]
        np.testing.assert_allclose(found, slopes, rtol=1e-6)

    rms = run(scratch, "-m", "halfcar", "rms", "tractor_cab_3dof", "--road", "C")
    assert rms.returncode == 0, rms.stderr
    assert "seat_acceleration_wk" in rms.stdout and "ISO 2631-1 comfort" in rms.stdout

    ride = run(
        scratch,
        "-m",
        "halfcar",
        "ride",
        "tractor_cab_3dof",
        "--road",
        "C",
        "--speed",
        "20",
        "--json",
    )
    assert ride.returncode == 0, ride.stderr
    report = json.loads(ride.stdout)
    assert report["outputs"]["comfort"] == "seat_acceleration_wk"
    for column in report["columns"].values():
        assert column["static_load"]["axle"] == pytest.approx(9.81 * (800 + 400 + 75), rel=1e-12)
        assert column["travel"]["cab"]["rms"][0] > 0
