"""Primal side of branch-and-price: plans from the master's columns.

Two ways, both returning real routes (elementary, checked by the caller):

- :func:`integral_routes`: when an LP solution serves every target by one vehicle only, each
  vehicle's targets are known; its shortest route through them (a support column, or
  :func:`.leaf.shortest_route`) is a plan if it fits the limit.
- :func:`master_mip`: the restricted master as a MIP (HiGHS), minimising the longest chosen
  column over the elementary columns found so far: a near-optimal plan from the columns,
  often the optimum itself.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import highspy
import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from ...tours import simple_tour
from ..setpart.master import Master, MasterSolution, _quiet_highs
from .leaf import HELD_KARP_MAX, shortest_route

SHARE_EPS = 1e-6


def shares(sol: MasterSolution, n: int, m: int) -> NDArray[np.float64]:
    """``y[k, i]``: how much of target ``i`` vehicle ``k``'s positive columns cover (capped at one visit)."""
    y = np.zeros((m, n))
    for k, route, value in sol.support:
        y[k, list(set(route))] += value
    return y


def dedupe(instance: Instance, routes: Sequence[Sequence[int]]) -> list[list[int]]:
    """Every target kept at its first visit only (by the triangle inequality no route gets longer)."""
    seen: set[int] = set()
    out: list[list[int]] = []
    for route in routes:
        out.append([i for i in dict.fromkeys(route) if i not in seen])
        seen.update(out[-1])
    return out


def integral_routes(
    instance: Instance, sol: MasterSolution, y: NDArray[np.float64], limit: float, deadline: float
) -> tuple[list[list[int]] | None, list[int]]:
    """A plan within ``limit`` when ``y`` gives every target to exactly one vehicle.

    Returns the routes (or None) and the vehicles whose targets need more than ``limit``.
    """
    whole = y >= 1.0 - SHARE_EPS
    if np.any((y > SHARE_EPS) & ~whole) or not np.all(whole.sum(axis=0) == 1):
        return None, []
    routes: list[list[int]] = []
    failing: list[int] = []
    for k in range(instance.m):
        targets = set(np.flatnonzero(whole[k]).tolist())
        fits = [list(r) for kk, r, _ in sol.support if kk == k and len(set(r)) == len(r) and set(r) == targets]
        best = min(fits, key=lambda r: instance.tour_time(k, r)) if fits else None
        if best is None or instance.tour_time(k, best) > limit:
            found = shortest_route(instance, k, sorted(targets), remaining(deadline))
            if found is None:  # out of time: no verdict on this vehicle
                return None, []
            best = found[0]
        routes.append(best)
        if instance.tour_time(k, best) > limit:
            failing.append(k)
    return (None if failing else routes), failing


def rounded_routes(instance: Instance, y: NDArray[np.float64], allow: NDArray[np.bool_] | None) -> list[list[int]]:
    """A plan from LP shares: every target to the allowed vehicle with the largest share, each
    vehicle's targets in a good tour (Held-Karp when small, else nearest neighbour and 2-opt)."""
    score = np.where(allow, y, -1.0) if allow is not None else y
    owner = np.argmax(score, axis=0)
    routes: list[list[int]] = []
    for k in range(instance.m):
        mine = np.flatnonzero(owner == k).tolist()
        if len(mine) <= HELD_KARP_MAX:
            found = shortest_route(instance, k, mine)
            assert found is not None  # Held-Karp always answers
            routes.append(found[0])
        else:
            routes.append(simple_tour(instance.cost_matrix(k), instance.n, mine))
    return routes


def master_mip(
    instance: Instance, master: Master, upper: float, time_limit: float
) -> tuple[list[list[int]], float] | None:
    """Best plan over the master's elementary columns of duration ``< upper`` (HiGHS MIP), or None;
    columns are taken whatever the master's current rules (any plan is a plan).

    ``min z`` subject to every target covered, at most one column per vehicle, and
    ``z >= duration`` of each vehicle's column.  The routes returned are deduplicated.
    """
    cols = [
        c
        for c, (route, dur) in enumerate(zip(master.routes, master.durations, strict=True))
        if dur < upper and len(set(route)) == len(route)
    ]
    if not cols or time_limit <= 0:
        return None
    n, m = instance.n, instance.m
    h = _quiet_highs()
    h.setOptionValue("time_limit", float(time_limit))
    h.setOptionValue("mip_rel_gap", 1e-6)
    inf = highspy.kHighsInf
    for _ in range(n):
        h.addRow(1.0, inf, 0, np.zeros(0, dtype=np.int32), np.zeros(0))
    for _ in range(m):
        h.addRow(-inf, 1.0, 0, np.zeros(0, dtype=np.int32), np.zeros(0))
    for _ in range(m):  # duration_k - z <= 0
        h.addRow(-inf, 0.0, 0, np.zeros(0, dtype=np.int32), np.zeros(0))
    for c in cols:
        k = master.vehicle[c]
        rows = np.array([*sorted(set(master.routes[c])), n + k, n + m + k], dtype=np.int32)
        vals = np.ones(len(rows))
        vals[-1] = master.durations[c]
        h.addCol(0.0, 0.0, 1.0, len(rows), rows, vals)
    h.addCol(1.0, 0.0, inf, m, np.arange(n + m, n + 2 * m, dtype=np.int32), -np.ones(m))
    integer = np.full(len(cols), highspy.HighsVarType.kInteger)
    h.changeColsIntegrality(len(cols), np.arange(len(cols), dtype=np.int32), integer)
    h.run()
    sol = h.getSolution()
    if not sol.value_valid:
        return None
    values = np.asarray(sol.col_value)[: len(cols)]
    chosen: list[list[int]] = [[] for _ in range(m)]
    for c, v in zip(cols, values, strict=True):
        if v > 0.5:
            chosen[master.vehicle[c]] = list(master.routes[c])
    routes = dedupe(instance, chosen)
    if len({i for r in routes for i in r}) != n:
        return None
    return routes, max(instance.tour_time(k, r) for k, r in enumerate(routes))


def remaining(deadline: float) -> float:
    """Seconds left before ``deadline``."""
    return max(0.0, deadline - time.perf_counter())
