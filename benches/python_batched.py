"""Batched point calls from Python (issue 20's bench target).

    python benches/python_batched.py [--poses N] [--repeat N]

``rrr3.ik(m, poses)`` on an array of N poses (N × 3): one call, the loop over poses in Rust
with the GIL released, returning theta, phi, alpha, q, S and the reachable mask. The figure
is the wall time of the whole call divided by N (target: ≤ 0.3 µs per pose for IK + S), best of
``--repeat`` calls. The poses are seeded uniform draws over a box around the paper's
workspace (x 0.10..0.45 m, y 0.05..0.40 m, α −1..1 rad), of which about two thirds are
reachable; the same with reachable poses only is printed too, and, for scale, a Python loop
of one-pose calls (``ik(m, pose).s``) on the first 10⁴ poses, and the process's CPU time
per pose (all threads: a batch of 8192 poses or more runs on every core).

Best-of because the machine is shared; print the load with the figures.
"""

import argparse
import os
import time

import numpy as np

import rrr3


def best_per_item(fn, n: int, repeat: int, clock=time.perf_counter) -> float:
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return min(times) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=21)
    args = ap.parse_args()
    m = rrr3.Manipulator.paper()
    rng = np.random.default_rng(20)
    n = args.poses
    poses = np.column_stack(
        [rng.uniform(0.10, 0.45, n), rng.uniform(0.05, 0.40, n), rng.uniform(-1.0, 1.0, n)]
    )
    r = rrr3.ik(m, poses, "+-+")  # warm-up
    reach = poses[r["reachable"]]
    mixed = best_per_item(lambda: rrr3.ik(m, poses, "+-+"), n, args.repeat)
    only = best_per_item(lambda: rrr3.ik(m, reach, "+-+"), len(reach), args.repeat)
    # CPU time of the process (every thread): the work per pose, whatever the wall clock
    # gains from threads (a batch of 8192 poses or more runs on every core) or loses to load
    cpu = best_per_item(lambda: rrr3.ik(m, poses, "+-+"), n, args.repeat, time.process_time)
    k = min(10_000, len(reach))
    loop_poses = [tuple(p) for p in reach[:k]]

    def python_loop() -> None:
        for p in loop_poses:
            rrr3.ik(m, p, "+-+").s

    loop = best_per_item(python_loop, k, max(3, args.repeat // 7))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"batched ik + S, best of {args.repeat} calls (load average {load:.1f}):")
    print(f"  {n} poses, {r['reachable'].mean():.0%} reachable:  {mixed * 1e6:6.3f} µs per pose")
    print(f"  {len(reach)} reachable poses only:     {only * 1e6:6.3f} µs per pose")
    print(f"  CPU time (all threads), {n} poses: {cpu * 1e6:6.3f} µs per pose")
    print(f"  a Python loop of ik(m, pose).s:      {loop * 1e6:6.3f} µs per pose "
          f"({loop / only:.0f}× the batch)")


if __name__ == "__main__":
    main()
