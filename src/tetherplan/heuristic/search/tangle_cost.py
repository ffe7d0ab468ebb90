"""The tangle-free cost of a set of routes: resolve, shorten waits, check (beyond the paper).

The anytime search of :mod:`tetherplan.heuristic.search.anytime` walks over tether-free route
sets; what it optimises is the makespan of the tangle-free schedule those routes become:

1. the routes are resolved by the paper's hybrid (Algorithm 5,
   :func:`tetherplan.heuristic.coordination.resolve.resolve`), which inserts waits
   (Algorithm 7) or moves targets (Algorithm 6) at each tether conflict;
2. every inserted wait is cut as far as the compiled port of the checker's tether test allows,
   and the schedule is screened by it (:func:`tetherplan.heuristic.coordination.refine.screened_waits`,
   the bisection of ``shorten_waits`` without its final check); a schedule that fails the screen
   (e.g. a fallback that could not be made tangle-free) costs infinity.
3. what the search keeps goes through :meth:`TangleCost.admit`, the checker
   (:func:`tetherplan.check.check_plan`), so only checked schedules can ever be kept.

Results are cached by route set, so revisiting a route set costs nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ...check import check_plan
from ...errors import InstanceError
from ...instance import Instance
from ..coordination.refine import screened_waits
from ..coordination.resolve import resolve
from ..coordination.schedule import Schedule

RouteKey = tuple[tuple[int, ...], ...]


@dataclass
class TangleCost:
    """Cached tangle-free makespan of route sets of one instance.

    Parameters
    ----------
    instance : Instance
        The instance (distinct depots).
    mode : str
        Resolution mode of :func:`tetherplan.heuristic.coordination.resolve.resolve`.
    bisection_steps : int
        Bisection steps when shortening one wait.
    """

    instance: Instance
    mode: str = "proposed"
    bisection_steps: int = 6
    evaluations: int = 0
    cache: dict[RouteKey, tuple[float, Schedule | None]] = field(default_factory=dict)

    def __call__(self, routes: Sequence[Sequence[int]]) -> tuple[float, Schedule | None]:
        """``(makespan, schedule)`` of the screened tangle-free schedule of ``routes``; ``(inf, None)`` if none.

        Screened, not checked: pass the schedule to :meth:`admit` before keeping it.
        """
        key: RouteKey = tuple(tuple(int(t) for t in r) for r in routes)
        if key in self.cache:
            return self.cache[key]
        self.evaluations += 1
        try:
            res = resolve(self.instance, [list(r) for r in key], self.mode)
        except InstanceError:  # no tangle-free fallback exists for these routes
            self.cache[key] = (float("inf"), None)
            return self.cache[key]
        schedule, makespan = screened_waits(self.instance, res.schedule, self.bisection_steps)
        out = (float("inf"), None) if makespan is None else (makespan, schedule)
        self.cache[key] = out
        return out

    def admit(self, schedule: Schedule) -> tuple[float, Schedule | None]:
        """``(makespan, schedule)`` if ``schedule`` passes the checker with tethers, else ``(inf, None)``."""
        plan = schedule.to_plan("draft")
        if not check_plan(self.instance, plan, tethers=True).ok:
            return float("inf"), None
        return plan.makespan, schedule
