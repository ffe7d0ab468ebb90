"""The local search of :mod:`tetherplan.heuristic.routing`, compiled with numba.

Best-improvement 2-opt and Or-opt (segments of 1-3 nodes moved elsewhere, either
orientation) on the cycle ``tour`` (``tour[0]`` is the depot), until no move improves
by more than ``eps``.  Each step takes the better of the best 2-opt move and the best
Or-opt move (ties: 2-opt).  The moves are scanned in the order the earlier numpy code
took its ``argmin`` (2-opt by ``(i, j)``; Or-opt by segment length, orientation, start,
insertion edge), first minimum kept, and every delta is formed with the same
floating-point operations in the same order, so the tours are the same; only the
``O(L^2)`` temporaries per step are gone.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def best_two_opt(cost: FloatArray, tour: IntArray) -> tuple[float, int, int]:  # pragma: no cover - compiled
    """Best 2-opt move: delta, i, j (reverse ``tour[i+1 .. j]``); ``(inf, 0, 0)`` if there is none."""
    size = tour.shape[0]
    best, bi, bj = np.inf, 0, 0
    for i in range(size):
        a_i, b_i = tour[i], tour[(i + 1) % size]
        d_i = cost[a_i, b_i]
        for j in range(i + 2, size):
            if i == 0 and j == size - 1:  # edges (t[0], t[1]) and (t[L-1], t[0]) are adjacent
                continue
            a_j, b_j = tour[j], tour[(j + 1) % size]
            delta = cost[a_i, a_j] + cost[b_i, b_j] - d_i - cost[a_j, b_j]
            if delta < best:
                best, bi, bj = delta, i, j
    return best, bi, bj


@njit(cache=True)
def best_or_opt(
    cost: FloatArray, tour: IntArray, max_len: int
) -> tuple[float, int, int, int, bool]:  # pragma: no cover
    """Best Or-opt move: delta, segment start, length, edge to insert after, reversed?"""
    size = tour.shape[0]
    best, b_start, b_len, b_edge, b_rev = np.inf, -1, 0, -1, False
    for s in range(1, min(max_len, size - 2) + 1):
        for rev in (False, True):
            if s == 1 and rev:
                continue
            for st in range(1, size - s + 1):  # segment tour[st .. st+s-1], never the depot
                first, last = tour[st], tour[st + s - 1]
                prev, nxt = tour[st - 1], tour[(st + s) % size]
                gain = cost[prev, first] + cost[last, nxt] - cost[prev, nxt]
                for j in range(size):
                    if st - 1 <= j <= st + s - 1:  # edge j = (tour[j], tour[j+1]) touches the segment
                        continue
                    a, b = tour[j], tour[(j + 1) % size]
                    if rev:
                        ins = cost[a, last] + cost[first, b] - cost[a, b]
                    else:
                        ins = cost[a, first] + cost[last, b] - cost[a, b]
                    delta = ins - gain
                    if delta < best:
                        best, b_start, b_len, b_edge, b_rev = delta, st, s, j, rev
    return best, b_start, b_len, b_edge, b_rev


@njit(cache=True, nogil=True)  # routes are polished on threads (primal_dual/solve.py)
def local_search(cost: FloatArray, tour: IntArray, eps: float, max_moves: int) -> IntArray:  # pragma: no cover
    """Apply the better of the best 2-opt and Or-opt moves until neither gains more than ``eps``."""
    tour = tour.copy()
    size = tour.shape[0]
    for _ in range(max_moves):
        d2, i, j = best_two_opt(cost, tour)
        d3, si, s, ej, rev = best_or_opt(cost, tour, 3)
        if min(d2, d3) >= -eps:
            break
        if d2 <= d3:
            tour[i + 1 : j + 1] = tour[i + 1 : j + 1][::-1].copy()
            continue
        seg = tour[si : si + s].copy()
        if rev:
            seg = seg[::-1].copy()
        anchor = tour[ej]
        rest = np.concatenate((tour[:si], tour[si + s :]))
        at = 0
        while rest[at] != anchor:
            at += 1
        at += 1
        out = np.empty(size, dtype=tour.dtype)
        out[:at] = rest[:at]
        out[at : at + s] = seg
        out[at + s :] = rest[at:]
        tour = out
    return tour
