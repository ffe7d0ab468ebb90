"""The inner loops of the primal-dual event clock, compiled with numba.

:mod:`tetherplan.heuristic.primal_dual.loop` finds, per vehicle, the next edge to become
tight (Algorithm 3, line 3: ``eps1 = (W_p c_ij - dual(i) - dual(j)) / (active(i) + active(j))``)
from a cached minimum per row of the matrix of tight times.  The first implementation
stored that matrix (``N x N`` per vehicle) and wrote ``inf`` into the columns of every
rewritten row; at n = 1000, m = 20 that memory traffic was most of the run time.  The
matrix is now implicit, entry for entry the same:

* each row rewrite gets a stamp ``wrow[i]``, larger than all before (0: never rewritten);
  entry ``(i, j)`` is ``inf`` while ``wrow[j] > wrow[i]`` (the column was retired) or while
  ``i`` and ``j`` share a component, and otherwise :func:`tight_time` of the current duals.
  That is the value the stored row held: a vertex's dual rate and offset change only when
  its rows are rewritten (the one exception in the code, both parts of a merge changing
  activity, needs an edge event between two inactive components, whose tight time is
  ``inf``), so a valid entry's inputs are those of the time its row was written; at the
  start ``(W c - 0 - 0) * (1 / 2) = W c / 2`` and ``W c``, Algorithm 2's values.
* a row's entries only grow between two rewrites of that row (columns retire), so its
  cached minimum is a lower bound, exact while the entry it points at still equals it.
  The earliest row whose cache is exact holds the event; stale rows met on the way are
  recomputed.  Same event (ties: lowest row, then lowest column) as ``argmin`` over the
  whole matrix, at ``O(N)`` instead of ``O(N^2)`` per event (:func:`next_edge`; the loop
  finds the earliest row from a tournament tree instead, :func:`.selection.next_edge`).
* a rewrite of many rows of one component reads only the columns that can be finite
  (:func:`update_component`), and an inactive row only the active targets
  (:func:`row_least_any`).
* the first row minima come from the few nearest targets of each row (:func:`nearest`,
  once per cost matrix), not from all ``N^2`` entries in every trial.

Every value is formed with the floating-point operations of the first implementation, in
the same order, so the events and hence the plans are unchanged.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def _cost(block: FloatArray, drow: FloatArray, dcol: FloatArray, i: int, j: int) -> float:  # pragma: no cover
    """``cost[i, j]`` of one vehicle: its targets' block, its depot row ``drow`` and column ``dcol``."""
    n = block.shape[0] - 1
    if i == n:
        return drow[j]
    if j == n:
        return dcol[i]
    return block[i, j]


@njit(cache=True)
def tight_time(
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    wrow: IntArray,
    i: int,
    j: int,
) -> float:  # pragma: no cover - compiled
    """Entry ``(i, j)`` of the tight-time matrix (module docstring).

    Slack ``W c_ij - alpha_i - alpha_j`` over the rate ``1 + a_j`` when ``i`` grows, else the
    slack itself when ``j`` grows and ``inf`` when neither does; ``inf`` inside a component
    and in retired columns.  The costs are ``block, drow, dcol`` (:func:`_cost`).
    """
    if wrow[j] > wrow[i] or comp[j] == comp[i]:
        return np.inf
    slack = weight * _cost(block, drow, dcol, i, j) - alpha[i] - alpha[j]
    if act_v[i] > 0:
        return slack * (1.0 / (1.0 + act_v[j]))
    if act_v[j] > 0:
        return slack + 0.0
    return np.inf


