"""The neighbour-list local search for long tours (heuristic/routing_neighbours.py)."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan.heuristic import routing, routing_moves, routing_neighbours
from tetherplan.tours import tour_cost

EPS = 1e-12


def _cost(n: int, seed: int) -> np.ndarray:
    pts = np.random.default_rng(seed).uniform(0.0, 2.0, size=(n, 3))
    return np.linalg.norm(pts[:, None] - pts[None], axis=2)


def _length(cost: np.ndarray, tour: np.ndarray) -> float:
    return float(cost[tour, np.roll(tour, -1)].sum())


def test_neighbour_lists_are_the_nearest_other_nodes_in_order() -> None:
    cost = _cost(30, 1)
    neigh = routing_neighbours.neighbour_lists(cost, 5)
    for v in range(30):
        others = [u for u in np.argsort(cost[v], kind="stable") if u != v]
        assert list(neigh[v]) == others[:5]
    assert routing_neighbours.neighbour_lists(cost[:4, :4], 10).shape == (4, 3)


@pytest.mark.parametrize("seed", range(8))
def test_each_applied_move_gains_what_it_claims_and_keeps_pos(seed: int) -> None:
    size = 12 + seed
    cost = _cost(size, seed)
    neigh = routing_neighbours.neighbour_lists(cost, size - 1)
    rng = np.random.default_rng(seed)
    for _ in range(20):
        tour = rng.permutation(size).astype(np.int64)
        pos = np.argsort(tour).astype(np.int64)
        before = _length(cost, tour)
        a = int(rng.integers(size))
        touched = routing_neighbours._try_two_opt(cost, tour, pos, neigh, a, EPS)
        if touched.shape[0] == 0:
            touched = routing_neighbours._try_or_opt(cost, tour, pos, neigh, a, 3, EPS)
        assert sorted(tour) == list(range(size))
        assert np.array_equal(pos, np.argsort(tour))
        if touched.shape[0]:
            assert _length(cost, tour) < before - EPS
        else:
            assert _length(cost, tour) == before


@pytest.mark.parametrize("seed", range(6))
def test_with_all_neighbours_the_descent_ends_two_opt_optimal(seed: int) -> None:
    size = 8 + 3 * seed
    cost = _cost(size, seed)
    neigh = routing_neighbours.neighbour_lists(cost, size - 1)
    start = np.random.default_rng(seed).permutation(size).astype(np.int64)
    tour = routing_neighbours.local_search(cost, start, neigh, np.arange(size), EPS, 100_000)
    assert sorted(tour) == list(range(size))
    assert _length(cost, tour) <= _length(cost, start)
    # an improving 2-opt move shortens an edge at one of its endpoints, so the gain criterion
    # with every node as a neighbour misses none of them
    assert routing_moves.best_two_opt(cost, tour)[0] >= -1e-9
    again = routing_neighbours.local_search(cost, tour, neigh, np.arange(size), EPS, 100_000)
    assert np.array_equal(again, tour)


def test_long_tours_use_it_and_stay_close_to_the_full_scans() -> None:
    ratios = []
    for seed in range(3):
        cost = _cost(101, seed)
        nodes = list(range(1, 101))
        fast = routing.iterated_local_search(cost, 0, nodes, kicks=50, seed=seed)
        assert sorted(fast) == nodes
        assert fast == routing.iterated_local_search(cost, 0, nodes, kicks=50, seed=seed)
        # the same search with the O(L^2) scans (the long-tour limit raised above the size)
        scan = routing.iterated_local_search(cost, 0, nodes, kicks=50, seed=seed, long_tour=len(nodes))
        ratios.append(tour_cost(cost, 0, fast) / tour_cost(cost, 0, scan))
    assert max(ratios) < 1.02


def test_long_local_search_never_worsens() -> None:
    cost = _cost(151, 4)
    order = [int(v) for v in np.random.default_rng(4).permutation(np.arange(1, 151))]
    out = routing.local_search(cost, 0, order)
    assert sorted(out) == sorted(order)
    assert tour_cost(cost, 0, out) < tour_cost(cost, 0, order)


@pytest.mark.parametrize("seed", range(40))
def test_tour_lists_read_off_global_lists_are_the_tours_own_lists(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(5, 90)), int(rng.integers(1, 4))
    # integer points half the time: many equal distances, so the tie order is tested too
    pts = rng.integers(0, 10, (n + m, 2)).astype(float) if seed % 2 else rng.random((n + m, 2))
    full = np.ascontiguousarray(np.linalg.norm(pts[:, None] - pts[None], axis=2))
    near = routing_neighbours.neighbour_lists(np.ascontiguousarray(full[:n, :n]), int(rng.integers(1, 25)))
    size = int(rng.integers(2, n + 1))
    nodes = np.array([n + int(rng.integers(m)), *rng.permutation(n)[: size - 1]], dtype=np.int64)  # depot first
    block = routing_neighbours.sub_matrix(full, nodes)
    k = int(rng.integers(1, 12))
    got = routing_neighbours.tour_neighbour_lists(full, block, nodes, near, k)
    assert np.array_equal(got, routing_neighbours.neighbour_lists(block, k))


def test_a_long_tour_searched_with_global_lists_is_the_same_tour() -> None:
    rng = np.random.default_rng(3)
    pts = rng.random((160, 2))
    full = np.ascontiguousarray(np.linalg.norm(pts[:, None] - pts[None], axis=2))
    near = routing_neighbours.neighbour_lists(np.ascontiguousarray(full[:150, :150]), 20)
    order = [int(v) for v in rng.permutation(150)[:90]]
    assert routing.local_search(full, 155, order, near=near) == routing.local_search(full, 155, order)
    kicked = routing.iterated_local_search(full, 155, order, kicks=15, seed=2, initial=order, near=near)
    assert kicked == routing.iterated_local_search(full, 155, order, kicks=15, seed=2, initial=order)


def test_a_tour_node_the_global_lists_do_not_cover_falls_back_to_the_full_lists() -> None:
    rng = np.random.default_rng(1)
    pts = rng.integers(0, 6, (14, 2)).astype(float)  # 12 targets and 2 depots, many ties
    full = np.ascontiguousarray(np.linalg.norm(pts[:, None] - pts[None], axis=2))
    near = routing_neighbours.neighbour_lists(np.ascontiguousarray(full[:12, :12]), 3)
    nodes = np.array([12, 3, 13, 7, 0, 9], dtype=np.int64)  # the second depot inside the tour
    block = routing_neighbours.sub_matrix(full, nodes)
    got = routing_neighbours.tour_neighbour_lists(full, block, nodes, near, 4)
    assert np.array_equal(got, routing_neighbours.neighbour_lists(block, 4))
