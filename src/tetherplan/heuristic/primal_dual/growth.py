"""The event clock of one vehicle's growing forest in the primal-dual main loop (Algorithm 3).

Per chain position: the reduced edge costs between its components, the row minima that
give the next edge event (two components' duals make an edge tight), and the time of
its next bound event.  :class:`tetherplan.heuristic.primal_dual.forest.PrimalDualForest`
owns one per vehicle and advances the shared growth parameter to the earliest event of all.

The next edge event is read from a cached minimum per row of the tight-time matrix, not
from a scan of the whole matrix: a row's entries only grow between two rewrites of that
row (columns are set to ``inf`` when their vertices change), so a cached minimum is a
lower bound, and it is exact while the entry it points at is unchanged.  The earliest
row whose cache is exact is the event; stale rows met on the way are recomputed.  This
gives the same event (ties: lowest row, then lowest column) as ``argmin`` over the full
matrix at ``O(N)`` instead of ``O(N^2)`` per event (the loops are compiled, :mod:`.kernels`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import kernels

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
INF = np.inf


class VehicleGrowth:
    """The growing forest of one vehicle (one chain position)."""

    def __init__(self, cost: FloatArray, weight: float, has_next: bool, has_prev: bool) -> None:
        N = cost.shape[0]
        n = N - 1
        self.N, self.n = N, n
        self.cost, self.weight = cost, float(weight)  # W_p c, formed row by row (no N x N copy)
        self.has_next = has_next
        self.comp = np.arange(N)
        self.size = np.ones(N, dtype=np.int64)
        self.members: list[IntArray] = [np.array([v]) for v in range(N)]
        self.alive = np.ones(N, dtype=bool)
        self.act = np.ones(N)  # per slot (component representative)
        self.act[n] = 0.0  # Algorithm 2, line 5: the depot does not grow
        self.act_v = self.act.copy()  # per vertex
        self.alpha = np.zeros(N)  # dual_p(v) = alpha[v] + act_v[v] t
        self.y0 = np.zeros(N)  # own Y_p(C) = y0[C] + act[C] t
        self.c0 = np.zeros(N)  # cum_p(C) = c0[C] + act[C] t
        self.b0 = np.zeros(N)  # bound_p(C) = b0[C] + rate[C] t
        self.rate = np.zeros(N)
        if has_next:
            self.rate[:n] = 1.0  # Algorithm 2, line 6: child {v} of {v}, active
        self.par = np.full(N, -1)  # component of the previous vehicle holding this one, or -1
        if has_prev:
            self.par[:n] = np.arange(n)
        self.history: list[tuple[IntArray, float]] = []
        self.forest: list[tuple[int, int]] = []
        self.marked = np.zeros(N, dtype=bool)
        # every vertex but the depot grows at rate 1 at first: pairs of targets meet at W c / 2
        self.tm = self.weight * cost
        self.tm /= 2.0
        self.tm[n, :] = self.weight * cost[n, :]
        self.tm[:, n] = self.weight * cost[:, n]
        np.fill_diagonal(self.tm, INF)
        self.row_arg = self.tm.argmin(axis=1).astype(np.int64)
        self.row_min = self.tm[np.arange(N), self.row_arg]
        self.gap = np.full(N, INF)  # bound-event times per slot, see sync_gap

    def update_rows(self, idx: IntArray, same: IntArray, act: float) -> None:
        """Recompute the edge tight times of the vertices ``idx``, all of activity ``act``.

        ``same`` holds the vertices of their component (no edge event inside it).
        Invariant: for every pair, the smaller of ``tm[i, j]`` and ``tm[j, i]`` is its
        tight time.  The rows of ``idx`` get the fresh values and their columns INF.
        """
        mask = np.zeros(self.N, dtype=np.bool_)
        mask[same] = True
        kernels.update_rows(
            self.tm,
            self.row_min,
            self.row_arg,
            self.cost,
            self.weight,
            self.alpha,
            self.act_v,
            np.ascontiguousarray(idx, dtype=np.int64),
            mask,
            float(act),
        )

    def next_edge(self) -> tuple[float, int, int]:
        """The earliest tight time between two components and its edge ``(i, j)`` (module docstring)."""
        tt, i, j = kernels.next_edge(self.tm, self.row_min, self.row_arg)
        return float(tt), int(i), int(j)

    def sync_gap(self, c: int) -> None:
        """Refresh the bound-event gap of slot ``c`` (finite only for active slots with no active child)."""
        if self.has_next and self.alive[c] and self.act[c] > 0 and self.rate[c] == 0:
            self.gap[c] = self.b0[c] - self.c0[c]  # tight when c0 + t = b0 (rate 0)
        else:
            self.gap[c] = INF

    def next_bound(self) -> tuple[float, int]:
        c = int(self.gap.argmin())
        return float(self.gap[c]), c

    def change_rate(self, c: int, delta: float, t: float) -> None:
        """Change the growth rate of ``bound(c)`` at time ``t``, keeping its value."""
        self.b0[c] -= delta * t
        self.rate[c] += delta
        self.sync_gap(c)

    def own_y(self, c: int, t: float) -> float:
        return float(self.y0[c] + self.act[c] * t)
