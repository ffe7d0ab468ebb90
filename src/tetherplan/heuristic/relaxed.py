"""The relaxed routes (tethers ignored): primal-dual allocation (Algorithms 1-4) with near-optimal
tours, optionally improved by min-max local search; the first stage of every tether-aware method."""

from __future__ import annotations

import time
from typing import Any

from ..instance import Instance


def relaxed_routes(
    instance: Instance,
    *,
    seed: int = 0,
    improve: float | None = None,
    accept: float | None = None,
    neighbours: int | None = None,
    start: str | None = None,
) -> tuple[list[list[int]], dict]:
    """Primal-dual routes (tethers ignored), optionally improved for ``improve`` seconds
    (:func:`improve_relaxed`, with the search's ``accept``, ``neighbours`` and ``start`` if given)."""
    from .primal_dual.solve import solve_primal_dual
    from .routing import route

    began = time.perf_counter()
    pd = solve_primal_dual(instance, polish=lambda c, s, nodes: route(c, s, nodes, seed=seed))
    routes = [list(r) for r in pd.routes]
    stats: dict[str, Any] = {
        "pd_makespan": pd.makespan,
        "dual_bound": pd.dual_bound,
        "w_trials": pd.trials,
        "pd_events": pd.events,
        "relaxed_s": time.perf_counter() - began,
    }
    if improve:
        routes = improve_relaxed(
            instance,
            routes,
            seed=seed,
            seconds=improve,
            stats=stats,
            accept=accept,
            neighbours=neighbours,
            start=start,
        )
    return routes, stats


def improve_relaxed(
    instance: Instance,
    routes: list[list[int]],
    *,
    seed: int,
    seconds: float,
    stats: dict | None = None,
    accept: float | None = None,
    neighbours: int | None = None,
    start: str | None = None,
) -> list[list[int]]:
    """The local search of ``relaxed --improve`` on ``routes`` for ``seconds``: what
    :func:`relaxed_routes` does after its construction (same seed, same moves).  ``accept``,
    ``neighbours`` and ``start`` are those of :class:`.search.ils.ImproveParams` (``None``: its
    defaults); ``stats`` gets ``improve_start``, where the search started."""
    from .search.ils import ImproveParams, improve_routes
    from .search.state import NEIGHBOURS

    k = NEIGHBOURS if neighbours is None else neighbours
    params = ImproveParams(
        iterations=10**9,
        time_limit=seconds,
        seed=seed,
        accept=accept,
        neighbours=k,
        start=ImproveParams.start if start is None else start,
    )
    res = improve_routes(instance, routes, params)
    if stats is not None:
        stats.update(
            improve_s=res.seconds,
            improve_rounds=res.rounds,
            makespan_before_improve=res.initial_makespan,
            improve_start=res.start,
        )
    return [list(r) for r in res.routes]
