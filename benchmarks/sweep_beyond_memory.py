"""A sweep far larger than memory, reduced on a dask.distributed LocalCluster.

Run from the repository root: ``python benchmarks/sweep_beyond_memory.py``.
By default 200,000 rear spring rates x 200,000 front skyhook gains, all 8
mean squares: 2.6 TB of results, about 100 times this machine's 24 GB.  The
cluster streams it through ``rms.min(over the gains)`` and the script checks
rows of the reduction against the eager evaluator.  Prints time and the
cluster's peak worker memory.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import halfcar  # noqa: E402

# The seed's four outputs (8 pairs), the sweep the README reports.
SEED_OUTPUTS = [y.name for y in halfcar.model("half_car_2dof").outputs if y.weighting is None]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--side", type=int, default=200_000, help="points per axis")
    parser.add_argument("--rows", type=int, default=25, help="spring rates per block")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    from distributed import Client, LocalCluster

    k = halfcar.axis("k", np.linspace(1e4, 4e4, args.side), "N/m")
    c = halfcar.axis("c", np.linspace(200.0, 5000.0, args.side), "N s/m")
    results = 8 * args.side**2
    print(f"{args.side} x {args.side} points, {results * 8 / 1e12:.2f} TB of results")
    with (
        LocalCluster(
            n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=":0"
        ) as cluster,
        Client(cluster) as client,
    ):
        lazy = halfcar.sweep(
            "half_car_2dof",
            output=SEED_OUTPUTS,
            k_s2=k,
            c_on1=c,
            c_off1=196.0,
            c_on2=2156.0,
            c_off2=196.0,
            chunks={"k": args.rows, "c": args.side},
        )
        start = time.perf_counter()
        best = lazy.rms.min("c").compute()
        seconds = time.perf_counter() - start
        memory = max(w["metrics"]["memory"] for w in client.scheduler_info()["workers"].values())
    rows = np.linspace(0, args.side - 1, 5).astype(int)
    eager = halfcar.sweep(
        "half_car_2dof",
        output=SEED_OUTPUTS,
        k_s2=k.values[rows],
        c_on1=c.values,
        c_off1=196.0,
        c_on2=2156.0,
        c_off2=196.0,
    )
    same = np.array_equal(best.values[:, :, rows], eager.rms.min("c_on1").values)
    print(
        f"reduced in {seconds:.1f} s ({args.side**2 / seconds:.3g} points/s); "
        f"worker memory at the end {memory / 1e9:.2f} GB; "
        f"rows {rows.tolist()} equal the eager path: {same}"
    )
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
