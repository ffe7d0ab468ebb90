"""The exact methods behind ``tetherplan solve --method``: the MDTSP engines, the tethered MILP and
the bracket, each started from a heuristic plan (:mod:`.warm`).  Plans are checked by
:mod:`tetherplan.methods.registry`, as every method's."""

from __future__ import annotations

import logging
import time
from typing import TYPE_CHECKING

from ..heuristic.relaxed import improve_relaxed, relaxed_routes
from ..instance import Instance
from ..plan import Plan
from .warm import warm_plan, warm_seconds

log = logging.getLogger(__name__)

if TYPE_CHECKING:
    from ..exact.mdtsp.result import MdtspResult
    from ..exact.tethered.params import TetheredParams
    from .race import ImprovedRace


def run_mdtsp(
    instance: Instance, *, seed: int = 0, time_limit: float | None = None, solver: str = "bp", race: bool = True
) -> Plan:
    """The exact min-max MDTSP (:func:`mdtsp_result`) as a plan."""
    result = mdtsp_result(instance, seed=seed, time_limit=time_limit, solver=solver, race=race)
    return result.to_plan(instance, method="mdtsp")


def mdtsp_result(
    instance: Instance, *, seed: int = 0, time_limit: float | None = None, solver: str = "bp", race: bool = True
) -> MdtspResult:
    """The exact min-max MDTSP, started from ``relaxed --improve`` run for :func:`warm_seconds`.

    ``solver``: ``"bp"`` (branch-and-price, the default), ``"cpsat"`` or a Pyomo MILP solver name
    (``"highs"``: the MILP through highspy).  The time limit covers the start and the engine's
    import too.  With a time limit and ``race``, ``relaxed --improve`` runs beside the engine in a
    second process until the limit (:func:`~tetherplan.methods.race.start_race`), and the
    shorter plan is returned with the engine's bound, so the run is never worse than that
    heuristic given the same seconds (``extra["source"]`` says whose plan it is).
    """
    from ..exact.engines import engine
    from ..exact.mdtsp.params import MdtspParams
    from .race import start_race

    start = time.perf_counter()
    routes, _ = relaxed_routes(instance, seed=seed)  # the construction of relaxed --improve
    rival = None
    if time_limit is not None and race and time_limit > 0:
        rival = start_race(instance, seed=seed, deadline=start + time_limit, routes=routes)
    try:
        solve = engine(solver)  # imports Pyomo or OR-Tools: charged to the limit
        warm = warm_seconds(time_limit)
        if warm:  # the start: the same search for a share of the limit
            routes = improve_relaxed(instance, routes, seed=seed, seconds=warm)
        left = None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - start))
        found = solve(instance, MdtspParams(time_limit=left, seed=seed), routes, None)
        result = _no_worse_than(instance, found, routes)
        if rival is not None:
            # a proven optimum needs no rival; otherwise wait for it until the deadline
            raced = None if result.status == "optimal" else rival.result()
            if raced is not None:
                result = _no_worse_than(instance, result, raced, source="race")
    finally:
        if rival is not None:
            rival.stop()
    return result


def _no_worse_than(
    instance: Instance, result: MdtspResult, routes: list[list[int]], *, source: str = "start"
) -> MdtspResult:
    """``result`` with ``routes`` (the start's, or the race's) when the engine returned none or
    longer ones (an engine that only takes a hint, CP-SAT, may end its time with neither); its
    proven bound is kept.  ``extra["source"]`` names the plan's origin: ``engine``, ``start``, ``race``."""
    from dataclasses import replace

    from ..exact.mdtsp.result import relative_gap, route_makespan

    start = route_makespan(instance, routes)
    if result.makespan is not None and result.makespan <= start:
        return result if "source" in result.extra else replace(result, extra={**result.extra, "source": "engine"})
    extra = {**result.extra, "source": source}
    status = "optimal" if result.lower_bound >= start * (1 - 1e-6) else result.status
    if status == "no_solution":
        status = "time_limit"
    gap = relative_gap(start, result.lower_bound)
    return replace(result, routes=routes, makespan=start, gap=gap, status=status, extra=extra)


def run_mdtsp_cpsat(instance: Instance, *, seed: int = 0, time_limit: float | None = None, race: bool = True) -> Plan:
    """``mdtsp --solver cpsat`` under its own name."""
    result = mdtsp_result(instance, seed=seed, time_limit=time_limit, solver="cpsat", race=race)
    return result.to_plan(instance, "mdtsp-cpsat")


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
    race: bool = True,
) -> Plan:
    """The time-indexed tethered MILP, warm-started by ``improved``, cut by the MDTSP bound.

    Its plan is the optimum of the discretised conservative model (an upper bound on the
    true optimum); ``stats["bracket"]`` pairs it with the MDTSP lower bound.
    ``conflict_rule`` is ``"region"`` or ``"swept"``; ``tie_break`` the seconds spent, once the
    model optimum is proven, on the optimal schedule that ends earliest in continuous time
    (``None``: off); see :func:`tetherplan.exact.tethered.solve.solve_tethered`.
    """
    from ..errors import TetherplanError
    from ..exact.tethered.params import TetheredParams
    from .race import ImprovedRace

    if not time_step > 0:
        raise TetherplanError(f"--time-step must be positive, got {time_step}")
    params = TetheredParams(time_step=time_step, seed=seed, rule=conflict_rule, tie_break=tie_break)  # checked early
    start = time.perf_counter()
    with ImprovedRace(instance, seed=seed, time_limit=time_limit if race else None, start=start) as rival:
        return _exact(instance, params, seed, time_limit, levels, improve, start, rival)


