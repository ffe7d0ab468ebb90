"""Single-vehicle tour primitives on a cost matrix (part of the core: imports nothing of the package).

Nodes are indices into a square cost matrix; a tour starts and ends at ``start``, which is not
part of an ``order``.  These are the one implementation of each primitive that ``heuristic/``
and ``exact/`` share:

* :func:`tour_cost`, :func:`insertion_costs`, :func:`cheapest_position`, :func:`cheapest_insertion`;
* :func:`nearest_neighbour`, :func:`two_opt` and their composition :func:`simple_tour`;
* Held-Karp (Held & Karp, J. SIAM 10(1):196-210, 1962): :func:`held_karp` for one optimal tour,
  :func:`held_karp_tables` for the optimal tour of every subset (the brute-force MDTSP), and
  :func:`subset_tours` for every vehicle of an instance;
* :func:`sequential_starts`, when each vehicle leaves if the previous one flies one after another.

Ties always go to the lowest index (the first position, the lowest node).  Everything is
deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import accumulate
from typing import TYPE_CHECKING, TypeVar

import numpy as np
from numba import njit
from numpy.typing import NDArray

if TYPE_CHECKING:  # for the annotation only: the core's tours import nothing of the package at run time
    from .instance import Instance

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Order = list[int] | tuple[int, ...]
Num = TypeVar("Num", int, float)


def tour_cost(cost: FloatArray, start: int, order: Order) -> float:
    """Cost of the closed tour ``start, *order, start`` (0 for an empty order)."""
    if len(order) == 0:
        return 0.0
    seq = np.array([start, *order, start])
    return float(cost[seq[:-1], seq[1:]].sum())


def insertion_costs(cost: FloatArray, start: int, order: Order, node: int) -> FloatArray:
    """Added cost of ``node`` at every position ``p`` of ``start, *order, start`` (before ``order[p]``)."""
    seq = np.array([start, *order, start])
    return cost[seq[:-1], node] + cost[node, seq[1:]] - cost[seq[:-1], seq[1:]]


def cheapest_position(cost: FloatArray, start: int, order: Order, node: int) -> tuple[int, float]:
    """The position where ``node`` adds the least cost to the tour (ties: the first) and that cost."""
    added = insertion_costs(cost, start, order, node)
    pos = int(np.argmin(added))
    return pos, float(added[pos])


def cheapest_insertion(cost: FloatArray, start: int, order: Order, extra: Sequence[int]) -> list[int]:
    """``order`` with ``extra`` inserted one by one, each at its cheapest position."""
    route = [int(v) for v in order]
    for v in extra:
        route.insert(cheapest_position(cost, start, route, int(v))[0], int(v))
    return route


def nearest_neighbour(cost: FloatArray, start: int, nodes: Sequence[int]) -> list[int]:
    """Visit ``nodes`` from ``start`` always going next to the nearest unvisited one (ties: lowest index)."""
    left = np.array(sorted(int(v) for v in nodes), dtype=np.int64)
    if len(left) == 0:
        return []
    return [int(v) for v in _nearest_order(np.ascontiguousarray(cost, dtype=np.float64), int(start), left)]


@njit(cache=True)
def _nearest_order(cost: FloatArray, start: int, left: IntArray) -> IntArray:  # pragma: no cover - compiled
    """The loop of :func:`nearest_neighbour` over the sorted ``left`` (compiled; the first of equal costs wins)."""
    size = left.shape[0]
    used = np.zeros(size, dtype=np.bool_)
    order = np.empty(size, dtype=np.int64)
    here = start
    for step in range(size):
        best, arg = np.inf, -1
        for q in range(size):
            if not used[q] and (arg < 0 or cost[here, left[q]] < best):
                best, arg = cost[here, left[q]], q
        used[arg] = True
        here = left[arg]
        order[step] = here
    return order


def two_opt(cost: FloatArray, start: int, order: Order, max_rounds: int = 1000) -> list[int]:
    """Improve the closed tour ``start, *order, start`` by first-improvement 2-opt moves until none improves."""
    tour = np.array([start, *order, start], dtype=np.int64)
    out = _two_opt_rounds(np.ascontiguousarray(cost, dtype=np.float64), tour, max_rounds)
    return [int(v) for v in out[1:-1]]


@njit(cache=True)
def _two_opt_rounds(cost: FloatArray, tour: IntArray, max_rounds: int) -> IntArray:  # pragma: no cover - compiled
    """The loops of :func:`two_opt` (compiled; same scan order and arithmetic as the plain loops)."""
    n = tour.shape[0]
    for _ in range(max_rounds):
        improved = False
        for i in range(1, n - 2):
            a, b = tour[i - 1], tour[i]
            for j in range(i + 1, n - 1):
                c, d = tour[j], tour[j + 1]
                delta = cost[a, c] + cost[b, d] - cost[a, b] - cost[c, d]
                if delta < -1e-12:
                    tour[i : j + 1] = tour[i : j + 1][::-1].copy()
                    b = tour[i]
                    improved = True
        if not improved:
            break
    return tour


def simple_tour(cost: FloatArray, start: int, nodes: Sequence[int]) -> list[int]:
    """A fast, reasonable tour: nearest neighbour followed by 2-opt."""
    return two_opt(cost, start, nearest_neighbour(cost, start, nodes))


def _subset_paths(cost: FloatArray, start: int, nodes: Sequence[int]) -> tuple[FloatArray, IntArray]:
    """The Held-Karp tables over the subsets of ``nodes`` (bit ``j`` of a mask is ``nodes[j]``).

    ``dp[S, j]`` is the least cost of a path from ``start`` through the node set ``S`` ending
    at ``j`` in ``S`` (``inf`` for ``j`` not in ``S``); ``dp[S, j] = min_i dp[S - {j}, i] + cost[i, j]``
    and ``parent[S, j]`` is that ``i`` (the lowest on ties; ``-1`` after ``start``).  Time
    ``O(2^k k^2)``, memory ``O(2^k k)``; the recursion is one compiled loop (:func:`_held_karp_loop`).
    """
    idx = np.asarray(nodes, dtype=np.int64)
    sub = np.ascontiguousarray(cost[np.ix_(idx, idx)], dtype=np.float64)
    first = np.ascontiguousarray(cost[start, idx], dtype=np.float64)
    return _held_karp_loop(sub, first)


@njit(cache=True)
def _held_karp_loop(sub: FloatArray, first: FloatArray) -> tuple[FloatArray, IntArray]:  # pragma: no cover
    """``dp`` and ``parent`` of :func:`_subset_paths` from the node block ``sub`` and the first legs.

    Masks in increasing order come after all their subsets; each ``dp[S, j]`` is the sum
    ``dp[S - {j}, i] + sub[i, j]`` minimised over ``i`` with the first minimum kept, the same
    float64 sums and choices as the numpy reduction (``argmin`` over ``i``) this replaced.
    """
    k = first.shape[0]
    size = 1 << k
    dp = np.full((size, k), np.inf)
    parent = np.full((size, k), -1, dtype=np.int64)
    for j in range(k):
        dp[1 << j, j] = first[j]
    for mask in range(1, size):
        if mask & (mask - 1) == 0:  # one node: the first leg
            continue
        for j in range(k):
            bit = 1 << j
            if not mask & bit:
                continue
            prev = mask ^ bit
            best_v = dp[prev, 0] + sub[0, j]
            best_i = 0
            for i in range(1, k):
                v = dp[prev, i] + sub[i, j]
                if v < best_v:
                    best_v, best_i = v, i
            dp[mask, j] = best_v
            parent[mask, j] = best_i
    return dp, parent


def _trace(parent: IntArray, subset: int, last: int) -> list[int]:
    """Local indices, in visiting order, of the best path through ``subset`` ending at ``last``."""
    order: list[int] = []
    j, s = last, subset
    while j >= 0:
        order.append(j)
        prev = int(parent[s, j])
        s &= ~(1 << j)
        j = prev
    return order[::-1]


def held_karp(cost: FloatArray, start: int, nodes: Sequence[int]) -> tuple[list[int], float]:
    """An optimal tour from ``start`` through ``nodes`` by the Held-Karp recursion.

    Returns
    -------
    order : list of int
        The visiting order (without ``start``); up to two nodes, ``nodes`` as given.
    length : float
        Its cost.
    """
    nodes = [int(v) for v in nodes]
    k = len(nodes)
    if k == 0:
        return [], 0.0
    if k <= 2:
        return nodes, tour_cost(cost, start, nodes)
    dp, parent = _subset_paths(cost, start, nodes)
    full = (1 << k) - 1
    closing = dp[full] + cost[nodes, start]
    last = int(np.argmin(closing))
    return [nodes[i] for i in _trace(parent, full, last)], float(closing[last])


@dataclass(frozen=True)
class SubsetTours:
    """Optimal single-vehicle tours of every target subset (the Held-Karp tables of one vehicle).

    Attributes
    ----------
    time : ndarray, shape (2^n,)
        ``time[S]`` is the optimal tour time (travel + service) of subset bitmask ``S``.
    last : ndarray, shape (2^n, n)
        ``last[S, j]`` is the least travel time from the depot through all of ``S`` ending at ``j``
        (``inf`` when ``j`` is not in ``S``).
    parent : ndarray, shape (2^n, n)
        Predecessor of ``j`` on that best path (``-1`` for the depot).
    end : ndarray, shape (2^n,)
        Last target of the optimal tour of ``S`` (``-1`` for the empty set).
    """

    time: FloatArray
    last: FloatArray
    parent: IntArray
    end: IntArray

    def route(self, subset: int) -> list[int]:
        """The optimal visiting order of bitmask ``subset``."""
        return _trace(self.parent, subset, int(self.end[subset]))


def held_karp_tables(cost: FloatArray, service: FloatArray) -> SubsetTours:
    """Held-Karp over all subsets for one vehicle.

    Parameters
    ----------
    cost : ndarray, shape (n+1, n+1)
        Travel times over targets ``0..n-1`` and the depot at index ``n``.
    service : ndarray, shape (n,)
        Service time of each target.
    """
    n = cost.shape[0] - 1
    size = 1 << n
    last, parent = _subset_paths(cost, n, list(range(n)))
    closing = last + cost[:n, n][None, :]
    end = np.argmin(closing, axis=1).astype(np.int64)
    bits = (np.arange(size)[:, None] >> np.arange(n)[None, :]) & 1
    tour = closing[np.arange(size), end] + bits @ service
    tour[0] = 0.0
    end[0] = -1
    return SubsetTours(time=tour, last=last, parent=parent, end=end)


def subset_tours(instance: Instance) -> list[SubsetTours]:
    """:func:`held_karp_tables` of every vehicle of ``instance`` (its travel times and service times)."""
    return [held_karp_tables(instance.cost_matrix(k), instance.service_time) for k in range(instance.m)]


def sequential_starts(durations: Sequence[Num], zero: Num) -> list[Num]:
    """Start times when vehicles go out one at a time, in order: each leaves when the previous is home.

    ``durations[k]`` is how long vehicle ``k`` is out; ``zero`` is the first start (``0`` or ``0.0``,
    which fixes the type).  The last start plus the last duration is the sequential makespan.
    """
    return list(accumulate(durations, initial=zero))[:-1]
