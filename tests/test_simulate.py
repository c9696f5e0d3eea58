"""halfcar.simulate against independent references.

The closed form (paper Eq. 16) and the Lyapunov equation are the references
for the linear law; quadrature for Van Loan's covariance; SymPy's state space
for the generated matrices; a re-implementation of Eq. 5 in numpy for the
switching.  Every random draw has a fixed seed, so the statistical tests are
deterministic.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from conftest import raw_outputs
from scipy import integrate, linalg, stats

import halfcar
from derive.models import HALF_CAR_2DOF
from derive.state_space import state_space as symbolic_state_space
from halfcar import discretisation as dz
from halfcar import simulation as sim

SEMI_ACTIVE = {"c_on1": 2156.0, "c_off1": 196.0, "c_on2": 2156.0, "c_off2": 196.0}


def _random_half_car(rng: np.random.Generator) -> dict[str, float]:
    """A car around Table 2's, with linear skyhook dampers of random ratios."""
    car = {
        "m_s": rng.uniform(500, 1000),
        "I_yy": rng.uniform(1500, 3500),
        "k_s1": rng.uniform(1e4, 4e4),
        "k_s2": rng.uniform(1e4, 4e4),
        "l_f": rng.uniform(0.8, 1.6),
        "l_r": rng.uniform(1.2, 2.0),
    }
    for corner in "12":
        c_s = rng.uniform(300, 3000)
        car[f"c_on{corner}"] = c_s * rng.uniform(0.5, 3.0)
        car[f"c_off{corner}"] = c_s * rng.uniform(0.1, 1.0)
    return car


def _random_quarter_car(rng: np.random.Generator) -> dict[str, float]:
    c_s = rng.uniform(300, 3000)
    return {
        "m_s": rng.uniform(300, 600),
        "k_s": rng.uniform(1e4, 4e4),
        "c_on": c_s * rng.uniform(0.5, 3.0),
        "c_off": c_s * rng.uniform(0.1, 1.0),
    }


def _z_scores(model: str, car: dict, seed: int, realisations: int, duration: float) -> np.ndarray:
    """(simulated - closed form) / standard error, one per (input, output)."""
    scores = []
    for input in halfcar.model(model).input_names:
        ds = halfcar.simulate(
            model,
            input,
            S0=0.3,
            duration=duration,
            dt=2e-3,
            realisations=realisations,
            seed=seed,
            **car,
        )
        exact = halfcar.mean_square(model, input, raw_outputs(model), S0=0.3, **car)
        scores.append((ds.mean_square.values - exact) / ds.mean_square_se.values)
    return np.concatenate(scores)


def test_linear_law_agrees_with_the_closed_form_within_its_statistical_error() -> None:
    # 12 random half cars x 2 inputs x 4 outputs and 8 quarter cars x 2 outputs.
    # Each z is (mean - exact) / (s / sqrt(R)) over R independent realisations,
    # so it follows Student's t with R - 1 degrees of freedom.
    rng = np.random.default_rng(20090593)
    realisations = 24
    scores = [
        _z_scores("half_car_2dof", _random_half_car(rng), seed, realisations, 40.0)
        for seed in range(12)
    ]
    scores += [
        _z_scores("quarter_car_1dof", _random_quarter_car(rng), 100 + seed, realisations, 40.0)
        for seed in range(8)
    ]
    z = np.concatenate(scores)
    assert z.size == 12 * 8 + 8 * 2
    t = stats.t(df=realisations - 1)
    assert abs(z.mean()) < 0.35, z.mean()
    assert 0.6 < z.var() / t.var() < 1.5, z.var()
    assert stats.kstest(z, t.cdf).pvalue > 1e-3
    assert np.abs(z).max() < 5.0