@njit(cache=True)
def first_min(buf: FloatArray) -> tuple[float, int]:  # pragma: no cover - compiled
    """``(min, argmin)`` of ``buf`` (no NaN; the first of equal entries, ``-0.0 == 0.0``), as a plain loop gives.

    The least value is found over the doubles' bits read as integers that order like the
    doubles (a loop the compiler vectorises, unlike a comparison of doubles with its index);
    a second loop returns the first entry equal to it (for a zero, of either sign).
    """
    bits = buf.view(np.int64)
    mask = np.int64(0x7FFFFFFFFFFFFFFF)
    low = mask
    for j in range(bits.shape[0]):
        b = bits[j]
        key = b ^ ((b >> 63) & mask)  # monotone in the double's value; -0.0 -> -1, 0.0 -> 0
        low = key if key < low else low
    if low == -1 or low == 0:
        for j in range(buf.shape[0]):
            if buf[j] == 0.0:
                return buf[j], j
    least = low ^ ((low >> 63) & mask)  # the map is its own inverse
    for j in range(bits.shape[0]):
        if bits[j] == least:
            return buf[j], j
    return np.inf, 0


@njit(cache=True)
def row_least(
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    wrow: IntArray,
    i: int,
    buf: FloatArray,
) -> tuple[float, int]:  # pragma: no cover - compiled
    """The least entry of row ``i`` and its column (the first of ties); ``buf`` (``N``) is work space.

    The entries go to a buffer in a loop without branches (which the compiler vectorises),
    then :func:`first_min`.  ``act_v`` is 0 or 1, so ``1 / (1 + act_v)`` is 0.5 or 1 exactly.
    """
    n_rows = comp.shape[0]
    n = n_rows - 1
    wi, ci, ai = wrow[i], comp[i], alpha[i]
    inf = np.inf
    crow = drow if i == n else block[i]
    if act_v[i] > 0:
        for j in range(n_rows):
            tt = (weight * crow[j] - ai - alpha[j]) * (0.5 if act_v[j] > 0 else 1.0)
            buf[j] = inf if (wrow[j] > wi) | (comp[j] == ci) else tt
    else:
        for j in range(n_rows):
            tt = (weight * crow[j] - ai - alpha[j]) + 0.0
            buf[j] = inf if (wrow[j] > wi) | (comp[j] == ci) | (act_v[j] <= 0) else tt
    if i != n:  # the depot column of this vehicle (the block's is another vehicle's)
        buf[n] = tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, n)
    return first_min(buf)


@njit(cache=True)
def active_columns(act_v: FloatArray, cols: IntArray, meta: IntArray) -> int:  # pragma: no cover - compiled
    """The number of active targets, listed ascending in ``cols``; relisted first when ``meta[1]`` says stale.

    ``meta[0]`` keeps the count; whoever changes ``act_v`` sets ``meta[1] = 1``.
    """
    if meta[1]:
        k = 0
        for j in range(act_v.shape[0] - 1):
            if act_v[j] > 0:
                cols[k] = j
                k += 1
        meta[0] = k
        meta[1] = 0
    return meta[0]


@njit(cache=True)
def row_least_inactive(
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    wrow: IntArray,
    i: int,
    buf: FloatArray,
    cols: IntArray,
    count: int,
) -> tuple[float, int]:  # pragma: no cover - compiled
    """:func:`row_least` of an inactive row ``i`` from the active targets ``cols[:count]`` (ascending).

    Only active columns are finite in an inactive row (the depot's, last, is read as
    :func:`row_least` reads it), so late in the loop, with few targets still growing, the
    row costs ``O(count)``.  Entry for entry :func:`row_least`'s expression; the first least
    column as :func:`first_min` keeps it; an all-``inf`` row gives column 0.
    """
    n = comp.shape[0] - 1
    wi, ci, ai = wrow[i], comp[i], alpha[i]
    inf = np.inf
    crow = drow if i == n else block[i]
    for q in range(count):
        j = cols[q]
        tt = (weight * crow[j] - ai - alpha[j]) + 0.0
        buf[q] = inf if (wrow[j] > wi) | (comp[j] == ci) else tt
    best, arg = inf, 0
    if count > 0:
        best, at = first_min(buf[:count])
        arg = cols[at]
    if i != n:
        e = tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, n)
        if e < best:
            best, arg = e, n
    if best == inf:
        arg = 0
    return best, arg


