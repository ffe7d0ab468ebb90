"""Branch-and-price for the min-max MDTSP: the set-partitioning bound, then trees over ``T``.

1. Start from the best plan given (else the MDTSP insertion routes): incumbent ``U``.
2. The column-generation search over ``T`` (:func:`tetherplan.exact.setpart.search.lp_search`)
   raises the lower bound ``L`` to the LP bound; its columns stay in the master.
3. The restricted master as a MIP (:func:`.rounding.master_mip`) may improve ``U``.
4. While ``U - L > gap U``: a trial ``T`` (the midpoint while the gap is above
   :data:`MIDPOINT_GAP`, then ``U (1 - gap)``) is decided by :func:`.tree.decide`: no plan fits
   ``T`` (so ``L = T``) or one does (so ``U`` drops to its makespan).

``L`` only ever takes proven values, so a run stopped at its time limit returns a valid bound and
the best plan found; ``"optimal"`` means ``U - L <= gap U``.
"""

from __future__ import annotations

import logging
import time

from ...instance import Instance
from ..mdtsp.params import MdtspParams
from ..mdtsp.result import MdtspResult, relative_gap, route_makespan, validated_routes
from ..mdtsp.routes import insertion_routes
from ..setpart.pricing import DEFAULT_NG_SIZE
from ..setpart.search import ColumnSearch, lp_search
from .rounding import master_mip, remaining
from .tree import decide

logger = logging.getLogger(__name__)

LP_TOL = 1e-4  # relative width at which the LP search hands over to the trees
MIDPOINT_GAP = 0.01  # above this relative gap the trial T is the midpoint (the bound rises fastest)
MIP_SHARE = 0.1  # share of the remaining time given to each restricted-master MIP
MIP_CAP = 10.0  # seconds, at most, per restricted-master MIP


def solve_branch_price(
    instance: Instance,
    params: MdtspParams | None = None,
    *,
    incumbent: list[list[int]] | None = None,
    lower: float | None = None,
    progress: bool = False,
) -> MdtspResult:
    """Solve the min-max multi-depot TSP exactly by branch-and-price (module docstring).

    Parameters
    ----------
    instance : Instance
    params : MdtspParams, optional
        ``time_limit``, ``gap`` and ``node_limit`` (nodes per tree) are used.
    incumbent : list of list of int, optional
        A known plan's routes (e.g. ``relaxed --improve``): the first incumbent and columns.
        Ignored if they fail the checker.
    lower : float, optional
        A valid lower bound to start from.
    progress : bool
        Log each trial at INFO level.

    Returns
    -------
    MdtspResult
        Engine ``"bp"``; ``extra`` holds columns, trees, nodes and pricing calls.
    """
    params = params if params is not None else MdtspParams()
    start = time.perf_counter()
    deadline = start + (params.time_limit if params.time_limit is not None else float("inf"))
    log = logger.info if progress else logger.debug
    routes = validated_routes(instance, incumbent) or [list(r) for r in insertion_routes(instance)]
    upper = route_makespan(instance, routes)
    search = ColumnSearch(instance, DEFAULT_NG_SIZE, deadline, log)
    search.seed(routes)
    lo = max(instance.round_trip_time(), lower or 0.0)
    lo, _, _, _, _ = lp_search(search, lo, upper, tol=LP_TOL, start=start)
    lp_bound = lo
    found = master_mip(instance, search.master, upper, min(MIP_CAP, MIP_SHARE * remaining(deadline)))
    if found is not None and found[1] < upper:
        routes, upper = found
    trees = nodes = 0
    while _open(lo, upper, params.gap) and time.perf_counter() < deadline:
        t = upper * (1.0 - params.gap)
        if (upper - lo) > MIDPOINT_GAP * upper:
            t = min(t, lo + 0.5 * (upper - lo))
        if t <= lo:
            break
        better = _Best(instance, upper)
        decision = decide(search, t, params.node_limit, better.offer)
        if better.routes is not None and validated_routes(instance, better.routes):
            routes, upper = better.routes, better.makespan
        trees += 1
        nodes += decision.nodes
        log("bp %s: T=%.6g %s nodes=%d [%.6g, %.6g]", instance.name, t, decision.outcome, decision.nodes, lo, upper)
        if decision.outcome == "infeasible":
            lo = t
        elif decision.outcome == "feasible" and decision.routes is not None:
            routes, upper = decision.routes, route_makespan(instance, decision.routes)
        else:
            break
    lo = min(lo, upper)
    status = "time_limit" if _open(lo, upper, params.gap) else "optimal"
    if status != "optimal" and params.node_limit is not None and time.perf_counter() < deadline:
        status = "node_limit"
    checked = validated_routes(instance, routes)
    return MdtspResult(
        routes=checked,
        makespan=None if checked is None else upper,
        lower_bound=lo,
        status=status,
        gap=relative_gap(None if checked is None else upper, lo),
        runtime=time.perf_counter() - start,
        iterations=search.iterations,
        engine="bp",
        extra={
            "lp_bound": lp_bound,
            "columns": len(search.master),
            "trees": trees,
            "nodes": nodes,
            "pricing_calls": search.pricing_calls,
        },
    )


def _open(lower: float, upper: float, gap: float) -> bool:
    """Whether ``[lower, upper]`` is still wider than the relative ``gap`` (with round-off slack)."""
    return upper - lower > gap * upper * (1.0 + 1e-9)


class _Best:
    """The best plan offered that beats ``makespan`` (starts as the incumbent's)."""

    def __init__(self, instance: Instance, makespan: float) -> None:
        self.instance, self.makespan = instance, makespan
        self.routes: list[list[int]] | None = None

    def offer(self, routes: list[list[int]]) -> None:
        value = route_makespan(self.instance, routes)
        if value < self.makespan:
            self.routes, self.makespan = [list(r) for r in routes], value
