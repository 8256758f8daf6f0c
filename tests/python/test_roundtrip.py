"""Round trips through the Python front: numpy in and out, scenario keys, a run from Python
against the `rrr3` command's files, errors with their fields, in-process sweeps."""

from __future__ import annotations

import csv
import json
import pickle
import subprocess
from pathlib import Path

import numpy as np
import pytest

import rrr3

PAPER_START = (0.23, 0.20, 0.0)
# Exactly representable in float32 and as integers over 4, so every input dtype below
# converts to the same float64 values.
THETA_DOT = [0.25, -0.5, 0.75]
TAU = [0.125, -0.25, 1.0]


@pytest.fixture(scope="module")
def m():
    return rrr3.Manipulator.paper()


@pytest.fixture(scope="module")
def q(m):
    return rrr3.ik(m, PAPER_START, "+-+")


def assert_float64_c(a: np.ndarray, shape) -> None:
    assert isinstance(a, np.ndarray)
    assert a.dtype == np.float64
    assert a.flags.c_contiguous
    assert a.shape == shape


def layouts(values):
    """The same three numbers as many kinds of input."""
    v = np.asarray(values, dtype=np.float64)
    wide = np.zeros(9)
    wide[::3] = v
    fortran = np.asfortranarray(np.stack([v, 2 * v, 3 * v]))  # rows strided in memory
    rev = v[::-1].copy()[::-1]
    return {
        "c": v.copy(),
        "strided": wide[::3],
        "fortran-row": fortran[0],
        "reversed": rev,
        "list": list(values),
        "tuple": tuple(values),
        "float32": v.astype(np.float32),
        "readonly": np.frombuffer(v.tobytes(), dtype=np.float64),
    }


def test_numpy_inputs_of_any_layout_give_identical_results(m, q):
    model = rrr3.Model(m)
    reference = model.forward_dynamics(q, np.array(THETA_DOT), np.array(TAU))
    kinds = layouts(THETA_DOT)
    for name in ("strided", "fortran-row", "reversed"):
        assert not kinds[name].flags.c_contiguous, name
    assert not kinds["readonly"].flags.writeable
    for name, td in kinds.items():
        for tau_name, tau in layouts(TAU).items():
            got = model.forward_dynamics(q, td, tau)
            assert_float64_c(got, (3,))
            assert np.array_equal(got, reference), (name, tau_name)
    # q as a 7-vector, strided, equals the Configuration
    wide = np.zeros(14)
    wide[::2] = q.q
    assert np.array_equal(model.forward_dynamics(wide[::2], THETA_DOT, TAU), reference)
    # integer arrays
    assert np.array_equal(model.forward_dynamics(q, np.array([1, -2, 3]) / 4, TAU), reference)


def test_numpy_outputs_are_float64_c_contiguous(m, q):
    model = rrr3.Model(m)
    for a, shape in [
        (q.theta, (3,)), (q.phi, (3,)), (q.q, (7,)),
        (rrr3.j_phi_theta(m, q), (4, 3)), (rrr3.j_q_theta(m, q), (7, 3)),
        (rrr3.j1(m, q), (2, 3)), (rrr3.dp_dtheta(m, q), (3,)), (rrr3.ds_dtheta(m, q), (3,)),
        (model.mass_matrix(q), (7, 7)),
        (model.reduced(q, THETA_DOT).m_theta, (3, 3)),
        (model.reduced(q, THETA_DOT).c_theta_theta_dot, (3,)),
        (model.multipliers(q, THETA_DOT, TAU).joint_force_on_platform_n, (3, 2)),
        (model.multipliers(q, THETA_DOT, TAU).q_ddot, (7,)),
        (m.base_m, (3, 2)),
    ]:
        assert_float64_c(a, shape)
    # outputs are fresh arrays: writing to one does not change the object
    t = q.theta
    t[0] = 99.0
    assert q.theta[0] != 99.0


