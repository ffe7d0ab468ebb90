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
from numpy.typing import NDArray

from ...instance import Instance
from .tri_distance import last_conflict, segment_triangle_distance, triangle_distance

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

    def last_conflict(self, k1: int, leg: tuple[int, int], k2: int, others: FloatArray, lowest: int = 0) -> int:
        """The highest ``c >= lowest`` with ``legs_conflict(k1, *leg, k2, ...)`` for the leg of ``others[c]``, or -1.

        ``others`` holds vehicle ``k2``'s cable planes (:meth:`triangles`); the scan runs from
        the end and stops at the first conflict, in one compiled call.
        """
        self.tests += 1
        return int(last_conflict(self.triangles(k1, [leg])[0], others, lowest, self.threshold))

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
