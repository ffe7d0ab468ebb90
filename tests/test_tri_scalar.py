"""The allocation-free distances (tri_scalar.py) are bit for bit those of tri_distance.py."""

from __future__ import annotations

import numpy as np

from tetherplan import tri_scalar
from tetherplan.heuristic.coordination import tri_distance


def _triangles(rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    one, two = rng.normal(size=(count, 3, 3)), rng.normal(size=(count, 3, 3))
    one[::4, 2] = one[::4, 0] + 0.5 * (one[::4, 1] - one[::4, 0])  # degenerate: a segment
    two[::5, 1] = two[::5, 2] = two[::5, 0]  # a point
    one[1::7, 0] = two[1::7, 1]  # a shared vertex
    two[2::11] = one[2::11] + 1e-9 * rng.normal(size=two[2::11].shape)  # nearly coincident
    return one, two


def test_triangle_distance_is_the_same_to_the_last_bit() -> None:
    one, two = _triangles(np.random.default_rng(3), 3000)
    for t1, t2 in zip(one, two, strict=True):
        assert tri_scalar.triangle_distance(t1, t2) == tri_distance.triangle_distance(t1, t2)


def test_segment_triangle_distance_is_the_same_to_the_last_bit() -> None:
    one, two = _triangles(np.random.default_rng(4), 3000)
    for t1, t2 in zip(one, two, strict=True):
        p0, p1 = t1[0], t1[1]
        assert tri_scalar.segment_triangle_distance(p0, p1, t2) == tri_distance.segment_triangle_distance(p0, p1, t2)
        assert tri_scalar.segment_triangle_distance(p0, p0, t2) == tri_distance.segment_triangle_distance(p0, p0, t2)
