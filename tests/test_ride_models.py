"""The ride models on tyres (docs/model.md) against independent references.

quarter_car_2dof (order 4, paper Eq. 16) and half_car_4dof (order 8,
Astrom's recursion): random cars over the issue's wide domain against a
50-digit Lyapunov solve of state matrices typed in from docs/model.md, the
textbook passive-deflection result, the rigid-wheel limit, a truck and a
1:10 scale model, and the general routine against Eq. 16 on the same points.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import replace
from fractions import Fraction
from math import prod
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from conftest import TABLE2, derived_model, raw_outputs
from reference_ride import HALF_CAR_4DOF, mean_squares, random_cars

import halfcar
from derive.models import HALF_CAR_2DOF, QUARTER_CAR_1DOF, QUARTER_CAR_2DOF
from halfcar.compiled import ffi, lib

ROOT = Path(__file__).resolve().parent.parent
TOLERANCE = {"quarter_car_2dof": 1e-12, "half_car_4dof": 1e-11}


def _reference(model: str, cars: dict[str, np.ndarray]) -> np.ndarray:
    points = len(next(iter(cars.values())))
    return np.stack(
        [mean_squares(model, {k: float(v[i]) for k, v in cars.items()}) for i in range(points)],
        axis=-1,
    )


def _relative(computed: np.ndarray, reference: np.ndarray) -> np.ndarray:
    return np.abs(computed - reference) / reference


@pytest.mark.parametrize("model, size", [("quarter_car_2dof", 150), ("half_car_4dof", 12)])
def test_random_cars_over_the_wide_domain_match_50_digits(model: str, size: int) -> None:
    cars = random_cars(model, np.random.default_rng(2026), size)
    S0 = np.random.default_rng(1).uniform(0.1, 10.0, size)
    computed = halfcar.mean_square(model, None, raw_outputs(model), S0=S0, **cars)
    errors = _relative(computed, S0 * _reference(model, cars))
    worst = np.unravel_index(np.argmax(errors), errors.shape)
    assert errors.max() <= TOLERANCE[model], f"worst {errors[worst]:.3g} at {worst}"


def test_passive_quarter_car_deflection_is_the_textbook_result() -> None:
    # pi S0 (m_s + m_u) / c whatever the springs (docs/model.md).
    rng = np.random.default_rng(3)
    m_s, m_u = rng.uniform(100, 2000, 50), rng.uniform(10, 200, 50)
    k_s, k_t, c = rng.uniform(5e3, 1e5, 50), rng.uniform(5e4, 1e6, 50), rng.uniform(100, 1e4, 50)
    computed = halfcar.mean_square(
        "quarter_car_2dof",
        "road",
        "suspension_deflection",
        S0=0.5,
        m_s=m_s,
        m_u=m_u,
        k_s=k_s,
        k_t=k_t,
        c_on=c,
        c_off=c,
    )
    np.testing.assert_allclose(computed, np.pi * 0.5 * (m_s + m_u) / c, rtol=1e-12, atol=0)


def test_rigid_massless_wheels_tend_to_the_seed_half_car() -> None:
    damping = {"c_on1": 2156.0, "c_off1": 196.0, "c_on2": 980.0, "c_off2": 980.0}
    shared = raw_outputs("half_car_2dof")
    seed = halfcar.mean_square("half_car_2dof", None, shared, **TABLE2, **damping)
    gaps = []
    for scale in (1e-1, 1e-3, 1e-5):
        wheels = {"m_u1": 40.0 * scale, "m_u2": 40.0 * scale}
        wheels |= {"k_t1": 175000.0 / scale, "k_t2": 175000.0 / scale}
        tyred = halfcar.mean_square("half_car_4dof", None, shared, **TABLE2, **wheels, **damping)
        gaps.append(np.max(np.abs(tyred - seed) / seed))
    assert gaps[0] > 10 * gaps[1] > 100 * gaps[2]
    assert gaps[2] <= 1e-4


# A 10 t truck on stiff tyres, and a Froude-scaled 1:10 model of Table 2's car
# (lengths / 10, masses / 1000, inertia / 1e5, springs / 100, dampers / 10^1.5).
TRUCK = {
    "m_s": 10000.0,
    "I_yy": 60000.0,
    "k_s1": 4.0e5,
    "k_s2": 6.0e5,
    "l_f": 2.2,
    "l_r": 2.8,
    "m_u1": 700.0,
    "m_u2": 1000.0,
    "k_t1": 2.0e6,
    "k_t2": 2.0e6,
    "c_on1": 6.0e4,
    "c_off1": 1.5e4,
    "c_on2": 3.0e4,
    "c_off2": 3.0e4,
}
_FROUDE = {"m": 1e-3, "I": 1e-5, "k": 1e-2, "l": 1e-1, "c": 10**-2.5}
SCALE_MODEL = {
    name: value * _FROUDE["I" if name == "I_yy" else name[0]]
    for name, value in {
        **HALF_CAR_4DOF,
        "c_on1": 2156.0,
        "c_off1": 196.0,
        "c_on2": 2156.0,
        "c_off2": 196.0,
    }.items()
}


@pytest.mark.parametrize("car", [TRUCK, SCALE_MODEL], ids=["truck", "scale_model"])
def test_a_truck_and_a_scale_model_are_finite_and_right(car: dict) -> None:
    computed = halfcar.mean_square(
        "half_car_4dof", None, raw_outputs("half_car_4dof"), errors="raise", **car
    )
    reference = mean_squares("half_car_4dof", car)
    assert np.all(np.isfinite(computed))
    np.testing.assert_allclose(computed, reference, rtol=1e-11, atol=0)
    quarter = {
        "m_s": car["m_s"] * car["l_r"] / (car["l_f"] + car["l_r"]),
        "m_u": car["m_u1"],
        "k_s": car["k_s1"],
        "k_t": car["k_t1"],
        "c_on": car["c_on1"],
        "c_off": car["c_off1"],
    }
    np.testing.assert_allclose(
        halfcar.mean_square(
            "quarter_car_2dof", None, raw_outputs("quarter_car_2dof"), errors="raise", **quarter
        ),
        mean_squares("quarter_car_2dof", quarter),
        rtol=1e-12,
        atol=0,
    )


def test_admissible_range_covers_every_realistic_magnitude() -> None:
    for name in halfcar.models():
        low, high = halfcar.model(name).magnitude_range
        assert low <= 1e-3 and high >= 1e7, name


def _float_coefficients(derived, point: dict[str, float]):
    """d and every pair's e at ``point``, exact rationals rounded once to float."""
    symbols = derived.state_space.parameters
    exact = sp.lambdify(
        symbols,
        [list(derived.transfer.d), [list(derived.transfer.e[p]) for p in derived.pairs]],
        modules=[{}],
    )
    d, e = exact(*[Fraction(point[str(s)]) for s in symbols])
    return [float(x) for x in d], {
        pair: [float(x) for x in coefs] for pair, coefs in zip(derived.pairs, e, strict=True)
    }


