"""The pair test of :mod:`.pair_kernel` without heap allocations in its inner loops.

:func:`.pair_kernel.pair_grid` builds a pair's time grid with two ``np.unique`` (sorts)
and six ``np.interp``; :func:`.pair_kernel.grid_hit` allocates a few small arrays per
interval it examines.  At about 30 grid points per pair that bookkeeping, not the
geometry, was the cost (some 27 us per grid, 1 us per interval).  Here

* the grid is a merge of the two sorted time columns (the same sorted set of values),
* the places on it are interpolated as numba's ``np.interp`` does (the same search for
  the bracketing rows, the same end and exact-hit rules, the same
  ``slope * (x - x_j) + y_j`` with the same NaN fallbacks), walking the rows instead of
  bisecting, and
* the interval test keeps its vectors in 3-tuples (:mod:`tetherplan.tri_scalar`), with the
  same operations in the same order.

So every value is bit for bit the one of :mod:`.pair_kernel`
(``tests/heuristic/coordination/test_pair_fast.py`` compares them); the rare branches
that bisect (a clearance, or tethers coplanar throughout an interval) call
:mod:`.pair_kernel`'s own code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ... import tri_scalar
from .pair_kernel import _first_below

FloatArray = NDArray[np.float64]
_EPS = 1e-30


@njit(cache=True)
def _interp(times: FloatArray, traj: FloatArray, c: int, out: FloatArray) -> None:  # pragma: no cover - compiled
    """``out[:, c - 1] = np.interp(times, t, traj[keep, c])`` with ``keep`` as in ``pair_kernel._positions``."""
    rows = traj.shape[0]
    # the kept rows: the last of each run of equal times
    n = 0
    idx = np.empty(rows, dtype=np.int64)
    for r in range(rows):
        if r == rows - 1 or traj[r + 1, 0] - traj[r, 0] > 0:
            idx[n] = r
            n += 1
    if n == 1:
        for q in range(times.shape[0]):
            out[q, c - 1] = traj[idx[0], c]
        return
    x0 = traj[idx[0], 0]
    x_last = traj[idx[n - 1], 0]
    j = 0
    for q in range(times.shape[0]):
        x = times[q]
        if np.isnan(x):
            out[q, c - 1] = x
            continue
        if x < x0:
            out[q, c - 1] = traj[idx[0], c]
            continue
        if x > x_last:
            out[q, c - 1] = traj[idx[n - 1], c]
            continue
        if j < 0:
            j = 0
        while j + 1 < n and traj[idx[j + 1], 0] <= x:  # the last kept row at or before x
            j += 1
        while j > 0 and traj[idx[j], 0] > x:
            j -= 1
        xj, yj = traj[idx[j], 0], traj[idx[j], c]
        if j == n - 1 or xj == x:
            out[q, c - 1] = yj
            continue
        x1, y1 = traj[idx[j + 1], 0], traj[idx[j + 1], c]
        slope = (y1 - yj) / (x1 - xj)
        value = slope * (x - xj) + yj
        if np.isnan(value):
            value = slope * (x - x1) + y1
            if np.isnan(value) and yj == y1:
                value = yj
        out[q, c - 1] = value


@njit(cache=True)
def pair_grid(
    traj_i: FloatArray, traj_j: FloatArray, horizon: float
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """:func:`.pair_kernel.pair_grid`: the union of both time columns (and 0, ``horizon``) up to ``horizon``."""
    ni, nj = traj_i.shape[0], traj_j.shape[0]
    extra = (0.0, horizon) if horizon >= 0.0 else (horizon, 0.0)
    buf = np.empty(ni + nj + 2)
    n = 0
    a = b = e = 0
    # a three-way merge of the sorted columns and (0, horizon), keeping distinct values:
    # np.unique's sorted set; values above horizon are dropped, as pair_kernel does
    while a < ni or b < nj or e < 2:
        v = np.inf
        src = -1
        if a < ni:
            v, src = traj_i[a, 0], 0
        if b < nj and (src < 0 or traj_j[b, 0] < v):
            v, src = traj_j[b, 0], 1
        if e < 2 and (src < 0 or extra[e] < v):
            v, src = extra[e], 2
        if src == 0:
            a += 1
        elif src == 1:
            b += 1
        else:
            e += 1
        if src < 2 and not v <= horizon:
            continue
        if n == 0 or buf[n - 1] != v:
            buf[n] = v
            n += 1
    times = buf[:n].copy()
    if n == 1:  # nobody moves at all
        p_i, p_j = np.empty((2, 3)), np.empty((2, 3))
        one_i, one_j = np.empty((1, 3)), np.empty((1, 3))
        for c in range(1, 4):
            _interp(times, traj_i, c, one_i)
            _interp(times, traj_j, c, one_j)
        for c in range(3):
            p_i[0, c] = p_i[1, c] = one_i[0, c]
            p_j[0, c] = p_j[1, c] = one_j[0, c]
        return np.zeros(2), p_i, p_j
    p_i, p_j = np.empty((n, 3)), np.empty((n, 3))
    for c in range(1, 4):
        _interp(times, traj_i, c, p_i)
        _interp(times, traj_j, c, p_j)
    return times, p_i, p_j


@njit(cache=True)
def _roots(c2: float, c1: float, c0: float, hi: float, scale: float) -> tuple[bool, int, float, float]:
    """``pair_kernel._roots`` with at most two roots returned as (flat, count, first, second)."""  # noqa: D401
    lo = 0.0
    tiny = 1e-12 * scale
    span = hi - lo if hi > lo else 1.0
    if abs(c2) * span * span <= tiny and abs(c1) * span <= tiny and abs(c0) <= tiny:
        return True, 0, 0.0, 0.0
    found = 0
    r1 = r2 = 0.0
    if abs(c2) * span * span <= tiny:
        if abs(c1) * span > tiny:
            r1, found = -c0 / c1, 1
    else:
        disc = c1 * c1 - 4 * c2 * c0
        if disc < 0 and disc > -1e-9 * (c1 * c1 + abs(4 * c2 * c0)):
            disc = 0.0
        if disc >= 0:
            sq = math.sqrt(disc)
            q = -0.5 * (c1 + math.copysign(sq, c1)) if c1 != 0 else -0.5 * sq
            if q != 0:
                r1, r2, found = q / c2, c0 / q, 2
            else:
                r1, found = 0.0, 1
    margin = 1e-12 * span
    count = 0
    k1 = k2 = 0.0
    for w in range(found):
        r = r1 if w == 0 else r2
        if lo - margin <= r <= hi + margin:
            kept = min(max(r, lo), hi)
            if count == 0:
                k1 = kept
            else:
                k2 = kept
            count += 1
    if count == 2 and k2 < k1:  # np.sort
        k1, k2 = k2, k1
    return False, count, k1, k2


@njit(cache=True, inline="always")
def _at(a: tri_scalar.Vec, v: tri_scalar.Vec, t: float) -> tri_scalar.Vec:  # pragma: no cover - compiled
    return (a[0] + v[0] * t, a[1] + v[1] * t, a[2] + v[2] * t)


@njit(cache=True)
def grid_hit(
    times: FloatArray,
    p_i: FloatArray,
    p_j: FloatArray,
    d_i: FloatArray,
    d_j: FloatArray,
    horizon: float,
    clearance: float,
    tol: float,
    start: float,
    after: float,
    until: float,
) -> tuple[bool, float, float, float]:  # pragma: no cover - compiled
    """:func:`.pair_kernel.grid_hit`, the same intervals in the same order and the same arithmetic."""
    min_width = 1e-12 * max(1.0, horizon)
    first = np.searchsorted(times, after, side="right") if after > -np.inf else 0
    di, dj = tri_scalar.vec(d_i), tri_scalar.vec(d_j)
    dd = tri_scalar._sub(dj, di)
    for s in range(first, times.shape[0] - 1):
        t0, t1 = times[s], times[s + 1]
        if t0 > until:
            break
        if not (t1 >= start and t0 > after):
            continue
        gap2 = 0.0
        for c in range(3):
            lo_i = min(min(p_i[s, c], p_i[s + 1, c]), d_i[c])
            hi_i = max(max(p_i[s, c], p_i[s + 1, c]), d_i[c])
            lo_j = min(min(p_j[s, c], p_j[s + 1, c]), d_j[c])
            hi_j = max(max(p_j[s, c], p_j[s + 1, c]), d_j[c])
            g = max(0.0, max(lo_j - hi_i, lo_i - hi_j))
            gap2 += g * g
        if math.sqrt(gap2) > clearance + tol:
            continue
        h = t1 - t0
        a_i, a_j = tri_scalar.vec(p_i[s]), tri_scalar.vec(p_j[s])
        if h > 0:
            v_i = (
                (p_i[s + 1, 0] - a_i[0]) / h,
                (p_i[s + 1, 1] - a_i[1]) / h,
                (p_i[s + 1, 2] - a_i[2]) / h,
            )
            v_j = (
                (p_j[s + 1, 0] - a_j[0]) / h,
                (p_j[s + 1, 1] - a_j[1]) / h,
                (p_j[s + 1, 2] - a_j[2]) / h,
            )
        else:
            v_i = v_j = (0.0, 0.0, 0.0)
        ok, at, value = False, 0.0, 0.0
        flat = False
        if clearance <= 0:
            axd, bxd = tri_scalar._cross(tri_scalar._sub(a_i, di), dd), tri_scalar._cross(v_i, dd)
            e = tri_scalar._sub(a_j, dj)
            c2 = tri_scalar._dot(bxd, v_j)
            c1 = tri_scalar._dot(axd, v_j) + tri_scalar._dot(bxd, e)
            c0 = tri_scalar._dot(axd, e)
            ai, aj = tri_scalar._sub(a_i, di), e
            li = math.sqrt(tri_scalar._dot(ai, ai)) + math.sqrt(tri_scalar._dot(v_i, v_i)) * h
            lj = math.sqrt(tri_scalar._dot(aj, aj)) + math.sqrt(tri_scalar._dot(v_j, v_j)) * h
            flat, count, r1, r2 = _roots(c2, c1, c0, h, li * lj * math.sqrt(tri_scalar._dot(dd, dd)) + _EPS)
            if not flat:
                for w in range(count):
                    r = r1 if w == 0 else r2
                    dr = tri_scalar.segment_distance(di, _at(a_i, v_i, r), dj, _at(a_j, v_j, r))
                    if dr <= tol:
                        ok, at, value = True, r, dr
                        break
        if clearance > 0 or flat:  # bisection: pair_kernel's own code on arrays
            ai_arr, aj_arr = p_i[s].copy(), p_j[s].copy()
            vi_arr = np.array([v_i[0], v_i[1], v_i[2]])
            vj_arr = np.array([v_j[0], v_j[1], v_j[2]])
            lipschitz = math.sqrt(tri_scalar._dot(v_i, v_i)) + math.sqrt(tri_scalar._dot(v_j, v_j))
            threshold = clearance - tol if clearance > 0 else tol
            ok, at, value = _first_below(d_i, ai_arr, vi_arr, d_j, aj_arr, vj_arr, h, lipschitz, threshold, min_width)
        if ok:
            return True, t0 + at, value, t1
    return False, 0.0, 0.0, 0.0
