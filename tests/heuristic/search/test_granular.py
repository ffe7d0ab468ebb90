"""Granular pair scans: the full scans when every neighbour is kept, consistent moves when few are."""

from __future__ import annotations

import numpy as np
import pytest
from test_move_kernels import _instance, _routes

from tetherplan.errors import TetherplanError
from tetherplan.heuristic.routing_neighbours import neighbour_lists
from tetherplan.heuristic.search import state
from tetherplan.heuristic.search.granular import granular_pair_scan
from tetherplan.heuristic.search.ils import LONG_ROUTE_ACCEPT, LONG_ROUTES, ImproveParams, improve_routes
from tetherplan.heuristic.search.move_kernels import pair_scan
from tetherplan.heuristic.search.state import Search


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


def test_a_search_over_granular_scans_is_deterministic_and_never_worse(monkeypatch: pytest.MonkeyPatch) -> None:
    # every pair granular, on an instance small enough to run fast
    monkeypatch.setattr(state, "GRANULAR", 0)
    monkeypatch.setattr(state, "LONG_ROUTES", 1)
    rng = np.random.default_rng(4)
    inst = _instance(40, 3, 11, grid=False)
    routes = _routes(40, 3, rng)
    params = ImproveParams(iterations=5, seed=1, neighbours=4)
    first, second = improve_routes(inst, routes, params), improve_routes(inst, routes, params)
    assert first.routes == second.routes
    assert (first.makespan, first.total) <= (first.initial_makespan, first.initial_total)
    full = improve_routes(inst, routes, ImproveParams(iterations=5, seed=1, neighbours=0))
    assert full.makespan <= full.initial_makespan


def test_neighbours_must_not_be_negative() -> None:
    with pytest.raises(TetherplanError, match="neighbours"):
        ImproveParams(neighbours=-1)


def test_the_default_temperature_anneals_only_long_routes() -> None:
    params = ImproveParams()
    assert params.temperature(LONG_ROUTES * 4, 4) == 0.0
    assert params.temperature(LONG_ROUTES * 4 + 1, 4) == LONG_ROUTE_ACCEPT
    assert ImproveParams(accept=0.0).temperature(10**4, 2) == 0.0
    assert ImproveParams(accept=0.02).temperature(10, 2) == 0.02
