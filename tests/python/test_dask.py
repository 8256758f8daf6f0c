"""``rrr3.sweep`` on a Dask cluster: the same rows as in process, row for row."""

from __future__ import annotations

import pytest

import rrr3

distributed = pytest.importorskip(
    "dask.distributed",
    reason="dask.distributed is not importable: the Dask sweep test needs "
    "`pip install 'dask[distributed]'`",
)


def without_wall_time(rows):
    # The wall-clock time of a run is the one field that is not a function of the inputs.
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_dask_sweep_on_a_local_cluster_equals_the_in_process_sweep():
    sc = rrr3.Scenario.paper()
    sc.set("run.duration_s", 0.3)
    grid = {
        "controller.k_nm": [100.0, 110.0, 115.0, 120.0],
        "controller.null_damping_per_s": [0.0, 5.0],
        "integrator.kind": ["rk4", "dopri5"],
    }
    local = rrr3.sweep(sc, grid)
    assert len(local) == 16
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        remote = rrr3.sweep(sc, grid, client=client)
        # an uneven number of shards, more shards than workers
        remote5 = rrr3.sweep(sc, grid, client=client, shards=5)
        # a bad key raises the same typed error from a worker
        with pytest.raises(rrr3.ScenarioError) as info:
            rrr3.sweep(sc, {"controller.kp": [-1.0]}, client=client)
        assert info.value.key == "controller.kp"
    assert without_wall_time(remote) == without_wall_time(local)
    assert without_wall_time(remote5) == without_wall_time(local)
    assert [r["index"] for r in remote] == list(range(16))
