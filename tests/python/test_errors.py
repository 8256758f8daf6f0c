"""Every exception class of ``rrr3`` (``rrr3._errors.__all__``), raised by a real call where
the public API can raise it: its type, its fields (``err.fields`` and the attributes) and
that it pickles with them (a Dask worker's error reaches the client that way)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import rrr3
from rrr3 import _errors

PAPER_START = (0.23, 0.20, 0.0)


@pytest.fixture(scope="module")
def m():
    return rrr3.Manipulator.paper()


def round_trip(err: rrr3.Rrr3Error) -> None:
    """The error pickles to an equal one: same class, message and fields."""
    again = pickle.loads(pickle.dumps(err))
    assert type(again) is type(err)
    assert str(again) == str(err)
    assert again.fields == err.fields
    assert set(err.fields) == set(type(err)._fields)
    for name, value in err.fields.items():
        assert getattr(err, name) == value or (value != value and getattr(err, name) != getattr(err, name))


def singular_configuration(m):
    """A configuration with |S| < 1e-10: bisect α for S = 0 at a fixed centroid (in the
    paper's mode S changes sign along α there); 200 halvings reach the double next to the
    root."""
    x, y = 0.30, 0.20
    r = rrr3.ik(m, np.column_stack([np.full(301, x), np.full(301, y), np.linspace(-1.5, 1.5, 301)]))
    s, alpha = r["s"], r["alpha"]
    k = next(i for i in range(300) if s[i] * s[i + 1] < 0)
    lo, hi = alpha[k], alpha[k + 1]
    s_lo = rrr3.ik(m, (x, y, lo)).s
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if rrr3.ik(m, (x, y, mid)).s * s_lo > 0:
            lo = mid
        else:
            hi = mid
    q = rrr3.ik(m, (x, y, lo))
    assert abs(q.s) < 1e-10
    return q


def test_every_class_is_covered_here():
    # A class added to _errors.py without a test here fails this test.
    covered = {"Rrr3Error", "ScenarioError", "UnreachableError", "SingularError",
               "NotConvergedError", "BranchJumpError"}
    assert set(_errors.__all__) == covered
    for name in covered:
        assert getattr(rrr3, name) is getattr(_errors, name)
        assert issubclass(getattr(rrr3, name), rrr3.Rrr3Error)


def test_scenario_error(tmp_path):
    with pytest.raises(rrr3.ScenarioError) as info:
        rrr3.Scenario.from_toml("[controller]\nk_nm = -1.0\n")
    e = info.value
    assert isinstance(e, ValueError) and isinstance(e, rrr3.Rrr3Error)
    assert e.key == "controller.k_nm" and e.fields == {"key": "controller.k_nm"}
    round_trip(e)
    sc = rrr3.Scenario.paper()
    with pytest.raises(rrr3.ScenarioError) as info:
        sc.set("controller.bogus", 1)
    assert info.value.key == "controller.bogus"
    round_trip(info.value)


def test_unreachable_error(m):
    with pytest.raises(rrr3.UnreachableError) as info:
        rrr3.ik(m, (2.0, 0.0, 0.0))
    e = info.value
    assert isinstance(e, ValueError)
    assert e.leg == 1
    # the vertex is outside the annulus [|l - r|, l + r] by excess_m
    assert e.min_m == pytest.approx(0.25 - 1 / 6, rel=1e-15)
    assert e.max_m == pytest.approx(0.25 + 1 / 6, rel=1e-15)
    assert e.excess_m == pytest.approx(e.distance_m - e.max_m, rel=1e-12)
    round_trip(e)


def test_singular_error(m):
    q = singular_configuration(m)
    with pytest.raises(rrr3.SingularError) as info:
        rrr3.j_phi_theta(m, q)
    e = info.value
    assert isinstance(e, ArithmeticError)
    assert abs(e.s_value) < 1e-10 and e.threshold == 1e-10
    assert e.s_value == q.s  # the S of the configuration, not a recomputation elsewhere
    round_trip(e)
    with pytest.raises(rrr3.SingularError) as info:
        rrr3.Model(m).forward_dynamics(q, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    round_trip(info.value)


def test_not_converged_error(m):
    # A long step of θ3 down from the paper's start: the Newton corrector does not reach
    # the loop closure within its iterations even after the halvings.
    q = rrr3.ik(m, PAPER_START)
    with pytest.raises(rrr3.NotConvergedError) as info:
        rrr3.follow_branch(m, q, q.theta + np.array([0.0, 0.0, -0.5]))
    e = info.value
    assert not isinstance(e, ValueError)
    assert isinstance(e.iterations, int) and e.iterations > 0
    assert e.residual > 1e-9  # above the solved-configuration tolerance
    round_trip(e)


def test_branch_jump_error(m):
    # θ1 + 2 rad from the paper's start: the configuration found is in another working mode.
    q = rrr3.ik(m, PAPER_START)
    with pytest.raises(rrr3.BranchJumpError) as info:
        rrr3.follow_branch(m, q, q.theta + np.array([2.0, 0.0, 0.0]))
    e = info.value
    assert e.kind == "WorkingMode"
    assert e.modes_before == "+-+" and e.modes_after != e.modes_before
    assert len(e.modes_after) == 3 and set(e.modes_after) <= {"+", "-"}
    assert np.isfinite([e.s_before, e.s_after, e.correction_rad]).all()
    assert set(e.fields) == {"s_before", "s_after", "modes_before", "modes_after",
                             "correction_rad", "kind"}
    round_trip(e)


def test_rrr3_error_base():
    # No input of the public API raises the base class itself: it is what the extension
    # raises for failures that are not the caller's input (the eigenvalue solver of fk_all
    # failing, a scenario that cannot be serialised, a layer's error added later), none of
    # which a valid or invalid argument produces. So it is built directly here, as the
    # extension builds it; every subclass above is also caught as an Rrr3Error.
    e = rrr3.Rrr3Error("eigenvalue solver failed")
    assert e.fields == {} and str(e) == "eigenvalue solver failed"
    round_trip(e)
    with pytest.raises(TypeError, match="unknown fields"):
        rrr3.Rrr3Error("x", leg=1)
    with pytest.raises(rrr3.Rrr3Error):
        rrr3.ik(rrr3.Manipulator.paper(), (2.0, 0.0, 0.0))
