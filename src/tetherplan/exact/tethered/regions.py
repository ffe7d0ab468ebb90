"""Tether regions and their conflicts, precomputed for the time-indexed tethered MILP.

While vehicle ``k`` flies a leg ``a -> b`` its tether stays inside the triangle
``(d_k, p_a, p_b)`` (the paper's cable plane ``CP_k``, models/tethers.md, 'Cable planes'); while it waits
(or serves) at ``a`` it is the segment ``(d_k, p_a)``; resting at home it is the
point ``d_k``.  A leg from or to the depot sweeps the segment ``(d_k, p_i)`` (the
vehicle moves along its own tether), so it shares the region of waiting at ``i``.

Regions of vehicle ``k`` are numbered

- ``0``: the rest point ``d_k``;
- ``1 + i``: the segment ``(d_k, p_i)``, target ``i``;
- ``1 + n + e``: the triangle ``(d_k, p_i, p_j)`` of the ``e``-th target pair ``i < j``.

Two regions of different vehicles *conflict* when their distance is at most the
clearance plus a small tolerance: a plan in which they are never occupied at
the same time keeps the tethers farther apart than the clearance (see
``models/tethered.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ... import tri_scalar
from ...instance import Instance

FloatArray = NDArray[np.float64]
CONFLICT_TOL = 1e-7  # relative to the instance scale: a margin above the checker's 1e-9


def target_pairs(n: int) -> list[tuple[int, int]]:
    """Unordered target pairs ``(i, j)``, ``i < j``, in the order of their triangle regions."""
    return [(i, j) for i in range(n) for j in range(i + 1, n)]


def n_regions(n: int) -> int:
    """Regions per vehicle: the rest point, ``n`` segments and ``n (n - 1) / 2`` triangles."""
    return 1 + n + n * (n - 1) // 2


def segment_region(i: int) -> int:
    """Region of waiting at target ``i`` (and of the depot legs to and from it)."""
    return 1 + i


def leg_region(n: int, a: int, b: int) -> int:
    """Region of a leg between nodes ``a`` and ``b`` (``n`` = the depot, either end)."""
    if a == n and b == n:
        return 0
    if a == n or b == n:
        return segment_region(b if a == n else a)
    i, j = (a, b) if a < b else (b, a)
    # index of (i, j) in target_pairs(n)
    e = i * n - i * (i + 1) // 2 + (j - i - 1)
    return 1 + n + e


def region_triangles(instance: Instance, k: int) -> FloatArray:
    """The regions of vehicle ``k`` as (possibly degenerate) triangles, shape ``(R, 3, 3)``."""
    d = instance.depots[k]
    p = instance.targets
    tris = [np.array([d, d, d])]
    tris += [np.array([d, d, p[i]]) for i in range(instance.n)]
    tris += [np.array([d, p[i], p[j]]) for i, j in target_pairs(instance.n)]
    return np.array(tris, dtype=float)


@dataclass(frozen=True)
class ConflictTable:
    """Which regions of two vehicles conflict.

    Attributes
    ----------
    pairs : dict
        ``pairs[(k, j)]`` for ``k < j``: boolean matrix ``(R, R)``, entry ``[r, q]`` true when
        region ``r`` of ``k`` and region ``q`` of ``j`` come within the clearance.
    distance : dict
        The region distances behind ``pairs`` (same keys).
    threshold : float
        Distances at most this conflict: clearance plus the tolerance.
    """

    pairs: dict[tuple[int, int], NDArray[np.bool_]]
    distance: dict[tuple[int, int], FloatArray]
    threshold: float

    def conflicts(self, k: int, r: int, j: int) -> NDArray[np.int64]:
        """Regions of vehicle ``j`` that conflict with region ``r`` of vehicle ``k``."""
        if k < j:
            return np.flatnonzero(self.pairs[(k, j)][r])
        return np.flatnonzero(self.pairs[(j, k)][:, r])

    def count(self) -> int:
        """Number of conflicting region pairs over all vehicle pairs."""
        return int(sum(int(mat.sum()) for mat in self.pairs.values()))


@njit(cache=True)
def _distances(
    one: FloatArray, two: FloatArray, rows: NDArray[np.int64], cols: NDArray[np.int64], out: FloatArray
) -> None:  # pragma: no cover - compiled
    """``out[r, q]`` = the distance of triangle ``one[r]`` and ``two[q]`` for each listed pair."""
    for e in range(len(rows)):
        r, q = rows[e], cols[e]
        out[r, q] = tri_scalar.triangle_distance(one[r], two[q])


def conflict_table(instance: Instance, tol: float = CONFLICT_TOL) -> ConflictTable:
    """Distances between every region of every pair of vehicles, and which of them conflict.

    Bounding boxes farther apart than the threshold skip the exact distance
    (:func:`tetherplan.tri_scalar.triangle_distance`, the compiled port of
    :func:`tetherplan.geometry.triangle_distance`, which handles degenerate triangles).
    The port agrees with the reference up to the rounding of dot products, far below the
    margin ``tol`` that a conflict adds to the clearance (``models/tethered.md``).
    """
    scale = instance.scale
    threshold = instance.clearance + tol * scale
    tris = [region_triangles(instance, k) for k in range(instance.m)]
    lo = [t.min(axis=1) for t in tris]
    hi = [t.max(axis=1) for t in tris]
    pairs: dict[tuple[int, int], NDArray[np.bool_]] = {}
    dists: dict[tuple[int, int], FloatArray] = {}
    for k in range(instance.m):
        for j in range(k + 1, instance.m):
            apart = np.maximum(lo[j][None, :, :] - hi[k][:, None, :], lo[k][:, None, :] - hi[j][None, :, :])
            gap = np.maximum(0.0, apart)
            box = np.linalg.norm(gap, axis=2)
            dist = box.copy()
            rows, cols = np.nonzero(box <= threshold)
            _distances(tris[k], tris[j], rows.astype(np.int64), cols.astype(np.int64), dist)
            pairs[(k, j)] = dist <= threshold
            dists[(k, j)] = dist
    return ConflictTable(pairs, dists, threshold)
