"""Cable planes of scheduled legs and a cache of which pairs of them conflict.

While vehicle ``k`` flies from node ``a`` to node ``b`` its tether sweeps the
triangle ``CP_k = (d_k, a, b)`` (paper, Algorithm 5 notation); while it waits at
``a`` it is the segment ``(d_k, a)``, an edge of the adjacent triangles.  Two
vehicles whose triangles stay farther apart than the clearance can never
entangle while they fly those legs (models/tethers.md, 'The sound planning rule'), whatever
their timing.  Algorithms 6 and 7 ask this question many times about the same
legs, so answers are cached by (vehicle, from node, to node).

:meth:`CablePlanes.last_conflict` answers "which is the last of these legs of another
vehicle that this leg may entangle with?" by a scan from the end that stops at the
first conflict; pairs are filtered by their bounding boxes and the rest get the exact
distance, in one compiled call
(:mod:`.tri_distance`, a numba port of :func:`tetherplan.geometry.triangle_distance`,
which every test here uses), with the answers of :meth:`CablePlanes.legs_conflict`.
"""

from __future__ import annotations

import numpy as np
from numba import types
from numba.typed import Dict
from numpy.typing import NDArray

from ...instance import Instance
from ...tri_scalar import segment_triangle_distance
from .schedule import Schedule
from .tri_distance import _ID_SPAN, last_conflict, reach_down, reach_down_memo, segment_meets_any, triangle_distance

FloatArray = NDArray[np.float64]
DEPOT = -1  # node id of a vehicle's own depot


def _leg(k: int, a: int, b: int) -> tuple[int, int, int]:
    """Cache key of vehicle ``k``'s leg between ``a`` and ``b``; a leg's triangle does not depend on its direction."""
    return (k, a, b) if a <= b else (k, b, a)


