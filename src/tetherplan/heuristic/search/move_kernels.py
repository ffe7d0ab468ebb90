"""The inter-route move scans of :class:`tetherplan.heuristic.search.state.Search`, compiled with numba.

Each scan evaluates the candidates of one move kind between routes ``p`` and ``q`` and
returns the lexicographically least ``(makespan, total, index)``: least makespan, then
least total among the candidates of that makespan, then the first in the order the
earlier numpy code flattened its candidate arrays (``index`` is that flat index).  Every
new tour time is formed with the same floating-point operations in the same order as
those numpy expressions (the sum of all tour times, whose numpy order is pairwise,
comes in precomputed as ``total``), so the chosen moves and hence the searches are the
same; only the ``O(r s)`` temporaries and the Python overhead of small numpy calls are
gone.  Per row of candidates, the new tour times are first formed in a loop without
branches (both sides of a case computed, as ``np.where`` did, boundary cells patched
after), which the compiler can vectorise, then scanned for the least key.

Rows that cannot win are skipped by exact lower bounds on a new tour time, valid in
floating point because rounding is monotone and every dropped term is a sum of
non-negative distances or service times: a row is left out only when its bound
exceeds the least makespan found so far, so the result does not change.  Rows of
relocate are visited by increasing bound; the lexicographic comparison including the
index makes the result independent of the visiting order.

Routes come in as ``seq = [depot, *route, depot]`` (int64).  For every candidate the
makespan is ``max(t_p, t_q, others)`` and the total ``base + t_p + t_q``, where
``others`` is the longest other tour time (0 if there is none) and ``base`` the sum of
all tour times less those of ``p`` and ``q`` (subtracted in that order).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Best = tuple[float, float, int]


@njit(cache=True)
def others_max(times: FloatArray, p: int, q: int) -> float:  # pragma: no cover - compiled
    """Longest tour time of the vehicles other than ``p`` and ``q`` (0 if there is none)."""
    found = False
    best = 0.0
    for k in range(times.shape[0]):
        if k != p and k != q and (not found or times[k] > best):
            best = times[k]
            found = True
    return best


@njit(cache=True)
def _less(
    ms: float,
    tot: float,
    idx: int,
    best_ms: float,
    best_tot: float,
    best_idx: int,
) -> bool:  # pragma: no cover - compiled
    """``(ms, tot, idx) < (best_ms, best_tot, best_idx)`` lexicographically."""
    if ms != best_ms:
        return ms < best_ms
    if tot != best_tot:
        return tot < best_tot
    return idx < best_idx


@njit(cache=True)
def relocate_scan(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    sp: IntArray,
    sq: IntArray,
    time_p: float,
    time_q: float,
    speed_p: float,
    speed_q: float,
    base: float,
    others: float,
) -> Best:  # pragma: no cover - compiled
    """Best move of target ``i`` of ``p`` to position ``e`` of ``q``; index ``i * (s + 1) + e``.

    ``sp`` must hold at least one target.  Row ``i`` has makespan at least
    ``max(t_p(i), others)``; rows go by increasing ``t_p(i)`` and the scan stops at the
    first whose bound exceeds the best makespan.
    """
    r = sp.shape[0] - 2
    cols = sq.shape[0] - 1  # insertion edges of q: s + 1
    tps = np.empty(r)
    for i in range(r):
        prev, t, nxt = sp[i], sp[i + 1], sp[i + 2]
        rem = dist[prev, t] + dist[t, nxt] - dist[prev, nxt]
        tps[i] = (time_p - rem / speed_p - serv[t]) + 0.0
        if r == 1:
            tps[i] = 0.0
    edge_q = np.empty(cols)
    for e in range(cols):
        edge_q[e] = dist[sq[e], sq[e + 1]]
    tqs = np.empty(cols)
    best_ms, best_tot, best_idx = np.inf, np.inf, 0
    for i in np.argsort(tps):
        tp = tps[i]
        if max(tp, others) > best_ms:
            break
        t = sp[i + 1]
        row_t, col_t, serv_t = dist[t], dist_t[t], serv[t]
        for e in range(cols):  # a loop without branches, for the compiler to vectorise
            tqs[e] = time_q + (col_t[sq[e]] + row_t[sq[e + 1]] - edge_q[e]) / speed_q + serv_t
        floor, head = max(tp, others), base + tp
        for e in range(cols):
            ms = max(floor, tqs[e])  # max(t_p, t_q, others)
            if ms <= best_ms and _less(ms, head + tqs[e], i * cols + e, best_ms, best_tot, best_idx):
                best_ms, best_tot, best_idx = ms, head + tqs[e], i * cols + e
    return best_ms, best_tot, best_idx


@njit(cache=True)
def swap_scan(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    sp: IntArray,
    sq: IntArray,
    time_p: float,
    time_q: float,
    speed_p: float,
    speed_q: float,
    base: float,
    others: float,
) -> Best:  # pragma: no cover - compiled
    """Best exchange of target ``i`` of ``p`` with target ``j`` of ``q``; index ``i * s + j``.

    Both routes must hold at least one target.  Bound: the incoming target adds a
    non-negative detour and at most the service time of ``t_i`` is lost, so the new
    ``t_p`` is at least ``t_p - out_p(i) / speed_p - serv(t_i)``.
    """
    r = sp.shape[0] - 2
    s = sq.shape[0] - 2
    out_q = np.empty(s)
    for j in range(s):
        u = sq[j + 1]
        out_q[j] = dist[sq[j], u] + dist[u, sq[j + 2]]
    tps, tqs = np.empty(s), np.empty(s)
    best_ms, best_tot, best_idx = np.inf, np.inf, 0
    for i in range(r):
        pp, t, pn = sp[i], sp[i + 1], sp[i + 2]
        out_p = dist[pp, t] + dist[t, pn]
        if max(time_p - out_p / speed_p - serv[t], others) > best_ms:
            continue
        row_pp, col_pn, row_t, col_t, serv_t = dist[pp], dist_t[pn], dist[t], dist_t[t], serv[t]
        for j in range(s):  # a loop without branches, for the compiler to vectorise
            qp, u, qn = sq[j], sq[j + 1], sq[j + 2]
            in_p = row_pp[u] + col_pn[u]  # u at t's place
            in_q = col_t[qp] + row_t[qn]  # t at u's place
            ds = serv[u] - serv_t
            tps[j] = time_p + (in_p - out_p) / speed_p + ds
            tqs[j] = time_q + (in_q - out_q[j]) / speed_q - ds
        for j in range(s):
            ms = max(max(tps[j], tqs[j]), others)
            if ms <= best_ms and _less(ms, base + tps[j] + tqs[j], i * s + j, best_ms, best_tot, best_idx):
                best_ms, best_tot, best_idx = ms, base + tps[j] + tqs[j], i * s + j
    return best_ms, best_tot, best_idx


@njit(cache=True)
def _cuts(
    dist: FloatArray,
    serv: FloatArray,
    seq: IntArray,
) -> tuple[FloatArray, FloatArray, FloatArray, IntArray]:  # pragma: no cover - compiled
    """Per cut ``i`` in ``0..r`` of ``seq = [depot, *route, depot]``: ``pre``, ``tail``, ``spre``, ``first``.

    ``pre[i]``: depot to ``route[i-1]``; ``tail[i]``: ``route[i]`` to the last target
    (0 for ``i >= r - 1``); ``spre[i]``: service of ``route[:i]``; ``first[i]``:
    ``route[i]``, the depot for ``i = r``.  Sums run in the order of ``numpy.cumsum``.
    """
    r = seq.shape[0] - 2
    pre = np.zeros(r + 1)
    spre = np.zeros(r + 1)
    tail = np.zeros(r + 1)
    first = np.empty(r + 1, dtype=np.int64)
    for i in range(r):
        pre[i + 1] = pre[i] + dist[seq[i], seq[i + 1]]
        spre[i + 1] = spre[i] + serv[seq[i + 1]]
        first[i] = seq[i + 1]
    first[r] = seq[0]
    for i in range(r - 2, -1, -1):
        tail[i] = tail[i + 1] + dist[seq[i + 1], seq[i + 2]]
    return pre, tail, spre, first


@njit(cache=True)
def two_opt_star_scan(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    sp: IntArray,
    sq: IntArray,
    speed_p: float,
    speed_q: float,
    base: float,
    others: float,
) -> Best:  # pragma: no cover - compiled
    """Best tail exchange over all cuts ``i`` of ``p`` and ``j`` of ``q``; index ``(v * (r + 1) + i) * (s + 1) + j``.

    Variant ``v = 0``: ``p' = P1 Q2``, ``q' = Q1 P2``; ``v = 1``: ``p' = P1 rev(Q1)``,
    ``q' = rev(Q2) P2`` (``P1 = route_p[:i]``, ``Q1 = route_q[:j]``).  Bound: in both
    variants ``p'`` takes at least the time of ``P1`` from the depot, so a cut ``i``
    whose ``P1`` alone exceeds the best makespan is skipped.
    """
    r = sp.shape[0] - 2
    s = sq.shape[0] - 2
    dp, dq = sp[0], sq[0]
    pre_p, tail_p, spre_p, first_p = _cuts(dist, serv, sp)
    pre_q, tail_q, spre_q, first_q = _cuts(dist, serv, sq)
    last_p, last_q = sp[r], sq[s]  # the depot for an empty route
    q0 = first_q[0]
    rev_q0, back_q0 = dist[dq, q0], dist[q0, dp]  # Q1 reversed: leave out depot -> q0, close q0 -> p's depot
    close_p = dist[last_p, dq]
    row_low = np.empty(r + 1)
    for i in range(r + 1):
        row_low[i] = max(pre_p[i] / speed_p + spre_p[i], others)
    # the distances the inner loops need, gathered per cut or read along a row of dist or of
    # its transpose (equal entries, better locality)
    to_dq = np.empty(s + 1)  # q's head end at cut j back to q's depot
    fq_dq = np.empty(s + 1)  # first of Q2 back to q's depot
    for j in range(s + 1):
        to_dq[j] = dist[sq[j], dq]
        fq_dq[j] = dist[first_q[j], dq]
    back_p, back_q, out_q = dist[last_q, dp], close_p, dist[dq, last_q]
    ssuf_q = np.empty(s + 1)  # service of Q2, as numpy formed it: spre[-1] - spre
    for j in range(s + 1):
        ssuf_q[j] = spre_q[s] - spre_q[j]
    tps, tqs = np.empty(s + 1), np.empty(s + 1)
    best_ms, best_tot, best_idx = np.inf, np.inf, 0
    for v in range(2):
        for i in range(r + 1):
            if row_low[i] > best_ms:
                continue
            hp, fp = sp[i], first_p[i]  # head end of P1 (the depot for i = 0), first of P2
            p_empty_tail = i == r
            home_p, from_dq = dist[hp, dp], dist[dq, fp]
            d_hp, dt_fp = dist[hp], dist_t[fp]
            pre_i, tail_i, spre_i, ssuf_i = pre_p[i], tail_p[i], spre_p[i], spre_p[r] - spre_p[i]
            # every cut j at once, both sides of each case formed as numpy did (np.where), then the
            # boundary cuts patched: loops without branches, for the compiler to vectorise
            if v == 0:
                for j in range(s + 1):
                    hq, fq = sq[j], first_q[j]
                    dist_p = pre_i + (d_hp[fq] + tail_q[j] + back_p)
                    dist_q = pre_q[j] + (to_dq[j] if p_empty_tail else dt_fp[hq] + tail_i + back_q)
                    tps[j] = dist_p / speed_p + (spre_i + ssuf_q[j])
                    tqs[j] = dist_q / speed_q + (spre_q[j] + ssuf_i)
                tps[s] = (pre_i + home_p) / speed_p + (spre_i + ssuf_q[s])  # Q2 empty
                if i == 0:
                    tps[s] = 0.0
                if p_empty_tail:
                    tqs[0] = 0.0
            else:
                for j in range(s + 1):
                    hq, fq = sq[j], first_q[j]
                    dist_p = pre_i + (d_hp[hq] + pre_q[j] - rev_q0 + back_q0)
                    tail = fq_dq[j] if p_empty_tail else dt_fp[fq] + tail_i + back_q
                    dist_q = out_q + tail_q[j] + tail
                    tps[j] = dist_p / speed_p + (spre_i + spre_q[j])
                    tqs[j] = dist_q / speed_q + (ssuf_q[j] + ssuf_i)
                tps[0] = (pre_i + home_p) / speed_p + (spre_i + spre_q[0])  # Q1 empty
                rest = 0.0 if p_empty_tail else from_dq + tail_i + back_q
                tqs[s] = rest / speed_q + (ssuf_q[s] + ssuf_i)  # Q2 empty
                if i == 0:
                    tps[0] = 0.0
                if p_empty_tail:
                    tqs[s] = 0.0
            start = (v * (r + 1) + i) * (s + 1)
            for j in range(s + 1):
                ms = max(max(tps[j], tqs[j]), others)
                if ms <= best_ms and _less(ms, base + tps[j] + tqs[j], start + j, best_ms, best_tot, best_idx):
                    best_ms, best_tot, best_idx = ms, base + tps[j] + tqs[j], start + j
    return best_ms, best_tot, best_idx


@njit(cache=True)
def pair_scan(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    times: FloatArray,
    speed: FloatArray,
    sp: IntArray,
    sq: IntArray,
    p: int,
    q: int,
    total: float,
) -> tuple[Best, Best, Best, Best]:  # pragma: no cover - compiled
    """The four scans of a route pair: relocate ``p -> q``, relocate ``q -> p``, swap, 2-opt*.

    ``total`` is the sum of all tour times (numpy's, pairwise).  A kind without
    candidates (no target to move) gives ``(inf, inf, -1)``.
    """
    r, s = sp.shape[0] - 2, sq.shape[0] - 2
    others = others_max(times, p, q)
    t_p, t_q = times[p], times[q]
    base_pq = total - t_p - t_q
    base_qp = total - t_q - t_p
    none = (np.inf, np.inf, -1)
    move_pq = relocate_scan(dist, dist_t, serv, sp, sq, t_p, t_q, speed[p], speed[q], base_pq, others) if r else none
    move_qp = relocate_scan(dist, dist_t, serv, sq, sp, t_q, t_p, speed[q], speed[p], base_qp, others) if s else none
    swap = swap_scan(dist, dist_t, serv, sp, sq, t_p, t_q, speed[p], speed[q], base_pq, others) if r and s else none
    tails = two_opt_star_scan(dist, dist_t, serv, sp, sq, speed[p], speed[q], base_pq, others) if r or s else none
    return move_pq, move_qp, swap, tails


@njit(cache=True)
def best_insertion(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    times: FloatArray,
    speed: FloatArray,
    seqs: IntArray,
    starts: IntArray,
    target: int,
) -> tuple[int, int]:  # pragma: no cover - compiled
    """Vehicle and position where ``target`` goes back in a ruin-and-recreate kick.

    ``seqs[starts[k]:starts[k + 1]]`` is route ``k`` closed at its depot.  In each route
    the cheapest position (the first of equal added costs, as ``np.argmin`` of
    :func:`tetherplan.tours.insertion_costs`), then the vehicle of the least
    ``(makespan, added tour time)`` (ties: the first vehicle), both formed as before.
    """
    m = times.shape[0]
    best_ms, best_add, best_q, best_e = np.inf, np.inf, -1, 0
    for q in range(m):
        pos, added = 0, np.inf
        for e in range(starts[q], starts[q + 1] - 1):
            a, b = seqs[e], seqs[e + 1]
            cost = dist_t[target, a] + dist[target, b] - dist[a, b]
            if cost < added:
                pos, added = e - starts[q], cost
        new_time = times[q] + added / speed[q] + serv[target]
        ms = max(new_time, others_max(times, q, q))
        add = new_time - times[q]
        if best_q < 0 or ms < best_ms or (ms == best_ms and add < best_add):
            best_ms, best_add, best_q, best_e = ms, add, q, pos
    return best_q, best_e
