"""The compiled pair loop of ``Search._best_move`` against the Python loop it replaced."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from test_move_kernels import _instance, _routes

from tetherplan.heuristic.search.state import GRANULAR, LONG_ROUTES, Search, better


def _python_loop(
    search: Search, pairs: list[tuple[int, int]], use_cache: bool
) -> tuple[tuple[tuple[float, float], Callable[[], None], int, int] | None, dict]:
    """The loop of ``Search._best_move`` before it was compiled (scans through ``_pair_scan``)."""
    stale = dict(search.stale)
    best = None
    current = search.key()
    seqs = [search._seq(k) for k in range(search.m)]
    total = float(search.times.sum())
    places: list = []
    for p, q in pairs:
        stamp = (search.version[p], search.version[q])
        if use_cache and stale.get((p, q)) == stamp:
            continue
        found = False
        for kind, (ms, tot, idx) in enumerate(search._pair_scan(p, q, seqs, total, places)):
            if idx < 0:
                continue
            key = (ms, tot)
            found = found or better(key, current)
            if best is None or better(key, best[0]):
                best = (key, kind, idx, p, q)
        if not found:
            stale[(p, q)] = stamp
    if best is None:
        return None, stale
    key, kind, idx, p, q = best
    return (key, search._move(kind, p, q, idx), p, q), stale


def _same(search: Search, pairs: list[tuple[int, int]], use_cache: bool) -> None:
    want, want_stale = _python_loop(search, pairs, use_cache)
    got = search._best_move(pairs, use_cache=use_cache)
    assert search.stale == want_stale
    if want is None:
        assert got is None
        return
    assert got is not None and got[0] == want[0] and got[2:] == want[2:]  # the key exactly, and the pair
    before = [list(r) for r in search.routes]
    want[1]()
    after_want = [list(r) for r in search.routes]
    search.routes = [list(r) for r in before]
    got[1]()
    assert search.routes == after_want  # the same move
    search.routes = before  # neither applied: the caller goes on from the state it had


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(20))
def test_compiled_loop_picks_the_python_loops_move(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 30)), int(rng.integers(2, 6))
    search = Search(_instance(n, m, 900 + seed, grid=grid), _routes(n, m, rng))
    pairs = [(p, q) for p in range(m) for q in range(p + 1, m)]
    for step in range(6):  # a few descent steps, the stale cache filling on the way
        use_cache = step % 2 == 1
        _same(search, pairs, use_cache)
        found = search._best_move(pairs)
        if found is None or not better(found[0], search.key()):
            break
        search.commit(found[1], found[2], found[3])


@pytest.mark.parametrize("seed", range(4))
def test_compiled_loop_on_granular_and_full_pairs_together(seed: int) -> None:
    """Two long routes (a granular pair) and a short one (full scans with either), over descent steps."""
    rng = np.random.default_rng(seed)
    n, m = 3 * LONG_ROUTES + 20, 3
    order = [int(t) for t in rng.permutation(n)]
    routes = [order[:80], order[80:160], order[160:]]  # 80 x 80 > GRANULAR; 80 x 10 is not
    search = Search(_instance(n, m, 40 + seed, grid=seed % 2 == 1), routes, neighbours=3)
    assert search.neighbours == 3 and 80 * 80 > GRANULAR >= 80 * 10
    pairs = [(0, 1), (0, 2), (1, 2)]
    for step in range(4):
        _same(search, pairs, step % 2 == 1)
        found = search._best_move(pairs)
        if found is None or not better(found[0], search.key()):
            break
        search.commit(found[1], found[2], found[3])


def test_no_pairs_left_gives_no_move() -> None:
    rng = np.random.default_rng(0)
    search = Search(_instance(6, 2, 1, grid=False), _routes(6, 2, rng))
    assert search._best_move([]) is None
