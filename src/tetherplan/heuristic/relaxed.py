"""The relaxed routes (tethers ignored): primal-dual allocation (Algorithms 1-4) with near-optimal
tours, optionally improved by min-max local search; the first stage of every tether-aware method."""

from __future__ import annotations

import time
from typing import Any

from ..instance import Instance


def relaxed_routes(
    instance: Instance, *, seed: int = 0, improve: float | None = None, deadline: float | None = None
) -> tuple[list[list[int]], dict]:
    """Primal-dual routes (tethers ignored), optionally improved for ``improve`` seconds.

    ``deadline`` (a ``time.perf_counter()`` value) ends the local search earlier if it comes first,
    so a caller with a wall-clock budget can charge the construction to it.
    """
    from .primal_dual.solve import solve_primal_dual
    from .routing import route

    start = time.perf_counter()
    pd = solve_primal_dual(instance, polish=lambda c, s, nodes: route(c, s, nodes, seed=seed))
    routes = [list(r) for r in pd.routes]
    stats: dict[str, Any] = {
        "pd_makespan": pd.makespan,
        "dual_bound": pd.dual_bound,
        "w_trials": pd.trials,
        "pd_events": pd.events,
        "relaxed_s": time.perf_counter() - start,
    }
    if improve and deadline is not None:
        improve = max(0.0, min(improve, deadline - time.perf_counter()))
    if improve:
        from .search.ils import ImproveParams, improve_routes

        res = improve_routes(instance, routes, ImproveParams(iterations=10**9, time_limit=improve, seed=seed))
        routes = [list(r) for r in res.routes]
        stats.update(improve_s=res.seconds, improve_rounds=res.rounds, makespan_before_improve=res.initial_makespan)
    return routes, stats
