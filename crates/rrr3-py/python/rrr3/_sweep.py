"""``rrr3.sweep``: a scenario over the cartesian product of values of any keys, in parallel
in Rust, or split into shards over a Dask cluster."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence

from . import _rrr3

__all__ = ["sweep"]


def _axes(grid: Mapping[str, Sequence[Any]]) -> list:
    if not isinstance(grid, Mapping):
        raise TypeError("sweep: grid must be a mapping {dotted_key: [values, ...]}")
    return [(str(k), list(v) if not isinstance(v, (str, bytes)) else v) for k, v in grid.items()]


def _run_shard(scenario: "_rrr3.Scenario", axes: list, index: int, count: int,
               threads: int) -> List[Dict[str, Any]]:
    """One Dask task: the Rust sweep of shard ``index`` of ``count`` (GIL released)."""
    return _rrr3._sweep(scenario, axes, index, count, threads)


def sweep(
    scenario: "_rrr3.Scenario",
    grid: Mapping[str, Sequence[Any]],
    client: Optional[Any] = None,
    *,
    shards: Optional[int] = None,
    threads: Optional[int] = None,
) -> List[Dict[str, Any]]:
    """Run ``scenario`` at every point of the grid and return one row per point.

    ``grid`` maps dotted scenario keys to lists of values, e.g.
    ``{"controller.k_nm": [100, 110, 120], "controller.kp": [800, 1000]}``. The points are
    the cartesian product in row-major order (the last key varies fastest); each is the
    scenario with those keys set as by ``Scenario.set`` (a bad key or value raises
    ``ScenarioError`` before anything runs).

    Each row is a dict: ``index`` (the point's number), each key with its value, every field
    of ``summary.json`` but the scenario (``status``, ``stop_reason``, ``s_min_abs``,
    ``alpha_min_rad``, ``e_max_m``, ``tau_max_nm``, ``wall_time_s``, ...) and
    ``tau_max_abs_nm``. ``pandas.DataFrame(rows)`` makes a table of them.

    Without ``client`` the points run in this process on ``threads`` threads (default: all
    cores), in Rust with the GIL released, each thread taking the next point as it finishes
    one.

    With a ``dask.distributed.Client`` the grid is cut into ``shards`` deterministic slices
    (the same ``shard i of n`` as ``rrr3 sweep --shard I/N``: contiguous, balanced, in grid
    order; default four per worker thread, at most one per point), one task per shard; each
    task runs the Rust sweep of its slice on ``threads`` threads (default 1, since Dask
    already runs one task per worker thread), and the rows are gathered in grid order. The
    workers need rrr3 installed, and files the scenario names (a CSV path) must be at the
    same path on them.
    """
    axes = _axes(grid)
    if client is None:
        return _rrr3._sweep(scenario, axes, 0, 1, 0 if threads is None else int(threads))
    n_points = _rrr3._grid_len(axes)
    if shards is None:
        worker_threads = sum(client.nthreads().values()) or 1
        shards = 4 * worker_threads
    shards = max(1, min(int(shards), n_points))
    per_task = 1 if threads is None else int(threads)
    futures = [
        client.submit(_run_shard, scenario, axes, i, shards, per_task, pure=False)
        for i in range(shards)
    ]
    rows: List[Dict[str, Any]] = []
    for part in client.gather(futures):
        rows.extend(part)
    return rows
