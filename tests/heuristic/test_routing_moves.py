"""The compiled local search (heuristic/routing_moves.py) against the numpy scans it replaced."""

from __future__ import annotations

import numpy as np

from tetherplan.heuristic import routing_moves
from tetherplan.tours import tour_cost, two_opt


def _numpy_two_opt(cost, tour):  # type: ignore[no-untyped-def]
    a, b = tour, np.roll(tour, -1)
    d = cost[a, b]
    delta = cost[a[:, None], a[None, :]] + cost[b[:, None], b[None, :]] - d[:, None] - d[None, :]
    size = len(tour)
    delta = np.triu(delta, 2) + np.tril(np.full((size, size), np.inf), 1)
    delta[0, size - 1] = np.inf
    i, j = divmod(int(np.argmin(delta)), size)
    return float(delta[i, j]), i, j


def _numpy_or_opt(cost, tour):  # type: ignore[no-untyped-def]
    size = len(tour)
    a, b = tour, np.roll(tour, -1)
    d = cost[a, b]
    pos = np.arange(size)
    best = (np.inf, -1, 0, -1, False)
    for s in range(1, min(3, size - 2) + 1):
        starts = np.arange(1, size - s + 1)
        first, last, prev, nxt = tour[starts], tour[starts + s - 1], tour[starts - 1], tour[(starts + s) % size]
        gain = cost[prev, first] + cost[last, nxt] - cost[prev, nxt]
        fwd = cost[a[None, :], first[:, None]] + cost[last[:, None], b[None, :]] - d[None, :]
        rev = cost[a[None, :], last[:, None]] + cost[first[:, None], b[None, :]] - d[None, :]
        bad = (pos[None, :] >= starts[:, None] - 1) & (pos[None, :] <= starts[:, None] + s - 1)
        for reverse, ins in ((False, fwd), (True, rev)):
            if s == 1 and reverse:
                continue
            delta = np.where(bad, np.inf, ins - gain[:, None])
            r, j = divmod(int(np.argmin(delta)), size)
            if delta[r, j] < best[0]:
                best = (float(delta[r, j]), int(starts[r]), s, j, reverse)
    return best


def _cost(n: int, seed: int) -> np.ndarray:
    pts = np.random.default_rng(seed).uniform(0.0, 2.0, size=(n, 3))
    return np.linalg.norm(pts[:, None] - pts[None], axis=2)


def test_the_best_moves_are_those_of_the_numpy_scans() -> None:
    for seed in range(15):
        n = 6 + seed * 3
        cost = _cost(n, seed)
        tour = np.random.default_rng(seed).permutation(n).astype(np.int64)
        assert routing_moves.best_two_opt(cost, tour) == _numpy_two_opt(cost, tour)
        assert routing_moves.best_or_opt(cost, tour, 3) == _numpy_or_opt(cost, tour)


def test_local_search_ends_in_a_local_optimum_with_the_same_nodes() -> None:
    cost = _cost(40, 3)
    tour = np.random.default_rng(3).permutation(40).astype(np.int64)
    out = routing_moves.local_search(cost, tour, 1e-12, 100_000)
    assert sorted(out.tolist()) == list(range(40))
    assert min(routing_moves.best_two_opt(cost, out)[0], routing_moves.best_or_opt(cost, out, 3)[0]) >= -1e-12
    start, order = int(out[0]), [int(v) for v in out[1:]]
    assert tour_cost(cost, start, two_opt(cost, start, order)) <= tour_cost(cost, start, order) + 1e-12