@pytest.mark.parametrize("declaration", [HALF_CAR_2DOF, QUARTER_CAR_2DOF], ids=lambda m: m.name)
def test_general_routine_equals_eq16_at_order_4(declaration) -> None:
    derived = derived_model(declaration)
    model = declaration.name
    cars = random_cars(model, np.random.default_rng(8), 20) if model != "half_car_2dof" else None
    if cars is None:
        from reference_models import random_half_cars

        cars = random_half_cars(np.random.default_rng(8), 20)
    pairs = derived.unweighted_pairs
    eq16 = halfcar.mean_square(model, None, raw_outputs(model), **cars).reshape(len(pairs), -1)
    for i in range(20):
        d, e = _float_coefficients(derived, {k: float(v[i]) for k, v in cars.items()})
        for k, pair in enumerate(pairs):
            general = lib.halfcar_integral(4, ffi.new("double[]", d), ffi.new("double[]", e[pair]))
            assert general == pytest.approx(eq16[k, i], rel=1e-12, abs=0)


def test_general_routine_verdicts() -> None:
    def integral(d, e):
        return lib.halfcar_integral(len(d) - 1, ffi.new("double[]", d), ffi.new("double[]", e))

    assert integral([1.0, 1.0], [1.0]) == pytest.approx(np.pi, rel=1e-15)  # 1/(s+1)
    assert integral([1.0, 0.0, 1.0], [1.0, 0.0]) == np.inf  # undamped
    assert integral([1.0, -1.0, 1.0], [1.0, 0.0]) == np.inf  # unstable
    assert np.isnan(integral([1.0, 1.0, 1e300], [1.0, 0.0]))  # beyond the kernels' bound
    assert np.isnan(lib.halfcar_integral(33, ffi.new("double[]", 34), ffi.new("double[]", 33)))
    # Order 24, poles -1..-24, N = 1: with H = sum_k r_k / (s + k),
    # integral |H(jw)|^2 dw = 2 pi sum_(k,l) r_k r_l / (k + l), in exact rationals.
    poles = range(1, 25)
    r = {k: Fraction(1, prod(j - k for j in poles if j != k)) for k in poles}
    exact = 2 * np.pi * float(sum(r[k] * r[m] / (k + m) for k in poles for m in poles))
    d = [1.0]
    for k in poles:  # D(s) = prod (s + k), highest power first, exact in doubles
        d = [a + k * b for a, b in zip([*d, 0.0], [0.0, *d], strict=True)]
    assert integral(d, [1.0] + [0.0] * 23) == pytest.approx(exact, rel=1e-12)


