"""Cheapest insertion of one target into every route at once, compiled, for route modification.

Route modification (:mod:`.move`) prices a candidate target at its cheapest position in
every other vehicle's route; one call here does what
:func:`tetherplan.tours.cheapest_position` does for each route in turn, with the same
arithmetic (``c[a, t] + c[t, b] - c[a, b]`` per position) and the same tie rule (the
first position of the least added cost), so the positions and costs are identical.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.typed import List
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def cheapest_positions(
    costs: List, flat: IntArray, offsets: IntArray, depot: int, target: int, skip: int
) -> tuple[IntArray, FloatArray]:  # pragma: no cover - compiled
    """Per vehicle ``k != skip``: the cheapest position of ``target`` in its route and the added cost.

    ``flat[offsets[k]:offsets[k + 1]]`` is vehicle ``k``'s route and ``costs[k]`` its cost
    matrix (index ``depot`` is its depot); row ``skip`` of the answer is left at (0, inf).
    """
    m = offsets.shape[0] - 1
    pos = np.zeros(m, dtype=np.int64)
    added = np.full(m, np.inf)
    for k in range(m):
        if k == skip:
            continue
        c = costs[k]
        lo, length = offsets[k], offsets[k + 1] - offsets[k]
        best, at = np.inf, 0
        for p in range(length + 1):
            a = depot if p == 0 else flat[lo + p - 1]
            b = depot if p == length else flat[lo + p]
            value = c[a, target] + c[target, b] - c[a, b]
            if value < best or p == 0:  # np.argmin: the first of equal minima
                best, at = value, p
        pos[k], added[k] = at, best
    return pos, added
