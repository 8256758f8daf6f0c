"""The point calls over arrays: a batch of shape (..., k) equals the one-point calls row by
row, bit for bit (the same Rust function runs for each row), and is NaN exactly where the
one-point call raises ``UnreachableError`` / ``SingularError`` (or gets a NaN). Seeded
random poses, reachable and not, over the leading shapes (), (5,), (2, 3) and more."""

from __future__ import annotations

import numpy as np
import pytest

import rrr3
from test_errors import singular_configuration

# A box around the paper's workspace: about two thirds of its poses are reachable in +-+.
X_RANGE_M = (0.05, 0.50)
Y_RANGE_M = (0.00, 0.45)
ALPHA_RANGE_RAD = (-1.2, 1.2)
SHAPES = [(), (5,), (2, 3), (4, 1, 2)]
SEEDS = range(4)
MODES = ["+-+", "---", "+++"]


@pytest.fixture(scope="module")
def m():
    return rrr3.Manipulator.paper()


def random_poses(seed: int, lead: tuple) -> np.ndarray:
    rng = np.random.default_rng(seed)
    shape = lead + (3,)
    lo = np.array([X_RANGE_M[0], Y_RANGE_M[0], ALPHA_RANGE_RAD[0]])
    hi = np.array([X_RANGE_M[1], Y_RANGE_M[1], ALPHA_RANGE_RAD[1]])
    return lo + (hi - lo) * rng.random(shape)