@njit(cache=True)
def row_least_any(
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    wrow: IntArray,
    i: int,
    buf: FloatArray,
    cols: IntArray,
    meta: IntArray,
) -> tuple[float, int]:  # pragma: no cover - compiled
    """:func:`row_least`; from the active targets (:func:`active_columns`) when ``i`` is inactive and few grow."""
    if act_v[i] <= 0:
        count = active_columns(act_v, cols, meta)
        if 4 * count <= 3 * (comp.shape[0] - 1):  # a gathered entry costs about 1.4 full-row entries
            return row_least_inactive(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, buf, cols, count)
    return row_least(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, buf)


@njit(cache=True)
def update_rows(
    row_min: FloatArray,
    row_arg: IntArray,
    wrow: IntArray,
    stamp: int,
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    idx: IntArray,
    buf: FloatArray,
) -> None:  # pragma: no cover - compiled
    """Rewrite the rows ``idx`` (one component, duals already updated) with ``stamp``, larger than any before.

    The new stamp retires the columns ``idx`` in every older row; the rows get their exact minima.
    """
    for q in range(idx.shape[0]):
        wrow[idx[q]] = stamp
    for q in range(idx.shape[0]):
        i = idx[q]
        row_min[i], row_arg[i] = row_least(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, buf)


@njit(cache=True)
def update_component(
    row_min: FloatArray,
    row_arg: IntArray,
    wrow: IntArray,
    stamp: int,
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    idx: IntArray,
    buf: FloatArray,
    cols: IntArray,
    work: FloatArray,
) -> None:  # pragma: no cover - compiled
    """:func:`update_rows` for many rows of one component, reading only the columns that can be finite.

    The fresh rows share their mask: the new stamp retires none of their columns, their own
    component's columns are ``inf``, and an inactive row sees only active columns.  Those
    columns are listed once, ascending, in ``cols`` (with their duals and rates in ``work``,
    ``(2, N)``), and each row evaluates them alone: ``O(|rows| (N - |C|))`` instead of
    ``O(|rows| N)``, where a bound event deactivates a component of hundreds of targets.
    Entry for entry the expression of :func:`row_least`, and the first least column as
    :func:`first_min` keeps it, so the row minima are identical.  A row of another component or
    activity (none in the loop) falls back to :func:`row_least`.
    """
    size = comp.shape[0]
    n = size - 1
    for q in range(idx.shape[0]):
        wrow[idx[q]] = stamp
    if idx.shape[0] == 0:
        return
    ci, ai0 = comp[idx[0]], act_v[idx[0]]
    active = ai0 > 0
    col_alpha, col_rate = work[0], work[1]
    nj = 0
    for j in range(n):  # the targets; the depot column (the vehicle's own costs) comes last, below
        if comp[j] != ci and (active or act_v[j] > 0):
            cols[nj] = j
            col_alpha[nj] = alpha[j]
            col_rate[nj] = 0.5 if act_v[j] > 0 else 1.0
            nj += 1
    dense = 4 * nj > 3 * n  # a gathered entry costs about 1.4 full-row entries (measured)
    for q in range(idx.shape[0]):
        i = idx[q]
        if dense or comp[i] != ci or act_v[i] != ai0:
            row_min[i], row_arg[i] = row_least(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, buf)
            continue
        crow = drow if i == n else block[i]
        ai = alpha[i]
        if active:
            for k in range(nj):
                buf[k] = (weight * crow[cols[k]] - ai - col_alpha[k]) * col_rate[k]
        else:
            for k in range(nj):
                buf[k] = (weight * crow[cols[k]] - ai - col_alpha[k]) + 0.0
        best, arg = np.inf, 0
        if nj > 0:
            best, at = first_min(buf[:nj])
            arg = cols[at]
        if i != n:  # the depot column, last: it wins only when strictly less (first of ties)
            e = tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, n)
            if e < best:
                best, arg = e, n
        if best == np.inf:
            arg = 0  # an all-inf row: first_min's column 0
        row_min[i], row_arg[i] = best, arg


