"""The triangle distances of :mod:`tetherplan.geometry`, compiled, on 3-tuples of floats.

The core's reference routines (Ericson, *Real-Time Collision Detection*, 2005, Sections
5.1.5 and 5.1.9) are pure Python; the planner's compiled port on small numpy arrays
(``heuristic/coordination/tri_distance.py``) allocates on every ``b - a`` inside numba,
about 7 us per triangle distance.  These are the same routines, operation for operation
(every component by the same sequence of IEEE operations, dot products summed
``x + y + z`` in that order), on tuples that stay in registers: bit for bit the results
of the array port (``tests/test_tri_scalar.py`` checks it), so the planner's decisions do
not change.  They agree with :mod:`tetherplan.geometry` up to the rounding of dot
products.  They live in the core because both sides use them: the planner's conflict
search and the tethered MILP's conflict table (:mod:`tetherplan.exact.tethered.regions`).
The entry points take the (3, 3) triangle arrays the callers already hold.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
Vec = tuple[float, float, float]
_EPS = 1e-30  # as in tetherplan.geometry
_PARALLEL = 1e-12


@njit(cache=True, inline="always")
def _sub(u: Vec, v: Vec) -> Vec:  # pragma: no cover - compiled
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


@njit(cache=True, inline="always")
def _add(u: Vec, v: Vec) -> Vec:  # pragma: no cover - compiled
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


@njit(cache=True, inline="always")
def _mul(u: Vec, s: float) -> Vec:  # pragma: no cover - compiled
    return (u[0] * s, u[1] * s, u[2] * s)


@njit(cache=True, inline="always")
def _dot(u: Vec, v: Vec) -> float:  # pragma: no cover - compiled
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(cache=True, inline="always")
def _cross(u: Vec, v: Vec) -> Vec:  # pragma: no cover - compiled
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


@njit(cache=True, inline="always")
def _clamp01(x: float) -> float:  # pragma: no cover - compiled
    return 0.0 if x < 0.0 else 1.0 if x > 1.0 else x


@njit(cache=True, inline="always")
def _pair_dist(r: Vec, d1: Vec, d2: Vec, s: float, t: float) -> float:  # pragma: no cover - compiled
    dx = r[0] + s * d1[0] - t * d2[0]
    dy = r[1] + s * d1[1] - t * d2[1]
    dz = r[2] + s * d1[2] - t * d2[2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def segment_distance(p0: Vec, p1: Vec, q0: Vec, q1: Vec) -> float:  # pragma: no cover - compiled
    """:func:`.tri_distance.segment_distance`."""
    d1, d2, r = _sub(p1, p0), _sub(q1, q0), _sub(p0, q0)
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
def _is_degenerate(a: Vec, b: Vec, c: Vec) -> bool:  # pragma: no cover - compiled
    u, v = _sub(b, a), _sub(c, a)
    n = _cross(u, v)
    w = _sub(v, u)
    scale = max(_dot(u, u), _dot(v, v), _dot(w, w))
    return _dot(n, n) <= 1e-24 * scale * scale or scale <= _EPS


@njit(cache=True)
def _length(x: Vec) -> float:  # pragma: no cover - compiled
    return math.sqrt(_dot(x, x))


@njit(cache=True)
def point_triangle_distance(p: Vec, a: Vec, b: Vec, c: Vec) -> float:  # pragma: no cover - compiled
    """:func:`.tri_distance.point_triangle_distance` (Ericson 5.1.5)."""
    if _is_degenerate(a, b, c):
        return min(segment_distance(p, p, a, b), segment_distance(p, p, b, c), segment_distance(p, p, a, c))
    ab, ac, ap = _sub(b, a), _sub(c, a), _sub(p, a)
    d1, d2 = _dot(ab, ap), _dot(ac, ap)
    if d1 <= 0 and d2 <= 0:
        return _length(ap)
    bp = _sub(p, b)
    d3, d4 = _dot(ab, bp), _dot(ac, bp)
    if d3 >= 0 and d4 <= d3:
        return _length(bp)
    vc = d1 * d4 - d3 * d2
    if vc <= 0 and d1 >= 0 and d3 <= 0:
        return _length(_sub(p, _add(a, _mul(ab, d1 / (d1 - d3)))))
    cp = _sub(p, c)
    d5, d6 = _dot(ab, cp), _dot(ac, cp)
    if d6 >= 0 and d5 <= d6:
        return _length(cp)
    vb = d5 * d2 - d1 * d6
    if vb <= 0 and d2 >= 0 and d6 <= 0:
        return _length(_sub(p, _add(a, _mul(ac, d2 / (d2 - d6)))))
    va = d3 * d6 - d5 * d4
    if va <= 0 and (d4 - d3) >= 0 and (d5 - d6) >= 0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return _length(_sub(p, _add(b, _mul(_sub(c, b), w))))
    denom = 1.0 / (va + vb + vc)
    return _length(_sub(p, _add(_add(a, _mul(ab, vb * denom)), _mul(ac, vc * denom))))


@njit(cache=True)
def _pierces(p0: Vec, p1: Vec, a: Vec, b: Vec, c: Vec) -> bool:  # pragma: no cover - compiled
    n = _cross(_sub(b, a), _sub(c, a))
    s0, s1 = _dot(n, _sub(p0, a)), _dot(n, _sub(p1, a))
    if s0 * s1 > 0 or s0 == s1:
        return False
    x = _add(p0, _mul(_sub(p1, p0), s0 / (s0 - s1)))
    c1 = _dot(_cross(_sub(b, a), _sub(x, a)), n)
    c2 = _dot(_cross(_sub(c, b), _sub(x, b)), n)
    c3 = _dot(_cross(_sub(a, c), _sub(x, c)), n)
    return (c1 >= 0 and c2 >= 0 and c3 >= 0) or (c1 <= 0 and c2 <= 0 and c3 <= 0)


@njit(cache=True)
def segment_triangle(p0: Vec, p1: Vec, a: Vec, b: Vec, c: Vec) -> float:  # pragma: no cover - compiled
    """:func:`.tri_distance.segment_triangle_distance` of segment ``p0 p1`` and triangle ``a b c``."""
    flat = _is_degenerate(a, b, c)
    if not flat and _pierces(p0, p1, a, b, c):
        return 0.0
    edges = min(segment_distance(p0, p1, a, b), segment_distance(p0, p1, b, c), segment_distance(p0, p1, a, c))
    if flat:
        return edges
    return min(edges, point_triangle_distance(p0, a, b, c), point_triangle_distance(p1, a, b, c))


@njit(cache=True, inline="always")
def vec(arr: FloatArray) -> Vec:  # pragma: no cover - compiled
    """A row of three floats as a tuple."""
    return (arr[0], arr[1], arr[2])


@njit(cache=True)
def triangle_distance(tri1: FloatArray, tri2: FloatArray) -> float:  # pragma: no cover - compiled
    """:func:`.tri_distance.triangle_distance` of two (3, 3) vertex arrays."""
    t1 = (vec(tri1[0]), vec(tri1[1]), vec(tri1[2]))
    t2 = (vec(tri2[0]), vec(tri2[1]), vec(tri2[2]))
    best = math.inf
    for i in range(3):
        best = min(best, segment_triangle(t1[i], t1[(i + 1) % 3], t2[0], t2[1], t2[2]))
        best = min(best, segment_triangle(t2[i], t2[(i + 1) % 3], t1[0], t1[1], t1[2]))
        if best == 0.0:
            break
    return best


@njit(cache=True)
def segment_triangle_distance(p0: FloatArray, p1: FloatArray, tri: FloatArray) -> float:  # pragma: no cover
    """:func:`.tri_distance.segment_triangle_distance` on arrays."""
    return segment_triangle(vec(p0), vec(p1), vec(tri[0]), vec(tri[1]), vec(tri[2]))