def bits(a) -> np.ndarray:
    """The float64 bit patterns: equal bits, not merely equal values (-0.0 != 0.0 here)."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def assert_bits_equal(a, b) -> None:
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.array_equal(bits(a), bits(b))


def single_ik(m, pose, mode):
    try:
        return rrr3.ik(m, pose, mode)
    except rrr3.UnreachableError:
        return None


@pytest.mark.parametrize("lead", SHAPES)
@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("mode", MODES)
def test_ik_batch_equals_the_single_calls(m, lead, seed, mode):
    poses = random_poses(seed, lead)
    if lead == ():
        # one pose keeps today's type; as a batch of one it is the same numbers
        q = single_ik(m, poses, mode)
        r = rrr3.ik(m, poses[None, :], mode)
        assert r["reachable"].shape == (1,)
        if q is None:
            assert not r["reachable"][0]
        else:
            assert isinstance(q, rrr3.Configuration)
            assert_bits_equal(r["q"][0], q.q)
        return
    r = rrr3.ik(m, poses, mode)
    assert set(r) == {"theta", "phi", "alpha", "q", "s", "reachable"}
    for key, tail in [("theta", (3,)), ("phi", (3,)), ("alpha", ()), ("q", (7,)), ("s", ())]:
        assert r[key].shape == lead + tail and r[key].dtype == np.float64
    assert r["reachable"].shape == lead and r["reachable"].dtype == np.bool_
    n_reach = 0
    for idx in np.ndindex(*lead):
        q = single_ik(m, poses[idx], mode)
        if q is None:
            assert not r["reachable"][idx]
            assert np.isnan(r["q"][idx]).all() and np.isnan(r["s"][idx])
            assert np.isnan(r["theta"][idx]).all() and np.isnan(r["phi"][idx]).all()
            assert np.isnan(r["alpha"][idx])
        else:
            n_reach += 1
            assert r["reachable"][idx]
            assert_bits_equal(r["q"][idx], q.q)
            assert_bits_equal(r["theta"][idx], q.theta)
            assert_bits_equal(r["phi"][idx], q.phi)
            assert_bits_equal(r["alpha"][idx], q.alpha)
            assert_bits_equal(r["s"][idx], q.s)
    assert n_reach == r["reachable"].sum()


def test_ik_batch_has_both_kinds_of_rows(m):
    # the property test above would be vacuous if the box were all in or all out of reach
    r = rrr3.ik(m, random_poses(0, (200,)), "+-+")
    assert 0.2 < r["reachable"].mean() < 0.9


def test_ik_batch_nan_and_lists(m):
    poses = [[0.23, 0.20, 0.0], [np.nan, 0.2, 0.0], [2.0, 0.0, 0.0]]
    r = rrr3.ik(m, poses)  # nested lists are a batch too
    assert r["reachable"].tolist() == [True, False, False]
    assert_bits_equal(r["q"][0], rrr3.ik(m, poses[0]).q)
    empty = rrr3.ik(m, np.zeros((0, 3)))
    assert empty["q"].shape == (0, 7) and empty["reachable"].shape == (0,)
    # strided and non-float64 input: the same numbers
    wide = np.zeros((3, 6))
    wide[:, ::2] = np.array([[0.23, 0.20, 0.0], [0.25, 0.21, 0.1], [0.3, 0.2, -0.2]])
    assert_bits_equal(rrr3.ik(m, wide[:, ::2])["q"], rrr3.ik(m, wide[:, ::2].copy())["q"])


def test_batch_shape_errors_name_the_argument_and_shape(m):
    with pytest.raises(ValueError, match=r"pose: expected shape \(3,\) or \(\.\.\., 3\), got shape \(4, 2\)"):
        rrr3.ik(m, np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"theta: .*got shape \(2, 7\)"):
        rrr3.fk_all(m, np.zeros((2, 7)))
    with pytest.raises(ValueError, match=r"q: .*got shape \(5, 3\)"):
        rrr3.j1(m, np.zeros((5, 3)))
    with pytest.raises(TypeError, match="pose: expected"):
        rrr3.ik(m, [["a", "b", "c"]])
    model = rrr3.Model(m)
    near = np.array([[0.23, 0.20, 0.0], [0.24, 0.20, 0.05], [0.25, 0.21, -0.05], [0.22, 0.19, 0.1]])
    r = rrr3.ik(m, near)
    assert r["reachable"].all()
    q = r["q"]
    with pytest.raises(ValueError, match=r"do not broadcast: q \(4,\), theta_dot \(3,\), tau \(\)"):
        model.forward_dynamics(q, np.zeros((3, 3)), np.zeros(3))
    # a finite row that does not close the loop is bad input: raised, with its index
    bad = q.copy()
    bad[2, 0] += 0.01
    with pytest.raises(ValueError, match=r"q\[2\]: the configuration does not close the loop"):
        rrr3.j_phi_theta(m, bad)
    with pytest.raises(ValueError, match=r"q\[1, 0\]: the configuration does not close"):
        model.forward_dynamics(bad.reshape(2, 2, 7), np.zeros(3), np.zeros(3))


JACOBIANS = [
    ("j_phi_theta", lambda m, q: rrr3.j_phi_theta(m, q), (4, 3)),
    ("j_q_theta", lambda m, q: rrr3.j_q_theta(m, q), (7, 3)),
    ("j1", lambda m, q: rrr3.j1(m, q), (2, 3)),
    ("dp_dtheta det", lambda m, q: rrr3.dp_dtheta(m, q, "det"), (3,)),
    ("dp_dtheta s", lambda m, q: rrr3.dp_dtheta(m, q, "s"), (3,)),
    ("ds_dtheta", lambda m, q: rrr3.ds_dtheta(m, q), (3,)),
]


@pytest.mark.parametrize("name,call,tail", JACOBIANS, ids=[j[0] for j in JACOBIANS])
@pytest.mark.parametrize("lead", SHAPES[1:])
@pytest.mark.parametrize("seed", SEEDS)
def test_jacobian_batch_equals_the_single_calls(m, name, call, tail, lead, seed):
    r = rrr3.ik(m, random_poses(seed, lead))
    qs = r["q"]
    out = call(m, qs)
    assert out.shape == lead + tail and out.dtype == np.float64
    for idx in np.ndindex(*lead):
        if r["reachable"][idx]:
            assert_bits_equal(out[idx], call(m, rrr3.Configuration.from_q(qs[idx])))
        else:
            assert np.isnan(out[idx]).all()  # an unreachable row of ik stays NaN


@pytest.mark.parametrize("lead", SHAPES[1:])
def test_det_batch_equals_the_single_calls(m, lead):
    r = rrr3.ik(m, random_poses(7, lead))
    det = rrr3.det_j_eta_phi(m, r["q"])
    assert det.shape == lead
    for idx in np.ndindex(*lead):
        if r["reachable"][idx]:
            assert_bits_equal(det[idx], rrr3.det_j_eta_phi(m, r["q"][idx]))
        else:
            assert np.isnan(det[idx])


def test_singular_rows_are_nan_in_a_batch(m):
    qs = singular_configuration(m)
    ok = rrr3.ik(m, (0.23, 0.20, 0.0))
    batch = np.stack([ok.q, qs.q])
    with pytest.raises(rrr3.SingularError):
        rrr3.j_phi_theta(m, qs)
    j = rrr3.j_phi_theta(m, batch)
    assert_bits_equal(j[0], rrr3.j_phi_theta(m, ok))
    assert np.isnan(j[1]).all()
    acc = rrr3.Model(m).forward_dynamics(batch, [0.1, 0.2, 0.3], [1.0, 0.0, 0.0])
    assert np.isfinite(acc[0]).all() and np.isnan(acc[1]).all()


@pytest.mark.parametrize("lead", SHAPES[1:3])
@pytest.mark.parametrize("seed", range(2))
def test_fk_all_batch_equals_the_single_calls(m, lead, seed):
    r = rrr3.ik(m, random_poses(seed, lead))
    out = rrr3.fk_all(m, r["theta"])
    assert np.shape(np.empty(lead, dtype=object)) == lead
    for idx in np.ndindex(*lead):
        item = out
        for i in idx:
            item = item[i]
        assert isinstance(item, list)
        if r["reachable"][idx]:
            single = rrr3.fk_all(m, r["theta"][idx])
            assert item == single and len(single) >= 1
            # the ik solution is one of the assembly modes
            assert any(abs(c.alpha - r["alpha"][idx]) < 1e-9 for c in item)
        else:
            assert item == []  # a NaN θ has no assembly mode
    assert len(out) == lead[0]


@pytest.mark.parametrize("seed", SEEDS)
def test_forward_dynamics_batch_broadcasts_and_equals_the_single_calls(m, seed):
    model = rrr3.Model(m)
    rng = np.random.default_rng(100 + seed)
    r = rrr3.ik(m, random_poses(seed, (2, 3)))
    theta_dot = rng.uniform(-1.0, 1.0, (3, 3))  # leading (3,) broadcasts against (2, 3)
    tau = rng.uniform(-1.0, 1.0, 3)              # one τ for every row
    acc = model.forward_dynamics(r["q"], theta_dot, tau)
    assert acc.shape == (2, 3, 3)
    for i, j in np.ndindex(2, 3):
        if r["reachable"][i, j]:
            one = model.forward_dynamics(rrr3.Configuration.from_q(r["q"][i, j]), theta_dot[j], tau)
            assert_bits_equal(acc[i, j], one)
        else:
            assert np.isnan(acc[i, j]).all()
    # a single q against a batch of θ̇
    q0 = rrr3.ik(m, (0.23, 0.20, 0.0))
    acc = model.forward_dynamics(q0, theta_dot, tau)
    assert acc.shape == (3, 3)
    for j in range(3):
        assert_bits_equal(acc[j], model.forward_dynamics(q0, theta_dot[j], tau))
    # a single point keeps today's type and shape
    one = model.forward_dynamics(q0, theta_dot[0], tau)
    assert isinstance(one, np.ndarray) and one.shape == (3,)


def test_a_large_ik_batch_split_over_the_cores_equals_the_single_calls(m):
    # 20 000 poses: above the size (8192) from which ik's batch runs on several threads, so
    # the split into chunks is exercised; every row is still the one-pose call's bits.
    poses = random_poses(11, (20_000,))
    r = rrr3.ik(m, poses, "+-+")
    assert 0.2 < r["reachable"].mean() < 0.9
    q_single = np.full((len(poses), 7), np.nan)
    s_single = np.full(len(poses), np.nan)
    for i, pose in enumerate(poses):
        q = single_ik(m, pose, "+-+")
        if q is not None:
            q_single[i], s_single[i] = q.q, q.s
    assert np.array_equal(~np.isnan(s_single), r["reachable"])
    assert_bits_equal(r["q"], q_single)
    assert_bits_equal(r["s"], s_single)
    assert_bits_equal(r["theta"], q_single[:, :3])
    assert_bits_equal(r["alpha"], q_single[:, 6])
