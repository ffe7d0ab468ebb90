"""Inter-route Or-opt on long routes: a run of 2 or 3 consecutive targets moves to another route.

Relocate moves one target at a time, and on long routes two neighbouring targets near the
border of two routes often belong together: moving either alone leaves the other stranded
and is no improvement, while moving both is.  The Or-opt move (Or, 1976; between routes as in
the granular neighbourhoods of Toth & Vigo, INFORMS J. Computing 15(4), 2003) moves a segment
``t_1 .. t_L`` (``L`` = 2 or 3) of route ``p`` into an edge of route ``q``, as it is or
reversed.  Candidates are granular, as in :mod:`.granular`: the segment goes next to a
neighbour of one of its two ends in ``q`` (the edges before and after it), or next to
``q``'s depot.

:func:`segment_scan` returns the lexicographically least ``(makespan, total, index)`` with
``index = ((L - 2) * r + i) * 2 + reverse) * (s + 1) + e``: the segment starts at target
``i`` of ``p`` (``r`` targets) and goes between stops ``e`` and ``e + 1`` of ``q`` closed at
its depot (``s`` targets).  It is used only on the pairs that get the granular scans, so the
search on shorter routes (all of the paper's sizes) makes the moves it made before.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .move_kernels import _less

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
Best = tuple[float, float, int]


@njit(cache=True)
def segment_scan(
    dist: FloatArray,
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
    """Best granular move of a segment of ``p`` (closed as ``sp``) into ``q`` (closed as ``sq``); index as above.

    ``base`` is the sum of the tour times other than ``p``'s and ``q``'s, ``others`` the longest
    of them; ``(inf, inf, -1)`` when no candidate is kept.
    """
    r = sp.shape[0] - 2
    cols = sq.shape[0] - 1
    best_ms, best_tot, best_idx = np.inf, np.inf, -1
    edges = np.empty(4 * near.shape[1] + 2, dtype=np.int64)
    for length in (2, 3):
        for i in range(r - length + 1):
            a, b = sp[i + 1], sp[i + length]
            inner, inner_rev, serv_seg = 0.0, 0.0, 0.0
            for k in range(i + 1, i + length):
                inner += dist[sp[k], sp[k + 1]]
                inner_rev += dist[sp[k + 1], sp[k]]
            for k in range(i + 1, i + length + 1):
                serv_seg += serv[sp[k]]
            prev, nxt = sp[i], sp[i + length + 1]
            rem = dist[prev, a] + inner + dist[b, nxt] - dist[prev, nxt]
            tp = (time_p - rem / speed_p - serv_seg) + 0.0
            if r == length:
                tp = 0.0  # p is left empty
            floor, head = max(tp, others), base + tp
            if floor > best_ms:
                continue
            edges[0], edges[1] = 0, cols - 1  # the edges at q's depot
            count = 2
            for end in (a, b):
                for c in range(near.shape[1]):
                    v = near[end, c]
                    if where[v] == q:
                        edges[count], edges[count + 1] = pos[v], pos[v] + 1
                        count += 2
            for k in range(count):
                e = edges[k]
                x, y = sq[e], sq[e + 1]
                cut = dist[x, y]
                for rev in range(2):
                    if rev == 0:
                        add = dist[x, a] + inner + dist[b, y] - cut
                    else:
                        add = dist[x, b] + inner_rev + dist[a, y] - cut
                    tq = time_q + add / speed_q + serv_seg
                    ms = max(floor, tq)
                    idx = (((length - 2) * r + i) * 2 + rev) * cols + e
                    if ms <= best_ms and _less(ms, head + tq, idx, best_ms, best_tot, best_idx):
                        best_ms, best_tot, best_idx = ms, head + tq, idx
    return best_ms, best_tot, best_idx


def decode(index: int, r: int, s: int) -> tuple[int, int, bool, int]:
    """``(start, length, reverse, edge)`` of :func:`segment_scan`'s ``index`` for routes of ``r`` and ``s`` targets."""
    rest, edge = divmod(index, s + 1)
    rest, reverse = divmod(rest, 2)
    extra, start = divmod(rest, r)
    return start, extra + 2, bool(reverse), edge
