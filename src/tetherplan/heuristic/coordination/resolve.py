"""Entanglement-free coordination (the paper's Algorithm 5) and its variants.

Starting from relaxed routes (tethers ignored), the schedule is simulated and the
earliest tether conflict is found exactly (equation 7, through the checker's
own pair test, which examines every pair of concurrent legs and of a leg against
a waiting or resting tether; :class:`.conflicts.ConflictFinder` re-examines only
the pairs of vehicles that changed).  Each conflict
is resolved by time scheduling (Algorithm 7), by route modification
(Algorithm 6), or, in the hybrid, by whichever gives the lower maximum tour time
(Algorithm 5, lines 14-21; ties go to route modification as in line 17); then
detection restarts.  Restarting at ``t = 0`` as the paper does finds the same
conflict as restarting where the schedule first changed, because the schedule
before that time is unchanged and was conflict-free; the latter is what runs.

Termination: route sets never repeat (route modification skips sets seen
before) and the number of resolutions is capped; if the cap is reached, or no
resolution applies, the routes are flown one vehicle at a time (the paper's
sequential plan), which is tangle-free unless a tether passes within the
clearance of another depot.  ``stats["fallback"]`` records it.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass
from typing import Any

from ...check import check_plan
from ...errors import InstanceError
from ...instance import Instance
from ..sequential import sequential_waits
from .cable_planes import CablePlanes
from .conflicts import ConflictFinder
from .move import Insertions, apply_move, best_insertion, route_modification
from .schedule import Schedule
from .wait import apply_wait, node_id, time_scheduling

log = logging.getLogger(__name__)
MODES = ("proposed", "ts", "rm")


@dataclass(frozen=True)
class ResolveParams:
    """Parameters of the resolution loop.

    Parameters
    ----------
    max_resolutions : int
        Cap on resolved conflicts before falling back to the sequential schedule;
        ``None`` means ``20 * (n + m)``.
    """

    max_resolutions: int | None = None

    def cap(self, instance: Instance) -> int:
        if self.max_resolutions is not None:
            if self.max_resolutions < 0:
                raise ValueError("max_resolutions must be non-negative")
            return self.max_resolutions
        return 20 * (instance.n + instance.m)


@dataclass
class Resolution:
    """The outcome of resolving one set of relaxed routes."""

    schedule: Schedule
    mode: str
    conflicts: int = 0
    waits: int = 0
    moves: int = 0
    fallback: str = ""
    runtime_s: float = 0.0
    priority: bool = False

    def stats(self) -> dict[str, Any]:
        return {
            "conflicts": self.conflicts,
            "waits_inserted": self.waits,
            "targets_moved": self.moves,
            "total_wait_s": self.schedule.total_wait(),
            "fallback": self.fallback,
            "priority_waits": self.priority,
            "resolution_s": self.runtime_s,
        }


def resolve(instance: Instance, routes: list[list[int]], mode: str, params: ResolveParams | None = None) -> Resolution:
    """Resolve every tether conflict of ``routes`` with ``mode`` in ``proposed``, ``ts``, ``rm``."""
    if mode not in MODES:
        raise ValueError(f"unknown resolution mode {mode!r}")
    params = params or ResolveParams()
    started = time.perf_counter()
    schedule = Schedule.unscheduled(instance, routes)
    out = Resolution(schedule, mode)
    planes = CablePlanes(instance)
    finder = ConflictFinder(instance)  # the checker's first_tether_violation, incrementally
    # only route modification needs the travel-time matrices (one per vehicle, O(n^2) each)
    costs = [instance.cost_matrix(k) for k in range(instance.m)] if mode != "ts" else []
    insertions = Insertions(schedule, costs)
    visited = {schedule.key()}
    start = 0.0
    cap = params.cap(instance)
    # Waits can chase each other round a cycle (0 waits for 1, 1 for 2, 2 for 0, again and
    # again, each time later).  Once a vehicle has yielded at the same node three times, a
    # fixed priority decides who yields (the longest relaxed tour never waits): a vehicle
    # then only waits for vehicles ranked above it, so no cycle of waits can form.
    yields: dict[tuple[int, int], int] = {}
    priority: list[int] | None = None
    while True:
        found = finder.first(schedule, start)
        if found is None:
            break
        out.conflicts += 1
        if out.conflicts > cap:
            out.fallback = f"sequential: more than {cap} conflicts"
            break
        i, j = found.vehicles
        t_star = float(found.time)  # type: ignore[arg-type]
        timings = finder.timings(schedule)
        move = None
        if mode in ("proposed", "rm"):
            move = route_modification(schedule, timings, planes, costs, i, j, t_star, visited, insertions)
        # Algorithm 5 keeps the cheaper of the two.  A wait only delays one vehicle, so its
        # makespan is at least the current one: a move that does not lengthen the plan wins
        # (ties go to the move) whatever the wait, and the wait need not be sought.
        current = max(float(t.arrive[-1]) for t in timings)
        settled = move is not None and (mode == "rm" or move.makespan <= current)
        wait = None if settled else time_scheduling(schedule, timings, planes, i, j, t_star, priority)
        use_move = move is not None and (settled or wait is None or move.makespan <= wait.makespan)
        if use_move:
            assert move is not None
            start = min(
                float(timings[move.source].depart[move.from_pos]), float(timings[move.dest].depart[move.to_pos])
            )
            apply_move(schedule, move)
            visited.add(schedule.key())
            out.moves += 1
        elif wait is not None:
            start = float(timings[wait.vehicle].depart[wait.node])
            apply_wait(schedule, wait)
            out.waits += 1
            key = (wait.vehicle, node_id(schedule, wait.vehicle, wait.node))
            yields[key] = yields.get(key, 0) + 1
            if priority is None and yields[key] >= 3:
                tours = schedule.tour_times()
                order = sorted(range(instance.m), key=lambda k: (-tours[k], k))
                priority = [order.index(k) for k in range(instance.m)]
                out.priority = True
        else:
            out.fallback = f"sequential: no resolution for vehicles {i} and {j} at t={t_star:.4f}"
            break
        log.debug(
            "conflict %d: vehicles %d/%d at %.4f resolved by %s",
            out.conflicts,
            i,
            j,
            t_star,
            "move" if use_move else "wait",
        )
    if out.fallback:
        log.info("%s", out.fallback)
        out.schedule = _sequential(instance, schedule)
    out.runtime_s = time.perf_counter() - started
    return out


def _sequential(instance: Instance, schedule: Schedule) -> Schedule:
    """The routes flown one vehicle at a time, as a schedule of waits at the depots.

    A resting tether is a point at its depot, so the sequential plan can only fail
    where a flying tether passes within the clearance of another vehicle's depot;
    then the target of the offending leg is handed to the owner of that depot
    (whose own tether to it is short) and the sequential plan is tried again.
    """
    seq = Schedule.unscheduled(instance, schedule.routes)
    costs = [instance.cost_matrix(k) for k in range(instance.m)]
    for _ in range(instance.n + 1):
        seq.waits = sequential_waits(instance, seq.routes)
        found = check_plan(instance, seq.to_plan("sequential")).violation
        if found is None:
            return seq
        timings = seq.timings()
        t = float(found.time)  # type: ignore[arg-type]
        flying = [k for k in found.vehicles if timings[k].node_at(t)[1]]
        if len(flying) != 1:
            break
        f = flying[0]
        rest = found.vehicles[1] if found.vehicles[0] == f else found.vehicles[0]
        leg = timings[f].node_at(t)[0]
        node = leg + 1 if leg + 1 <= len(seq.routes[f]) else leg
        if node < 1:
            break
        target = seq.remove(f, node - 1)
        pos, _ = best_insertion(seq, costs, rest, target)
        seq.insert(rest, pos, target)
    raise InstanceError(
        f"no tangle-free schedule found for '{instance.name}': a tether keeps passing within the clearance "
        f"({instance.clearance:g} m) of another vehicle's depot"
    )


def coordinate(
    instance: Instance, routes: list[list[int]], mode: str, params: ResolveParams | None = None
) -> Resolution:
    """Resolve ``routes`` with ``mode``; ``proposed`` also runs time scheduling alone and keeps the better.

    That last comparison is Algorithm 5, lines 30-31.
    """
    result = resolve(instance, routes, mode, params)
    if mode == "proposed":
        alone = resolve(instance, routes, "ts", params)
        if alone.schedule.makespan() < result.schedule.makespan() - 1e-12:
            alone.mode = "proposed"
            alone.runtime_s += result.runtime_s
            alone.fallback = alone.fallback or ""
            return alone
        result.runtime_s += alone.runtime_s
    return result


def quality(instance: Instance, routes: list[list[int]], makespan: float) -> dict[str, float]:
    """The paper's posterior bounds (equations 8 and 9) against the relaxed routes."""
    tours = [instance.tour_time(k, r) for k, r in enumerate(routes)]
    t_lb, t_ub = max(tours), sum(tours)
    pb1 = (makespan - t_lb) / (t_ub - t_lb) if t_ub > t_lb else 0.0
    return {"t_lb": t_lb, "t_ub": t_ub, "t_algo": makespan, "pb1": pb1, "pb2": makespan / t_lb if t_lb > 0 else 1.0}
