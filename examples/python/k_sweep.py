"""Where does the avoidance scheme work? The paper's run over the avoidance gain k.

    python examples/python/k_sweep.py [--out k_sweep.png]

Each k is one full 2.5 s run; ``rrr3.sweep`` runs them on all cores in Rust. The smallest
|S| of each run is plotted, marked by how it ended: completed, stopped at a type-II
singularity (k too small), or stopped where a leg aligned (type I: k too large, the undamped
null-space motion turns the platform too far).
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rrr3  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="k_sweep.png", help="the PNG to write")
    ap.add_argument("--from", dest="k0", type=float, default=90.0)
    ap.add_argument("--to", dest="k1", type=float, default=130.0)
    ap.add_argument("--step", type=float, default=1.0)
    args = ap.parse_args()

    ks = np.arange(args.k0, args.k1 + 0.5 * args.step, args.step)
    rows = rrr3.sweep(rrr3.Scenario.paper(), {"controller.k_nm": ks.tolist()})
    ok = np.array([r["status"] == "completed" for r in rows])
    s_min = np.array([r["s_min_abs"] for r in rows])
    t_end = np.array([r["t_end_s"] for r in rows])
    for r in rows:
        print(f"k = {r['controller.k_nm']:6.1f} N·m: {r['stop_reason']:<22} "
              f"t_end = {r['t_end_s']:.3f} s, min |S| = {r['s_min_abs']:.4f}")
    if ok.any():
        print(f"completed for k in [{ks[ok].min():g}, {ks[ok].max():g}] N·m "
              f"({ok.sum()} of {len(ks)} runs)")

    fig, (ax_s, ax_t) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), dpi=120)
    ax_s.plot(ks, s_min, color="0.6", lw=0.8)
    reason = np.array([r["stop_reason"] for r in rows])
    for tag, marker, colour, label in [
        ("completed", "o", "tab:green", "completed"),
        ("singularity", "x", "tab:red", "stopped: type-II singularity"),
        ("type_i_singularity", "^", "tab:orange", "stopped: a leg aligned (type I)"),
    ]:
        sel = reason == tag
        if sel.any():
            ax_s.plot(ks[sel], s_min[sel], marker, color=colour, label=label)
    other = ~np.isin(reason, ["completed", "singularity", "type_i_singularity"])
    if other.any():
        ax_s.plot(ks[other], s_min[other], "s", color="tab:gray", label="stopped: other")
    ax_s.axvline(115.0, color="k", ls=":", lw=0.8, label="the paper's k = 115")
    ax_s.set_ylabel("min |S| over the run")
    ax_s.legend(fontsize=8)
    ax_s.grid(alpha=0.3)
    ax_t.plot(ks, t_end, ".-", color="tab:blue")
    ax_t.set_xlabel("k (N·m)")
    ax_t.set_ylabel("run end (s)")
    ax_t.grid(alpha=0.3)
    fig.suptitle("The paper's circle over the avoidance gain k")
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
