"""The cost of the Python front (issue 9's two bench targets).

    python benches/python_overhead.py [--cli target/release/rrr3]

1. ``Model.forward_dynamics``: the mean time of one call from Python (a ``Configuration``
   and two float64 arrays in, an array out) minus the mean time of the same work done in a
   Rust loop (``rrr3._rrr3._bench_forward_dynamics``, private: loop check, Jacobians, reduced model,
   Cholesky solve). The difference is the binding's overhead per call (target <= 1.5 µs).
2. ``Scenario.paper().run()`` against the CLI (``rrr3 run --no-plots``): the median wall
   time of the whole Python call, and the median integration time each reports
   (``summary["wall_time_s"]``), over ``--repeat`` runs (target: within 5 %).

Seeded inputs; best-of / median over repeats because the machine is shared.
"""

import argparse
import json
import statistics
import subprocess
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

import rrr3
from rrr3._rrr3 import _bench_forward_dynamics

ROOT = Path(__file__).resolve().parents[1]


def forward_dynamics_overhead(n: int, repeat: int) -> None:
    m = rrr3.Manipulator.paper()
    model = rrr3.Model(m)
    q = rrr3.ik(m, (0.23, 0.20, 0.0), "+-+")
    rng = np.random.default_rng(9)
    theta_dot = rng.uniform(-1, 1, 3)
    tau = rng.uniform(-1, 1, 3)
    fd = model.forward_dynamics
    py = min(timeit.repeat(lambda: fd(q, theta_dot, tau), number=n, repeat=repeat)) / n
    rust = min(_bench_forward_dynamics(model, q, theta_dot, tau, n) for _ in range(repeat))
    q7 = q.q
    py_q7 = min(timeit.repeat(lambda: fd(q7, theta_dot, tau), number=n, repeat=repeat)) / n
    lists = (theta_dot.tolist(), tau.tolist())
    py_list = min(timeit.repeat(lambda: fd(q, *lists), number=n, repeat=repeat)) / n
    print("Model.forward_dynamics (best of %d x %d calls):" % (repeat, n))
    print(f"  call from Python (Configuration, ndarrays): {py * 1e6:7.3f} µs")
    print(f"  the same work in a Rust loop:               {rust * 1e6:7.3f} µs")
    print(f"  overhead of the Python call:                {(py - rust) * 1e6:7.3f} µs")
    print(f"  call with q as a 7-array:                   {py_q7 * 1e6:7.3f} µs")
    print(f"  call with lists for theta_dot, tau:         {py_list * 1e6:7.3f} µs")
    try:
        import pinocchio as pin  # for scale: Pinocchio's own binding on the same mechanism
        import sys
        sys.path.insert(0, str(ROOT / "tests" / "python"))
        from test_pinocchio import PinocchioMechanism

        mech = PinocchioMechanism(m)
        qr = mech.rel(q.q)
        vr = mech.rel(rrr3.j_q_theta(m, q) @ theta_dot)
        tr = mech.torques(tau)
        prox = pin.ProximalSettings(1e-14, 1e-12, 100)
        args = (mech.model, mech.data, qr, vr, tr, mech.constraints, mech.constraint_data, prox)
        t = min(timeit.repeat(lambda: pin.constraintDynamics(*args), number=n // 4,
                              repeat=repeat)) / (n // 4)
        print(f"  (Pinocchio constraintDynamics from Python:  {t * 1e6:7.3f} µs per call)")
    except ImportError:
        pass


def run_vs_cli(cli: Path, repeat: int) -> None:
    sc = rrr3.Scenario.paper()
    py_wall, py_int, cli_int, cli_wall = [], [], [], []
    with tempfile.TemporaryDirectory() as d:

        def cli_run() -> None:
            t0 = time.perf_counter()
            subprocess.run([str(cli), "run", "--out", d, "--no-plots", "--quiet"], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            cli_wall.append(time.perf_counter() - t0)
            cli_int.append(json.loads((Path(d) / "summary.json").read_text())["wall_time_s"])

        def py_run() -> None:
            t0 = time.perf_counter()
            r = sc.run()
            py_wall.append(time.perf_counter() - t0)
            py_int.append(r.summary["wall_time_s"])

        py_run(), cli_run()  # warm-up (page cache, CPU frequency)
        del py_wall[:], py_int[:], cli_int[:], cli_wall[:]
        for _ in range(repeat):  # interleaved, so that both see the same machine load
            py_run()
            cli_run()
    med = statistics.median
    ratios = sorted(p / c for p, c in zip(py_wall, cli_int))
    print(f"The paper run (25 001 RK4 steps), median of {repeat} interleaved pairs:")
    print(f"  Scenario.run() from Python, whole call:     {med(py_wall) * 1e3:7.1f} ms")
    print(f"  its integration time (summary wall_time_s): {med(py_int) * 1e3:7.1f} ms")
    print(f"  CLI integration time ({cli.name}):            {med(cli_int) * 1e3:7.1f} ms")
    print(f"  CLI process, whole (incl. writing files):   {med(cli_wall) * 1e3:7.1f} ms")
    print(f"  Python call / CLI integration, per pair:    median {med(ratios):.3f} "
          f"(range {ratios[0]:.3f} .. {ratios[-1]:.3f})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=str(ROOT / "target" / "release" / "rrr3"),
                    help="the rrr3 binary to compare with (cargo build --release)")
    ap.add_argument("--calls", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=11)
    args = ap.parse_args()
    forward_dynamics_overhead(args.calls, args.repeat)
    cli = Path(args.cli)
    if cli.is_file():
        run_vs_cli(cli, args.repeat)
    else:
        print(f"(no CLI at {cli}: cargo build --release, or pass --cli)")


if __name__ == "__main__":
    main()