@pytest.mark.parametrize("name", halfcar.models())
def test_every_model_declares_dampers_and_simulates_both_laws(name: str) -> None:
    # Every model, whatever its order: dampers declared (so the on-off law
    # applies), the linear law within its statistical error of the closed
    # form at the paper's typical semi-active case, the on-off law finite.
    m = halfcar.model(name)
    assert sim._entry(m)["simulation"]["dampers"], f"{name} declares no dampers"
    case = m.case("semi_active_typical").values
    for input in m.input_names:
        common = dict(duration=20.0, dt=2e-3, realisations=24, seed=4, **case)
        linear = halfcar.simulate(name, input, **common)
        exact = halfcar.mean_square(name, input, raw_outputs(name), **case)
        z = (linear.mean_square.values - exact) / linear.mean_square_se.values
        assert np.all(np.abs(z) < 4.5), (input, z)
        on_off = halfcar.simulate(name, input, law="on_off", **common)
        assert np.all(np.isfinite(on_off.rms) & (on_off.rms > 0))
        assert np.all((on_off.on_fraction > 0.2) & (on_off.on_fraction < 0.8))


def test_a_generic_order_eight_system_matches_its_lyapunov_solution() -> None:
    # Nothing in the simulator knows the order: a random stable 8-state
    # system, discretised and run directly, against the Lyapunov equation.
    rng = np.random.default_rng(8)
    n = 8
    A = rng.normal(size=(n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 1.5) * np.eye(n)
    b, C = rng.normal(size=n), rng.normal(size=(3, n))
    W = 2 * np.pi * 0.5
    exact = np.diag(C @ dz.stationary_covariance(A, b, W) @ C.T)
    plan = sim.discretise(
        [(A, b, C)], W, 0.01, (A, b), np.zeros((0, n)), np.zeros((0, n)), np.zeros((0, n)), []
    )
    result = sim.run(plan, 0, 4000, seed=3, realisations=60)
    s = sim.summary(result.mean_square)
    z = (s["mean_square"] - exact) / s["mean_square_se"]
    assert np.all(np.abs(z) < 4), z


def test_state_space_function_is_the_symbolic_derivation() -> None:
    ss = symbolic_state_space(HALF_CAR_2DOF)
    rng = np.random.default_rng(1)
    m = halfcar.model("half_car_2dof")
    values = {p.name: rng.uniform(0.5, 3.0) * (p.default or 1000.0) for p in m.parameters}
    point = np.array([values[name] for name in m.parameter_names])
    numeric = sim.state_space(m, point)
    subs = {s: values[str(s)] for s in ss.parameters}
    A = np.array(ss.A.subs(subs), dtype=float)
    B = np.array(sp.Matrix.hstack(*ss.B_physical.values()).subs(subs), dtype=float)
    # The simulator carries the raw outputs' rows; a weighted one's filter has
    # states it does not simulate.
    C = np.array(sp.Matrix.vstack(*(ss.C[y] for y in raw_outputs(m.name))).subs(subs), dtype=float)
    np.testing.assert_allclose(numeric["A"], A, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(numeric["B"], B, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(numeric["C"], C, rtol=1e-14, atol=1e-14)


def test_damper_rows_are_the_kinematics_of_docs_model_md() -> None:
    m = halfcar.model("half_car_2dof")
    point = np.array([m.defaults.get(name, 1000.0) for name in m.parameter_names])
    rows = sim.state_space(m, point)
    l_f, l_r = 1.011, 1.803
    # v_1 = x1 -/+ l x2 (body corner), deflections x3, x4 with rates of paper Eq. 3-4.
    np.testing.assert_array_equal(rows["corner"], [[1, -l_f, 0, 0], [1, l_r, 0, 0]])
    np.testing.assert_array_equal(rows["deflection"], [[0, 0, 1, 0], [0, 0, 0, 1]])
    np.testing.assert_array_equal(rows["relative"], [[1, -l_f, 0, 0], [1, l_r, 0, 0]])
    np.testing.assert_array_equal(rows["relative_input"], [[-1, 0], [0, -1]])
    dampers = sim._entry(m)["simulation"]["dampers"]
    assert [d["relative_velocity_feeds_input"] for d in dampers] == [True, True]


def test_van_loan_covariance_is_the_integral_it_stands_for() -> None:
    rng = np.random.default_rng(2)
    A = rng.normal(size=(3, 3)) - 2 * np.eye(3)
    b = rng.normal(size=3)
    W, dt = 1.7, 0.3
    phi, Q = dz.van_loan(A, b, W, dt)

    def integrand(s: float) -> np.ndarray:
        column = linalg.expm(A * s) @ b
        return W * np.outer(column, column)

    reference, _ = integrate.quad_vec(integrand, 0.0, dt, epsabs=1e-14, epsrel=1e-12)
    np.testing.assert_allclose(Q, reference, rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(phi, linalg.expm(A * dt), rtol=1e-12)
    if dz.is_hurwitz(A):
        P = dz.stationary_covariance(A, b, W)
        np.testing.assert_allclose(phi @ P @ phi.T + Q, P, rtol=1e-10, atol=1e-14)


def test_covariance_factor_of_a_singular_covariance() -> None:
    v = np.array([1.0, -2.0, 0.5])
    Q = np.outer(v, v)
    Q[0, 0] -= 1e-18  # rounding can leave a tiny negative eigenvalue
    L = dz.covariance_factor(Q)
    assert L.shape == (3, 1)
    np.testing.assert_allclose(L @ L.T, np.outer(v, v), atol=1e-15)
    assert dz.covariance_factor(np.zeros((2, 2))).shape == (2, 0)


def _white_plan() -> sim.Modes:
    """x_(k+1) = z_k, y = x: the output history is the generator's normals."""
    return sim.Modes(
        phi=np.zeros((1, 1, 1)),
        noise=np.ones((1, 1, 1)),
        out_rows=np.ones((1, 1, 1)),
        initial=np.ones((1, 1)),
        corner=np.zeros((0, 1)),
        deflection=np.zeros((0, 1)),
        relative=np.zeros((0, 1)),
        increment=np.zeros(0, np.int32),
        time_constant=1.0,
    )


def test_the_generators_normals_are_standard_and_independent() -> None:
    z = sim.run(_white_plan(), 0, 500_000, seed=11, realisations=2, histories=True).history
    assert not np.array_equal(z[0], z[1])  # each realisation its own stream
    z = z.ravel()
    assert abs(z.mean()) < 4 / np.sqrt(z.size)
    assert abs(z.var() - 1) < 4 * np.sqrt(2 / z.size)
    assert abs(np.mean(z**4) - 3) < 4 * np.sqrt(96 / z.size)
    assert abs(np.corrcoef(z[:-1], z[1:])[0, 1]) < 4 / np.sqrt(z.size)
    assert stats.kstest(z, "norm").pvalue > 1e-3
    tail = np.mean(np.abs(z) > 3.6)  # beyond the ziggurat's base layer
    expected = 2 * stats.norm.sf(3.6)
    assert abs(tail - expected) < 5 * np.sqrt(expected / z.size)


def test_results_do_not_depend_on_the_thread_count() -> None:
    common = dict(duration=5.0, realisations=7, seed=5, law="on_off", **SEMI_ACTIVE)
    one = halfcar.simulate("half_car_2dof", "heave", threads=1, **common)
    two = halfcar.simulate("half_car_2dof", "heave", threads=2, **common)
    three = halfcar.simulate("half_car_2dof", "heave", threads=3, **common)
    np.testing.assert_array_equal(one.realisation_mean_square, two.realisation_mean_square)
    np.testing.assert_array_equal(one.realisation_mean_square, three.realisation_mean_square)
    other = halfcar.simulate("half_car_2dof", "heave", threads=2, **{**common, "seed": 6})
    assert not np.any(other.realisation_mean_square.values == one.realisation_mean_square.values)


def test_on_off_with_equal_coefficients_is_the_passive_damper() -> None:
    passive = {"c_on1": 980.0, "c_off1": 980.0, "c_on2": 1200.0, "c_off2": 1200.0}
    common = dict(duration=4.0, realisations=4, seed=9, burn_in=1.0, **passive)
    on_off = halfcar.simulate("half_car_2dof", "pitch", law="on_off", **common)
    linear = halfcar.simulate("half_car_2dof", "pitch", law="linear", **common)
    np.testing.assert_allclose(
        on_off.realisation_mean_square, linear.realisation_mean_square, rtol=1e-12
    )


def _deterministic(plan: sim.Modes) -> sim.Modes:
    """``plan`` without noise, from a random start: each step is Phi_mode x."""
    n = plan.phi.shape[1]
    return sim.Modes(
        **{
            **plan.__dict__,
            "noise": np.zeros((plan.phi.shape[0], n, 0)),
            "initial": np.diag(np.linspace(0.5, 1.5, n)),
        }
    )


def _replay(plan: sim.Modes, x: np.ndarray, v12_of) -> None:
    """Check each step of history ``x`` is Phi of the mode Eq. 5 picks."""
    for k in range(1, x.shape[0] - 1):
        mode = 0
        for j in range(plan.corner.shape[0]):
            v1 = plan.corner[j] @ x[k]
            if v1 * v12_of(j, k) >= 0:
                mode |= 1 << j
        np.testing.assert_allclose(x[k + 1], plan.phi[mode] @ x[k], rtol=1e-9, atol=1e-15)


def test_on_off_switches_by_eq5_on_the_deflection_increment() -> None:
    m = halfcar.model("half_car_2dof")
    s = sim.setup(
        m, "heave", S0=1.0, duration=1.0, dt=1e-3, law="on_off", burn_in=0, params=SEMI_ACTIVE
    )
    plan = _deterministic(s.modes)
    assert plan.phi.shape[0] == 4 and list(plan.increment) == [1, 1]
    x = sim.run(plan, 0, 600, seed=1, realisations=1, histories=True).history[0]  # outputs = x
    _replay(plan, x, lambda j, k: plan.deflection[j] @ (x[k] - x[k - 1]))
    modes_used = {
        tuple(plan.corner[j] @ x[k] * plan.deflection[j] @ (x[k] - x[k - 1]) >= 0 for j in (0, 1))
        for k in range(1, 600)
    }
    assert len(modes_used) >= 3  # the test saw the dampers switch


def test_on_off_uses_the_plain_rule_where_the_damper_sits_on_a_wheel() -> None:
    # The quarter car on a tyre of docs/model.md, built here by hand: v_12 =
    # x1 - x3 is a difference of states, so the sign is the one at t_k.
    m_s, m_u, k_s, k_t, c_on, c_off = 470.0, 40.0, 17500.0, 175000.0, 2000.0, 200.0

    def system(c: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        A = np.array(
            [
                [-c / m_s, -k_s / m_s, c / m_s, 0],
                [1, 0, -1, 0],
                [c / m_u, k_s / m_u, -c / m_u, -k_t / m_u],
                [0, 0, 1, 0],
            ]
        )
        return A, np.array([0, 0, 0, -1.0]), np.eye(4)

    plan = sim.discretise(
        [system(c_off), system(c_on)],
        2 * np.pi,
        1e-3,
        system(c_on)[:2],
        corner=np.array([[1.0, 0, 0, 0]]),
        deflection=np.array([[0, 1.0, 0, 0]]),
        relative=np.array([[1.0, 0, -1, 0]]),
        increment=[False],
    )
    plan = _deterministic(plan)
    x = sim.run(plan, 0, 800, seed=2, realisations=1, histories=True).history[0]
    _replay(plan, x, lambda j, k: plan.relative[j] @ x[k])


def test_dataset_layout_units_and_histories() -> None:
    ds = halfcar.simulate(
        "half_car_2dof",
        "heave",
        duration=0.5,
        dt=0.01,
        realisations=3,
        seed=1,
        law="on_off",
        burn_in=0.2,
        histories=True,
        **SEMI_ACTIVE,
    )
    assert list(ds.output.values) == raw_outputs("half_car_2dof")
    assert ds.history.shape == (3, 50, 4)
    np.testing.assert_allclose(ds.time.values[[0, -1]], [0.2, 0.69])
    np.testing.assert_allclose(
        ds.realisation_mean_square.values, (ds.history.values**2).mean(axis=1), rtol=1e-12
    )
    np.testing.assert_allclose(ds.rms, np.sqrt(ds.mean_square))
    assert list(ds.damper.values) == ["front", "rear"]
    assert np.all((ds.on_fraction >= 0) & (ds.on_fraction <= 1))
    assert ds.attrs["law"] == "on_off" and ds.attrs["c_on1"] == 2156.0
    assert "(m/s)^2" in ds.mean_square.attrs["units"]
    assert "history" not in halfcar.simulate(
        "half_car_2dof", "heave", duration=0.1, realisations=2, seed=1, **SEMI_ACTIVE
    )


@pytest.mark.parametrize(
    ("change", "error", "match"),
    [
        ({"law": "skyhook"}, ValueError, "law must be"),
        ({"input": "roll"}, ValueError, "unknown input"),
        ({"dt": 0.0}, ValueError, "dt must be"),
        ({"dt": float("nan")}, ValueError, "dt must be"),
        ({"duration": -1.0}, ValueError, "duration must be"),
        ({"duration": 1e-4}, ValueError, "shorter than one step"),
        ({"realisations": 0}, ValueError, "realisations must be"),
        ({"seed": -1}, ValueError, "seed must be"),
        ({"seed": 1 << 64}, ValueError, "below 2"),
        ({"S0": -1.0}, ValueError, "S0 must be"),
        ({"burn_in": -1.0}, ValueError, "burn_in must be"),
        ({"c_on1": np.array([1.0, 2.0])}, ValueError, "one parameter point"),
        ({"m_s": 0.0}, ValueError, "must be > 0"),
        ({"c_on1": float("inf")}, ValueError, "not finite"),
        ({"c_on1": -5000.0}, ValueError, "must be >= 0"),
        ({"k_s1": -50000.0}, ValueError, "not asymptotically stable"),
        ({"c_off1": -1.0, "law": "on_off"}, ValueError, "must be >= 0"),
        ({"c_off1": 0.0, "c_off2": 0.0, "law": "on_off"}, ValueError, "not asymptotically"),
        ({"k_s9": 1.0}, TypeError, "unknown parameter"),
        ({"threads": 0}, ValueError, "threads must be"),
        ({"seed": 1.5}, ValueError, "seed must be"),
        ({"realisations": 10**4, "duration": 100.0, "histories": True}, ValueError, "GiB"),
    ],
)
def test_bad_arguments_are_clear_errors(change: dict, error: type, match: str) -> None:
    arguments = dict(
        model="half_car_2dof", input="heave", duration=1.0, realisations=2, seed=1, **SEMI_ACTIVE
    )
    arguments.update(change)
    with pytest.raises(error, match=match):
        halfcar.simulate(**arguments)


def test_no_input_gives_zero_responses() -> None:
    ds = halfcar.simulate(
        "half_car_2dof", "heave", S0=0.0, duration=1.0, realisations=3, seed=1, **SEMI_ACTIVE
    )
    assert np.all(ds.mean_square == 0) and np.all(ds.rms_se == 0)


def test_missing_damper_coefficients_are_named() -> None:
    with pytest.raises(TypeError, match="c_off2"):
        halfcar.simulate(
            "half_car_2dof",
            "heave",
            duration=1.0,
            realisations=2,
            seed=1,
            c_on1=1.0,
            c_off1=1.0,
            c_on2=1.0,
        )
