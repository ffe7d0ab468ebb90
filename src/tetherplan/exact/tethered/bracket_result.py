"""The result of :func:`tetherplan.exact.tethered.bracket.tethered_bracket` and when a plan settles a route set."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ...errors import TetherplanError
from ...plan import Plan
from .routesets import RouteSet

SETTLED_TOL = 1e-9  # relative: a plan this close to its route set's makespan attains it (float round-off)


def settles(plan: Plan | None, rs: RouteSet) -> bool:
    """Whether ``plan`` attains the makespan of ``rs`` (within round-off)."""
    return plan is not None and plan.makespan <= rs.makespan * (1 + SETTLED_TOL)


@dataclass(frozen=True)
class BracketResult:
    """Outcome of :func:`tethered_bracket`.

    Attributes
    ----------
    plan : Plan or None
        The best tangle-free plan (checked with tethers), ``None`` if none was given or found.
    lower, upper : float
        ``lower <= tethered optimum <= upper`` (``upper`` is the plan's makespan, ``inf`` without one).
    status : str
        ``"optimal"`` (``lower`` meets ``upper``), ``"time_limit"`` (route sets left untried) or
        ``"open"`` (every route set below ``upper`` tried, some without a plan at their makespan).
    tried : int
        Route sets the sweep took (``extra["log"]`` lists every try of both passes).
    runtime : float
        Wall-clock seconds.
    extra : dict
        Per route set tried: makespan, how it ended and the plan's makespan (``log``).
    """

    plan: Plan | None
    lower: float
    upper: float
    status: str
    tried: int
    runtime: float
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def gap(self) -> float:
        """``(upper - lower) / upper`` (0 for a zero makespan, ``inf`` without a plan)."""
        if not math.isfinite(self.upper):
            return math.inf
        return 0.0 if self.upper <= 0 else max(0.0, (self.upper - self.lower) / self.upper)

    def to_plan(self) -> Plan:
        """The plan with the bracket in its ``stats`` (what a method returns).

        Raises
        ------
        TetherplanError
            If there is no plan (none was given and none was found).
        """
        if self.plan is None:
            raise TetherplanError(f"the tethered bracket found no plan ({self.status}) and was given none")
        return self.plan.with_stats(**self.stats())

    def stats(self) -> dict[str, Any]:
        """What a plan's ``stats`` records of the bracket."""
        return {
            "engine": "tethered-bracket",
            "status": self.status,
            "bracket": [self.lower, self.upper],
            "bracket_gap": self.gap,
            "lower_bound": self.lower,
            "route_sets_tried": self.tried,
            "solver_runtime_s": self.runtime,
        }
