"""The ways of finding a tangle-free plan for one route set (``models/tethered_bracket.md``, "The loop").

:class:`RouteSetTries` flies a route set at full speed, hands it to the caller's schedulers
(cheap), flies other orders of its assignment with detours (:mod:`.detour`), or hands it to the
time-indexed MILP restricted to it (:mod:`.restricted`); every plan is checked.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from ...check import check_plan
from ...instance import Instance
from ...plan import Plan
from .bracket_result import settles
from .detour import detour_plan
from .regions import ConflictTable
from .restricted import full_speed_plan, restricted_plan, restricted_table
from .result import SoundnessError
from .routesets import RouteSet

Scheduler = Callable[[Instance, list[list[int]]], "Plan | None"]  # routes -> a tangle-free plan (any routes)
MIN_MILP_S = 0.5  # seconds: less time left than this is not worth a MILP


def checked(instance: Instance, plan: Plan | None) -> Plan | None:
    """``plan`` if it passes the checker with tethers, else ``None``."""
    if plan is None or not check_plan(instance, plan, tethers=True).ok:
        return None
    return plan


class RouteSetTries:
    """The ways of finding a tangle-free plan for one route set, with the conflict tables they share."""

    def __init__(
        self, instance: Instance, schedulers: Sequence[Scheduler], fixed: bool, seed: int, detour_checks: int = 0
    ) -> None:
        self.instance = instance
        self.schedulers = schedulers
        self.detour_checks = detour_checks
        self.fixed, self.seed = fixed, seed
        self.tables: dict[tuple[frozenset[int], ...], ConflictTable] = {}

    def cheap(self, rs: RouteSet) -> tuple[Plan | None, str]:
        """Full speed, each scheduler, then detours; the best plan, stopping at one that settles ``rs``."""
        instance = self.instance
        plan = full_speed_plan(instance, rs.routes)
        if plan is not None:
            return plan, "full_speed"
        best: Plan | None = None
        how = "none"
        for i, scheduler in enumerate(self.schedulers):
            found = checked(instance, scheduler(instance, [list(r) for r in rs.routes]))
            if found is not None and (best is None or found.makespan < best.makespan):
                best, how = found, f"scheduler{i}"
                if settles(found, rs):
                    return best, how
        if self.detour_checks > 0 and not self.fixed:
            found = checked(instance, detour_plan(instance, rs, rs.makespan, self.detour_checks))
            if found is not None:  # its makespan is at most rs's: it settles rs
                return found, "detour"
        return best, how

    def milp(self, rs: RouteSet, upper: float, limit: float | None, rule: str, step: float) -> tuple[Plan | None, str]:
        """The restricted MILP of ``rs`` (horizon: ``upper``, or the routes flown one after another)."""
        instance = self.instance
        key = rs.targets()
        if key not in self.tables:
            self.tables[key] = restricted_table(instance, rs.routes)
        routes = [list(r) for r in rs.routes]
        horizon = upper if math.isfinite(upper) else sum(instance.tour_time(k, r) for k, r in enumerate(routes))
        found, info = restricted_plan(
            instance,
            self.tables[key],
            rs.routes,
            time_step=step,
            horizon=horizon,
            lower=rs.makespan,
            time_limit=None if limit is None else max(MIN_MILP_S, limit),
            fixed=self.fixed,
            rule=rule,
            seed=self.seed,
        )
        if found is not None and checked(instance, found) is None:
            raise SoundnessError("a restricted-MILP plan fails the checker")
        return found, f"milp:{info.get('termination', '?')}"
