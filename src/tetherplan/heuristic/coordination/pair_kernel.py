"""The checker's test of one pair of tethers, compiled with numba, for the resolution loop.

A port of the pair test of :mod:`tetherplan.check` (``_pair_hit``): on the union of the
two trajectories' time grids, the intervals whose tether boxes come within the clearance
are examined in time order; with no clearance the tethers can only meet at a root of
equation (7) (:func:`tetherplan.geometry.coplanarity_times`), and where the four points
stay coplanar, or with a clearance, the distance is certified by the Lipschitz
bisection of ``check._first_below``.  Same branches and constants as the reference;
the arithmetic agrees with it up to the rounding of dot products.  Only the planner
uses it (:mod:`.conflicts`); every plan a method returns is still verified by
:func:`tetherplan.check.check_plan`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ... import tri_scalar
from .tri_distance import _cross, _dot

FloatArray = NDArray[np.float64]
_EPS = 1e-30


@njit(cache=True)
def _positions(traj: FloatArray, times: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """Places at ``times``; rows at one time share one place, the last of each run kept."""
    rows = traj.shape[0]
    keep = np.ones(rows, dtype=np.bool_)
    for r in range(rows - 1):
        keep[r] = traj[r + 1, 0] - traj[r, 0] > 0
    sub = traj[keep]
    out = np.empty((times.shape[0], 3))
    for c in range(3):
        out[:, c] = np.interp(times, sub[:, 0], sub[:, c + 1])
    return out


@njit(cache=True)
def _roots(c2: float, c1: float, c0: float, hi: float, scale: float) -> tuple[bool, FloatArray]:  # pragma: no cover
    """:func:`tetherplan.geometry.quadratic_roots` on ``[0, hi]``: (identically zero?, sorted roots)."""
    lo = 0.0
    tiny = 1e-12 * scale
    span = hi - lo if hi > lo else 1.0
    if abs(c2) * span * span <= tiny and abs(c1) * span <= tiny and abs(c0) <= tiny:
        return True, np.empty(0)
    found = []
    if abs(c2) * span * span <= tiny:
        if abs(c1) * span > tiny:
            found.append(-c0 / c1)
    else:
        disc = c1 * c1 - 4 * c2 * c0
        if disc < 0 and disc > -1e-9 * (c1 * c1 + abs(4 * c2 * c0)):
            disc = 0.0
        if disc >= 0:
            sq = math.sqrt(disc)
            q = -0.5 * (c1 + math.copysign(sq, c1)) if c1 != 0 else -0.5 * sq
            if q != 0:
                found.append(q / c2)
                found.append(c0 / q)
            else:
                found.append(0.0)
    margin = 1e-12 * span
    kept = [min(max(r, lo), hi) for r in found if lo - margin <= r <= hi + margin]
    out = np.empty(len(kept))
    for q in range(len(kept)):
        out[q] = kept[q]
    return False, np.sort(out)


@njit(cache=True)
def _dist(
    d_i: FloatArray, a_i: FloatArray, v_i: FloatArray, d_j: FloatArray, a_j: FloatArray, v_j: FloatArray, t: float
) -> float:  # pragma: no cover  # noqa: E501
    # tri_distance.segment_distance(d_i, a_i + v_i * t, d_j, a_j + v_j * t), without allocating
    p_i = (a_i[0] + v_i[0] * t, a_i[1] + v_i[1] * t, a_i[2] + v_i[2] * t)
    p_j = (a_j[0] + v_j[0] * t, a_j[1] + v_j[1] * t, a_j[2] + v_j[2] * t)
    return tri_scalar.segment_distance(tri_scalar.vec(d_i), p_i, tri_scalar.vec(d_j), p_j)


@njit(cache=True)
def _first_below(
    d_i: FloatArray,
    a_i: FloatArray,
    v_i: FloatArray,
    d_j: FloatArray,
    a_j: FloatArray,
    v_j: FloatArray,
    h: float,
    lipschitz: float,
    threshold: float,
    min_width: float,
) -> tuple[bool, float, float]:  # pragma: no cover - compiled
    """``check._first_below``: earliest-first bisection for a time in ``[0, h]`` below ``threshold``."""
    stack = [(0.0, h)]
    found, at, value = False, 0.0, 0.0
    while len(stack) > 0:
        a, b = stack.pop()
        mid = 0.5 * (a + b)
        dm = _dist(d_i, a_i, v_i, d_j, a_j, v_j, mid)
        if dm < threshold:
            found, at, value = True, mid, dm
            stack.clear()
            stack.append((a, mid))
            continue
        if dm - lipschitz * (b - a) / 2 >= threshold or b - a <= min_width:
            continue
        stack.append((mid, b))
        stack.append((a, mid))
    return found, at, value


@njit(cache=True)
def pair_grid(
    traj_i: FloatArray, traj_j: FloatArray, horizon: float
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """The pair's time grid (both trajectories' times, 0 and ``horizon``) and both places on it."""
    times = np.unique(np.concatenate((traj_i[:, 0], traj_j[:, 0])))
    times = np.unique(np.concatenate((times[times <= horizon], np.array([0.0, horizon]))))
    p_i, p_j = _positions(traj_i, times), _positions(traj_j, times)
    if times.shape[0] == 1:  # nobody moves at all
        times = np.zeros(2)
        p_i = np.vstack((p_i, p_i))
        p_j = np.vstack((p_j, p_j))
    return times, p_i, p_j


@njit(cache=True)
def pair_hit(
    traj_i: FloatArray,
    traj_j: FloatArray,
    d_i: FloatArray,
    d_j: FloatArray,
    horizon: float,
    clearance: float,
    tol: float,
    start: float,
    after: float,
    until: float,
) -> tuple[bool, float, float, float]:  # pragma: no cover - compiled
    """``(found, time, distance, interval end)`` of the pair's first violation, as the checker finds it."""
    times, p_i, p_j = pair_grid(traj_i, traj_j, horizon)
    return grid_hit(times, p_i, p_j, d_i, d_j, horizon, clearance, tol, start, after, until)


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
    """:func:`pair_hit` on the grid of :func:`pair_grid` (which a caller may keep while the pair is unchanged)."""
    min_width = 1e-12 * max(1.0, horizon)
    # the grid is sorted: intervals beginning at or before ``after`` or after ``until`` are skipped
    first = np.searchsorted(times, after, side="right") if after > -np.inf else 0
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
        a_i, a_j = p_i[s].copy(), p_j[s].copy()
        v_i = (p_i[s + 1] - a_i) / h if h > 0 else np.zeros(3)
        v_j = (p_j[s + 1] - a_j) / h if h > 0 else np.zeros(3)
        lipschitz = math.sqrt(_dot(v_i, v_i)) + math.sqrt(_dot(v_j, v_j))
        if clearance > 0:
            ok, at, value = _first_below(d_i, a_i, v_i, d_j, a_j, v_j, h, lipschitz, clearance - tol, min_width)
        else:
            dd = d_j - d_i
            axd, bxd, e = _cross(a_i - d_i, dd), _cross(v_i, dd), a_j - d_j
            c2, c1, c0 = _dot(bxd, v_j), _dot(axd, v_j) + _dot(bxd, e), _dot(axd, e)
            ai, aj = a_i - d_i, a_j - d_j
            li = math.sqrt(_dot(ai, ai)) + math.sqrt(_dot(v_i, v_i)) * h
            lj = math.sqrt(_dot(aj, aj)) + math.sqrt(_dot(v_j, v_j)) * h
            flat, roots = _roots(c2, c1, c0, h, li * lj * math.sqrt(_dot(dd, dd)) + _EPS)
            ok, at, value = False, 0.0, 0.0
            if flat:  # coplanar throughout: certify instead
                ok, at, value = _first_below(d_i, a_i, v_i, d_j, a_j, v_j, h, lipschitz, tol, min_width)
            else:
                for r in roots:
                    dr = _dist(d_i, a_i, v_i, d_j, a_j, v_j, r)
                    if dr <= tol:
                        ok, at, value = True, r, dr
                        break
        if ok:
            return True, t0 + at, value, t1
    return False, 0.0, 0.0, 0.0
