"""Time scheduling (the paper's Algorithm 7): one vehicle of a conflicting pair loiters.

For the pair ``(yield, pass)`` and a conflict at ``t*``: the yielding vehicle
waits at a node ``u`` it left before ``t*`` (Algorithm 7, line 2) until the
passing vehicle reaches a node ``n_pass`` after which none of its cable planes
meets any of the yielding vehicle's remaining cable planes (line 3); the wait is
``W = t_pass - t_yield`` (lines 4-6).  The latest ``u`` is tried first; ``u`` is
valid only if the yielding tether, standing at ``u`` during the wait, stays clear
of every cable plane the passing vehicle sweeps meanwhile.  This makes the pair
conflict-free for good (their later sweeps are disjoint), which is what makes
the rule sound.  Both roles are tried and the smaller wait is kept (lines 7-8).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cable_planes import DEPOT, CablePlanes
from .schedule import Schedule, Timing


@dataclass(frozen=True)
class WaitOption:
    """Insert ``wait`` seconds at node ``node`` (0 = depot) of vehicle ``vehicle``."""

    vehicle: int
    node: int
    wait: float
    makespan: float


def node_id(schedule: Schedule, k: int, node: int) -> int:
    """Target index of node ``node`` of vehicle ``k``'s tour, or ``DEPOT``."""
    route = schedule.routes[k]
    return route[node - 1] if 1 <= node <= len(route) else DEPOT


def yield_option(
    schedule: Schedule, timings: list[Timing], planes: CablePlanes, y: int, p: int, t_star: float
) -> WaitOption | None:
    """The wait that lets vehicle ``y`` yield to vehicle ``p`` for a conflict at ``t_star``, if any."""
    ty, tp = timings[y], timings[p]
    if ty.legs == 0:
        return None
    at_y, moving_y = ty.node_at(t_star)
    at_p, _ = tp.node_at(t_star)
    first = at_y if moving_y else at_y - 1
    home_p = (DEPOT, DEPOT)
    top = min(first, ty.legs - 1)
    if top < 0:
        return None
    # line 3: the last leg of p (from at_p on) that meets any of y's legs u .. end; each
    # new u adds one leg of y, so the reach is kept and each leg scans only beyond it.
    # p's resting tether at home is a point inside every cable plane of p; if y's
    # remaining planes touch it, no wait of y behind p can help.  The legs after top
    # go in one compiled scan, each u's new leg in one more.
    scan = planes.yield_scan(y, p, at_p, tp.legs, schedule)
    reach = planes.reach_down(scan, ty.legs - 1, top + 1, -1)
    if reach == -2:
        return None
    leave = tp.depart[:-1]  # p flies leg lp over [depart[lp], arrive[lp + 1]]
    back = tp.arrive[1:]
    for u in range(top, -1, -1):
        reach = planes.reach_down(scan, u, u, reach)
        if reach == -2:
            return None
        n_pass = at_p + reach + 1 if reach >= 0 else at_p
        t_pass = float(tp.arrive[n_pass])
        t_dep = float(ty.depart[u])
        wait = t_pass - t_dep
        if wait <= 0:
            continue
        # y's tether stands at u during [t_dep, t_pass]: clear of what p sweeps meanwhile?
        u_id = node_id(schedule, y, u)
        sweeping = np.flatnonzero((leave < t_pass) & (back > t_dep)).tolist()
        if planes.tether_meets_route(y, u_id, p, schedule.routes[p], sweeping):
            continue
        if t_pass >= tp.arrive[-1] and planes.tether_conflicts_leg(y, u_id, p, *home_p):
            continue
        new_end = float(ty.arrive[-1]) + wait
        makespan = max(new_end, *(float(t.arrive[-1]) for k, t in enumerate(timings) if k != y))
        return WaitOption(y, u, wait, makespan)
    return None


def time_scheduling(
    schedule: Schedule,
    timings: list[Timing],
    planes: CablePlanes,
    i: int,
    j: int,
    t_star: float,
    priority: list[int] | None = None,
) -> WaitOption | None:
    """Algorithm 7: try ``i`` yielding to ``j`` and ``j`` yielding to ``i``; keep the smaller wait.

    With ``priority`` (a rank per vehicle, lower first), the vehicle of worse rank yields
    whenever it can: waits then never form a cycle (see :func:`tetherplan.heuristic.coordination.resolve.resolve`).
    """
    first = yield_option(schedule, timings, planes, i, j, t_star)
    second = yield_option(schedule, timings, planes, j, i, t_star)
    if priority is not None:
        low, high = (first, second) if priority[i] > priority[j] else (second, first)
        return low if low is not None else high
    options = [o for o in (first, second) if o is not None]
    return min(options, key=lambda o: (o.wait, o.makespan, o.vehicle)) if options else None


def apply_wait(schedule: Schedule, option: WaitOption) -> None:
    schedule.waits[option.vehicle][option.node] += option.wait
