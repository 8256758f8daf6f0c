"""The paper's run from Python: α(t) and S(t) of Nasa & Bandyopadhyay's section 5.

    python examples/python/paper_run.py [--out paper_run.png]

The centroid tracks the circle while the platform turns (α, top) so that |S| (bottom) stays
away from 0; the no-avoidance run is drawn beside it and stops at its singularity.
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rrr3  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="paper_run.png", help="the PNG to write")
    args = ap.parse_args()

    paper = rrr3.Scenario.paper()
    result = paper.run()  # 2 501 records (1 ms output grid); the GIL is released while it integrates
    baseline = paper.copy()
    baseline.set("controller.kind", "no-avoidance")
    base = baseline.run()  # stops at the type-II singularity: a result, not an exception
    s = result.summary
    print(f"paper run: {result.status}; α in [{np.degrees(s['alpha_min_rad']):.1f}°, "
          f"{np.degrees(s['alpha_max_rad']):.1f}°], min |S| = {s['s_min_abs']:.4f}, "
          f"max |e| = {s['e_max_m']:.1e} m")
    print(f"no avoidance: {base.stop_detail}")

    fig, (ax_a, ax_s) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5), dpi=120)
    ax_a.plot(result["t_s"], np.degrees(result["alpha_rad"]), label="with avoidance (k = 115 N·m)")
    ax_a.plot(base["t_s"], np.degrees(base["alpha_rad"]), "--", label="without avoidance")
    ax_a.set_ylabel("α (°)")
    ax_a.legend(loc="lower left")
    ax_a.grid(alpha=0.3)
    ax_s.plot(result["t_s"], result["s"], label="with avoidance")
    ax_s.plot(base["t_s"], base["s"], "--", label="without avoidance")
    ax_s.axhline(0.0, color="k", lw=0.8)
    ax_s.set_xlabel("t (s)")
    ax_s.set_ylabel("S")
    ax_s.grid(alpha=0.3)
    fig.suptitle("Planar 3-RRR, the paper's circle: orientation and singularity function")
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
