"""Granular pair scans for long routes: the moves of :func:`.move_kernels.pair_scan` near a neighbour.

On routes of hundreds of targets the full scans of :mod:`.move_kernels` evaluate every
``O(r s)`` candidate of a pair; a good move almost always creates short edges, so the
granular neighbourhoods of Toth & Vigo ("The granular tabu search and its application to
the vehicle-routing problem", INFORMS J. Computing 15(4), 2003) keep only the candidates
of which a new edge joins a target to one of its ``K`` nearest targets:

* relocate ``t`` from ``p`` into ``q``: next to each neighbour of ``t`` in ``q`` (before or
  after it), or next to ``q``'s depot;
* swap ``t`` of ``p`` with ``u`` of ``q``: ``u`` next to a neighbour of ``t`` in ``q`` (or is
  that neighbour), and the same from ``u``'s side;
* 2-opt*: a cut of ``q`` next to a neighbour of either end target of ``p``'s cut, plus
  every cut at a depot.

Every candidate kept is evaluated with the same floating-point operations as in the
full scans, and the result is the lexicographically least ``(makespan, total, index)``
over the kept candidates, with the same flat indices, so the caller decodes a move as
before.  With ``K >= n`` every candidate is kept and the result equals the full scan's
(tested).  What is lost is only moves without a short new edge: a heuristic restriction
of the search, never an accepted worse move (the caller re-checks the key).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .move_kernels import _cuts, _less, others_max

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Best = tuple[float, float, int]


@njit(cache=True)
def _relocate(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    near: IntArray,
    where: IntArray,
    pos: IntArray,
    sp: IntArray,
    sq: IntArray,
    q: int,
    time_p: float,
    time_q: float,
    speed_p: float,
    speed_q: float,
    base: float,
    others: float,
) -> Best:  # pragma: no cover - compiled
    """Relocate ``p -> q`` into the edges next to a neighbour; index as :func:`.move_kernels.relocate_scan`."""
    r = sp.shape[0] - 2
    cols = sq.shape[0] - 1
    best_ms, best_tot, best_idx = np.inf, np.inf, -1  # -1: no candidate kept
    for i in range(r):
        prev, t, nxt = sp[i], sp[i + 1], sp[i + 2]
        rem = dist[prev, t] + dist[t, nxt] - dist[prev, nxt]
        tp = (time_p - rem / speed_p - serv[t]) + 0.0
        if r == 1:
            tp = 0.0
        floor, head = max(tp, others), base + tp
        if floor > best_ms:
            continue
        row_t, col_t, serv_t = dist[t], dist_t[t], serv[t]
        for c in range(near.shape[1] + 1):
            first, second = 0, cols - 1  # c == near.shape[1]: the edges at q's depot
            if c < near.shape[1]:
                v = near[t, c]
                if where[v] != q:
                    continue
                first, second = pos[v], pos[v] + 1  # the edges before and after v
            for e in (first, second):
                tq = time_q + (col_t[sq[e]] + row_t[sq[e + 1]] - dist[sq[e], sq[e + 1]]) / speed_q + serv_t
                ms = max(floor, tq)
                if ms <= best_ms and _less(ms, head + tq, i * cols + e, best_ms, best_tot, best_idx):
                    best_ms, best_tot, best_idx = ms, head + tq, i * cols + e
    return best_ms, best_tot, best_idx


@njit(cache=True, inline="always")
def _swap_at(
    dist: FloatArray,
    serv: FloatArray,
    sp: IntArray,
    sq: IntArray,
    i: int,
    j: int,
    time_p: float,
    time_q: float,
    speed_p: float,
    speed_q: float,
) -> tuple[float, float]:  # pragma: no cover - compiled
    """New tour times when target ``i`` of ``p`` and ``j`` of ``q`` swap (as :func:`.move_kernels.swap_scan`)."""
    pp, t, pn = sp[i], sp[i + 1], sp[i + 2]
    qp, u, qn = sq[j], sq[j + 1], sq[j + 2]
    out_p = dist[pp, t] + dist[t, pn]
    out_q = dist[qp, u] + dist[u, qn]
    in_p = dist[pp, u] + dist[u, pn]
    in_q = dist[qp, t] + dist[t, qn]
    ds = serv[u] - serv[t]
    return time_p + (in_p - out_p) / speed_p + ds, time_q + (in_q - out_q) / speed_q - ds


@njit(cache=True)
def _swap(
    dist: FloatArray,
    serv: FloatArray,
    near: IntArray,
    where: IntArray,
    pos: IntArray,
    sp: IntArray,
    sq: IntArray,
    p: int,
    q: int,
    time_p: float,
    time_q: float,
    speed_p: float,
    speed_q: float,
    base: float,
    others: float,
) -> Best:  # pragma: no cover - compiled
    """Swaps of which a new edge is short; index ``i * s + j`` as :func:`.move_kernels.swap_scan`."""
    r, s = sp.shape[0] - 2, sq.shape[0] - 2
    best_ms, best_tot, best_idx = np.inf, np.inf, -1  # -1: no candidate kept
    for side in range(2):
        own, other, length = (sp, q, r) if side == 0 else (sq, p, s)
        for a in range(length):
            t = own[a + 1]
            for c in range(near.shape[1]):
                v = near[t, c]
                if where[v] != other:
                    continue
                span = s if side == 0 else r
                for b in range(pos[v] - 1, pos[v] + 2):  # the slots next to v, and v's own
                    if b < 0 or b >= span:
                        continue
                    i, j = (a, b) if side == 0 else (b, a)
                    tp, tq = _swap_at(dist, serv, sp, sq, i, j, time_p, time_q, speed_p, speed_q)
                    ms = max(max(tp, tq), others)
                    if ms <= best_ms and _less(ms, base + tp + tq, i * s + j, best_ms, best_tot, best_idx):
                        best_ms, best_tot, best_idx = ms, base + tp + tq, i * s + j
    return best_ms, best_tot, best_idx


@njit(cache=True)
def _tails(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    near: IntArray,
    where: IntArray,
    pos: IntArray,
    sp: IntArray,
    sq: IntArray,
    q: int,
    speed_p: float,
    speed_q: float,
    base: float,
    others: float,
) -> Best:  # pragma: no cover - compiled
    """2-opt* over the cuts of ``q`` next to a neighbour of ``p``'s cut ends, and every depot cut.

    The new tour times are formed as in :func:`.move_kernels.two_opt_star_scan` (same
    operations, same order, the same boundary cases), one candidate at a time.
    """
    r, s = sp.shape[0] - 2, sq.shape[0] - 2
    n = where.shape[0]
    pre_p, tail_p, spre_p, first_p = _cuts(dist, serv, sp)
    pre_q, tail_q, spre_q, first_q = _cuts(dist, serv, sq)
    dp, dq = sp[0], sq[0]
    last_p, last_q = sp[r], sq[s]
    q0 = first_q[0]
    rev_q0, back_q0 = dist[dq, q0], dist[q0, dp]
    back_p, back_q, out_q = dist[last_q, dp], dist[last_p, dq], dist[dq, last_q]
    best_ms, best_tot, best_idx = np.inf, np.inf, -1  # -1: no candidate kept
    js = np.empty(4 * near.shape[1] + 2, dtype=np.int64)
    for i in range(r + 1):
        if max(pre_p[i] / speed_p + spre_p[i], others) > best_ms:
            continue
        count = -1  # a cut at p's depot: every cut of q
        if 0 < i < r:
            js[0], js[1] = 0, s
            count = 2
            for end in (sp[i], sp[i + 1]):  # the targets on either side of p's cut
                if end >= n:
                    continue
                for c in range(near.shape[1]):
                    w = near[end, c]
                    if where[w] == q:
                        js[count], js[count + 1] = pos[w], pos[w] + 1
                        count += 2
        hp, fp = sp[i], first_p[i]
        empty_tail = i == r
        home_p, from_dq = dist[hp, dp], dist[dq, fp]
        d_hp, dt_fp = dist[hp], dist_t[fp]
        pre_i, tail_i, spre_i, ssuf_i = pre_p[i], tail_p[i], spre_p[i], spre_p[r] - spre_p[i]
        for v in range(2):
            start = (v * (r + 1) + i) * (s + 1)
            for k in range(s + 1 if count < 0 else count):
                j = k if count < 0 else js[k]
                hq, fq = sq[j], first_q[j]
                ssuf_j = spre_q[s] - spre_q[j]
                if v == 0:
                    if j == s:  # Q2 empty
                        tp = (pre_i + home_p) / speed_p + (spre_i + ssuf_j)
                        if i == 0:
                            tp = 0.0
                    else:
                        tp = (pre_i + (d_hp[fq] + tail_q[j] + back_p)) / speed_p + (spre_i + ssuf_j)
                    dist_q = pre_q[j] + (dist[hq, dq] if empty_tail else dt_fp[hq] + tail_i + back_q)
                    tq = dist_q / speed_q + (spre_q[j] + ssuf_i)
                    if empty_tail and j == 0:
                        tq = 0.0
                else:
                    if j == 0:  # Q1 empty
                        tp = (pre_i + home_p) / speed_p + (spre_i + spre_q[0])
                        if i == 0:
                            tp = 0.0
                    else:
                        tp = (pre_i + (d_hp[hq] + pre_q[j] - rev_q0 + back_q0)) / speed_p + (spre_i + spre_q[j])
                    if j == s:  # Q2 empty
                        rest = 0.0 if empty_tail else from_dq + tail_i + back_q
                        tq = rest / speed_q + (ssuf_j + ssuf_i)
                        if empty_tail:
                            tq = 0.0
                    else:
                        tail = dist[fq, dq] if empty_tail else dt_fp[fq] + tail_i + back_q
                        tq = (out_q + tail_q[j] + tail) / speed_q + (ssuf_j + ssuf_i)
                ms = max(max(tp, tq), others)
                if ms <= best_ms and _less(ms, base + tp + tq, start + j, best_ms, best_tot, best_idx):
                    best_ms, best_tot, best_idx = ms, base + tp + tq, start + j
    return best_ms, best_tot, best_idx


@njit(cache=True)
def granular_pair_scan(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    times: FloatArray,
    speed: FloatArray,
    near: IntArray,
    where: IntArray,
    pos: IntArray,
    sp: IntArray,
    sq: IntArray,
    p: int,
    q: int,
    total: float,
) -> tuple[Best, Best, Best, Best]:  # pragma: no cover - compiled
    """:func:`.move_kernels.pair_scan` over the granular candidates.

    ``near`` holds the nearest targets of every target (row per target); ``where[t]`` and
    ``pos[t]`` are target ``t``'s route and its index in that route.
    """
    r, s = sp.shape[0] - 2, sq.shape[0] - 2
    others = others_max(times, p, q)
    t_p, t_q = times[p], times[q]
    base_pq = total - t_p - t_q
    base_qp = total - t_q - t_p
    none = (np.inf, np.inf, -1)
    args = (dist, dist_t, serv, near, where, pos)
    move_pq = _relocate(*args, sp, sq, q, t_p, t_q, speed[p], speed[q], base_pq, others) if r else none
    move_qp = _relocate(*args, sq, sp, p, t_q, t_p, speed[q], speed[p], base_qp, others) if s else none
    swap = none
    if r and s:
        swap = _swap(dist, serv, near, where, pos, sp, sq, p, q, t_p, t_q, speed[p], speed[q], base_pq, others)
    tails = none
    if r or s:
        tails = _tails(*args, sp, sq, q, speed[p], speed[q], base_pq, others)
    return move_pq, move_qp, swap, tails
