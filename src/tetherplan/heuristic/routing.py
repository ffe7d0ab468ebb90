"""Single-vehicle routing: the "existing routing algorithm" the paper calls after allocation.

The paper (Section 3, after Algorithm 4) turns each vehicle's tree into a tour with an
existing TSP algorithm.  This module gives a tour within about 1% of optimal:

* up to ``exact_limit`` nodes (14 by default) the Held-Karp dynamic programme
  (:func:`tetherplan.tours.held_karp`, vectorised with numpy over the subsets of each
  size), which is exact;
* above that a multi-start iterated local search (Lourenco, Martin & Stuetzle,
  "Iterated local search", 2003): from nearest neighbour and from ``restarts - 1``
  seeded random orders, best-improvement 2-opt and Or-opt (segments of 1-3 nodes moved,
  either orientation) to a local optimum, then rounds of a seeded double-bridge kick
  followed by the same local search, keeping the best tour.  ``kicks`` rounds in all
  are shared among the starts.  Measured on random 3-D instances of 20-50 nodes against
  the MILP optimum (``benchmarks/routing_bench.py``, 40 instances): 100 kicks over 8
  starts give a mean gap of 0.07% and at most 0.97% (all 40 within 1%) in 0.19 s on average
  (at most 0.66 s) on a
  loaded 2-core machine; OR-Tools guided local search given 1 s had a mean gap of 0.25%
  and at most 2.8% (37 of 40 within 1%); one start with 100 kicks had at most 1.26%;
* above :data:`LONG_TOUR` nodes the same search with 2-opt and Or-opt over neighbour lists
  and don't-look bits (:mod:`.routing_neighbours`), so a descent after a kick re-examines
  the nodes at the kick only: ``O(K L)`` per move where the full scans are ``O(L^2)``.

Nodes are indices into a symmetric cost matrix; a tour starts and ends at ``start``,
which is not part of the returned order.  Everything is deterministic for a given seed.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..tours import held_karp, nearest_neighbour, tour_cost
from . import routing_moves, routing_neighbours

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
EPS = 1e-12  # least improvement a local-search move must make (guards against cycling)
EXACT_LIMIT = 14  # Held-Karp up to this many nodes: at 13-14 it takes ~0.03 s, the search ~0.1 s
DEFAULT_KICKS = 100  # double-bridge kicks in all, above the exact limit (measured: benchmarks/routing_bench.py)
DEFAULT_RESTARTS = 8  # starts of the search: nearest neighbour, then seeded random orders
# above this many nodes only the nearest-neighbour start is searched (with all the kicks): a
# best-improvement descent from a random order takes about n moves of O(n^2) each, which at
# n = 333 (n = 1000, m = 3) was 97 % of `relaxed` (results/scale_profile.md)
RANDOM_START_LIMIT = 120
# above this many nodes the descents use neighbour lists and don't-look bits
# (:mod:`.routing_neighbours`) instead of the O(L^2)-per-move full scans (same tour cost on
# average at 45-333 nodes: benchmarks/long_tour_bench.py); no tour of the paper's sizes is this
# long (`relaxed` on n = 100, m = 3, seeds 0-99: at most 42 targets), so their plans are unchanged
LONG_TOUR = 50
NEIGHBOURS = 10  # candidate neighbours per node in the long-tour search
MAX_MOVES = 100_000


def local_search(
    cost: FloatArray,
    start: int,
    order: list[int],
    max_moves: int = MAX_MOVES,
    long_tour: int = LONG_TOUR,
    near: IntArray | None = None,
) -> list[int]:
    """Best-improvement 2-opt and Or-opt on ``start, *order, start`` until no move improves.

    Each step applies the better of the best 2-opt move (reverse a stretch) and the
    best Or-opt move (move 1-3 consecutive nodes elsewhere, possibly reversed); the
    moves are scanned by the compiled kernel :func:`.routing_moves.local_search`.  Orders of
    more than ``long_tour`` nodes use the neighbour-list search of :mod:`.routing_neighbours`;
    ``near`` (optional) holds neighbour lists of ``cost``'s first rows, from which the tour's
    own lists are read faster (the same lists, :func:`.routing_neighbours.tour_neighbour_lists`).
    """
    if len(order) < 3:
        return list(order)
    if len(order) > long_tour:
        long = _LongTour(cost, start, order, near)
        return long.order(long.descend(np.arange(long.size), np.arange(long.size), max_moves))
    tour = np.array([start, *order], dtype=np.int64)
    tour = routing_moves.local_search(np.ascontiguousarray(cost, dtype=np.float64), tour, EPS, max_moves)
    return [int(v) for v in tour[1:]]


class _LongTour:
    """A long tour's nodes as local indices ``0 .. L-1`` (0 the depot), their costs and neighbour lists."""

    def __init__(self, cost: FloatArray, start: int, order: list[int], near: IntArray | None = None) -> None:
        self.nodes = np.array([start, *order], dtype=np.int64)
        self.size = len(self.nodes)
        full = np.asarray(cost, dtype=np.float64)
        self.cost = routing_neighbours.sub_matrix(full, self.nodes)
        if near is None:
            self.neigh = routing_neighbours.neighbour_lists(self.cost, NEIGHBOURS)
        else:
            self.neigh = routing_neighbours.tour_neighbour_lists(full, self.cost, self.nodes, near, NEIGHBOURS)

    def descend(self, tour: IntArray, active: IntArray, max_moves: int = MAX_MOVES) -> IntArray:
        return routing_neighbours.local_search(self.cost, tour, self.neigh, active, EPS, max_moves)

    def length(self, tour: IntArray) -> float:
        return float(self.cost[tour, np.roll(tour, -1)].sum())

    def order(self, tour: IntArray) -> list[int]:
        """The visiting order without the depot, read from the cycle ``tour``."""
        at = int(np.flatnonzero(tour == 0)[0])
        return self.nodes[np.roll(tour, -at)[1:]].tolist()


