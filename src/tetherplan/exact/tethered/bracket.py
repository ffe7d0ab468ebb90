"""The tethered optimum bracketed by MDTSP route sets in order of makespan (``models/tethered_bracket.md``).

Every tangle-free plan flies some route set, and no faster than that route set's MDTSP makespan
(tethers ignored).  So, taking route sets in non-decreasing MDTSP makespan (a
:class:`~tetherplan.exact.tethered.routesets.RouteSetSource`) and trying each for a tangle-free
plan (:mod:`.restricted`): a route set whose makespan reaches the incumbent's cannot beat it
(excluded, and so are all later ones); one whose plan attains its own makespan is settled; the
others stay open.  The tethered optimum lies in ``[lower, upper]`` with ``upper`` the best plan
and ``lower`` the least makespan of an open or untried route set (or ``upper``): when the first
route set is settled, ``lower = upper`` and the optimum is proven.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from ...instance import Instance
from ...plan import Plan
from .bracket_result import SETTLED_TOL, BracketResult, settles
from .routesets import RouteSet, RouteSetSource, SubsetRouteSets
from .tries import MIN_MILP_S, RouteSetTries, Scheduler, checked

__all__ = ["BracketResult", "Scheduler", "tethered_bracket"]


@dataclass
class _State:
    """The incumbent and the log, shared by the two passes."""

    best: Plan | None
    upper: float
    start: float
    time_limit: float | None
    log: list[dict[str, Any]] = field(default_factory=list)

    def left(self) -> float | None:
        """Seconds left (``None``: no limit)."""
        return None if self.time_limit is None else self.time_limit - (time.perf_counter() - self.start)

    def offer(self, rs: RouteSet, plan: Plan | None, how: str) -> bool:
        """Log a try of ``rs``, keep ``plan`` if it is shorter; whether it settles ``rs``."""
        self.log.append({"makespan": rs.makespan, "how": how, "plan": None if plan is None else plan.makespan})
        if plan is not None and plan.makespan < self.upper:
            self.best, self.upper = plan, plan.makespan
        return settles(plan, rs)

    def excluded(self, rs: RouteSet) -> bool:
        """Whether ``rs`` (and every later route set) cannot beat the incumbent."""
        return rs.makespan >= self.upper * (1 - SETTLED_TOL)


def tethered_bracket(
    instance: Instance,
    *,
    incumbent: Plan | None = None,
    source: RouteSetSource | None = None,
    time_limit: float | None = 60.0,
    time_step: float = 0.25,
    sweep_share: float = 0.5,
    fixed_routes: bool = False,
    escalate: Sequence[tuple[str, float]] | None = None,
    schedulers: Sequence[Scheduler] = (),
    max_route_sets: int | None = None,
    seed: int = 0,
    detour_checks: int = 500,
) -> BracketResult:
    """Bracket the tethered optimum of ``instance`` (``models/tethered_bracket.md``).

    First pass (the sweep): route sets in order, each flown at full speed, given to the
    ``schedulers`` and, if none settles it, flown in other orders with detours, until one is
    settled or excluded, or ``sweep_share`` of the time is used.
    Second pass: the route sets left open, in order, each given to the restricted MILP under
    every ``(rule, step)`` of ``escalate`` in turn, sharing the rest of the time.

    Parameters
    ----------
    instance : Instance
        Distinct depots (tethers are meaningless otherwise).
    incumbent : Plan, optional
        A tangle-free plan (e.g. the best heuristic's): the first upper end; ignored if it fails
        the checker.  ``exact/`` does not run heuristics itself, the caller passes one.
    source : RouteSetSource, optional
        Route sets in non-decreasing MDTSP makespan; default
        :class:`~tetherplan.exact.tethered.routesets.SubsetRouteSets` cut at the incumbent.
    time_limit : float, optional
        Seconds for the whole bracket, checked between tries (each MILP gets at most its share of
        the rest; model building and the checker come on top).
    time_step : float
        Step ``delta`` of the restricted time-indexed MILP (s).
    sweep_share : float
        Share of ``time_limit`` after which the sweep stops taking new route sets.
    fixed_routes : bool
        Restrict each vehicle to its route (either way round) instead of any order of its targets.
    escalate : sequence of (rule, time step), optional
        The MILPs of the second pass; default region at ``delta``, swept at ``delta`` and at
        ``delta / 2``; ``()`` skips the pass.
    schedulers : sequence of callables
        ``scheduler(instance, routes)`` returns a plan or ``None`` (e.g. the heuristics' time
        scheduling, which ``exact/`` may not import).  Every plan is checked here; one that fails
        is ignored.  A plan may fly other routes (an upper bound is an upper bound).
    max_route_sets : int, optional
        Most route sets the sweep takes (a machine-independent limit for tests).
    seed : int
        HiGHS ``random_seed``.
    detour_checks : int
        Plans the detour search (:func:`~tetherplan.exact.tethered.detour.detour_plan`) may check
        per route set that full speed and the schedulers leave open (``0``: no detours; also none
        with ``fixed_routes``, which keeps every vehicle on its route).

    Returns
    -------
    BracketResult

    Raises
    ------
    SoundnessError
        If a plan from the MILP fails the checker (never expected).
    """
    instance.require_distinct_depots("exact")
    best = checked(instance, incumbent)
    state = _State(best, math.inf if best is None else best.makespan, time.perf_counter(), time_limit)
    if source is None:
        source = SubsetRouteSets(instance, cutoff=state.upper)
    if escalate is None:
        escalate = (("region", time_step), ("swept", time_step), ("swept", time_step / 2))
    tries = RouteSetTries(instance, schedulers, fixed_routes, seed, detour_checks)
    sweep_limit = None if time_limit is None else sweep_share * time_limit
    opened: list[RouteSet] = []  # tried, no plan at their makespan yet (in order)
    stopped = False
    taken = 0
    for rs in source:
        rest = rs.makespan  # every route set from here on has at least this makespan
        if state.excluded(rs):
            break  # neither this one nor a later one can beat the incumbent
        used = time.perf_counter() - state.start
        if (sweep_limit is not None and used >= sweep_limit) or (
            max_route_sets is not None and taken >= max_route_sets
        ):
            stopped = True
            break
        taken += 1
        plan, how = tries.cheap(rs)
        if state.offer(rs, plan, how):
            break  # settled: upper is (within round-off) this makespan, the least of the rest
        opened.append(rs)
    else:
        rest = source.lower
    still = _escalate(tries, state, opened, escalate)
    lower = min([rest, state.upper, *(rs.makespan for rs in still)])
    proven = lower >= state.upper * (1 - SETTLED_TOL)
    status = "optimal" if proven else ("time_limit" if stopped else "open")
    runtime = time.perf_counter() - state.start
    return BracketResult(state.best, lower, state.upper, status, taken, runtime, {"log": state.log})


def _escalate(
    tries: RouteSetTries, state: _State, opened: list[RouteSet], escalate: Sequence[tuple[str, float]]
) -> list[RouteSet]:
    """The second pass: the restricted MILPs on the open route sets, in order; returns those still open."""
    still = list(opened)
    for rs in opened:
        left = state.left()
        if state.excluded(rs) or (left is not None and left <= MIN_MILP_S):
            break
        for i, (rule, step) in enumerate(escalate):
            left = state.left()
            if left is not None and left <= MIN_MILP_S:
                break
            share = None if left is None else left / (len(escalate) - i)  # the rest, shared
            plan, how = tries.milp(rs, state.upper, share, rule, step)
            if state.offer(rs, plan, f"{rule}@{step:g}:{how}"):
                still.remove(rs)
                return still  # upper <= this makespan: every later open route set is excluded
    return still
