"""Granular pair scans: the full scans when every neighbour is kept, consistent moves when few are."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from test_move_kernels import _instance, _routes

from tetherplan.errors import TetherplanError
from tetherplan.heuristic.routing_neighbours import neighbour_lists, sub_matrix
from tetherplan.heuristic.search import state
from tetherplan.heuristic.search.best_move import best_pair_move
from tetherplan.heuristic.search.granular import granular_pair_scan
from tetherplan.heuristic.search.ils import LONG_ROUTE_ACCEPT, ImproveParams, improve_routes
from tetherplan.heuristic.search.move_kernels import pair_scan
from tetherplan.heuristic.search.state import LONG_ROUTES, Search


def _scan(search: Search, p: int, q: int, neighbours: int) -> tuple[tuple[float, float, int], ...]:
    seqs = [search._seq(k) for k in range(search.m)]
    where, pos = search._places(seqs)
    near = neighbour_lists(np.ascontiguousarray(search.dist[: search.n, : search.n]), neighbours)
    args = (search.dist, search.dist_t, search.serv, search.times, search.speed)
    return granular_pair_scan(*args, near, where, pos, seqs[p], seqs[q], p, q, float(search.times.sum()))


def _full(search: Search, p: int, q: int) -> tuple[tuple[float, float, int], ...]:
    seqs = [search._seq(k) for k in range(search.m)]
    args = (search.dist, search.dist_t, search.serv, search.times, search.speed)
    return pair_scan(*args, seqs[p], seqs[q], p, q, float(search.times.sum()))


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(25))
def test_every_neighbour_kept_gives_the_full_scans_bit_for_bit(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 16)), int(rng.integers(2, 5))
    search = Search(_instance(n, m, 300 + seed, grid=grid), _routes(n, m, rng))
    for p in range(m):
        for q in range(p + 1, m):
            assert _scan(search, p, q, n - 1) == _full(search, p, q)


@pytest.mark.parametrize("seed", range(20))
def test_few_neighbours_give_moves_whose_key_is_the_tour_times_after_the_move(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(6, 30)), int(rng.integers(2, 4))
    search = Search(_instance(n, m, 700 + seed, grid=False), _routes(n, m, rng))
    routes = [list(r) for r in search.routes]
    for p in range(m):
        for q in range(p + 1, m):
            full = _full(search, p, q)
            for kind, (ms, tot, idx) in enumerate(_scan(search, p, q, 3)):
                if idx < 0:
                    continue
                # never better than the full scan, which sees every candidate
                assert (ms, tot) >= full[kind][:2]
                search._move(kind, p, q, idx)()
                times = [search.tour_time(k, r) for k, r in enumerate(search.routes)]
                assert sorted(t for r in search.routes for t in r) == list(range(n))
                assert ms == pytest.approx(max(times), rel=1e-12, abs=1e-12)
                assert tot == pytest.approx(sum(times), rel=1e-12, abs=1e-12)
                search.routes = [list(r) for r in routes]


def _kept(search: Search, p: int, q: int, near: np.ndarray) -> list[set[int]]:
    """The flat indices each kind keeps, listed from the rules of the module docstring."""
    P, Q = search.routes[p], search.routes[q]
    r, s = len(P), len(Q)
    nearest = [set(int(v) for v in near[t]) for t in range(search.n)]
    kept: list[set[int]] = [set(), set(), set(), set()]
    for kind, (A, B) in enumerate([(P, Q), (Q, P)]):  # relocate: next to a neighbour or to the depot
        for i, t in enumerate(A):
            for e in range(len(B) + 1):
                if e in (0, len(B)) or any(B[x] in nearest[t] for x in (e - 1, e) if 0 <= x < len(B)):
                    kept[kind].add(i * (len(B) + 1) + e)
    for i, t in enumerate(P):  # swap: next to (or at) a neighbour, from either side
        for j, u in enumerate(Q):
            near_t = any(Q[b] in nearest[t] for b in range(max(0, j - 1), min(s, j + 2)))
            near_u = any(P[b] in nearest[u] for b in range(max(0, i - 1), min(r, i + 2)))
            if near_t or near_u:
                kept[2].add(i * s + j)
    for v in range(2 if r or s else 0):  # 2-opt*: every depot cut, else a cut of q next to a neighbour
        for i in range(r + 1):
            for j in range(s + 1):
                ends = (P[i - 1], P[i]) if 0 < i < r else ()
                if not ends or j in (0, s) or any(Q[x] in nearest[e] for e in ends for x in (j - 1, j)):
                    kept[3].add((v * (r + 1) + i) * (s + 1) + j)
    return kept


def _key_after(search: Search, kind: int, p: int, q: int, idx: int) -> tuple[float, float]:
    routes = [list(r) for r in search.routes]
    search._move(kind, p, q, idx)()
    times = [search.tour_time(k, r) for k, r in enumerate(search.routes)]
    search.routes = routes
    return max(times), sum(times)


@pytest.mark.parametrize("seed", range(15))
def test_few_neighbours_give_the_best_move_of_the_kept_candidates(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(4, 22)), int(rng.integers(2, 4))
    search = Search(_instance(n, m, 1100 + seed, grid=seed % 3 == 0), _routes(n, m, rng))
    neighbours = int(rng.integers(1, 4))
    near = neighbour_lists(np.ascontiguousarray(search.dist[:n, :n]), neighbours)
    for p in range(m):
        for q in range(m):
            if p == q:
                continue
            kept = _kept(search, p, q, near)
            for kind, (ms, _tot, idx) in enumerate(_scan(search, p, q, neighbours)):
                if not kept[kind]:
                    assert idx == -1
                    continue
                assert idx in kept[kind]
                least = min(_key_after(search, kind, p, q, c)[0] for c in kept[kind])
                assert ms == pytest.approx(least, rel=1e-12, abs=1e-12)


def test_long_routes_ask_for_the_granular_scans_and_short_ones_for_the_full(monkeypatch: pytest.MonkeyPatch) -> None:
    """What the search asks of the compiled pair loop (which scan each pair gets is tested in test_best_move)."""
    calls: list[bool] = []  # per pair handed to the compiled pair loop: to be scanned granularly?

    def recording(*args: Any) -> Any:
        starts, ps, qs, granular, limit = args[6], args[7], args[8], args[13], args[14]
        for p, q in zip(ps, qs, strict=True):
            r, s = starts[p + 1] - starts[p] - 2, starts[q + 1] - starts[q] - 2
            calls.append(bool(granular) and r * s > limit)
        return best_pair_move(*args)

    monkeypatch.setattr(state, "best_pair_move", recording)
    rng = np.random.default_rng(5)
    short = _instance(2 * LONG_ROUTES, 2, 3, grid=False)  # 50 targets per vehicle: not long
    improve_routes(short, _routes(2 * LONG_ROUTES, 2, rng), ImproveParams(iterations=1, seed=0))
    assert calls and not any(calls)
    calls.clear()
    long = _instance(2 * LONG_ROUTES + 20, 2, 3, grid=False)
    routes = [list(range(0, 2 * LONG_ROUTES + 20, 2)), list(range(1, 2 * LONG_ROUTES + 20, 2))]
    first = improve_routes(long, routes, ImproveParams(iterations=2, seed=0))
    assert any(calls)
    assert improve_routes(long, routes, ImproveParams(iterations=2, seed=0)).routes == first.routes
    calls.clear()
    improve_routes(long, routes, ImproveParams(iterations=1, seed=0, neighbours=0))
    assert calls and not any(calls)


def test_sub_matrix_is_the_numpy_block() -> None:
    rng = np.random.default_rng(0)
    cost = rng.random((30, 30))
    nodes = rng.permutation(30)[:12].astype(np.int64)
    assert np.array_equal(sub_matrix(cost, nodes), cost[np.ix_(nodes, nodes)])


def test_neighbours_must_not_be_negative() -> None:
    with pytest.raises(TetherplanError, match="neighbours"):
        ImproveParams(neighbours=-1)


@pytest.mark.parametrize("accept", [-0.01, float("nan"), float("inf")])
def test_the_temperature_must_be_a_finite_non_negative_fraction(accept: float) -> None:
    with pytest.raises(TetherplanError, match="accept"):
        ImproveParams(accept=accept)


def test_the_default_temperature_anneals_only_long_routes() -> None:
    params = ImproveParams()
    assert params.temperature(LONG_ROUTES * 4, 4) == 0.0
    assert params.temperature(LONG_ROUTES * 4 + 1, 4) == LONG_ROUTE_ACCEPT
    assert ImproveParams(accept=0.0).temperature(10**4, 2) == 0.0
    assert ImproveParams(accept=0.02).temperature(10, 2) == 0.02