def _bridge_cuts(size: int, rng: np.random.Generator) -> tuple[int, int, int]:
    """Three distinct cut points ``0 < p < q < r < size`` of a double bridge, drawn from ``rng``."""
    p, q, r = (int(c) for c in np.sort(rng.choice(np.arange(1, size), size=3, replace=False)))
    return p, q, r


def _kick(tour: IntArray, rng: np.random.Generator) -> tuple[IntArray, IntArray]:
    """Double bridge on the cycle ``tour``; also the endpoints of the three new edges."""
    p, q, r = _bridge_cuts(len(tour), rng)
    kicked = np.concatenate((tour[:p], tour[q:r], tour[p:q], tour[r:]))
    ends = tour[[p - 1, p, q - 1, q, r - 1, r % len(tour)]]
    return kicked, ends


def _iterated_long(
    cost: FloatArray, start: int, order: list[int], kicks: int, seed: int, near: IntArray | None = None
) -> list[int]:
    """:func:`iterated_local_search` for tours above :data:`LONG_TOUR`: after each kick only the
    nodes at the new edges are re-examined."""
    long = _LongTour(cost, start, order, near)
    everything = np.arange(long.size)
    best = long.descend(everything, everything)
    best_cost = long.length(best)
    rng = np.random.default_rng(seed)
    for _ in range(kicks):
        kicked, ends = _kick(best, rng)
        cand = long.descend(kicked, ends)
        cand_cost = long.length(cand)
        if cand_cost < best_cost - EPS:
            best, best_cost = cand, cand_cost
    return long.order(best)


def _double_bridge(order: list[int], rng: np.random.Generator) -> list[int]:
    """Cut the order into A B C D at three random points and return A C B D."""
    p, q, r = _bridge_cuts(len(order), rng)
    return order[:p] + order[q:r] + order[p:q] + order[r:]


