"""The Or-opt scan between two routes against brute force over every segment move."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from test_move_kernels import _instance, _routes

from tetherplan.check import check_plan
from tetherplan.heuristic.routing_neighbours import neighbour_lists
from tetherplan.heuristic.search.ils import ImproveParams, improve_routes
from tetherplan.heuristic.search.segments import decode, segment_scan
from tetherplan.heuristic.search.state import LONG_ROUTES, Search
from tetherplan.plan import Plan


def _scan(search: Search, p: int, q: int, near: np.ndarray) -> tuple[float, float, int]:
    seqs = [search._seq(k) for k in range(search.m)]
    where, pos = search._places(seqs)
    t = search.times
    mask = np.ones(search.m, dtype=bool)
    mask[[p, q]] = False
    others = float(t[mask].max()) if mask.any() else 0.0
    base = float(t.sum()) - t[p] - t[q]
    return segment_scan(
        search.dist, search.serv, near, where, pos, seqs[p], seqs[q], q,
        float(t[p]), float(t[q]), float(search.speed[p]), float(search.speed[q]), base, others,
    )  # fmt: skip


def _after(search: Search, p: int, q: int, idx: int) -> tuple[float, float]:
    """The objective after the move ``idx``, recomputed from the routes."""
    i, length, reverse, e = decode(idx, len(search.routes[p]), len(search.routes[q]))
    routes = [list(r) for r in search.routes]
    seg = routes[p][i : i + length]
    del routes[p][i : i + length]
    routes[q][e:e] = seg[::-1] if reverse else seg
    times = [search.tour_time(k, r) for k, r in enumerate(routes)]
    return max(times), sum(times)


def _kept(search: Search, p: int, q: int, near: np.ndarray) -> set[int]:
    """Every index the granular rule keeps: the segment next to a neighbour of an end in ``q``, or at its depot."""
    r, s = len(search.routes[p]), len(search.routes[q])
    where = {t: (k, i) for k, route in enumerate(search.routes) for i, t in enumerate(route)}
    kept = set()
    for length in (2, 3):
        for i in range(r - length + 1):
            ends = (search.routes[p][i], search.routes[p][i + length - 1])
            edges = {0, s}
            for end in ends:
                for v in near[end]:
                    if where[int(v)][0] == q:
                        edges |= {where[int(v)][1], where[int(v)][1] + 1}
            for e in edges:
                for rev in (0, 1):
                    kept.add((((length - 2) * r + i) * 2 + rev) * (s + 1) + e)
    return kept


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(15))
def test_all_neighbours_give_the_best_segment_move(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(4, 20)), int(rng.integers(2, 4))
    search = Search(_instance(n, m, 300 + seed, grid=grid), _routes(n, m, rng))
    near = neighbour_lists(np.ascontiguousarray(search.dist[:n, :n]), n - 1)
    for p in range(m):
        for q in range(m):
            if p == q:
                continue
            ms, tot, idx = _scan(search, p, q, near)
            r, s = len(search.routes[p]), len(search.routes[q])
            if r < 2:
                assert idx == -1
                continue
            every = [(((lg - 2) * r + i) * 2 + v) * (s + 1) + e for lg in (2, 3) for i in range(r - lg + 1)
                     for v in (0, 1) for e in range(s + 1)]  # fmt: skip
            least = min(_after(search, p, q, c) for c in every)
            assert (ms, tot) == pytest.approx(least, rel=1e-12, abs=1e-12)
            assert _after(search, p, q, idx) == pytest.approx((ms, tot), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("seed", range(10))
def test_few_neighbours_give_the_best_of_the_kept_candidates(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(6, 24)), int(rng.integers(2, 4))
    search = Search(_instance(n, m, 700 + seed, grid=seed % 3 == 0), _routes(n, m, rng))
    near = neighbour_lists(np.ascontiguousarray(search.dist[:n, :n]), int(rng.integers(1, 4)))
    for p in range(m):
        for q in range(m):
            if p == q or len(search.routes[p]) < 2:
                continue
            ms, _tot, idx = _scan(search, p, q, near)
            kept = _kept(search, p, q, near)
            assert idx in kept
            assert ms == pytest.approx(min(_after(search, p, q, c)[0] for c in kept), rel=1e-12, abs=1e-12)


def test_decode_inverts_the_index() -> None:
    r, s = 7, 4
    for length in (2, 3):
        for i in range(r - length + 1):
            for rev in (0, 1):
                for e in range(s + 1):
                    idx = (((length - 2) * r + i) * 2 + rev) * (s + 1) + e
                    assert decode(idx, r, s) == (i, length, bool(rev), e)


@pytest.mark.parametrize("segments", [True, False])
def test_long_routes_use_the_segment_moves_when_asked(segments: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """On long routes the search picks segment moves (and none when switched off); the plan is valid."""
    applied: list[int] = []
    move = Search._segment_move

    def counting(self: Search, p: int, q: int, idx: int) -> Callable[[], None]:
        applied.append(idx)
        return move(self, p, q, idx)

    monkeypatch.setattr(Search, "_segment_move", counting)
    n, m = 3 * LONG_ROUTES + 60, 3
    inst = _instance(n, m, 11, grid=False)
    routes = [list(range(k, n, m)) for k in range(m)]
    res = improve_routes(inst, routes, ImproveParams(iterations=10, seed=0, segments=segments))
    assert check_plan(inst, Plan.from_routes(inst, res.routes), tethers=False).ok
    assert res.makespan < res.initial_makespan
    assert bool(applied) == segments
