"""The planning methods behind ``tetherplan solve --method``: each returns an unchecked plan.

:mod:`tetherplan.methods.registry` runs them, times them and checks every plan.  The
tether-aware methods share one first stage, the relaxed routes (primal-dual
allocation, Algorithms 1-4, with near-optimal tours), as the paper does, so
``proposed``, ``ts`` and ``rm`` are compared on the same input.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from ..bounds import round_trip_bound
from ..heuristic.relaxed import relaxed_routes
from ..instance import Instance
from ..plan import Plan

if TYPE_CHECKING:
    from ..exact.mdtsp.result import MdtspResult


def run_relaxed(
    instance: Instance, *, seed: int = 0, time_limit: float | None = None, improve: float | None = None
) -> Plan:
    """Primal-dual routes flown as they are (``time_limit`` is not used: ``improve`` sets the search time)."""
    routes, stats = relaxed_routes(instance, seed=seed, improve=improve)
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


def run_bracket(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float | None = None,
    time_step: float = 0.25,
    improve: float | None = None,
) -> Plan:
    """The tethered optimum bracketed by MDTSP route sets in order of makespan (n <= 18;
    :func:`tetherplan.exact.tethered.bracket.tethered_bracket`), from the :func:`warm_plan`.

    Each route set is flown at full speed, then scheduled by time scheduling (Algorithm 7) and
    by the hybrid with refinement, then by the restricted time-indexed MILP; ``stats`` holds the
    bracket ``[lower, upper]`` and its status.
    """
    from ..exact.tethered.bracket import tethered_bracket
    from ..heuristic.coordination.refine import RefineParams, refine, shorten_waits
    from ..heuristic.coordination.resolve import coordinate

    def time_scheduling(inst: Instance, routes: list[list[int]]) -> Plan:
        return shorten_waits(inst, coordinate(inst, routes, "ts").schedule).to_plan("ts")

    def hybrid(inst: Instance, routes: list[list[int]]) -> Plan:
        return refine(inst, coordinate(inst, routes, "proposed").schedule, RefineParams())[0].to_plan("improved")

    limit = 60.0 if time_limit is None else time_limit
    start = time.perf_counter()
    warm = warm_plan(instance, seed=seed, improve=improve, time_limit=limit)
    left = max(0.0, limit - (time.perf_counter() - start))
    res = tethered_bracket(
        instance, incumbent=warm, time_limit=left, time_step=time_step, schedulers=(time_scheduling, hybrid), seed=seed
    )
    from dataclasses import replace

    plan = res.to_plan().with_stats(heuristic_makespan=warm.makespan, source_method=res.to_plan().method)
    return replace(plan, method="bracket")


def warm_plan(
    instance: Instance, *, seed: int = 0, improve: float | None = None, time_limit: float | None = None
) -> Plan:
    """The ``improved`` plan: the warm start and cut-off of the tethered MILP (``exact`` and ``export-model``).

    With ``time_limit`` (the exact method's) and no ``improve``, the anytime ``improved`` search
    runs for :func:`warm_seconds` of it, so a time-limited exact run starts from the best
    tangle-free plan that share buys.
    """
    budget = warm_seconds(time_limit) if improve is None else None
    if budget:
        return run_improved(instance, seed=seed, time_limit=budget)
    return run_coordinated(instance, "proposed", seed=seed, improve=improve, refine=True)


WARM_SHARE = 0.1  # share of an exact method's time limit spent on its heuristic start
WARM_CAP = 10.0  # seconds, at most, of that start


def warm_seconds(time_limit: float | None) -> float | None:
    """Seconds of local search for an exact method's heuristic start: ``WARM_SHARE`` of its time
    limit, at most ``WARM_CAP``; none without a limit (the start stays deterministic)."""
    return None if time_limit is None else min(WARM_CAP, WARM_SHARE * time_limit) or None


def run_mdtsp(instance: Instance, *, seed: int = 0, time_limit: float | None = None, solver: str = "bp") -> Plan:
    """The exact min-max MDTSP (:func:`mdtsp_result`) as a plan."""
    return mdtsp_result(instance, seed=seed, time_limit=time_limit, solver=solver).to_plan(instance, method="mdtsp")


def mdtsp_result(
    instance: Instance, *, seed: int = 0, time_limit: float | None = None, solver: str = "bp"
) -> MdtspResult:
    """The exact min-max MDTSP, started from ``relaxed --improve`` run for :func:`warm_seconds`.

    ``solver``: ``"bp"`` (branch-and-price, the default), ``"cpsat"`` or a Pyomo MILP solver name
    (``"highs"``: the MILP through highspy).  The time limit covers the start too.
    """
    from ..exact.mdtsp.params import MdtspParams

    start = time.perf_counter()
    routes, _ = relaxed_routes(instance, seed=seed, improve=warm_seconds(time_limit))
    left = None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - start))
    params = MdtspParams(time_limit=left, seed=seed, solver="highs" if solver in ("bp", "cpsat") else solver)
    if solver == "bp":
        from ..exact.branch_price import solve_branch_price

        result = solve_branch_price(instance, params, incumbent=routes)
    elif solver == "cpsat":
        from ..exact.mdtsp.cpsat import solve_cpsat

        result = solve_cpsat(instance, params, hint=routes)
    else:
        from ..exact.mdtsp.milp import solve_mdtsp

        result = solve_mdtsp(instance, params, incumbent=routes)
    return _no_worse_than(instance, result, routes)


def _no_worse_than(instance: Instance, result: MdtspResult, routes: list[list[int]]) -> MdtspResult:
    """``result`` with the start's ``routes`` when the engine returned none or longer ones (an engine
    that only takes a hint, CP-SAT, may end its time with neither); its proven bound is kept."""
    from dataclasses import replace

    from ..exact.mdtsp.result import relative_gap, route_makespan

    start = route_makespan(instance, routes)
    if result.makespan is not None and result.makespan <= start:
        return result
    extra = {**result.extra, "returned_start": True}
    status = "optimal" if result.lower_bound >= start * (1 - 1e-6) else result.status
    if status == "no_solution":
        status = "time_limit"
    gap = relative_gap(start, result.lower_bound)
    return replace(result, routes=routes, makespan=start, gap=gap, status=status, extra=extra)


def run_mdtsp_cpsat(instance: Instance, *, seed: int = 0, time_limit: float | None = None) -> Plan:
    """``mdtsp --solver cpsat`` under its own name."""
    return mdtsp_result(instance, seed=seed, time_limit=time_limit, solver="cpsat").to_plan(instance, "mdtsp-cpsat")


def run_exact(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float | None = None,
    time_step: float = 0.25,
    levels: int = 1,
    improve: float | None = None,
    conflict_rule: str = "region",
    tie_break: float | None = 10.0,
) -> Plan:
    """The time-indexed tethered MILP, warm-started by ``improved``, cut by the MDTSP bound.

    Its plan is the optimum of the discretised conservative model (an upper bound on the
    true optimum); ``stats["bracket"]`` pairs it with the MDTSP lower bound.
    ``conflict_rule`` is ``"region"`` or ``"swept"``; ``tie_break`` the seconds spent, once the
    model optimum is proven, on the optimal schedule that ends earliest in continuous time
    (``None``: off); see :func:`tetherplan.exact.tethered.solve.solve_tethered`.
    """
    from dataclasses import replace

    from ..errors import TetherplanError
    from ..exact.branch_price import solve_branch_price
    from ..exact.mdtsp.params import MdtspParams
    from ..exact.tethered.params import TetheredParams
    from ..exact.tethered.solve import solve_tethered_cascade

    if not time_step > 0:
        raise TetherplanError(f"--time-step must be positive, got {time_step}")
    params = TetheredParams(time_step=time_step, seed=seed, rule=conflict_rule, tie_break=tie_break)  # checked early
    start = time.perf_counter()
    warm = warm_plan(instance, seed=seed, improve=improve, time_limit=time_limit)
    # the MDTSP bound by branch-and-price from the warm plan's routes (tethers ignored: still a plan)
    share = None if time_limit is None else max(1.0, 0.2 * time_limit)
    lb = solve_branch_price(instance, MdtspParams(time_limit=share), incumbent=warm.routes)
    remaining = None if time_limit is None else max(1.0, time_limit - (time.perf_counter() - start))
    res = solve_tethered_cascade(
        instance, replace(params, time_limit=remaining), levels=levels, warm=warm, lower_bound=lb.lower_bound
    )
    if res.plan is None:
        raise TetherplanError(f"the tethered MILP found no plan ({res.status}) within its limits")
    upper = min(res.plan.makespan, warm.makespan)
    return res.plan.with_stats(
        status=res.status,
        model_makespan=res.model_makespan,
        model_bound=res.model_bound,
        model_gap=res.gap,
        time_step=time_step,
        conflict_rule=conflict_rule,
        mdtsp_lower_bound=lb.lower_bound,
        mdtsp_status=lb.status,
        heuristic_makespan=warm.makespan,
        bracket=[lb.lower_bound, upper],
        bracket_gap=(upper - lb.lower_bound) / upper if upper > 0 else 0.0,
    )
