"""Entanglement-aware improvement after resolution (beyond the paper).

Two moves, each accepted only if the checker passes with tethers and the
makespan strictly drops, so the result is never worse than its input:

1. *Shorten waits*: each inserted wait is cut to the least fraction (tried as
   0, then by bisection) that keeps the plan tangle-free.  Cutting a wait only
   moves that vehicle's later schedule earlier, so the makespan cannot grow.
2. *Relocate and re-resolve*: a target of the vehicle that finishes last moves to
   the cheapest position of another vehicle; the new routes are resolved again
   (hybrid, Algorithm 5) and waits shortened.

The budget is a number of relocation attempts (deterministic); an optional
wall-clock limit serves the CLI.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

from ...check import check_plan
from ...instance import Instance
from .conflicts import ConflictFinder
from .move import best_insertion
from .resolve import ResolveParams, resolve
from .schedule import Schedule


@dataclass(frozen=True)
class RefineParams:
    """Budget of the improvement step.

    Parameters
    ----------
    max_attempts : int
        Relocations tried (each followed by a resolution).
    bisection_steps : int
        Bisection steps when shortening one wait.
    time_limit : float or None
        Optional wall-clock cap in seconds (not used in tests).
    """

    max_attempts: int = 30
    bisection_steps: int = 6
    time_limit: float | None = None


def _clean(instance: Instance, schedule: Schedule) -> bool:
    return check_plan(instance, schedule.to_plan("draft")).ok


def screened_waits(instance: Instance, schedule: Schedule, steps: int = 6) -> tuple[Schedule, float | None]:
    """:func:`shorten_waits` without its final check: the schedule, and its makespan if no two of
    its tethers meet by the screen (else ``None``).

    The screen is the compiled port of the checker's tether test (:class:`.conflicts.ConflictFinder`),
    much faster than :func:`tetherplan.check.check_plan` and giving the same answer; the caller
    checks what it returns or keeps.  The final question goes to the finder of the bisection,
    which re-examines only the pairs the last changes touched.
    """
    best, finder = _screened(instance, schedule, steps)
    return best, finder.end_time(best) if finder.first(best) is None else None


def shorten_waits(instance: Instance, schedule: Schedule, steps: int = 6) -> Schedule:
    """Cut every wait as far as the checker allows, largest waits first.

    The bisection asks the incremental conflict search (:class:`.conflicts.ConflictFinder`,
    the checker's tether test on the pairs a changed wait touches) instead of re-checking the
    whole plan at every step.  The result is then checked once; should the checker reject it
    (the two disagree), the bisection is redone with the checker deciding every step.
    """
    best, _ = _screened(instance, schedule, steps)
    if best.waits == schedule.waits or _clean(instance, best):
        return best
    return _shorten(schedule, steps, lambda trial: _clean(instance, trial))


def _screened(instance: Instance, schedule: Schedule, steps: int) -> tuple[Schedule, ConflictFinder]:
    """The bisection of :func:`shorten_waits` on the screen, and the finder that answered it."""
    finder = ConflictFinder(instance)
    return _shorten(schedule, steps, lambda trial: finder.first(trial) is None), finder


def _shorten(schedule: Schedule, steps: int, clean: Callable[[Schedule], bool]) -> Schedule:
    """:func:`shorten_waits` with ``clean`` deciding whether a trial schedule is tangle-free."""
    best = schedule.copy()
    entries = sorted(((w, k, i) for k, ws in enumerate(best.waits) for i, w in enumerate(ws) if w > 0), reverse=True)
    for wait, k, i in entries:
        lo, hi = 0.0, wait  # lo: untested smaller value, hi: known clean
        for attempt in range(steps + 1):
            trial = best.copy()
            value = 0.0 if attempt == 0 else 0.5 * (lo + hi)
            trial.waits[k][i] = value
            if clean(trial):
                hi = value
                if attempt == 0:
                    break
            else:
                lo = value
        best.waits[k][i] = hi
    return best


def refine(instance: Instance, schedule: Schedule, params: RefineParams | None = None) -> tuple[Schedule, dict]:
    """Improve a tangle-free schedule; returns it with ``stats`` of what was tried."""
    params = params or RefineParams()
    started = time.perf_counter()
    best = shorten_waits(instance, schedule, params.bisection_steps)
    best_span = best.makespan()
    kept = [best]  # the accepted schedules, each screened by the compiled tether test
    costs = [instance.cost_matrix(k) for k in range(instance.m)]
    accepted = attempts = 0
    tried: set = set()
    while attempts < params.max_attempts:
        if params.time_limit is not None and time.perf_counter() - started > params.time_limit:
            break
        timings = best.timings()
        last = max(range(instance.m), key=lambda k: timings[k].arrive[-1])
        options = []
        for pos, target in enumerate(best.routes[last]):
            for k in range(instance.m):
                if k != last and (target, k) not in tried:
                    to_pos, added = best_insertion(best, costs, k, target)
                    options.append((added + timings[k].arrive[-1], target, pos, k, to_pos))
        if not options:
            break
        _, target, pos, k, to_pos = min(options)
        tried.add((target, k))
        attempts += 1
        trial = best.copy()
        trial.remove(last, pos)
        trial.insert(k, to_pos, target)
        res = resolve(instance, trial.routes, "proposed", ResolveParams())
        cand, finder = _screened(instance, res.schedule, params.bisection_steps)
        span = cand.makespan()
        if span < best_span - 1e-9 and finder.first(cand) is None:
            best, best_span = cand, span
            kept.append(cand)
            accepted += 1
            tried.clear()
    # the checker has the last word: the latest accepted schedule it passes (it passes them all
    # unless the screen and the checker disagree; the first is the input, its waits shortened)
    while len(kept) > 1 and not _clean(instance, kept[-1]):
        kept.pop()
    best = kept[-1]
    stats = {"refine_attempts": attempts, "refine_accepted": accepted, "refine_s": time.perf_counter() - started}
    return best, stats