GCC = shutil.which("gcc")


def _order_5_with_awkward_names():
    """quarter_car_2dof plus a first-order lag of the body velocity (order 5, so the
    Astrom kernels), its parameters named like the templates' locals."""
    return replace(
        QUARTER_CAR_2DOF,
        name="awkward",
        order=5,
        states=(*QUARTER_CAR_2DOF.states, replace(QUARTER_CAR_2DOF.states[0], name="x5")),
        equations=(*QUARTER_CAR_2DOF.equations, "dot(x5) = fallback*(x1 - x5)"),
        parameters=(
            *QUARTER_CAR_2DOF.parameters,
            replace(QUARTER_CAR_2DOF.parameters[0], name="fallback", domain="real"),
        ),
        outputs=(
            *QUARTER_CAR_2DOF.outputs,
            replace(QUARTER_CAR_2DOF.outputs[0], name="lagged_velocity", expression="x5"),
        ),
        cases=(),
    )


@pytest.mark.skipif(
    GCC is None and not os.environ.get("CI"), reason="needs gcc (CI has it: the install compiles)"
)
@pytest.mark.parametrize(
    "declaration, names",
    [
        (QUARTER_CAR_1DOF, {"m_s": "d", "k_s": "i", "c_on": "scale", "c_off": "w1"}),
        (
            _order_5_with_awkward_names(),
            {"m_s": "d", "k_s": "i", "c_on": "routh", "k_t": "status", "m_u": "numerator0"},
        ),
    ],
    ids=["closed_form", "astrom"],
)
def test_parameters_named_like_template_locals_compile(declaration, names, tmp_path) -> None:
    from derive.derivation import derive_model
    from derive.kernel_context import model_context
    from derive.render import environment, header_model

    def renamed(text: str) -> str:
        scope = {n: sp.Symbol(n) for n in names} | {"dot": sp.Function("dot")}
        expr = sp.sympify(text, locals=scope)
        return str(expr.xreplace({sp.Symbol(a): sp.Symbol(b) for a, b in names.items()}))

    model = replace(
        declaration,
        parameters=tuple(
            replace(p, name=names.get(p.name, p.name)) for p in declaration.parameters
        ),
        definitions={k: renamed(v) for k, v in declaration.definitions.items()},
        equations=tuple(
            " = ".join(renamed(side) for side in eq.split("=")) for eq in declaration.equations
        ),
        outputs=tuple(replace(y, expression=renamed(y.expression)) for y in declaration.outputs),
        cases=(),
        dampers=tuple(
            replace(
                d,
                c_on=names.get(d.c_on, d.c_on),
                c_off=names.get(d.c_off, d.c_off),
                spring=names.get(d.spring, d.spring),
            )
            for d in declaration.dampers
        ),
        masses=tuple(
            replace(w, parameter=names.get(w.parameter, w.parameter)) for w in declaration.masses
        ),
    )
    derived = derive_model(model)
    assert derived.closed_form == (declaration.order <= 4)
    env = environment()
    header = env.get_template("model_header.h.j2").render(m=header_model(derived))
    (tmp_path / f"{model.name}.h").write_text(header)
    kernel = env.get_template("model_kernel.c.j2").render(**model_context(derived))
    (tmp_path / f"{model.name}.c").write_text(kernel)
    command = [GCC, "-std=c99", "-fsyntax-only", "-Wall", f"-I{ROOT / 'csrc'}", f"-I{tmp_path}"]
    run = subprocess.run(
        [*command, str(tmp_path / f"{model.name}.c")], capture_output=True, text=True
    )
    assert run.returncode == 0 and "error" not in run.stderr, run.stderr[-3000:]