def iterated_local_search(
    cost: FloatArray,
    start: int,
    nodes: list[int],
    *,
    kicks: int = DEFAULT_KICKS,
    seed: int = 0,
    initial: list[int] | None = None,
    long_tour: int = LONG_TOUR,
    near: IntArray | None = None,
) -> list[int]:
    """Nearest neighbour (or ``initial``), local search, then ``kicks`` double-bridge rounds.

    A kicked tour is kept when its local optimum is strictly cheaper than the best so far.
    Tours of more than ``long_tour`` nodes are searched over neighbour lists
    (:mod:`.routing_neighbours`), re-examining only the nodes at a kick's new edges; ``near``
    as in :func:`local_search`.
    """
    order = list(initial) if initial is not None else nearest_neighbour(cost, start, nodes)
    if len(order) > long_tour:
        return _iterated_long(cost, start, order, kicks, seed, near)
    best = local_search(cost, start, order, long_tour=long_tour)
    best_cost = tour_cost(cost, start, best)
    if len(best) < 8:
        return best
    rng = np.random.default_rng(seed)
    for _ in range(kicks):
        cand = local_search(cost, start, _double_bridge(best, rng), long_tour=long_tour)
        cand_cost = tour_cost(cost, start, cand)
        if cand_cost < best_cost - EPS:
            best, best_cost = cand, cand_cost
    return best


def multi_start_search(
    cost: FloatArray,
    start: int,
    nodes: list[int],
    *,
    kicks: int = DEFAULT_KICKS,
    restarts: int = DEFAULT_RESTARTS,
    seed: int = 0,
    long_tour: int = LONG_TOUR,
) -> list[int]:
    """:func:`iterated_local_search` from nearest neighbour and ``restarts - 1`` random orders.

    The ``kicks`` are shared equally among the starts; the cheapest tour is returned.  Above
    :data:`RANDOM_START_LIMIT` nodes only the nearest-neighbour start is used.
    """
    if len(nodes) > RANDOM_START_LIMIT:
        restarts = 1
    rng = np.random.default_rng(seed)
    per_start = max(1, kicks // max(1, restarts))
    best: list[int] = []
    best_cost = np.inf
    for r in range(max(1, restarts)):
        initial = nearest_neighbour(cost, start, nodes) if r == 0 else [int(v) for v in rng.permutation(nodes)]
        cand = iterated_local_search(
            cost, start, nodes, kicks=per_start, seed=seed + r, initial=initial, long_tour=long_tour
        )
        cand_cost = tour_cost(cost, start, cand)
        if cand_cost < best_cost - EPS:
            best, best_cost = cand, cand_cost
    return best


def route(
    cost: FloatArray,
    start: int,
    nodes: list[int],
    *,
    exact_limit: int = EXACT_LIMIT,
    kicks: int = DEFAULT_KICKS,
    restarts: int = DEFAULT_RESTARTS,
    seed: int = 0,
) -> list[int]:
    """A tour from ``start`` through ``nodes``: exact up to ``exact_limit`` nodes, else ILS.

    Parameters
    ----------
    cost : ndarray, shape (N, N)
        Symmetric travel costs.
    start : int
        Index of the depot.
    nodes : list of int
        Indices to visit (not containing ``start``).
    exact_limit : int
        Largest node count solved exactly by :func:`held_karp`.
    kicks : int
        Double-bridge rounds in all of :func:`multi_start_search` above the limit.
    restarts : int
        Starts of :func:`multi_start_search`.
    seed : int
        Seed of the kicks.

    Returns
    -------
    list of int
        The visiting order, without the depot.
    """
    nodes = [int(v) for v in nodes]
    if len(nodes) <= exact_limit:
        return held_karp(cost, start, nodes)[0]
    return multi_start_search(cost, start, nodes, kicks=kicks, restarts=restarts, seed=seed)
