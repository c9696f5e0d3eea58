"""Speed of the time-domain simulator, and the time step's effect on the on-off law.

Run from the repository root after ``pip install -e '.[test,bench]'``::

    python benchmarks/simulate.py            # the speed target, both laws
    python benchmarks/simulate.py --dt-study # also the on-off RMS against dt
    python benchmarks/simulate.py --every-model --realisations 100 --duration 10
                                             # on-off / linear of every model with dampers

The target (issue 15): 1000 realisations of 300 s at dt = 1 ms for
``half_car_2dof`` (3e8 state updates) in under 60 s on 2 cores.  Each run is
the seed's typical semi-active car (``c_on = 2.2 c_s``, ``c_off = 0.2 c_s``,
``c_s = 980`` N s/m) under the heave input.  The linear law's mean squares
are checked against the closed form (z-scores).  Timings on a shared machine
are noisy, so they are reported, never asserted in the tests.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

import halfcar  # noqa: E402
from halfcar.dispatch import available_cores  # noqa: E402

MODEL = "half_car_2dof"
CAR = {"c_on1": 2156.0, "c_off1": 196.0, "c_on2": 2156.0, "c_off2": 196.0}
TARGET_SECONDS = 60.0


def timed_run(law: str, realisations: int, duration: float, dt: float, threads: int | None):
    start = time.perf_counter()
    ds = halfcar.simulate(
        MODEL,
        "heave",
        duration=duration,
        dt=dt,
        realisations=realisations,
        seed=2009,
        law=law,
        threads=threads,
        **CAR,
    )
    return ds, time.perf_counter() - start


def speed(realisations: int, duration: float, dt: float, threads: int | None) -> bool:
    updates = realisations * round(duration / dt)
    print(f"{MODEL}, heave, {realisations} realisations x {duration:g} s at dt = {dt * 1e3:g} ms")
    print(
        f"({updates:.3g} state updates, burn-in not counted), "
        f"{threads or available_cores()} threads"
    )
    met = True
    for law in ("linear", "on_off"):
        ds, seconds = timed_run(law, realisations, duration, dt, threads)
        burn = ds.attrs["burn_in"]
        total = realisations * round((duration + burn) / dt)
        ok = seconds < TARGET_SECONDS
        met &= ok
        print(
            f"  {law:7s} {seconds:7.1f} s  {total / seconds:.3g} updates/s (burn-in {burn:.2f} s "
            f"included)  target < {TARGET_SECONDS:g} s: {'met' if ok else 'NOT met'}"
        )
        if law == "linear":
            # The simulator's outputs: the raw ones (not the ISO 2631-1 weighted).
            raw = [y.name for y in halfcar.model(MODEL).outputs if y.weighting is None]
            exact = halfcar.mean_square(MODEL, "heave", raw, **CAR)
            z = (ds.mean_square.values - exact) / ds.mean_square_se.values
            print(f"          z against the closed form: {np.array2string(z, precision=2)}")
        else:
            print(f"          on-off / linear RMS: {np.array2string(ratio(ds), precision=4)}")
    return met


def ratio(ds) -> np.ndarray:
    linear = halfcar.rms(MODEL, ds.attrs["input"], S0=ds.attrs["S0"], **CAR)
    return ds.rms.values / linear


def dt_study(realisations: int, duration: float) -> None:
    print("\non-off / linear RMS against dt (heave input; +- one standard error):")
    outputs = halfcar.model(MODEL).output_names
    print("  dt ms   " + "  ".join(f"{y:>22s}" for y in outputs))
    for dt in (0.25e-3, 0.5e-3, 1e-3, 2e-3, 4e-3, 8e-3):
        ds, _ = timed_run("on_off", realisations, duration, dt, None)
        r = ratio(ds)
        se = ds.rms_se.values / halfcar.rms(MODEL, "heave", **CAR)
        cells = "  ".join(f"{v:14.4f} +- {e:.4f}" for v, e in zip(r, se, strict=True))
        on = ", ".join(f"{v:.3f}" for v in ds.on_fraction.values)
        print(f"  {dt * 1e3:5.2f}   {cells}   on {on}")


def every_model(realisations: int, duration: float) -> None:
    """On-off / linear RMS at each model's semi-active typical case, for dt 0.25, 1 and 4 ms."""
    from halfcar.simulation import _entry

    print("\non-off / linear RMS at each model's semi_active_typical case (+- one s.e.):")
    for name in halfcar.models():
        m = halfcar.model(name)
        dampers = _entry(m)["simulation"]["dampers"]
        if not dampers:
            continue
        rule = (
            "v_12 from the deflection increment"
            if any(d["relative_velocity_feeds_input"] for d in dampers)
            else "v_12 a state difference"
        )
        case = m.case("semi_active_typical").values
        print(f"  {name} (order {m.order}, {rule})")
        for input_type in m.input_names:
            linear = halfcar.rms(name, input_type, **case)
            for dt in (0.25e-3, 1e-3, 4e-3):
                ds = halfcar.simulate(
                    name,
                    input_type,
                    duration=duration,
                    dt=dt,
                    realisations=realisations,
                    seed=7,
                    law="on_off",
                    **case,
                )
                cells = ", ".join(
                    f"{y} {r:.3f}+-{e:.3f}"
                    for y, r, e in zip(
                        m.output_names,
                        ds.rms.values / linear,
                        ds.rms_se.values / linear,
                        strict=True,
                    )
                )
                print(f"    {input_type:6s} dt {dt * 1e3:4.2f} ms: {cells}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realisations", type=int, default=1000)
    parser.add_argument("--duration", type=float, default=300.0, help="s per realisation")
    parser.add_argument("--dt", type=float, default=1e-3, help="s")
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--dt-study", action="store_true")
    parser.add_argument(
        "--every-model", action="store_true", help="on-off / linear for every model with dampers"
    )
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, Python {platform.python_version()}")
    met = speed(args.realisations, args.duration, args.dt, args.threads)
    if args.dt_study:
        dt_study(realisations=200, duration=100.0)
    if args.every_model:
        every_model(realisations=32, duration=100.0)
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