class CablePlanes:
    """Conflict tests between cable planes (triangles) and tether segments, cached."""

    def __init__(self, instance: Instance) -> None:
        self.instance = instance
        scale = instance.scale
        # a planner is conservative: treat "almost touching" as touching
        self.threshold = instance.clearance + 1e-9 * scale
        self._tri: dict[tuple[int, int, int], FloatArray] = {}
        self._box: dict[tuple[int, int, int], tuple[FloatArray, FloatArray]] = {}
        self._cache: dict[tuple[int, ...], bool] = {}
        self._routes: list[dict[tuple[int, ...], FloatArray]] = [{} for _ in range(instance.m)]
        self._ids: list[dict[tuple[int, ...], np.ndarray]] = [{} for _ in range(instance.m)]
        # the answers of the compiled scans, by leg ids (vehicle, lower node, upper node)
        self._span = instance.n + 1
        self._memo = Dict.empty(key_type=types.int64, value_type=types.int8)
        self._use_memo = instance.m * self._span * self._span < int(_ID_SPAN)
        self.tests = 0

    def point(self, k: int, node: int) -> FloatArray:
        return self.instance.depots[k] if node == DEPOT else self.instance.targets[node]

    def triangle(self, k: int, a: int, b: int) -> FloatArray:
        key = (k, a, b)
        tri = self._tri.get(key)
        if tri is None:
            tri = np.array([self.instance.depots[k], self.point(k, a), self.point(k, b)])
            self._tri[key] = tri
            self._box[key] = (tri.min(axis=0), tri.max(axis=0))
        return tri

    def _far(self, key1: tuple[int, int, int], key2: tuple[int, int, int]) -> bool:
        lo1, hi1 = self._box[key1]
        lo2, hi2 = self._box[key2]
        gap = np.maximum(0.0, np.maximum(lo2 - hi1, lo1 - hi2))
        return float(np.linalg.norm(gap)) > self.threshold

    def legs_conflict(self, k1: int, a1: int, b1: int, k2: int, a2: int, b2: int) -> bool:
        """Whether leg ``a1 -> b1`` of vehicle ``k1`` and leg ``a2 -> b2`` of ``k2`` may entangle."""
        e1, e2 = _leg(k1, a1, b1), _leg(k2, a2, b2)
        key = (*e1, *e2) if e1 <= e2 else (*e2, *e1)
        hit = self._cache.get(key)
        if hit is None:
            t1, t2 = self.triangle(*e1), self.triangle(*e2)
            hit = False if self._far(e1, e2) else triangle_distance(t1, t2) <= self.threshold
            self._cache[key] = hit
            self.tests += 1
        return hit

    def triangles(self, k: int, legs: list[tuple[int, int]]) -> FloatArray:
        """The cable planes ``(d_k, a, b)`` of vehicle ``k``'s legs, shape ``(len(legs), 3, 3)``."""
        inst = self.instance
        out = np.empty((len(legs), 3, 3))
        out[:, 0] = inst.depots[k]
        for r, (a, b) in enumerate(legs):
            a, b = min(a, b), max(a, b)  # the vertex order of triangle(*_leg(k, a, b))
            out[r, 1] = inst.depots[k] if a == DEPOT else inst.targets[a]
            out[r, 2] = inst.depots[k] if b == DEPOT else inst.targets[b]
        return out

    def route_triangles(self, k: int, route: list[int]) -> FloatArray:
        """:meth:`triangles` of every leg of vehicle ``k`` flying ``route`` (depot to depot), cached by route.

        The same arrays as ``triangles(k, legs)`` (the vertices are copied, not computed);
        callers must not write to them.
        """
        key = tuple(route)
        tris = self._routes[k].get(key)
        if tris is None:
            inst = self.instance
            pts = np.vstack([inst.targets, inst.depots[k : k + 1]])  # the last row stands for DEPOT
            ids = np.array([DEPOT, *route, DEPOT], dtype=np.int64)
            a, b = np.minimum(ids[:-1], ids[1:]), np.maximum(ids[:-1], ids[1:])
            tris = np.empty((len(a), 3, 3))
            tris[:, 0] = inst.depots[k]
            tris[:, 1] = pts[a]  # DEPOT = -1 indexes the last row
            tris[:, 2] = pts[b]
            self._routes[k][key] = tris
        return tris

    def leg_ids(self, k: int, route: list[int]) -> np.ndarray:
        """An id per leg of :meth:`route_triangles` (vehicle, lower node, upper node), cached by route."""
        key = tuple(route)
        ids = self._ids[k].get(key)
        if ids is None:
            nodes = np.array([DEPOT, *route, DEPOT], dtype=np.int64) + 1
            a, b = np.minimum(nodes[:-1], nodes[1:]), np.maximum(nodes[:-1], nodes[1:])
            ids = (k * self._span + a) * self._span + b
            self._ids[k][key] = ids
        return ids

    def yield_scan(self, y: int, p: int, at_p: int, p_legs: int, schedule: Schedule) -> tuple:
        """What :meth:`reach_down` needs for yielding vehicle ``y`` and passing ``p`` (p's legs ``at_p ..``)."""
        y_tris = self.route_triangles(y, schedule.routes[y])
        ahead = self.route_triangles(p, schedule.routes[p])[at_p:p_legs]
        home = self.triangles(p, [(DEPOT, DEPOT)])
        if not self._use_memo:
            return (y_tris, ahead, home)
        y_ids = self.leg_ids(y, schedule.routes[y])
        ahead_ids = self.leg_ids(p, schedule.routes[p])[at_p:p_legs]
        return (y_tris, y_ids, ahead, ahead_ids, home[0], np.int64(p * self._span * self._span))

    def reach_down(self, scan: tuple, high: int, low: int, reach: int) -> int:
        """Time scheduling's scan (:func:`.tri_distance.reach_down`) on :meth:`yield_scan`'s legs.

        For y's legs ``high`` down to ``low`` in turn: -2 as soon as one meets p's resting
        tether at home, else ``reach`` raised to the last of p's legs ahead the leg meets.
        Each pair's answer is remembered by leg ids, so scans of unchanged legs cost a look-up.
        """
        self.tests += 2 * max(0, high - low + 1)
        if len(scan) == 3:
            y_tris, ahead, home = scan
            return int(reach_down(y_tris, high, low, ahead, home, reach, self.threshold))
        y_tris, y_ids, ahead, ahead_ids, home, home_id = scan
        return int(
            reach_down_memo(
                y_tris, y_ids, high, low, ahead, ahead_ids, home, home_id, reach, self.threshold, self._memo
            )
        )

    def last_conflict(self, k1: int, leg: tuple[int, int], k2: int, others: FloatArray, lowest: int = 0) -> int:
        """The highest ``c >= lowest`` with ``legs_conflict(k1, *leg, k2, ...)`` for the leg of ``others[c]``, or -1.

        ``others`` holds vehicle ``k2``'s cable planes (:meth:`triangles`); the scan runs from
        the end and stops at the first conflict, in one compiled call.
        """
        self.tests += 1
        return int(last_conflict(self.triangles(k1, [leg])[0], others, lowest, self.threshold))

    def tether_meets_route(self, k1: int, node: int, k2: int, route: list[int], legs: list[int]) -> bool:
        """Whether :meth:`tether_conflicts_leg` holds for any leg ``legs`` of vehicle ``k2`` flying ``route``.

        One compiled scan (:func:`.tri_distance.segment_meets_any`); the per-leg cached test
        where that scan cannot decide a box test the way :meth:`_far` does.
        """
        if not legs:
            return False
        tris = self.route_triangles(k2, route)
        found = segment_meets_any(
            self.instance.depots[k1], self.point(k1, node), tris, np.array(legs, dtype=np.int64), self.threshold
        )
        if found >= 0:
            return bool(found)
        ids = [DEPOT, *route, DEPOT]
        return any(self.tether_conflicts_leg(k1, node, k2, ids[lp], ids[lp + 1]) for lp in legs)

    def tether_conflicts_leg(self, k1: int, node: int, k2: int, a2: int, b2: int) -> bool:
        """Whether vehicle ``k1`` waiting at ``node`` may touch vehicle ``k2`` flying ``a2 -> b2``."""
        e2 = _leg(k2, a2, b2)
        key = (k1, node, node, *e2, 1)
        hit = self._cache.get(key)
        if hit is None:
            self.triangle(k1, node, node)
            tri = self.triangle(*e2)
            p0, p1 = self.instance.depots[k1], self.point(k1, node)
            hit = False if self._far((k1, node, node), e2) else segment_triangle_distance(p0, p1, tri) <= self.threshold
            self._cache[key] = hit
            self.tests += 1
        return hit
