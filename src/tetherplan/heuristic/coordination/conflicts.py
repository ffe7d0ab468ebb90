"""Incremental detection of the earliest tether conflict of a schedule (Algorithm 5, line 3).

The resolution loop asks, after every wait or move, for the earliest time two tethers
meet.  One resolution changes one or two vehicles, so most pairs of vehicles fly
exactly as before.  :class:`ConflictFinder` gives the same answer as
:func:`tetherplan.check.first_tether_violation` on ``schedule.to_plan(...)``, but keeps

* each vehicle's trajectory and timing, keyed by its route and waits (:mod:`.tracks`,
  which also gives the checker's mission boxes without rescanning the trajectory), and
* each pair's first violation from some ``start`` on (with the end of the time interval
  it lies on), keyed by both trajectories' versions and the plan's end time, which fixes
  the pair's time grid; these live in arrays indexed by the pair's rank, so a search
  sorts the pairs into "cached answer" and "to examine" without a Python loop.

A pair is re-examined only when one of its vehicles or the plan's end changed, or when
``start`` moved past the interval of its cached hit; otherwise its cached answer is the
answer (the intervals before the hit had none, whatever ``start`` is).  Pairs are
re-examined in a sweep bounded by the earliest conflict known so far (cached hits
first): intervals that begin later cannot hold an earlier conflict, so they are left
unexamined, and the cache records how far a pair is known to be clean.  The exact test
of one pair is the checker's own (:func:`tetherplan.check.first_pair_violation`), and
ties in time go to the first pair, as in the checker.  With ``compiled`` (the default)
the mission-box filter and the sweep are numba kernels (:mod:`.pair_sweep`) running the
checker's pair test as ported in :mod:`.pair_kernel` / :mod:`.pair_fast`, and a pair's
time grid is kept while its trajectories and the plan's end stay the same.
"""

from __future__ import annotations

import numpy as np

from ...check import Violation, first_pair_violation, tether_violation
from ...instance import Instance
from ...plan import Plan, VehiclePlan
from . import pair_sweep
from .schedule import Schedule, Timing
from .tracks import Key, Track, Tracks


