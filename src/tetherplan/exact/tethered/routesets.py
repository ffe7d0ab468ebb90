"""MDTSP route sets in order of makespan, tethers ignored (``models/tethered_bracket.md``).

A *route set* gives every vehicle a route; its MDTSP makespan is its longest tour time (no
waits).  :class:`RouteSetSource` is what :func:`~tetherplan.exact.tethered.bracket.tethered_bracket`
reads: an iterator over route sets in non-decreasing makespan with, at any moment, ``lower``:
a valid lower bound on the makespan of every route set *not yet yielded* (``inf`` once none is
left).  Any engine that proves that order can provide one (a branch-and-price tree, a MILP with
no-good cuts); :class:`SubsetRouteSets` is the one for small ``n``.

:class:`SubsetRouteSets` works on assignments: each target set ``S_k`` of vehicle ``k`` gets its
optimal tour ``g_k(S_k)`` (Held-Karp over all subsets, :func:`tetherplan.tours.held_karp_tables`),
and one route set per assignment is yielded, the best one, with makespan ``max_k g_k(S_k)``:
the least makespan of *every* route set of that assignment.  Assignments are listed in
threshold rounds: all those below ``t_j`` not listed before, sorted; then ``lower = t_j``.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError
from ...instance import Instance
from ...tours import SubsetTours, subset_tours

MAX_SUBSET_N = 18  # Held-Karp tables over 2^n subsets: 0.6 s per vehicle at n = 16
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class RouteSet:
    """One route per vehicle (target indices in visiting order) and the longest tour time."""

    routes: tuple[tuple[int, ...], ...]
    makespan: float

    def targets(self) -> tuple[frozenset[int], ...]:
        """The assignment: the target set of every vehicle."""
        return tuple(frozenset(r) for r in self.routes)


class RouteSetSource(Protocol):
    """Route sets in non-decreasing MDTSP makespan, with a valid bound on the ones not yet yielded."""

    def __iter__(self) -> Iterator[RouteSet]: ...

    @property
    def lower(self) -> float:
        """A lower bound on the makespan of every route set not yet yielded (``inf``: none left)."""
        ...


def submasks(mask: int) -> IntArray:
    """Every submask of ``mask`` (including 0 and ``mask``), built by doubling."""
    out = np.zeros(1, dtype=np.int64)
    bit = 0
    while mask >> bit:
        if (mask >> bit) & 1:
            out = np.concatenate([out, out | (1 << bit)])
        bit += 1
    return out


def assignments_below(tables: list[SubsetTours], full: int, below: float) -> IntArray:
    """Every assignment (rows: one target mask per vehicle) whose longest tour is below ``below``.

    Vehicles ``0 .. m-3`` loop over their feasible sets (``g_k(S) < below``; ``g_k`` grows with
    ``S``, so nothing is missed), the last two split the rest vectorised.
    """
    m = len(tables)
    feasible = [np.flatnonzero(t.time < below).astype(np.int64) for t in tables]
    rows: list[IntArray] = []

    def split(k: int, rest: int, prefix: list[int]) -> None:
        if k == m - 1:
            if tables[k].time[rest] < below:
                rows.append(np.array([[*prefix, rest]], dtype=np.int64))
            return
        if k == m - 2:
            sub = submasks(rest)
            other = rest ^ sub
            ok = (tables[k].time[sub] < below) & (tables[k + 1].time[other] < below)
            if ok.any():
                pre = np.tile(np.array(prefix, dtype=np.int64), (int(ok.sum()), 1))
                rows.append(np.column_stack([pre, sub[ok], other[ok]]))
            return
        cand = feasible[k][(feasible[k] & ~rest) == 0]
        for s in cand:
            split(k + 1, rest ^ int(s), [*prefix, int(s)])

    split(0, full, [])
    if not rows:
        return np.zeros((0, m), dtype=np.int64)
    return np.concatenate(rows, axis=0)


class SubsetRouteSets:
    """Best route set of every assignment, in non-decreasing makespan, by Held-Karp tables.

    Parameters
    ----------
    instance : Instance
        At most :data:`MAX_SUBSET_N` targets.
    cutoff : float
        Only route sets with makespan below ``cutoff`` are yielded (``lower`` is ``cutoff`` after
        them): set it to the incumbent's makespan, route sets at or above it cannot beat it.
    step : float
        Relative width of the first threshold round above the least makespan; later rounds
        double it (each round lists only the assignments of its band).
    """

    def __init__(self, instance: Instance, cutoff: float = math.inf, step: float = 1e-3) -> None:
        if instance.n > MAX_SUBSET_N:
            raise TetherplanError(
                f"subset route sets need at most {MAX_SUBSET_N} targets, the instance has {instance.n}"
            )
        self.n, self.m = instance.n, instance.m
        self.tables = subset_tours(instance)
        self.full = (1 << self.n) - 1
        self.cutoff = float(cutoff)
        self.step = float(step)
        self._lower = 0.0  # every assignment below this has been queued
        self._queue: deque[tuple[float, tuple[int, ...]]] = deque()
        self.listed = 0  # assignments listed so far (statistics)

    @property
    def lower(self) -> float:
        """The makespan of the next route set, or the round's threshold, or ``inf`` when none is left."""
        if self._queue:
            return self._queue[0][0]
        return math.inf if self._lower >= self.cutoff else self._lower

    def _value(self, masks: IntArray) -> NDArray[np.float64]:
        return np.max(np.column_stack([t.time[masks[:, k]] for k, t in enumerate(self.tables)]), axis=1)

    def _refill(self) -> None:
        """List the next band of assignments ``[lower, threshold)`` until one is found or the cutoff is reached."""
        width = self.step
        while not self._queue and self._lower < self.cutoff:
            if self._lower == 0.0:  # first round: least makespan = the MDTSP optimum (found below)
                high = self._least()
            else:
                high = min(self.cutoff, self._lower * (1.0 + width))
                width *= 2
            rows = assignments_below(self.tables, self.full, high)
            vals = self._value(rows) if len(rows) else np.zeros(0)
            keep = vals >= self._lower
            order = np.argsort(vals[keep], kind="stable")
            for v, row in zip(vals[keep][order], rows[keep][order], strict=True):
                self._queue.append((float(v), tuple(int(s) for s in row)))
            self.listed += len(self._queue)
            self._lower = high

    def _least(self) -> float:
        """A first threshold just above the MDTSP optimum: doubling from the best single-vehicle bound."""
        bound = max(float(min(t.time[1 << i] for t in self.tables)) for i in range(self.n)) if self.n else 0.0
        bound, width = max(bound, 1e-12), self.step
        while bound * (1.0 + width) < self.cutoff:
            if len(assignments_below(self.tables, self.full, bound * (1.0 + width))):
                return bound * (1.0 + width)
            width *= 2
        return self.cutoff

    def __iter__(self) -> Iterator[RouteSet]:
        while True:
            if not self._queue:
                self._refill()
            if not self._queue:
                return
            value, masks = self._queue.popleft()
            routes = tuple(tuple(t.route(int(s))) for t, s in zip(self.tables, masks, strict=True))
            yield RouteSet(routes, value)
