"""Triangle-triangle distance for the planner's cable-plane tests, compiled with numba.

A line-by-line port of :func:`tetherplan.geometry.triangle_distance` and the routines
under it (Ericson, *Real-Time Collision Detection*, 2005, Sections 5.1.5 and 5.1.9) on
plain floats: the same branches and the same degenerate-input rules, so it agrees with
the reference up to the rounding of dot products (``tests/heuristic/coordination``
compares them).  Only the planner uses it (:mod:`.cable_planes`, where a "may
entangle" answer decides waits and moves); the checker keeps the reference code, so
every returned plan is still verified by it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.typed import Dict
from numpy.typing import NDArray

from ... import tri_scalar

FloatArray = NDArray[np.float64]
_EPS = 1e-30  # as in tetherplan.geometry
_PARALLEL = 1e-12
_ID_SPAN = np.int64(1) << 31  # leg ids (see cable_planes.CablePlanes.route_legs) stay below it


@njit(cache=True)
def _clamp01(x: float) -> float:  # pragma: no cover - compiled
    return 0.0 if x < 0.0 else 1.0 if x > 1.0 else x


@njit(cache=True)
def _pair_dist(r: FloatArray, d1: FloatArray, d2: FloatArray, s: float, t: float) -> float:  # pragma: no cover
    dx = r[0] + s * d1[0] - t * d2[0]
    dy = r[1] + s * d1[1] - t * d2[1]
    dz = r[2] + s * d1[2] - t * d2[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def _dot(u: FloatArray, v: FloatArray) -> float:  # pragma: no cover - compiled
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(cache=True)
def segment_distance(p0: FloatArray, p1: FloatArray, q0: FloatArray, q1: FloatArray) -> float:  # pragma: no cover
    """:func:`tetherplan.geometry.segment_distance`."""
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a, e, f = _dot(d1, d1), _dot(d2, d2), _dot(d2, r)
    if a <= _EPS and e <= _EPS:
        return math.sqrt(_dot(r, r))
    if a <= _EPS:
        return _pair_dist(r, d1, d2, 0.0, _clamp01(f / e))
    c = _dot(d1, r)
    if e <= _EPS:
        return _pair_dist(r, d1, d2, _clamp01(-c / a), 0.0)
    b = _dot(d1, d2)
    denom = a * e - b * b
    if denom <= _PARALLEL * a * e:  # nearly parallel: the best of the four endpoint projections
        best = _pair_dist(r, d1, d2, 0.0, _clamp01(f / e))
        best = min(best, _pair_dist(r, d1, d2, 1.0, _clamp01((b + f) / e)))
        best = min(best, _pair_dist(r, d1, d2, _clamp01(-c / a), 0.0))
        return min(best, _pair_dist(r, d1, d2, _clamp01((b - c) / a), 1.0))
    s = _clamp01((b * f - c * e) / denom)
    t = (b * s + f) / e
    if t < 0.0:
        s, t = _clamp01(-c / a), 0.0
    elif t > 1.0:
        s, t = _clamp01((b - c) / a), 1.0
    return _pair_dist(r, d1, d2, s, t)


@njit(cache=True)
def _cross(u: FloatArray, v: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    return np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]])


@njit(cache=True)
def _is_degenerate(a: FloatArray, b: FloatArray, c: FloatArray) -> bool:  # pragma: no cover - compiled
    u, v = b - a, c - a
    n = _cross(u, v)
    w = v - u
    scale = max(_dot(u, u), _dot(v, v), _dot(w, w))
    return _dot(n, n) <= 1e-24 * scale * scale or scale <= _EPS


@njit(cache=True)
def point_triangle_distance(p: FloatArray, a: FloatArray, b: FloatArray, c: FloatArray) -> float:  # pragma: no cover
    """:func:`tetherplan.geometry.point_triangle_distance` (Ericson 5.1.5)."""
    if _is_degenerate(a, b, c):
        return min(segment_distance(p, p, a, b), segment_distance(p, p, b, c), segment_distance(p, p, a, c))
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    if d1 <= 0 and d2 <= 0:
        return math.sqrt(_dot(ap, ap))
    bp = p - b
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    if d3 >= 0 and d4 <= d3:
        return math.sqrt(_dot(bp, bp))
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        x = p - (a + d1 / (d1 - d3) * ab)
        return math.sqrt(_dot(x, x))
    cp = p - c
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    if d6 >= 0 and d5 <= d6:
        return math.sqrt(_dot(cp, cp))
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        x = p - (a + d2 / (d2 - d6) * ac)
        return math.sqrt(_dot(x, x))
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        x = p - (b + w * (c - b))
        return math.sqrt(_dot(x, x))
    denom = 1.0 / (va + vb + vc)
    x = p - (a + ab * (vb * denom) + ac * (vc * denom))
    return math.sqrt(_dot(x, x))


@njit(cache=True)
def _pierces(p0: FloatArray, p1: FloatArray, a: FloatArray, b: FloatArray, c: FloatArray) -> bool:  # pragma: no cover
    n = _cross(b - a, c - a)
    s0, s1 = _dot(n, p0 - a), _dot(n, p1 - a)
    if s0 * s1 > 0 or s0 == s1:
        return False
    x = p0 + (s0 / (s0 - s1)) * (p1 - p0)
    c1 = _dot(_cross(b - a, x - a), n)
    c2 = _dot(_cross(c - b, x - b), n)
    c3 = _dot(_cross(a - c, x - c), n)
    return (c1 >= 0 and c2 >= 0 and c3 >= 0) or (c1 <= 0 and c2 <= 0 and c3 <= 0)


@njit(cache=True)
def segment_triangle_distance(p0: FloatArray, p1: FloatArray, tri: FloatArray) -> float:  # pragma: no cover
    """:func:`tetherplan.geometry.segment_triangle_distance`."""
    a, b, c = tri[0], tri[1], tri[2]
    flat = _is_degenerate(a, b, c)
    if not flat and _pierces(p0, p1, a, b, c):
        return 0.0
    edges = min(segment_distance(p0, p1, a, b), segment_distance(p0, p1, b, c), segment_distance(p0, p1, a, c))
    if flat:
        return edges
    return min(edges, point_triangle_distance(p0, a, b, c), point_triangle_distance(p1, a, b, c))


@njit(cache=True)
def triangle_distance(tri1: FloatArray, tri2: FloatArray) -> float:  # pragma: no cover - compiled
    """:func:`tetherplan.geometry.triangle_distance`: least distance of two filled triangles."""
    best = math.inf
    for i in range(3):
        best = min(best, segment_triangle_distance(tri1[i], tri1[(i + 1) % 3], tri2))
        best = min(best, segment_triangle_distance(tri2[i], tri2[(i + 1) % 3], tri1))
        if best == 0.0:
            break
    return best


@njit(cache=True)
def triangle_distances(tri1: FloatArray, tri2: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    """:func:`triangle_distance` of ``tri1[q]`` and ``tri2[q]`` for every ``q`` (arrays of shape (N, 3, 3))."""
    out = np.empty(tri1.shape[0])
    for q in range(tri1.shape[0]):
        out[q] = triangle_distance(tri1[q], tri2[q])
    return out


@njit(cache=True)
def last_conflict(tri: FloatArray, others: FloatArray, lowest: int, threshold: float) -> int:  # pragma: no cover
    """The highest ``c >= lowest`` whose triangle ``others[c]`` comes within ``threshold`` of ``tri``, or -1.

    Scanned from the end, so it stops at the first conflict found; pairs whose bounding
    boxes are farther apart than ``threshold`` are ruled out before the exact distance
    (the box gap never exceeds the distance).
    """
    lo, hi = np.empty(3), np.empty(3)
    for c in range(3):
        lo[c] = min(tri[0, c], tri[1, c], tri[2, c])
        hi[c] = max(tri[0, c], tri[1, c], tri[2, c])
    for q in range(others.shape[0] - 1, lowest - 1, -1):
        gap2 = 0.0
        for c in range(3):
            o_lo = min(others[q, 0, c], others[q, 1, c], others[q, 2, c])
            o_hi = max(others[q, 0, c], others[q, 1, c], others[q, 2, c])
            g = max(0.0, max(o_lo - hi[c], lo[c] - o_hi))
            gap2 += g * g
        if math.sqrt(gap2) > threshold:
            continue
        if tri_scalar.triangle_distance(tri, others[q]) <= threshold:  # the same value, allocation-free
            return q
    return -1


@njit(cache=True)
def reach_down(
    y_tris: FloatArray, high: int, low: int, ahead: FloatArray, home: FloatArray, reach: int, threshold: float
) -> int:  # pragma: no cover - compiled
    """Time scheduling's scan (:func:`.wait.yield_option`) over the legs ``high`` down to ``low`` of ``y_tris``.

    For each leg in turn: -2 if it comes within ``threshold`` of a triangle of ``home``;
    otherwise ``reach`` becomes the larger of itself and the last triangle of ``ahead``
    beyond ``reach`` the leg comes within ``threshold`` of.  Returns the final ``reach``.
    """
    for ly in range(high, low - 1, -1):
        if last_conflict(y_tris[ly], home, 0, threshold) >= 0:
            return -2
        reach = max(reach, last_conflict(y_tris[ly], ahead, reach + 1, threshold))
    return reach


@njit(cache=True)
def segment_meets_any(
    p0: FloatArray, p1: FloatArray, tris: FloatArray, rows: NDArray[np.int64], threshold: float
) -> int:  # pragma: no cover - compiled
    """1 if segment ``p0 p1`` comes within ``threshold`` of a triangle ``tris[rows]``, else 0; -1: ask the caller.

    The test of :meth:`.cable_planes.CablePlanes.tether_conflicts_leg` (bounding boxes, then the
    exact distance), over many triangles at once.  The caller's box test takes
    ``np.linalg.norm`` of the gap, whose rounding may differ from the sum here; where that
    could change the side of ``threshold`` a gap falls on, -1 hands the question back.
    """
    lo, hi = np.empty(3), np.empty(3)
    for c in range(3):
        lo[c] = min(p0[c], p1[c])
        hi[c] = max(p0[c], p1[c])
    for q in rows:
        gap2 = 0.0
        for c in range(3):
            o_lo = min(tris[q, 0, c], tris[q, 1, c], tris[q, 2, c])
            o_hi = max(tris[q, 0, c], tris[q, 1, c], tris[q, 2, c])
            g = max(0.0, max(o_lo - hi[c], lo[c] - o_hi))
            gap2 += g * g
        gap = math.sqrt(gap2)
        if abs(gap - threshold) <= 1e-9 * max(threshold, gap):
            return -1
        if gap > threshold:
            continue
        if tri_scalar.segment_triangle_distance(p0, p1, tris[q]) <= threshold:
            return 1
    return 0


@njit(cache=True)
def _meets(
    tri: FloatArray, tri_id: np.int64, other: FloatArray, other_id: np.int64, threshold: float, memo: Dict
) -> bool:  # pragma: no cover - compiled
    """``last_conflict``'s test of one pair (box, then exact distance), remembered by the legs' ids.

    The key keeps the order of the pair (``tri`` first), so a remembered answer is the
    answer of the very same computation.
    """
    gap2 = 0.0
    for c in range(3):
        lo = min(tri[0, c], tri[1, c], tri[2, c])
        hi = max(tri[0, c], tri[1, c], tri[2, c])
        o_lo = min(other[0, c], other[1, c], other[2, c])
        o_hi = max(other[0, c], other[1, c], other[2, c])
        g = max(0.0, max(o_lo - hi, lo - o_hi))
        gap2 += g * g
    if math.sqrt(gap2) > threshold:
        return False
    key = tri_id * _ID_SPAN + other_id
    hit = memo.get(key, np.int8(-1))
    if hit < 0:
        hit = np.int8(1) if tri_scalar.triangle_distance(tri, other) <= threshold else np.int8(0)
        memo[key] = hit
    return hit == 1


@njit(cache=True)
def reach_down_memo(
    y_tris: FloatArray,
    y_ids: NDArray[np.int64],
    high: int,
    low: int,
    ahead: FloatArray,
    ahead_ids: NDArray[np.int64],
    home: FloatArray,
    home_id: np.int64,
    reach: int,
    threshold: float,
    memo: Dict,
) -> int:  # pragma: no cover - compiled
    """:func:`reach_down` (one home triangle), each pair's answer remembered in ``memo`` by leg ids."""
    for ly in range(high, low - 1, -1):
        tri, tri_id = y_tris[ly], y_ids[ly]
        if _meets(tri, tri_id, home, home_id, threshold, memo):
            return -2
        for q in range(ahead.shape[0] - 1, reach, -1):  # from the end, down to reach + 1
            if _meets(tri, tri_id, ahead[q], ahead_ids[q], threshold, memo):
                reach = q
                break
    return reach