class ConflictFinder:
    """The earliest tether conflict of a changing schedule, recomputed only where it changed."""

    def __init__(self, instance: Instance, *, compiled: bool = True) -> None:
        self.instance = instance
        self.compiled = compiled  # the numba port of the pair test, else the checker's own code
        self.scale = instance.scale
        self.tol = 1e-9 * self.scale
        self.tracks = Tracks(instance)
        self._timings: list[dict[Key, Timing]] = [{} for _ in range(instance.m)]
        m = instance.m
        self._i, self._j = (a.astype(np.int64) for a in np.triu_indices(m, 1))  # pairs in the checker's order
        pairs = len(self._i)
        # per pair: the trajectories' versions and the end the answer holds for, the start it
        # was sought from, the hit (time, distance, end of its interval) if any, and, without
        # a hit, the time up to which intervals beginning there are known to be clean
        self._ver = np.full((pairs, 2), -1, dtype=np.int64)
        self._horizon = np.full(pairs, np.nan)
        self._start = np.full(pairs, np.inf)
        self._has = np.zeros(pairs, dtype=bool)
        self._time = np.zeros(pairs)
        self._dist = np.zeros(pairs)
        self._end = np.zeros(pairs)
        self._until = np.full(pairs, -np.inf)
        self._grids = pair_sweep.empty_grids(pairs)  # each pair's time grid, for the versions and end in _grid_key
        self._grid_key = np.full((pairs, 3), np.nan)
        self._hits: dict[int, Violation] = {}  # the checker's own violations (compiled=False)
        self._last: list[tuple[list[int], list[float], Key, Track] | None] = [None] * m
        self.pair_tests = 0

    @staticmethod
    def _key(schedule: Schedule, k: int) -> Key:
        return tuple(schedule.routes[k]), tuple(schedule.waits[k])

    def _state(self, schedule: Schedule, k: int) -> tuple[Key, Track]:
        """Vehicle ``k``'s key and track; one resolution changes few vehicles, so the last
        answer is reused while the route and waits compare equal (no tuples to build and hash)."""
        last = self._last[k]
        if last is not None and last[0] == schedule.routes[k] and last[1] == schedule.waits[k]:
            return last[2], last[3]
        key = self._key(schedule, k)
        track = self.tracks.get(k, key)
        self._last[k] = (list(schedule.routes[k]), list(schedule.waits[k]), key, track)
        return key, track

    def timings(self, schedule: Schedule) -> list[Timing]:
        """``schedule.timings()``, reusing the timing of every vehicle that did not change."""
        out = []
        for k in range(self.instance.m):
            key, _ = self._state(schedule, k)
            timing = self._timings[k].get(key)
            if timing is None:
                timing = schedule.timing(k)
                self._timings[k][key] = timing
            out.append(timing)
        return out

    def end_time(self, schedule: Schedule) -> float:
        """``schedule.to_plan(...).end_time()``, the makespan, from the cached trajectories."""
        return max(self._state(schedule, k)[1].end for k in range(self.instance.m))

    def plan(self, schedule: Schedule, keys: list[Key] | None = None) -> Plan:
        """``schedule.to_plan("draft")`` from cached trajectories (the same rows)."""
        keys = keys or [self._key(schedule, k) for k in range(self.instance.m)]
        vehicles = [VehiclePlan(key[0], self.tracks.get(k, key).trajectory) for k, key in enumerate(keys)]
        return Plan(tuple(vehicles), self.instance.name, "draft")

    def _near(self, flat: _Flat, start: float) -> np.ndarray:
        """The pairs whose mission boxes from ``start`` on come within the clearance (the checker's filter)."""
        limit = self.instance.clearance + self.tol
        near, unsure, lo, hi = pair_sweep.near_pairs(
            flat.times, flat.low, flat.high, flat.offsets, start, self._i, self._j, limit
        )
        # the checker takes np.linalg.norm of each gap; where the two roundings could
        # disagree about the limit, ask it
        for r in np.flatnonzero(unsure):
            i, j = self._i[r], self._j[r]
            gap = np.maximum(0.0, np.maximum(lo[j] - hi[i], lo[i] - hi[j]))
            near[r] = not np.linalg.norm(gap) > limit
        return near

    def _test(
        self,
        schedule: Schedule,
        keys: list[Key],
        r: int,
        start: float,
        after: float,
        until: float,
    ) -> tuple[bool, float, float, float]:
        """The checker's own pair test of pair ``r`` on the intervals of the window: (found, time, 0, end)."""
        i, j = int(self._i[r]), int(self._j[r])
        hit = first_pair_violation(self.instance, self.plan(schedule, keys), i, j, start, after=after, until=until)
        if hit is None:
            return False, 0.0, 0.0, 0.0
        self._hits[r] = hit.violation
        return True, float(hit.violation.time), 0.0, float(hit.interval_end)  # type: ignore[arg-type]

    def first(self, schedule: Schedule, start: float = 0.0) -> Violation | None:
        """The earliest tether violation from ``start`` on, as ``first_tether_violation`` finds it."""
        m = self.instance.m
        states = [self._state(schedule, k) for k in range(m)]
        keys = [key for key, _ in states]
        tracks = [track for _, track in states]
        horizon = max(t.end for t in tracks)
        flat = _Flat(tracks)
        near = self._near(flat, start)
        version = np.array([t.version for t in tracks], dtype=np.int64)
        vi, vj = version[self._i], version[self._j]
        same = (self._ver[:, 0] == vi) & (self._ver[:, 1] == vj) & (self._horizon == horizon) & (start >= self._start)
        cached = near & same & self._has & (self._end >= start)
        best_t, best_r = np.inf, -1  # ties in time go to the first pair
        if cached.any():
            ranks = np.flatnonzero(cached)
            times = self._time[ranks]
            best_r = int(ranks[int(np.argmin(times))])  # argmin: the first of equal times
            best_t = float(self._time[best_r])
        clean = np.where(same & ~self._has, self._until, -np.inf)  # intervals beginning up to here are clean
        # the other pairs in turn, each only up to the earliest conflict known so far: a
        # pair's first hit lies in an interval that begins no later than the hit (the
        # bound only falls, so pairs already clean up to it need no look)
        todo = np.flatnonzero(near & ~cached & (clean < best_t))
        if self.compiled:
            if len(todo):
                best_t, best_r = self._sweep(flat, version, todo, clean, horizon, start, best_t, best_r)
        else:
            best_t, best_r = self._loop(schedule, keys, tracks, todo, clean, horizon, start, best_t, best_r)
        if best_r < 0:
            return None
        if not self.compiled:
            return self._hits[best_r]
        i, j = int(self._i[best_r]), int(self._j[best_r])
        return tether_violation(self.instance, i, j, float(self._time[best_r]), float(self._dist[best_r]))

    def _sweep(
        self,
        flat: _Flat,
        version: np.ndarray,
        todo: np.ndarray,
        clean: np.ndarray,
        horizon: float,
        start: float,
        best_t: float,
        best_r: int,
    ) -> tuple[float, int]:
        """The loop of :meth:`_loop` in one compiled call (:func:`.pair_sweep.sweep`)."""
        inst = self.instance
        offsets = flat.offsets
        best_t, best_r, tests = pair_sweep.sweep(
            flat.rows,
            offsets,
            version,
            inst.depots,
            self._i,
            self._j,
            todo,
            clean,
            horizon,
            float(inst.clearance),
            self.tol,
            start,
            best_t,
            best_r,
            self._grids,
            self._grid_key,
            self._ver,
            self._horizon,
            self._start,
            self._has,
            self._time,
            self._dist,
            self._end,
            self._until,
        )
        self.pair_tests += tests
        return best_t, best_r

    def _loop(
        self,
        schedule: Schedule,
        keys: list[Key],
        tracks: list[Track],
        todo: np.ndarray,
        clean: np.ndarray,
        horizon: float,
        start: float,
        best_t: float,
        best_r: int,
    ) -> tuple[float, int]:
        """Examine the pairs ``todo`` in rank order, each up to the best conflict so far; cache the answers."""
        for r in todo.tolist():
            until = best_t
            if clean[r] >= until:
                continue
            found, t, dist, end = self._test(schedule, keys, r, start, float(clean[r]), until)
            self.pair_tests += 1
            self._ver[r] = tracks[int(self._i[r])].version, tracks[int(self._j[r])].version
            self._horizon[r] = horizon
            self._start[r] = start
            self._has[r] = found
            self._until[r] = until
            if found:
                self._time[r], self._dist[r], self._end[r] = t, dist, end
                if (t, r) < (best_t, best_r):
                    best_t, best_r = t, r
        return best_t, best_r


class _Flat:
    """The vehicles' tracks one after the other, as the compiled kernels take them."""

    def __init__(self, tracks: list[Track]) -> None:
        self.offsets = np.zeros(len(tracks) + 1, dtype=np.int64)
        np.cumsum([len(t.times) for t in tracks], out=self.offsets[1:])
        self.rows = np.concatenate([t.trajectory for t in tracks])
        self.times = np.concatenate([t.times for t in tracks])
        self.low = np.concatenate([t.low for t in tracks])
        self.high = np.concatenate([t.high for t in tracks])
