"""Incremental detection of the earliest tether conflict of a schedule (Algorithm 5, line 3).

The resolution loop asks, after every wait or move, for the earliest time two tethers
meet.  One resolution changes one or two vehicles, so most pairs of vehicles fly
exactly as before.  :class:`ConflictFinder` gives the same answer as
:func:`tetherplan.check.first_tether_violation` on ``schedule.to_plan(...)``, but keeps

* each vehicle's trajectory and timing, keyed by its route and waits, and
* each pair's first violation from some ``start`` on (with the end of the time interval
  it lies on), keyed by both trajectories and the plan's end time, which fixes the
  pair's time grid.

A pair is re-examined only when one of its vehicles or the plan's end changed, or when
``start`` moved past the interval of its cached hit; otherwise its cached answer is the
answer (the intervals before the hit had none, whatever ``start`` is).  Pairs are
re-examined in a sweep bounded by the earliest conflict known so far (cached hits
first): intervals that begin later cannot hold an earlier conflict, so they are left
unexamined, and the cache records how far a pair is known to be clean.  The exact test
of one pair is the checker's own (:func:`tetherplan.check.first_pair_violation`), and
ties in time go to the first pair, as in the checker.
"""

from __future__ import annotations

import numpy as np

from ...check import PairHit, Violation, first_pair_violation, mission_boxes, tether_violation
from ...instance import Instance
from ...plan import Plan, VehiclePlan, route_trajectory
from . import pair_kernel
from .schedule import Schedule, Timing

Key = tuple[tuple[int, ...], tuple[float, ...]]


class ConflictFinder:
    """The earliest tether conflict of a changing schedule, recomputed only where it changed."""

    def __init__(self, instance: Instance, *, compiled: bool = True) -> None:
        self.instance = instance
        self.compiled = compiled  # the numba port of the pair test, else the checker's own code
        self.scale = instance.scale
        self.tol = 1e-9 * self.scale
        self._vehicles: list[dict[Key, VehiclePlan]] = [{} for _ in range(instance.m)]
        self._timings: list[dict[Key, Timing]] = [{} for _ in range(instance.m)]
        # pair -> (trajectories and end, start, first hit or None, intervals clean up to where they begin)
        self._pairs: dict[tuple[int, int], tuple[tuple[Key, Key, float], float, PairHit | None, float]] = {}
        self.pair_tests = 0

    @staticmethod
    def _key(schedule: Schedule, k: int) -> Key:
        return tuple(schedule.routes[k]), tuple(schedule.waits[k])

    def timings(self, schedule: Schedule) -> list[Timing]:
        """``schedule.timings()``, reusing the timing of every vehicle that did not change."""
        out = []
        for k in range(self.instance.m):
            key = self._key(schedule, k)
            timing = self._timings[k].get(key)
            if timing is None:
                timing = schedule.timing(k)
                self._timings[k][key] = timing
            out.append(timing)
        return out

    def plan(self, schedule: Schedule, keys: list[Key] | None = None) -> Plan:
        """``schedule.to_plan("draft")`` from cached trajectories (the same rows)."""
        keys = keys or [self._key(schedule, k) for k in range(self.instance.m)]
        vehicles = []
        for k, key in enumerate(keys):
            vehicle = self._vehicles[k].get(key)
            if vehicle is None:
                route = list(key[0])
                vehicle = VehiclePlan(key[0], route_trajectory(self.instance, k, route, list(key[1])))
                self._vehicles[k][key] = vehicle
            vehicles.append(vehicle)
        return Plan(tuple(vehicles), self.instance.name, "draft")

    def _pair(
        self, plan: Plan, i: int, j: int, horizon: float, start: float, after: float, until: float
    ) -> PairHit | None:
        """The checker's pair test (compiled, :mod:`.pair_kernel`) on the intervals of the window."""
        if not self.compiled:
            return first_pair_violation(self.instance, plan, i, j, start, after=after, until=until)
        inst = self.instance
        found, t, dist, end = pair_kernel.pair_hit(
            plan.vehicles[i].trajectory,
            plan.vehicles[j].trajectory,
            inst.depots[i],
            inst.depots[j],
            horizon,
            float(inst.clearance),
            self.tol,
            start,
            after,
            until,
        )
        return PairHit(tether_violation(inst, i, j, float(t), float(dist)), float(end)) if found else None

    def first(self, schedule: Schedule, start: float = 0.0) -> Violation | None:
        """The earliest tether violation from ``start`` on, as ``first_tether_violation`` finds it."""
        inst = self.instance
        keys = [self._key(schedule, k) for k in range(inst.m)]
        plan = self.plan(schedule, keys)
        horizon = plan.end_time()
        limit = inst.clearance + self.tol
        boxes = mission_boxes(inst, plan, start)
        best: Violation | None = None
        best_at: tuple[float, int] = (np.inf, -1)  # (time, pair rank): ties go to the first pair
        stale: list[tuple[int, int, int]] = []
        rank = -1
        for i in range(inst.m):
            for j in range(i + 1, inst.m):
                rank += 1
                (lo_i, hi_i), (lo_j, hi_j) = boxes[i], boxes[j]
                if np.linalg.norm(np.maximum(0.0, np.maximum(lo_j - hi_i, lo_i - hi_j))) > limit:
                    continue  # the checker skips the pair too: it cannot meet after start
                cached = self._pairs.get((i, j))
                hit = None
                if cached is not None and cached[0] == (keys[i], keys[j], horizon) and start >= cached[1]:
                    hit = cached[2] if cached[2] is not None and cached[2].interval_end >= start else None
                if hit is None:
                    stale.append((i, j, rank))
                elif (_when(hit), rank) < best_at:
                    best, best_at = hit.violation, (_when(hit), rank)
        # the other pairs in turn, each only up to the earliest conflict known so far: a
        # pair's first hit lies in an interval that begins no later than the hit
        for i, j, rank in stale:
            ident = (keys[i], keys[j], horizon)
            cached = self._pairs.get((i, j))
            clean = -np.inf  # intervals beginning up to here are known to be clean
            if cached is not None and cached[0] == ident and start >= cached[1] and cached[2] is None:
                clean = cached[3]
            until = best_at[0]
            if clean >= until:
                continue
            hit = self._pair(plan, i, j, horizon, start, clean, until)
            self.pair_tests += 1
            self._pairs[(i, j)] = (ident, start, hit, until)
            if hit is not None and (_when(hit), rank) < best_at:
                best, best_at = hit.violation, (_when(hit), rank)
        return best


def _when(hit: PairHit) -> float:
    """The time of a pair's violation (always set for tether violations)."""
    assert hit.violation.time is not None
    return float(hit.violation.time)
