"""``rrr3.design``: equal to ``rrr3 design --json`` for the same seed, the same on a Dask
cluster as in process, and typed errors naming the variable."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

import rrr3

# A coarse corridor grid, as in the CLI's design tests: the search's logic is under test, not
# the corridor's resolution.
COARSE = {"corridor.path_samples": 60, "corridor.alpha_samples": 144}
VARY = {"manipulator.platform_side_m": (0.1, 0.17), "manipulator.passive_length_m": (0.13, 0.2)}


def coarse_paper():
    sc = rrr3.Scenario.paper()
    for k, v in COARSE.items():
        sc.set(k, v)
    return sc


def cli():
    exe = os.environ.get("RRR3_CLI")
    if not exe:
        root = Path(__file__).resolve().parents[2]
        exe = str(root / "target" / "debug" / "rrr3")
    if not Path(exe).is_file():
        pytest.skip(f"no rrr3 binary at {exe} (set RRR3_CLI, or run `cargo build` first)")
    return exe


def test_design_equals_the_cli_json_for_the_same_seed():
    py = rrr3.design(coarse_paper(), VARY, budget=24, seed=7, particles=8)
    args = [cli(), "design", "--json", "--budget", "24", "--seed", "7", "--particles", "8"]
    for k, v in COARSE.items():
        args += ["--set", f"{k}={v}"]
    for k, (lo, hi) in VARY.items():
        args += ["--vary", f"{k}={lo!r}:{hi!r}"]
    out = subprocess.run(args, capture_output=True, text=True, check=True)
    assert py == json.loads(out.stdout)
    assert py["evaluations"] == 24 and py["best"]["margin"] > 0.0
    # the same seed again: the same result, bit for bit
    assert rrr3.design(coarse_paper(), VARY, budget=24, seed=7, particles=8) == py


def test_records_are_every_design_and_the_best_is_the_largest():
    r = rrr3.design(coarse_paper(), VARY, budget=12, seed=1, particles=6, records=True,
                    objectives=["size"])
    recs = r["records"]
    assert [e["index"] for e in recs] == list(range(12))
    assert max(e["margin"] for e in recs) == r["best"]["margin"]
    assert all("size_m" in e for e in recs)


def test_bad_variables_and_options_are_typed_errors_naming_them():
    sc = coarse_paper()
    with pytest.raises(rrr3.ScenarioError) as info:
        rrr3.design(sc, {"manipulator.platform_sid_m": (0.1, 0.2)}, budget=2)
    assert info.value.key == "manipulator.platform_sid_m"
    assert "manipulator.platform_sid_m" in str(info.value)
    with pytest.raises(rrr3.ScenarioError) as info:
        rrr3.design(sc, {"manipulator.passive_length_m": (0.0, 0.2)}, budget=2)
    assert info.value.key == "manipulator.passive_length_m"
    with pytest.raises(rrr3.ScenarioError, match="LO < HI"):
        rrr3.design(sc, {"manipulator.platform_side_m": (0.2, 0.1)}, budget=2)
    with pytest.raises(ValueError, match="objective"):
        rrr3.design(sc, VARY, budget=2, objectives=["speed"])
    with pytest.raises(ValueError, match="max_extent_m"):
        rrr3.design(sc, VARY, budget=2, max_extent_m=-1.0)
    with pytest.raises(TypeError, match="vary"):
        rrr3.design(sc, {}, budget=2)


def test_dask_design_equals_the_in_process_design():
    distributed = pytest.importorskip(
        "dask.distributed",
        reason="dask.distributed is not importable: the Dask design test needs "
        "`pip install 'dask[distributed]'`",
    )
    kw = dict(budget=20, seed=3, particles=7, objectives=["size"], records=True)
    local = rrr3.design(coarse_paper(), VARY, **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = rrr3.design(coarse_paper(), VARY, client=client, **kw)
    assert remote == local


def test_ctrl_c_returns_the_best_so_far():
    import signal
    import sys
    import time

    code = (
        "import json, sys, rrr3\n"
        "print('started', flush=True)\n"
        "r = rrr3.design(rrr3.Scenario.paper(), {'manipulator.platform_side_m': (0.1, 0.17)},"
        " budget=100000, threads=1)\n"
        "print(json.dumps({'interrupted': r['interrupted'], 'n': r['evaluations'],"
        " 'best': r['best']['margin']}))\n"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(2.0)  # about a second of designs after the import (each a few ms)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=120)
    assert p.returncode == 0, out
    r = json.loads(out.strip().splitlines()[-1])
    assert r["interrupted"] is True
    assert 0 < r["n"] < 100000
    assert r["best"] > 0.0