def _exact(
    instance: Instance,
    params: TetheredParams,
    seed: int,
    time_limit: float | None,
    levels: int,
    improve: float | None,
    start: float,
    rival: ImprovedRace,
) -> Plan:
    """:func:`run_exact` after its checks, with its rival (if any) running."""
    from dataclasses import replace

    from ..errors import TetherplanError
    from ..exact.branch_price import solve_branch_price
    from ..exact.mdtsp.params import MdtspParams
    from ..exact.tethered.solve import solve_tethered_cascade

    warm = warm_plan(instance, seed=seed, improve=improve, time_limit=time_limit)
    # the MDTSP bound by branch-and-price from the warm plan's routes (tethers ignored: still a plan)
    share = None if time_limit is None else max(1.0, 0.2 * time_limit)
    lb = solve_branch_price(instance, MdtspParams(time_limit=share), incumbent=warm.routes)
    remaining = None if time_limit is None else max(1.0, time_limit - (time.perf_counter() - start))
    res = solve_tethered_cascade(
        instance, replace(params, time_limit=remaining), levels=levels, warm=warm, lower_bound=lb.lower_bound
    )
    if res.plan is None and res.status not in ("time_limit", "node_limit"):  # a failure, not a limit
        raise TetherplanError(f"the tethered MILP found no plan ({res.status})")
    if res.plan is None:  # a limit before the model's first plan: the start is still a (checked) plan
        log.warning("the tethered MILP found no plan (%s) within its limits; returning the start", res.status)
    found = warm if res.plan is None else res.plan
    plan, source = rival.better(found, closed=found.makespan <= lb.lower_bound * (1 + 1e-9))
    if res.plan is None and source == "method":
        source = "start"
    upper = min(plan.makespan, warm.makespan)
    return replace(plan, method="exact").with_stats(
        source=source,
        model_plan=res.plan is not None,
        status=res.status,
        model_makespan=res.model_makespan,
        model_bound=res.model_bound,
        model_gap=res.gap,
        time_step=params.time_step,
        conflict_rule=params.rule,
        mdtsp_lower_bound=lb.lower_bound,
        mdtsp_status=lb.status,
        heuristic_makespan=warm.makespan,
        bracket=[lb.lower_bound, upper],
        bracket_gap=(upper - lb.lower_bound) / upper if upper > 0 else 0.0,
    )


def run_bracket(
    instance: Instance,
    *,
    seed: int = 0,
    time_limit: float | None = None,
    time_step: float = 0.25,
    improve: float | None = None,
    race: bool = True,
) -> Plan:
    """The tethered optimum bracketed by MDTSP route sets in order of makespan (n <= 18;
    :func:`tetherplan.exact.tethered.bracket.tethered_bracket`), from the :func:`warm_plan`.

    Each route set is flown at full speed, then scheduled by time scheduling (Algorithm 7) and
    by the hybrid with refinement, then by the restricted time-indexed MILP; ``stats`` holds the
    bracket ``[lower, upper]`` and its status.  With ``race``, the anytime ``improved`` runs beside
    it for the whole limit (:class:`~tetherplan.methods.race.ImprovedRace`); a shorter plan of
    it lowers the upper end.
    """
    from ..exact.tethered.bracket import tethered_bracket
    from ..heuristic.coordination.refine import RefineParams, refine, shorten_waits
    from ..heuristic.coordination.resolve import coordinate

    def time_scheduling(inst: Instance, routes: list[list[int]]) -> Plan:
        return shorten_waits(inst, coordinate(inst, routes, "ts").schedule).to_plan("ts")

    def hybrid(inst: Instance, routes: list[list[int]]) -> Plan:
        return refine(inst, coordinate(inst, routes, "proposed").schedule, RefineParams())[0].to_plan("improved")

    from dataclasses import replace

    from ..exact.tethered.bracket_result import SETTLED_TOL
    from .race import ImprovedRace

    limit = 60.0 if time_limit is None else time_limit
    start = time.perf_counter()
    with ImprovedRace(instance, seed=seed, time_limit=limit if race else None, start=start) as rival:
        warm = warm_plan(instance, seed=seed, improve=improve, time_limit=limit)
        left = max(0.0, limit - (time.perf_counter() - start))
        res = tethered_bracket(
            instance,
            incumbent=warm,
            time_limit=left,
            time_step=time_step,
            schedulers=(time_scheduling, hybrid),
            seed=seed,
        )
        source = "method"
        if res.plan is not None:
            best, source = rival.better(res.plan, closed=res.status == "optimal")
            if source == "race":  # a shorter plan: the upper end drops, the lower end stays proven
                lower = min(res.lower, best.makespan)
                status = "optimal" if lower >= best.makespan * (1 - SETTLED_TOL) else res.status
                res = replace(res, plan=best, upper=best.makespan, lower=lower, status=status)
    found = res.to_plan()
    plan = found.with_stats(heuristic_makespan=warm.makespan, source_method=found.method, source=source)
    return replace(plan, method="bracket")
