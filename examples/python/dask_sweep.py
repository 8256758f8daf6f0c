"""A 1,000-point study on a Dask cluster: avoidance gain × null-space damping × tracking gain.

    python examples/python/dask_sweep.py [--scheduler tcp://host:8786] [--csv study.csv]

Without ``--scheduler`` it starts a ``LocalCluster`` on this machine (one worker process per
core). To use a real cluster, start a scheduler and workers where rrr3 is installed
(``dask scheduler`` on one host, ``dask worker tcp://host:8786`` on each of the others, or
dask-jobqueue's ``SLURMCluster`` on a Slurm machine) and pass the scheduler's address:
``Client("tcp://host:8786")`` is all that changes. ``rrr3.sweep`` cuts the grid into
deterministic shards (the same ``shard i of n`` as ``rrr3 sweep --shard I/N``), runs one task
per shard, each the Rust sweep of its slice with the GIL released, and returns the rows in
grid order.
"""

import argparse
import os
import time

import numpy as np

import rrr3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheduler", help="address of a running Dask scheduler")
    ap.add_argument("--duration", type=float, default=2.5, help="simulated seconds per run")
    ap.add_argument("--csv", help="also write the rows as CSV (needs pandas)")
    args = ap.parse_args()

    from dask.distributed import Client, LocalCluster

    grid = {
        "controller.k_nm": np.linspace(90.0, 400.0, 25).tolist(),
        "controller.null_damping_per_s": [0.0, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0],
        "controller.kp": [600.0, 800.0, 1000.0, 1200.0, 1500.0],
    }  # 25 × 8 × 5 = 1000 runs
    scenario = rrr3.Scenario.paper()
    scenario.set("run.duration_s", args.duration)

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        print(f"running {25 * 8 * 5} points on {sum(client.nthreads().values())} worker threads")
        t0 = time.perf_counter()
        rows = rrr3.sweep(scenario, grid, client=client)
        wall = time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    done = [r for r in rows if r["status"] == "completed"]
    print(f"{len(rows)} runs in {wall:.1f} s; {len(done)} completed")
    for damping in grid["controller.null_damping_per_s"]:
        ks = [r["controller.k_nm"] for r in done
              if r["controller.null_damping_per_s"] == damping and r["controller.kp"] == 1000.0]
        span = f"k in [{min(ks):.0f}, {max(ks):.0f}] N·m" if ks else "no k"
        print(f"  kp = 1000, damping {damping:5.1f}/s: {len(ks):2d} of 25 completed, {span}")
    if args.csv:
        import pandas as pd

        pd.DataFrame(rows).drop(columns=["tau_min_nm", "tau_max_nm", "tau_s_max_abs_nm"]).to_csv(
            args.csv, index=False)
        print(f"wrote {args.csv}")


if __name__ == "__main__":
    main()
