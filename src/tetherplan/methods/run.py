"""The heuristic planning methods behind ``tetherplan solve --method``: each returns an unchecked
plan (the exact ones are in :mod:`.exact`).

:mod:`tetherplan.methods.registry` runs them, times them and checks every plan.  The
tether-aware methods share one first stage, the relaxed routes (primal-dual
allocation, Algorithms 1-4, with near-optimal tours), as the paper does, so
``proposed``, ``ts`` and ``rm`` are compared on the same input.
"""

from __future__ import annotations

from ..bounds import round_trip_bound
from ..heuristic.relaxed import relaxed_routes
from ..instance import Instance
from ..plan import Plan


def run_relaxed(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float | None = None,
    improve: float | None = None,
    accept: float | None = None,
    neighbours: int | None = None,
    start: str | None = None,
) -> Plan:
    """Primal-dual routes flown as they are (``time_limit`` is not used: ``improve`` sets the search time);
    ``accept``, ``neighbours`` and ``start`` tune that search (:class:`..heuristic.search.ils.ImproveParams`)."""
    if (accept is not None or neighbours is not None or start is not None) and not improve:
        from ..errors import TetherplanError

        raise TetherplanError("accept, neighbours and start tune the search of --improve; give --improve SECONDS too")
    routes, stats = relaxed_routes(
        instance, seed=seed, improve=improve, accept=accept, neighbours=neighbours, start=start
    )
    return Plan.from_routes(instance, routes, method="relaxed", stats=stats)


def run_ortools(instance: Instance, *, seed: int = 0, time_limit: float | None = None) -> Plan:
    """OR-Tools routing minimising the longest route within ``time_limit``."""
    from ..heuristic.ortools import ortools_plan

    return ortools_plan(instance, seed=seed, time_limit=time_limit)


def run_sequential(instance: Instance, *, seed: int = 0, time_limit: float | None = None) -> Plan:
    """The paper's T_UB: nearest-depot routes flown one vehicle at a time (deterministic, instant)."""
    from ..heuristic.sequential import solve_sequential

    return solve_sequential(instance)


def run_coordinated(
    instance: Instance,
    mode: str,
    *,
    seed: int = 0,
    time_limit: float | None = None,
    improve: float | None = None,
    refine: bool = False,
) -> Plan:
    """Relaxed routes, then entanglement resolution with ``mode`` (and the refinement step)."""
    from ..heuristic.coordination.resolve import coordinate, quality

    routes, stats = relaxed_routes(instance, seed=seed, improve=improve)
    res = coordinate(instance, routes, mode)
    schedule = res.schedule
    stats.update(res.stats())
    if refine:
        from ..heuristic.coordination.refine import RefineParams
        from ..heuristic.coordination.refine import refine as refine_tangle_free

        stats["makespan_before_refine"] = schedule.makespan()
        schedule, more = refine_tangle_free(instance, schedule, RefineParams())
        stats.update(more)
    stats.update(quality(instance, routes, schedule.makespan()))
    stats["round_trip_bound"] = round_trip_bound(instance)
    stats["lower_bound"] = max(stats["round_trip_bound"], stats["dual_bound"])
    name = "improved" if refine else mode
    return schedule.to_plan(name, stats)


def run_improved(
    instance: Instance, *, seed: int = 0, time_limit: float | None = None, improve: float | None = None
) -> Plan:
    """``improved``: without ``time_limit`` the hybrid plus refinement (as before, the same plan);
    with it, the anytime search of :mod:`tetherplan.heuristic.search.anytime` on that budget."""
    if time_limit is None:
        return run_coordinated(instance, "proposed", seed=seed, improve=improve, refine=True)
    from ..errors import TetherplanError
    from ..heuristic.search.anytime import AnytimeParams, anytime_search

    if improve is not None:
        raise TetherplanError("improved --time-limit sets the tether-free search time itself; drop --improve")
    res = anytime_search(instance, AnytimeParams(time_limit=time_limit, seed=seed))
    stats = dict(res.stats)
    stats["round_trip_bound"] = round_trip_bound(instance)
    stats["lower_bound"] = max(stats["round_trip_bound"], stats["dual_bound"])
    return res.schedule.to_plan("improved", stats)
