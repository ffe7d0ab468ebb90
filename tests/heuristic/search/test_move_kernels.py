"""The compiled move scans against the numpy evaluators they replace: same keys, same candidates, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan.heuristic.search.move_kernels import relocate_scan, swap_scan, two_opt_star_scan
from tetherplan.heuristic.search.state import Search
from tetherplan.instance import Instance
from tetherplan.tours import cheapest_position


def _instance(n: int, m: int, seed: int, *, grid: bool) -> Instance:
    rng = np.random.default_rng(seed)
    if grid:  # integer points, equal speeds, no service: many equal tour times, so ties decide
        return Instance(
            depots=np.c_[rng.integers(0, 4, (m, 2)), np.zeros(m)],
            targets=np.c_[rng.integers(0, 4, (n, 2)), np.ones(n)],
        )
    return Instance(
        depots=rng.random((m, 3)) * [2.0, 2.0, 0.0],
        targets=rng.random((n, 3)) * [2.0, 2.0, 3.2],
        speed=rng.uniform(0.5, 2.0, m),
        service_time=rng.uniform(0.0, 0.3, n),
    )


def _routes(n: int, m: int, rng: np.random.Generator) -> list[list[int]]:
    owner = rng.integers(0, m, n)
    if rng.random() < 0.3:  # an empty route now and then
        owner[owner == 0] = 1 % m
    return [[int(t) for t in rng.permutation(np.flatnonzero(owner == k))] for k in range(m)]


# --- the numpy evaluators of state.py before the port, kept as the reference -----------------
def _pick(s: Search, p: int, q: int, tp: np.ndarray, tq: np.ndarray) -> tuple[tuple[float, float], int]:
    mask = np.ones(s.m, dtype=bool)
    mask[[p, q]] = False
    others = float(s.times[mask].max()) if mask.any() else 0.0
    ms = np.maximum(np.maximum(tp, tq), others).ravel()
    tot = (float(s.times.sum()) - s.times[p] - s.times[q] + tp + tq).ravel()
    idx = int(np.argmin(np.where(ms <= ms.min(), tot, np.inf)))
    return (float(ms[idx]), float(tot[idx])), idx


def _ref_relocate(s: Search, p: int, q: int) -> tuple[tuple[float, float], int] | None:
    rp, rq = s.routes[p], s.routes[q]
    if not rp:
        return None
    d = s.dist
    sp = np.array([s.n + p, *rp, s.n + p])
    sq = np.array([s.n + q, *rq, s.n + q])
    t = sp[1:-1]
    rem = d[sp[:-2], t] + d[t, sp[2:]] - d[sp[:-2], sp[2:]]
    a, b = sq[:-1], sq[1:]
    ins = d[a[None, :], t[:, None]] + d[t[:, None], b[None, :]] - d[a, b][None, :]
    tp = (s.times[p] - rem / s.speed[p] - s.serv[t])[:, None] + np.zeros_like(ins)
    if len(rp) == 1:
        tp[:] = 0.0
    tq = s.times[q] + ins / s.speed[q] + s.serv[t][:, None]
    return _pick(s, p, q, tp, tq)


def _ref_swap(s: Search, p: int, q: int) -> tuple[tuple[float, float], int] | None:
    rp, rq = s.routes[p], s.routes[q]
    if not rp or not rq:
        return None
    d = s.dist
    sp = np.array([s.n + p, *rp, s.n + p])
    sq = np.array([s.n + q, *rq, s.n + q])
    t, u = sp[1:-1], sq[1:-1]
    out_p = d[sp[:-2], t] + d[t, sp[2:]]
    out_q = d[sq[:-2], u] + d[u, sq[2:]]
    in_p = d[sp[:-2][:, None], u[None, :]] + d[u[None, :], sp[2:][:, None]]
    in_q = d[sq[:-2][None, :], t[:, None]] + d[t[:, None], sq[2:][None, :]]
    ds = s.serv[u][None, :] - s.serv[t][:, None]
    tp = s.times[p] + (in_p - out_p[:, None]) / s.speed[p] + ds
    tq = s.times[q] + (in_q - out_q[None, :]) / s.speed[q] - ds
    return _pick(s, p, q, tp, tq)


def _cut_arrays(s: Search, k: int) -> dict[str, np.ndarray]:
    route = s.routes[k]
    depot = s.n + k
    seq = np.array([depot, *route], dtype=np.int64)
    pre = np.concatenate([[0.0], np.cumsum(s.dist[seq[:-1], seq[1:]])])
    inner = s.dist[seq[1:-1], seq[2:]] if len(route) > 1 else np.zeros(0)
    tail = np.concatenate([np.cumsum(inner[::-1])[::-1], [0.0, 0.0]])[: len(route) + 1]
    spre = np.concatenate([[0.0], np.cumsum(s.serv[seq[1:]])])
    first = np.concatenate([seq[1:], [depot]])
    return {"pre": pre, "tail": tail, "head": seq, "first": first, "spre": spre, "ssuf": spre[-1] - spre}


def _ref_two_opt_star(s: Search, p: int, q: int) -> tuple[tuple[float, float], int] | None:
    rp, rq = s.routes[p], s.routes[q]
    if not rp and not rq:
        return None
    d = s.dist
    A, B = _cut_arrays(s, p), _cut_arrays(s, q)
    r, sz = len(rp), len(rq)
    dp, dq = s.n + p, s.n + q
    last_p, last_q = A["head"][-1], B["head"][-1]
    ii = np.arange(r + 1)[:, None]
    jj = np.arange(sz + 1)[None, :]
    hp, hq = A["head"][:, None], B["head"][None, :]
    fp, fq = A["first"][:, None], B["first"][None, :]
    p_end, q_end = ii == r, jj == sz
    dist_pa = A["pre"][:, None] + np.where(q_end, d[hp, dp], d[hp, fq] + B["tail"][None, :] + d[last_q, dp])
    dist_qa = B["pre"][None, :] + np.where(p_end, d[hq, dq], d[hq, fp] + A["tail"][:, None] + d[last_p, dq])
    q0 = B["first"][0]
    rev_head = d[hp, hq] + B["pre"][None, :] - d[dq, q0] + d[q0, dp]
    dist_pb = A["pre"][:, None] + np.where(jj == 0, d[hp, dp], rev_head)
    rest_p = np.where(p_end, 0.0, d[dq, fp] + A["tail"][:, None] + d[last_p, dq])
    via_q = (
        d[dq, last_q] + B["tail"][None, :] + np.where(p_end, d[fq, dq], d[fq, fp] + A["tail"][:, None] + d[last_p, dq])
    )
    dist_qb = np.where(q_end, rest_p, via_q)
    tp = np.stack(
        [
            dist_pa / s.speed[p] + (A["spre"][:, None] + B["ssuf"][None, :]),
            dist_pb / s.speed[p] + (A["spre"][:, None] + B["spre"][None, :]),
        ]
    )
    tq = np.stack(
        [
            dist_qa / s.speed[q] + (B["spre"][None, :] + A["ssuf"][:, None]),
            dist_qb / s.speed[q] + (B["ssuf"][None, :] + A["ssuf"][:, None]),
        ]
    )
    tp = np.where(np.stack([(ii == 0) & q_end, (ii == 0) & (jj == 0)]), 0.0, tp)
    tq = np.where(np.stack([(jj == 0) & p_end, q_end & p_end]), 0.0, tq)
    return _pick(s, p, q, tp, tq)


def _compiled(search: Search, name: str, p: int, q: int) -> tuple[tuple[float, float], int] | None:
    """Key and flat candidate index of the compiled scan, called as :class:`Search` calls it."""
    r, s = len(search.routes[p]), len(search.routes[q])
    if (name == "relocate" and not r) or (name == "swap" and not (r and s)) or not (r or s):
        return None
    base, others = search._frame(p, q)
    times = (float(search.times[p]), float(search.times[q]))
    speeds = (float(search.speed[p]), float(search.speed[q]))
    common = (search.dist, search.dist_t, search.serv, search._seq(p), search._seq(q))
    if name == "relocate":
        ms, tot, idx = relocate_scan(*common, *times, *speeds, base, others)
    elif name == "swap":
        ms, tot, idx = swap_scan(*common, *times, *speeds, base, others)
    else:
        ms, tot, idx = two_opt_star_scan(*common, *speeds, base, others)
    return (ms, tot), idx


REFERENCE = {"relocate": _ref_relocate, "swap": _ref_swap, "two_opt_star": _ref_two_opt_star}


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(25))
def test_compiled_scans_match_the_numpy_reference_exactly(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 13)), int(rng.integers(2, 5))
    inst = _instance(n, m, 500 + seed, grid=grid)
    search = Search(inst, _routes(n, m, rng))
    for p in range(m):
        for q in range(m):
            if p == q:
                continue
            for name, ref in REFERENCE.items():
                want = ref(search, p, q)
                # keys bit for bit, and the same candidate among equal keys
                assert _compiled(search, name, p, q) == want, name
                found = getattr(search, name)(p, q)
                assert (found is None) == (want is None), name
                if found is not None and want is not None:
                    assert found[0] == want[0], name


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(25))
def test_pair_scan_gives_the_four_single_scans(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 13)), int(rng.integers(2, 5))
    inst = _instance(n, m, 900 + seed, grid=grid)
    search = Search(inst, _routes(n, m, rng))
    for p in range(m):
        for q in range(p + 1, m):
            singles = [search.relocate(p, q), search.relocate(q, p), search.swap(p, q), search.two_opt_star(p, q)]
            for single, paired in zip(singles, search.pair_moves(p, q), strict=True):
                assert (single is None) == (paired is None)
                if single is None or paired is None:
                    continue
                assert single[0] == paired[0]
                routes = [list(r) for r in search.routes]
                single[1]()
                via_single = search.routes
                search.routes = [list(r) for r in routes]
                paired[1]()
                assert search.routes == via_single
                search.routes = routes


def _ref_ruin_kick(s: Search, rng: np.random.Generator, size: int) -> None:
    """:meth:`Search.ruin_kick` before its reinsertion was compiled."""
    crit = int(np.argmax(s.times))
    from_crit = rng.random() < 0.5 and s.routes[crit]
    seed_target = int(rng.choice(s.routes[crit])) if from_crit else int(rng.integers(s.n))
    count = min(s.n, int(rng.integers(size, 2 * size + 1)))
    removed = [int(t) for t in np.argsort(s.dist[seed_target, : s.n], kind="stable")[:count]]
    gone = set(removed)
    for k in range(s.m):
        if any(t in gone for t in s.routes[k]):
            s.routes[k] = [t for t in s.routes[k] if t not in gone]
            s.times[k] = s.tour_time(k, s.routes[k])
    for target in rng.permutation(removed):
        target = int(target)
        best: tuple[float, float, int, int] | None = None
        for q in range(s.m):
            e, added = cheapest_position(s.dist, s.n + q, s.routes[q], target)
            new_time = s.times[q] + added / s.speed[q] + s.serv[target]
            others = np.delete(s.times, q)
            cand = (max(new_time, float(others.max()) if len(others) else 0.0), new_time - s.times[q], q, e)
            if best is None or cand[:2] < best[:2]:
                best = cand
        assert best is not None
        s.routes[best[2]].insert(best[3], target)
        s.times[best[2]] = s.tour_time(best[2], s.routes[best[2]])


@pytest.mark.parametrize("grid", [False, True])
@pytest.mark.parametrize("seed", range(15))
def test_ruin_kick_matches_the_python_reference(seed: int, grid: bool) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(2, 16)), int(rng.integers(2, 5))
    inst = _instance(n, m, 1300 + seed, grid=grid)
    routes = _routes(n, m, rng)
    fast, slow = Search(inst, routes), Search(inst, routes)
    rng_fast, rng_slow = np.random.default_rng(seed), np.random.default_rng(seed)
    for size in (1, 2, 3, 5):
        fast.ruin_kick(rng_fast, size)
        _ref_ruin_kick(slow, rng_slow, size)
        assert fast.routes == slow.routes
        assert np.array_equal(fast.times, slow.times)