def test_bad_array_inputs_are_value_errors(m, q):
    model = rrr3.Model(m)
    with pytest.raises(ValueError, match="theta_dot: expected 3 numbers"):
        model.forward_dynamics(q, [1.0, 2.0], TAU)
    # a 2-D tau is a batch of three; its last axis must be 3 (the message names the shape)
    with pytest.raises(ValueError, match=r"tau: expected shape \(3,\) or \(\.\.\., 3\), got shape \(3, 1\)"):
        model.forward_dynamics(q, THETA_DOT, np.zeros((3, 1)))
    with pytest.raises(ValueError, match="tau: expected 3 numbers"):
        model.forward_dynamics(q, THETA_DOT, np.zeros(4))
    with pytest.raises(ValueError):
        model.forward_dynamics(q, [np.nan, 0.0, 0.0], TAU)
    with pytest.raises(ValueError):
        model.forward_dynamics(q, THETA_DOT, [np.inf, 0.0, 0.0])
    with pytest.raises(TypeError):
        model.forward_dynamics(q, "abc", TAU)
    with pytest.raises(ValueError, match="does not close the loop"):
        model.forward_dynamics(q.q + 0.01, THETA_DOT, TAU)
    with pytest.raises(ValueError, match="working mode"):
        rrr3.ik(m, PAPER_START, "+-")


