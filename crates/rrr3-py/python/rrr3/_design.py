"""``rrr3.design``: the manipulator's geometry optimised for the corridor margin of one or
more tasks, searched in Rust, with batches of designs in this process or on a Dask cluster."""

from __future__ import annotations

from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _rrr3

__all__ = ["design"]


def _vary(vary: Mapping[str, Tuple[float, float]]) -> List[Tuple[str, float, float]]:
    if not isinstance(vary, Mapping) or not vary:
        raise TypeError("design: vary must be a non-empty mapping {dotted_key: (lo, hi)}")
    out = []
    for key, bounds in vary.items():
        try:
            lo, hi = bounds
        except (TypeError, ValueError):
            raise TypeError(f"design: vary[{key!r}] must be a pair (lo, hi)") from None
        out.append((str(key), float(lo), float(hi)))
    return out


def _evaluate_chunk(scenarios: list, vary: list, objectives: list, max_extent_m: Optional[float],
                    first_index: int, xs: list, threads: int) -> List[Dict[str, Any]]:
    """One Dask task: designs ``xs`` evaluated in Rust (GIL released)."""
    return _rrr3._design_evaluate(scenarios, vary, objectives, max_extent_m, first_index, xs,
                                  threads)


def design(
    scenarios: Union["_rrr3.Scenario", Sequence["_rrr3.Scenario"]],
    vary: Mapping[str, Tuple[float, float]],
    *,
    budget: int = 400,
    seed: int = 0,
    objectives: Sequence[str] = (),
    max_extent_m: Optional[float] = None,
    particles: int = 0,
    threads: Optional[int] = None,
    client: Optional[Any] = None,
    records: bool = False,
) -> Dict[str, Any]:
    """Search the geometry that gives every task the widest orientation corridor.

    ``scenarios`` is one task or a list of them (``Scenario`` objects); a design must pass
    every one, and its margin is the least over the tasks of the corridor margin m* at each
    task's ``corridor.max_turn_rad_per_m`` (0 for a task without a corridor). The robot is
    the first task's, changed by the design; the other tasks take its ``[manipulator]`` and
    keep their working mode.

    ``vary`` maps dotted numeric scenario keys to bounds ``(lo, hi)``, e.g.
    ``{"manipulator.platform_side_m": (0.1, 0.17)}``. An array key with a scalar sets every
    element (``manipulator.active_length_m``: a symmetric design), ``"KEY[i]"`` one element;
    ``manipulator.base_side_m`` and ``manipulator.base_centre_m`` are the equilateral base.
    A bad key or a bound the scenario refuses raises ``ScenarioError`` naming it.

    ``objectives`` adds secondary objectives to the Pareto front: ``"torque"`` (the peak |τ|
    of the ``planned`` run of every task) and ``"size"`` (the largest distance between base
    pivots). Designs wider than ``max_extent_m`` score 0.

    The search is a particle swarm of ``particles`` (0: 10 + 5 per variable) over
    ``budget`` designs, seeded by ``seed``: the same seed gives the same result, bit for bit,
    in this process or on a cluster. Returns ``rrr3 design --json`` as a dict: ``best``,
    ``baseline`` (the scenario's own robot), ``evaluations``, ``seed``, ``pareto``, ...;
    with ``records=True`` also ``records``, every design evaluated. Ctrl-C stops the search
    and returns the best so far, with ``interrupted`` true.

    Without ``client`` each batch of designs runs on ``threads`` threads (default: all
    cores). With a ``dask.distributed.Client`` each batch (one swarm generation) is cut into
    one task per worker thread, and the designs come back in order; the workers need rrr3
    installed, and files the scenarios name at the same path.
    """
    tasks = [scenarios] if isinstance(scenarios, _rrr3.Scenario) else list(scenarios)
    axes = _vary(vary)
    objs = [str(o) for o in objectives]
    extent = None if max_extent_m is None else float(max_extent_m)
    batch = None
    if client is not None:
        worker_threads = sum(client.nthreads().values()) or 1

        def batch(first_index: int, xs: List[List[float]]) -> List[Dict[str, Any]]:
            n = len(xs)
            parts = max(1, min(worker_threads, n))
            bounds = [n * k // parts for k in range(parts + 1)]
            futures = [
                client.submit(_evaluate_chunk, tasks, axes, objs, extent,
                              first_index + bounds[k], xs[bounds[k]:bounds[k + 1]], 1,
                              pure=False)
                for k in range(parts)
            ]
            out: List[Dict[str, Any]] = []
            for part in client.gather(futures):
                out.extend(part)
            return out

    return _rrr3._design(tasks, axes, objs, extent, int(budget), int(seed), int(particles),
                         0 if threads is None else int(threads), batch, bool(records))
