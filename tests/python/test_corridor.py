"""The analysis layer from Python: ``rrr3.corridor`` equals ``rrr3 corridor --json`` and
carries its profile and map as arrays; ``rrr3.s_map`` is S by IK over numpy arrays."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest

import rrr3


def cli_json(cli, *args):
    out = subprocess.run([str(cli), "corridor", "--json", *args], capture_output=True, check=False)
    assert out.returncode in (0, 1), out.stderr.decode()
    return json.loads(out.stdout)


@pytest.mark.parametrize("rho", [None, 3.0])
def test_corridor_equals_the_cli_json(cli, rho):
    sc = rrr3.Scenario.paper()
    got = rrr3.corridor(sc, max_turn_rad_per_m=rho)
    want = cli_json(cli, *(["--max-turn-rad-per-m", str(rho)] if rho is not None else []))
    # Every contract field, to the bit (one code path: rrr3_sim::corridor_json).
    for key, value in want.items():
        assert got[key] == value, key
    p = got["profile"]
    n = got["grid"][0]
    assert all(len(p[k]) == n for k in ("s_m", "t_s", "x_m", "y_m", "alpha_rad", "abs_s"))
    # The margin is the profile's min |S|, and the profile starts at the start orientation.
    assert float(p["abs_s"].min()) == got["margin"]
    assert p["alpha_rad"][0] == sc.get("start.alpha_rad")
    # The slope bound holds between nodes.
    rho_eff = got["effective_max_turn_rad_per_m"]
    assert np.all(np.abs(np.diff(p["alpha_rad"])) <= rho_eff * np.diff(p["s_m"]) * (1 + 1e-9) + 1e-12)
    # The map: |S| over (path, α), NaN where blocked, never above what IK gives.
    m = got["map"]
    assert m["abs_s"].shape == (len(m["alpha_rad"]), len(m["s_m"]))
    assert np.isfinite(m["abs_s"]).any() and np.isnan(m["abs_s"]).any()


def test_a_slow_turn_beats_the_fixed_orientation():
    got = rrr3.corridor(rrr3.Scenario.paper(), max_turn_rad_per_m=3.0)
    assert abs(got["effective_max_turn_rad_per_m"] - 3.0) <= 0.02 * 3.0
    assert got["margin"] > got["fixed_orientation_min_abs_s"] + 0.005


def test_corridor_bad_option_names_the_key():
    with pytest.raises(rrr3.ScenarioError) as e:
        rrr3.corridor(rrr3.Scenario.paper(), max_turn_rad_per_m=-1.0)
    assert e.value.key == "corridor.max_turn_rad_per_m"


def test_s_map_is_s_by_ik_elementwise_with_nan_out_of_reach():
    m = rrr3.Manipulator.paper()
    xs, ys = np.meshgrid(np.linspace(-0.1, 0.6, 23), np.linspace(-0.1, 0.5, 17))
    s = rrr3.s_map(m, "+-+", xs, ys, 0.3)
    assert s.shape == xs.shape
    reach = 0
    for x, y, v in zip(xs.ravel(), ys.ravel(), s.ravel()):
        try:
            q = rrr3.ik(m, (x, y, 0.3), "+-+")
        except rrr3.UnreachableError:
            assert math.isnan(v)
            continue
        reach += 1
        assert abs(v - q.s) <= 1e-12 * (1 + abs(q.s))
    assert 0 < reach < xs.size
    with pytest.raises(ValueError):
        rrr3.s_map(m, "+-+", xs, ys[:3], 0.3)


def test_a_branch_jump_raises_branch_jump_error_with_its_fields():
    # Issue 20, defect 1: the extension passed a `kind` field the class did not list, so a
    # branch jump surfaced as a RuntimeError. A large step of θ from the paper's start pose
    # makes the Newton correction leave the branch.
    m = rrr3.Manipulator.paper()
    q = rrr3.ik(m, (0.23, 0.20, 0.0), "+-+")
    with pytest.raises(rrr3.BranchJumpError) as e:
        rrr3.follow_branch(m, q, q.theta + np.array([-2.5, -2.5, 0.8]))
    err = e.value
    assert err.kind == "Correction"
    assert err.modes_before == "+-+" and err.modes_after == "+-+"
    assert err.s_before > err.s_after > 0.0 and err.correction_rad > 0.0
    assert set(err.fields) == {"s_before", "s_after", "modes_before", "modes_after",
                               "correction_rad", "kind"}
