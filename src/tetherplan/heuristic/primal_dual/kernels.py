"""The two inner loops of the primal-dual event clock, compiled with numba.

:class:`tetherplan.heuristic.primal_dual.growth.VehicleGrowth` keeps, per vehicle, the
matrix ``tm`` of the times at which edges between components become tight (Algorithm
3, line 3: ``eps1 = (W_p c_ij - dual(i) - dual(j)) / (active(i) + active(j))``) and a
cached minimum per row.  These kernels do, element by element and in the same
floating-point operations, what the numpy expressions they replace did, so the events
and hence the plans are unchanged; they only avoid the ``|rows| x N`` temporaries and
the strided column writes that dominated the run time at n >= 400.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


@njit(cache=True)
def update_rows(
    tm: FloatArray,
    row_min: FloatArray,
    row_arg: IntArray,
    cost: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    idx: IntArray,
    same: BoolArray,
    act: float,
) -> None:  # pragma: no cover - compiled
    """Fresh tight times for the rows ``idx`` (all of activity ``act``); their columns become ``inf``.

    ``same[j]`` is true for the vertices of their component (no edge event inside it).
    Entry ``(i, j)``: slack ``W c_ij - alpha_i - alpha_j`` over the rate ``1 + a_j`` when
    ``i`` grows, else the slack itself when ``j`` grows and ``inf`` when neither does.
    """
    n_rows = tm.shape[0]
    inf = np.inf
    for r in range(n_rows):
        for q in range(idx.shape[0]):
            tm[r, idx[q]] = inf
    for q in range(idx.shape[0]):
        i = idx[q]
        best, arg = inf, 0
        for j in range(n_rows):
            if same[j]:
                tt = inf
            else:
                slack = weight * cost[i, j] - alpha[i] - alpha[j]
                if act > 0:
                    tt = slack * (1.0 / (1.0 + act_v[j]))
                elif act_v[j] > 0:
                    tt = slack + 0.0
                else:
                    tt = inf
            tm[i, j] = tt
            if tt < best:
                best, arg = tt, j
        row_min[i] = best
        row_arg[i] = arg


@njit(cache=True)
def next_edge(tm: FloatArray, row_min: FloatArray, row_arg: IntArray) -> tuple[float, int, int]:  # pragma: no cover
    """The least entry of ``tm`` (ties: lowest row, then lowest column) from the row cache.

    A cached row minimum is a lower bound on its row (entries only grow between rewrites
    of the row) and exact while ``tm[i, row_arg[i]]`` still equals it; the earliest row
    whose cache is exact holds the answer, and stale rows met first are recomputed.
    """
    n_rows = tm.shape[0]
    while True:
        i = 0
        for r in range(1, n_rows):
            if row_min[r] < row_min[i]:
                i = r
        j = row_arg[i]
        if tm[i, j] == row_min[i]:
            return row_min[i], i, j
        best, arg = np.inf, 0
        for c in range(n_rows):
            if tm[i, c] < best:
                best, arg = tm[i, c], c
        row_min[i] = best
        row_arg[i] = arg
