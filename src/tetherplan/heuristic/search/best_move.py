"""The best inter-route move over a list of route pairs, in one compiled call.

:meth:`tetherplan.heuristic.search.state.Search.descend` asks, at every step, for the best
relocate, swap or 2-opt* over many pairs of routes (the longest route with each other, then
the other pairs).  At the paper's sizes each pair's scan takes microseconds, and the Python
loop around the scans (a call per pair, a comparison per candidate kind) took longer than the
scans themselves.  :func:`best_pair_move` runs that loop compiled:

* pairs in the order given, for each the four kinds in the order of
  :func:`.move_kernels.pair_scan` (that kernel, or :func:`.granular.granular_pair_scan` for a
  pair of more than ``limit`` candidate target pairs when ``granular``);
* the same comparisons as the Python loop: a candidate replaces the best so far when it is
  :func:`better` (the tolerance test of :func:`.state.better`, the same floating-point
  operations), and a pair has an improving move when one of its candidates is better than
  the current objective.

So the move chosen, and hence the search, is the same as with the Python loop (tested
against it).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .granular import granular_pair_scan
from .move_kernels import pair_scan

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@njit(cache=True, inline="always")
def better(a_ms: float, a_tot: float, b_ms: float, b_tot: float, rel: float) -> bool:  # pragma: no cover
    """:func:`.state.better` of ``(a_ms, a_tot)`` against ``(b_ms, b_tot)`` with tolerance ``rel``."""
    tol = rel * max(1.0, abs(b_ms))
    return a_ms < b_ms - tol or (a_ms <= b_ms and a_tot < b_tot - tol)


@njit(cache=True)
def best_pair_move(
    dist: FloatArray,
    dist_t: FloatArray,
    serv: FloatArray,
    times: FloatArray,
    speed: FloatArray,
    flat: IntArray,
    starts: IntArray,
    ps: IntArray,
    qs: IntArray,
    total: float,
    current_ms: float,
    current_tot: float,
    rel: float,
    granular: bool,
    limit: int,
    near: IntArray,
    where: IntArray,
    pos: IntArray,
) -> tuple[float, float, int, int, int, BoolArray]:  # pragma: no cover - compiled
    """Best move over the pairs ``(ps[t], qs[t])``: ``(makespan, total, kind, index, t, improving)``.

    Route ``k`` is ``flat[starts[k]:starts[k + 1]]``, closed at its depot.  ``kind`` and
    ``index`` are those of :func:`.move_kernels.pair_scan`; ``t = -1`` when no pair has a
    candidate.  ``improving[t]``: whether a candidate of pair ``t`` is better than the current
    objective ``(current_ms, current_tot)``.  ``near``, ``where`` and ``pos`` are read only for
    granular pairs.
    """
    count = ps.shape[0]
    improving = np.zeros(count, dtype=np.bool_)
    best_ms, best_tot, best_kind, best_idx, best_t = 0.0, 0.0, -1, -1, -1
    for t in range(count):
        p, q = ps[t], qs[t]
        sp, sq = flat[starts[p] : starts[p + 1]], flat[starts[q] : starts[q + 1]]
        if granular and (sp.shape[0] - 2) * (sq.shape[0] - 2) > limit:
            found = granular_pair_scan(dist, dist_t, serv, times, speed, near, where, pos, sp, sq, p, q, total)
        else:
            found = pair_scan(dist, dist_t, serv, times, speed, sp, sq, p, q, total)
        for kind in range(4):
            ms, tot, idx = found[kind]
            if idx < 0:
                continue
            if not improving[t] and better(ms, tot, current_ms, current_tot, rel):
                improving[t] = True
            if best_t < 0 or better(ms, tot, best_ms, best_tot, rel):
                best_ms, best_tot, best_kind, best_idx, best_t = ms, tot, kind, idx, t
    return best_ms, best_tot, best_kind, best_idx, best_t, improving
