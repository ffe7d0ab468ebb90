"""The heuristic start of the exact methods: how much of their time it gets, and the plan."""

from __future__ import annotations

from ..instance import Instance
from ..plan import Plan
from .run import run_coordinated, run_improved

WARM_SHARE = 0.1  # share of an exact method's time limit spent on its heuristic start
WARM_CAP = 10.0  # seconds, at most, of that start


def warm_seconds(time_limit: float | None) -> float | None:
    """Seconds of local search for an exact method's heuristic start: ``WARM_SHARE`` of its time
    limit, at most ``WARM_CAP``; none without a limit (the start stays deterministic)."""
    return None if time_limit is None else min(WARM_CAP, WARM_SHARE * time_limit) or None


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
