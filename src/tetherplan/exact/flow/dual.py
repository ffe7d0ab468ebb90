"""A lower bound on the edge LP recomputed from any row dual vector (weak duality, no solver trusted).

For ``min c x`` subject to ``lo_r <= a_r x <= hi_r`` and ``l <= x <= u`` (all of ``l, u`` finite
here), every vector ``y`` gives, for every ``x`` in the LP's feasible set,

    c x = y (A x) + (c - A^T y) x >= sum_r (y_r lo_r if y_r > 0 else y_r hi_r)
                                      + sum_j min(d_j l_j, d_j u_j),     d = c - A^T y,

after setting to 0 every ``y_r`` whose sign points at an infinite side.  So the value is a lower
bound on the LP with these rows whatever HiGHS's status, tolerances or time limit: only the
floating-point sums here are trusted.  Every feasible plan is such an ``x`` (``models/flow_bound.md``),
so the value is a lower bound on the makespan.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .model import FlowModel

FloatArray = NDArray[np.float64]


def dual_bound(model: FlowModel, row_dual: FloatArray) -> float:
    """The weak-duality bound of ``model`` from ``row_dual`` (one value per row, HiGHS's signs:
    ``d = c - A^T y``, ``y_r >= 0`` pushes against the row's lower side)."""
    y = np.asarray(row_dual, dtype=float).copy()
    lo = np.asarray(model.row_lo)
    hi = np.asarray(model.row_hi)
    y[(y > 0) & ~np.isfinite(lo)] = 0.0
    y[(y < 0) & ~np.isfinite(hi)] = 0.0
    rows = float(np.where(y > 0, y * np.where(np.isfinite(lo), lo, 0.0), y * np.where(np.isfinite(hi), hi, 0.0)).sum())
    d = model.cost.copy()
    for r in np.flatnonzero(y):
        d[model.row_idx[r]] -= y[r] * model.row_val[r]  # a row names each column once
    cols = float(np.minimum(d * model.lower, d * model.upper).sum())
    return rows + cols