@njit(cache=True)
def next_edge(
    row_min: FloatArray,
    row_arg: IntArray,
    wrow: IntArray,
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    buf: FloatArray,
) -> tuple[float, int, int]:  # pragma: no cover - compiled
    """The least entry of the tight-time matrix (ties: lowest row, then lowest column) from the row cache.

    Scans ``row_min`` for the earliest row; :func:`.selection.next_edge` is the same search
    with a tournament tree, which the loop uses.
    """
    while True:
        i = first_min(row_min)[1]
        j = row_arg[i]
        if tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, j) == row_min[i]:
            return row_min[i], i, j
        row_min[i], row_arg[i] = row_least(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, buf)


@njit(cache=True)
def same_block(a: FloatArray, b: FloatArray) -> bool:  # pragma: no cover - compiled
    """Whether the targets' blocks (all but the last row and column) of ``a`` and ``b`` are equal."""
    n = a.shape[0] - 1
    for i in range(n):
        for j in range(n):
            if a[i, j] != b[i, j]:
                return False
    return True


@njit(cache=True)
def nearest(cost: FloatArray, reps: IntArray) -> tuple[IntArray, IntArray]:  # pragma: no cover - compiled
    """Per target row ``i`` of the blocks ``cost[reps[g]]``: the targets ``j != i`` within ``1e-9`` of its least cost.

    Returned as ``(ptr, idx)``: the candidates of row ``i`` of block ``g`` are
    ``idx[ptr[g, i] : ptr[g, i + 1]]``, ascending.  Rounding is monotone, so the start value
    ``(W c - 0 - 0) / 2`` is least at one of them for every ``W > 0``, and :func:`first_rows`
    needs to look at no other target.
    """
    G, N = reps.shape[0], cost.shape[1]
    n = N - 1
    ptr = np.zeros((G, n + 1), dtype=np.int64)
    low = np.empty((G, n))
    total = 0
    for g in range(G):
        c = cost[reps[g]]
        for i in range(n):
            best = np.inf
            for j in range(n):
                if j != i and c[i, j] < best:
                    best = c[i, j]
            low[g, i] = best * (1.0 + 1e-9)
            for j in range(n):
                if j != i and c[i, j] <= low[g, i]:
                    total += 1
            ptr[g, i + 1] = total
    idx = np.empty(total, dtype=np.int64)
    at = 0
    for g in range(G):
        c = cost[reps[g]]
        for i in range(n):
            for j in range(n):
                if j != i and c[i, j] <= low[g, i]:
                    idx[at] = j
                    at += 1
    return ptr, idx


@njit(cache=True)
def first_rows(
    row_min: FloatArray,
    row_arg: IntArray,
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    wrow: IntArray,
    ptr: IntArray,
    idx: IntArray,
    buf: FloatArray,
) -> None:  # pragma: no cover - compiled
    """The row minima at the start (singletons, no row rewritten), from the candidates of :func:`nearest`.

    ``ptr`` is the row of one block (``n + 1`` entries).  Among the targets the start value
    is a monotone function of the cost, so its least (first of ties) is a candidate; the
    depot column ``n`` (the last) is the only other entry that can be least.  The depot's
    own row is scanned in full.
    """
    n = comp.shape[0] - 1
    for i in range(n):
        best, arg = np.inf, 0
        for q in range(ptr[i], ptr[i + 1]):
            e = tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, idx[q])
            if e < best:
                best, arg = e, idx[q]
        e = tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, n)
        if e < best:
            best, arg = e, n
        row_min[i] = best
        row_arg[i] = arg
    row_min[n], row_arg[n] = row_least(block, drow, dcol, weight, alpha, act_v, comp, wrow, n, buf)