def test_dynamics_are_consistent(m, q):
    model = rrr3.Model(m)
    m_theta, c = model.reduced(q, THETA_DOT)  # unpacks
    acc = model.forward_dynamics(q, THETA_DOT, TAU)
    np.testing.assert_allclose(m_theta @ acc + c, TAU, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(model.inverse_dynamics(q, THETA_DOT, acc), TAU, rtol=1e-12,
                               atol=1e-15)
    np.testing.assert_allclose(model.multipliers(q, THETA_DOT, TAU).theta_ddot, acc,
                               rtol=1e-9)
    td = np.array(THETA_DOT)
    assert model.energy(q, td) == pytest.approx(0.5 * td @ m_theta @ td, rel=1e-14)
    jq = rrr3.j_q_theta(m, q)
    full = model.mass_matrix(q)
    assert model.energy(q, td) == pytest.approx(0.5 * (jq @ td) @ full @ (jq @ td), rel=1e-12)


def test_kinematics_round_trip(m, q):
    assert q.mode == "+-+"
    assert q.loop_residual(m) < 1e-15
    assert q.pose(m) == pytest.approx(PAPER_START, abs=1e-15)
    sols = rrr3.fk_all(m, q.theta)
    assert any(abs(s.alpha) < 1e-9 and s.mode == "+-+" for s in sols)
    assert all(isinstance(s.s, float) for s in sols)
    nxt = rrr3.follow_branch(m, q, q.theta + 1e-3)
    assert nxt.loop_residual(m) < 1e-12 and nxt.mode == q.mode
    assert rrr3.det_j_eta_phi(m, q) == pytest.approx(
        -m.platform_side_m * np.prod(m.passive_length_m) * q.s, rel=1e-12)
    assert pickle.loads(pickle.dumps(q)) == q
    assert rrr3.Configuration.from_q(q.q) == q


def test_unreachable_error_has_its_fields_and_pickles(m):
    with pytest.raises(rrr3.UnreachableError) as info:
        rrr3.ik(m, (2.0, 0.0, 0.0))
    e = info.value
    assert isinstance(e, ValueError)
    assert e.leg == 1 and e.excess_m > 1.0 and e.min_m < e.max_m < e.distance_m
    again = pickle.loads(pickle.dumps(e))
    assert type(again) is rrr3.UnreachableError and again.fields == e.fields
    assert str(again) == str(e)


def test_singular_error_has_s(m):
    # Bisect α at a fixed centroid for S = 0 (in the paper's mode, S changes sign on α).
    x, y = 0.30, 0.20
    alphas = np.linspace(-1.5, 1.5, 301)
    ss = []
    for a in alphas:
        try:
            ss.append(rrr3.ik(m, (x, y, a), "+-+").s)
        except rrr3.UnreachableError:
            ss.append(np.nan)
    ss = np.array(ss)
    k = next(i for i in range(len(ss) - 1) if ss[i] * ss[i + 1] < 0)
    lo, hi = alphas[k], alphas[k + 1]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if rrr3.ik(m, (x, y, mid), "+-+").s * rrr3.ik(m, (x, y, lo), "+-+").s > 0:
            lo = mid
        else:
            hi = mid
    q = rrr3.ik(m, (x, y, lo), "+-+")
    assert abs(q.s) < 1e-10
    with pytest.raises(rrr3.SingularError) as info:
        rrr3.Model(m).forward_dynamics(q, THETA_DOT, TAU)
    assert abs(info.value.s_value) < 1e-10 and info.value.threshold == 1e-10
    with pytest.raises(rrr3.SingularError):
        rrr3.j_phi_theta(m, q)


# --- scenarios --------------------------------------------------------------------------

def test_set_goes_through_the_parser():
    sc = rrr3.Scenario.paper()
    sc.set("controller.k_nm", 150)
    assert sc.get("controller.k_nm") == 150.0
    sc.set("controller.k_nm", np.float64(140.5))
    assert sc.get("controller.k_nm") == 140.5
    # a numpy integer (run.record_every, which main's test used, is gone from the format)
    sc.set("corridor.path_samples", np.int64(60))
    assert sc.get("corridor.path_samples") == 60
    sc.set("integrator.kind", "dopri5")
    sc.set("start.position_m", np.array([0.23, 0.20]))
    assert sc.get("start.position_m") == [0.23, 0.20]
    sc.set("controller.kv", 40.0)
    sc.set("controller.kv", None)  # unset: back to 2√kp
    assert sc.get("controller.kv") is None
    assert rrr3.Scenario.from_toml(sc.to_toml()) == sc


@pytest.mark.parametrize("key, value, named", [
    ("controller.k_mn", 1.0, "controller.k_mn"),
    ("controler.k_nm", 1.0, "controler.k_nm"),
    ("nonsense", 1, "nonsense"),
    ("controller.kp", -1.0, "controller.kp"),
    ("controller.kp", "fast", "controller.kp"),
    ("controller.kp.x", 1.0, "controller.kp.x"),
    ("run.duration_s", 0.0, "run.duration_s"),
    ("integrator.kind", "euler", "integrator.kind"),
])
def test_a_bad_key_or_value_in_set_raises_value_error_naming_it(key, value, named):
    sc = rrr3.Scenario.paper()
    before = sc.copy()
    with pytest.raises(ValueError, match=named.replace(".", r"\.")) as info:
        sc.set(key, value)
    assert isinstance(info.value, rrr3.ScenarioError)
    assert info.value.key == named
    assert sc == before


def test_from_toml_takes_text_and_from_file_a_path(tmp_path):
    text = rrr3.Scenario.paper().to_toml().replace("k_nm = 115.0", "k_nm = 120.0")
    a = rrr3.Scenario.from_toml(text)
    p = tmp_path / "s.toml"
    p.write_text(text)
    b = rrr3.Scenario.from_file(p)
    c = rrr3.Scenario.from_file(str(p))
    assert a.get("controller.k_nm") == b.get("controller.k_nm") == c.get("controller.k_nm") == 120.0
    assert b.base_dir == tmp_path and c.base_dir == tmp_path
    assert b == c  # (a differs from them in base_dir only)
    assert a.to_toml() == b.to_toml()
    with pytest.raises(rrr3.ScenarioError, match="controller.bogus"):
        rrr3.Scenario.from_toml("[controller]\nbogus = 1\n")
    with pytest.raises(FileNotFoundError):
        rrr3.Scenario.from_file(tmp_path / "missing.toml")
    # no guessing: a path object is refused by from_toml, which points to from_file
    with pytest.raises(TypeError, match=r"Scenario\.from_file"):
        rrr3.Scenario.from_toml(p)
    with pytest.raises(TypeError, match="from_file: expected a path"):
        rrr3.Scenario.from_file(3)
    # a string is text, even when it names an existing file: it does not parse as TOML
    with pytest.raises(rrr3.ScenarioError):
        rrr3.Scenario.from_toml(str(p))
    manip = rrr3.Manipulator.from_toml("platform_side_m = 0.12\n")
    assert manip.platform_side_m == 0.12
    assert rrr3.Manipulator.from_toml(text) == rrr3.Manipulator.paper()
    with pytest.raises(rrr3.ScenarioError, match="manipulator.platform_side_m"):
        rrr3.Manipulator.from_toml("platform_side_m = -1.0\n")
    sc = pickle.loads(pickle.dumps(a))
    assert sc == a


# --- a run from Python equals the CLI's, bit for bit -----------------------------------

def read_csv(path: Path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


@pytest.mark.parametrize("k_nm, status", [(115, "completed"), (0, "failed")])
def test_a_run_from_python_equals_the_cli_csv_bit_for_bit(cli, tmp_path, k_nm, status):
    out_cli = tmp_path / "cli"
    proc = subprocess.run(
        [str(cli), "run", "--out", str(out_cli), "--no-plots", "--quiet", "--k", str(k_nm)],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.returncode == (0 if status == "completed" else 1), proc.stderr

    sc = rrr3.Scenario.paper()
    sc.set("controller.k_nm", k_nm)
    result = sc.run()
    assert result.status == status
    header, table = read_csv(out_cli / "timeseries.csv")
    assert header == list(rrr3.CSV_COLUMNS) == result.columns
    assert len(result) == table.shape[0]
    for j, name in enumerate(header):
        ours = result[name]
        assert ours.dtype == np.float64
        assert np.array_equal(ours.view(np.uint64), table[:, j].view(np.uint64)), name
    assert np.array_equal(result.to_numpy().view(np.uint64), table.view(np.uint64))

    out_py = tmp_path / "py"
    result.write(out_py)
    for name in ("timeseries.csv", "scenario.toml"):
        assert (out_py / name).read_bytes() == (out_cli / name).read_bytes(), name
    cli_summary = json.loads((out_cli / "summary.json").read_text())
    py_summary = result.summary
    for s in (cli_summary, py_summary):
        s.pop("wall_time_s")
    assert py_summary == cli_summary
    assert result.stop_reason == cli_summary["stop_reason"]


def test_run_result_api():
    sc = rrr3.Scenario.paper()
    sc.set("run.duration_s", 0.05)
    r = sc.run()
    assert r.status == "completed" and r.stop_reason == "completed"
    assert set(r.keys()) == set(rrr3.CSV_COLUMNS) and "alpha_rad" in r and "nope" not in r
    with pytest.raises(KeyError, match="alpha_rad"):
        r["alpha"]
    s = r.summary
    # 0.05 s on the default 1 ms output grid: t = 0 and 50 records after it.
    assert s["status"] == "completed" and s["records"] == len(r) == 51
    assert s["scenario"]["controller"]["k_nm"] == 115.0
    assert r["t_s"][-1] == pytest.approx(0.05)
    d = r.to_dict()
    assert list(d) == list(rrr3.CSV_COLUMNS)
    pd = pytest.importorskip("pandas", reason="to_pandas needs pandas")
    df = r.to_pandas()
    assert list(df.columns) == list(rrr3.CSV_COLUMNS) and len(df) == len(r)
    assert np.array_equal(df["alpha_rad"].to_numpy(), r["alpha_rad"])
    assert isinstance(df, pd.DataFrame)


def test_a_singular_stop_is_a_result_not_an_exception():
    sc = rrr3.Scenario.paper()
    sc.set("controller.kind", "no-avoidance")
    r = sc.run()
    assert r.status == "failed" and r.stop_reason == "singularity"
    assert 0.8 < r.summary["t_end_s"] < 1.0
    assert "type-II singularity" in r.stop_detail


# --- in-process sweeps ------------------------------------------------------------------

def strip(row):
    return {k: v for k, v in row.items() if k != "wall_time_s"}


def test_sweep_rows_are_the_runs_in_grid_order():
    sc = rrr3.Scenario.paper()
    sc.set("run.duration_s", 0.1)
    grid = {"controller.k_nm": [100, 130], "controller.kp": [800.0, 1000.0, 1200.0]}
    rows = rrr3.sweep(sc, grid)
    assert [r["index"] for r in rows] == list(range(6))
    assert [(r["controller.k_nm"], r["controller.kp"]) for r in rows] == [
        (k, kp) for k in grid["controller.k_nm"] for kp in grid["controller.kp"]]
    for r in rows:
        one = sc.copy()
        one.set("controller.k_nm", r["controller.k_nm"])
        one.set("controller.kp", r["controller.kp"])
        summary = one.run().summary
        summary.pop("scenario")
        assert strip({k: r[k] for k in summary}) == strip(summary)
    # shards of the same grid, concatenated in shard order, are the same rows
    axes = list(grid.items())
    for n in (1, 2, 4, 6):
        joined = [row for i in range(n) for row in rrr3._rrr3._sweep(sc, axes, i, n, 1)]
        assert [strip(r) for r in joined] == [strip(r) for r in rows]


def test_sweep_checks_every_point_before_running():
    sc = rrr3.Scenario.paper()
    with pytest.raises(rrr3.ScenarioError, match="controller.kp"):
        rrr3.sweep(sc, {"controller.kp": [1000.0, -5.0]})
    with pytest.raises(rrr3.ScenarioError, match="controller.nope"):
        rrr3.sweep(sc, {"controller.nope": [1.0]})
    with pytest.raises(TypeError):
        rrr3.sweep(sc, [("controller.kp", [1.0])])
