"""The next event of each vehicle: its cached tight times and two tournament trees (compiled).

:mod:`.loop` processes the events and calls this module after each to bring one vehicle's
next edge event (:func:`refresh_edge`) and bound event (:func:`refresh_bound`) up to date,
and to rewrite the tight times of a component whose duals changed (:func:`rewrite`; the
implicit matrix and its row cache are in :mod:`.kernels`).

Measured on W trials at n = 1000, m = 20 (about 20 000 events each), the loop spent its
time on ``O(N)`` work per event, not on the vehicles: the search over the ``m`` vehicles'
next events is ``O(m)`` and negligible.  Per event it recomputed 3.7 rows of tight times when
components changed, 2.7 stale cached rows, and scanned the row minima 3.7 times and the bound
gaps 1.9 times (0.55 us per scan of 1001 entries); where bound events deactivate components of
hundreds of targets, a trial recomputed up to 77 rows per event.  Hence (the rows, about
1 us per row of 1001 entries, stay the main cost):

* the first least row minimum and bound gap of a vehicle are read from a tournament tree
  kept beside the array, ``O(1)`` per query and ``O(log N)`` per changed entry, instead of a
  scan;
* a rewrite of many rows of one component reads only the columns that can be finite
  (:func:`.kernels.update_component`), a few hundred instead of ``N``;
* any other inactive row (a small rewrite, or a stale row met by :func:`next_edge`) reads
  only the active targets, listed per vehicle when activities have changed
  (:func:`.kernels.row_least_any`).

A tree over ``val`` (length ``N``) is an int array of ``2 P`` (``P`` the least power of two
``>= N``): leaf ``P + i`` is ``i`` (``-1`` past the end) and node ``k`` the winner of its
children ``2 k`` and ``2 k + 1``.  The left child's winner has the lower index, so keeping
it unless the right one is strictly less gives the first of equal entries, with
``-0.0 == 0.0``, as :func:`.kernels.first_min` does (no NaN); an all-``inf`` array gives 0.
Every value is computed as before, so the events, forests, duals and plans are identical.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .kernels import first_rows, row_least_any, tight_time, update_component

if TYPE_CHECKING:
    from .loop import LoopState

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BLOCK_ROWS = 4  # rewrites of at least this many rows list their columns first (update_component)


def tree_size(n: int) -> int:
    """The length ``2 P`` of a tree over ``n`` entries."""
    return 2 * (1 << max(n - 1, 0).bit_length())


@njit(cache=True)
def _winner(val: FloatArray, a: int, b: int) -> int:  # pragma: no cover - compiled
    """The winner of two subtrees' winners ``a < b`` (``-1``: an empty subtree)."""
    if b < 0:
        return a
    if a < 0:
        return b
    return b if val[b] < val[a] else a


@njit(cache=True)
def build(tree: IntArray, val: FloatArray) -> None:  # pragma: no cover - compiled
    """Fill ``tree`` for all of ``val``."""
    half = tree.shape[0] // 2
    for i in range(half):
        tree[half + i] = i if i < val.shape[0] else -1
    for k in range(half - 1, 0, -1):
        tree[k] = _winner(val, tree[2 * k], tree[2 * k + 1])


@njit(cache=True)
def update(tree: IntArray, val: FloatArray, i: int) -> None:  # pragma: no cover - compiled
    """Replay the matches on the path of entry ``i`` after ``val[i]`` changed."""
    k = (tree.shape[0] // 2 + i) >> 1
    while k >= 1:
        tree[k] = _winner(val, tree[2 * k], tree[2 * k + 1])
        k >>= 1


@njit(cache=True)
def update_many(tree: IntArray, val: FloatArray, idx: IntArray) -> None:  # pragma: no cover - compiled
    """:func:`update` for every entry of ``idx``."""
    for q in range(idx.shape[0]):
        update(tree, val, idx[q])


@njit(cache=True)
def first(tree: IntArray) -> int:  # pragma: no cover - compiled
    """The index of the first least entry (:func:`.kernels.first_min`'s ``argmin``)."""
    return tree[1]


@njit(cache=True)
def next_edge(
    row_min: FloatArray,
    row_arg: IntArray,
    tree: IntArray,
    wrow: IntArray,
    block: FloatArray,
    drow: FloatArray,
    dcol: FloatArray,
    weight: float,
    alpha: FloatArray,
    act_v: FloatArray,
    comp: IntArray,
    buf: FloatArray,
    active: IntArray,
    meta: IntArray,
) -> tuple[float, int, int]:  # pragma: no cover - compiled
    """:func:`.kernels.next_edge` with the first least row minimum read from ``tree`` (kept up to date here).

    A stale inactive row is recomputed from the active targets ``active`` (:func:`.kernels.row_least_any`).
    """
    while True:
        i = tree[1]
        j = row_arg[i]
        if tight_time(block, drow, dcol, weight, alpha, act_v, comp, wrow, i, j) == row_min[i]:
            return row_min[i], i, j
        row_min[i], row_arg[i] = row_least_any(
            block, drow, dcol, weight, alpha, act_v, comp, wrow, i, buf, active, meta
        )
        update(tree, row_min, i)


@njit(cache=True)
def start(s: LoopState) -> None:  # pragma: no cover - compiled
    """The first row minima, the trees and the first events."""
    m = s.comp.shape[0]
    for p in range(m):
        k = s.layer[p]
        g = s.group[k]
        first_rows(
            s.row_min[p],
            s.row_arg[p],
            s.cost[s.reps[g]],
            s.drow[k],
            s.dcol[k],
            s.weight[p],
            s.alpha[p],
            s.act_v[p],
            s.comp[p],
            s.wrow[p],
            s.ptr[g],
            s.idx,
            s.buf,
        )
        build(s.row_tree[p], s.row_min[p])
        build(s.gap_tree[p], s.gap[p])
    for p in range(m):
        refresh_edge(s, p)
        refresh_bound(s, p)


@njit(cache=True)
def refresh_edge(s: LoopState, p: int) -> None:  # pragma: no cover - compiled
    """The next edge event of vehicle ``p`` (``edge_t, edge_i, edge_j``), recomputing the stale rows met."""
    k = s.layer[p]
    block, drow, dcol = s.cost[s.reps[s.group[k]]], s.drow[k], s.dcol[k]
    tt, i, j = next_edge(
        s.row_min[p],
        s.row_arg[p],
        s.row_tree[p],
        s.wrow[p],
        block,
        drow,
        dcol,
        s.weight[p],
        s.alpha[p],
        s.act_v[p],
        s.comp[p],
        s.buf,
        s.active[p],
        s.active_meta[p],
    )
    s.edge_t[p] = tt
    s.edge_i[p] = i
    s.edge_j[p] = j


@njit(cache=True)
def refresh_bound(s: LoopState, p: int) -> None:  # pragma: no cover - compiled
    """The next bound event of vehicle ``p`` (``bound_t, bound_c``; none for the last vehicle)."""
    if p < 0 or p >= s.comp.shape[0] - 1:
        return
    c = first(s.gap_tree[p])
    s.bound_t[p] = s.gap[p, c]
    s.bound_c[p] = c


@njit(cache=True)
def rewrite(s: LoopState, p: int, rows: IntArray) -> None:  # pragma: no cover - compiled
    """Fresh tight times of the vertices ``rows`` of one component (their duals already updated).

    Small rewrites (the smaller part of most merges) are :func:`.kernels.update_rows`, an
    inactive row read from the active targets; from :data:`BLOCK_ROWS` rows on, listing the
    component's possible columns once pays off (:func:`.kernels.update_component`).
    """
    s.stamps[p] += 1
    k = s.layer[p]
    block, drow, dcol = s.cost[s.reps[s.group[k]]], s.drow[k], s.dcol[k]
    if rows.shape[0] < BLOCK_ROWS:  # kernels.update_rows, inactive rows from the active targets
        wrow = s.wrow[p]
        for q in range(rows.shape[0]):
            wrow[rows[q]] = s.stamps[p]
        for q in range(rows.shape[0]):
            i = rows[q]
            s.row_min[p, i], s.row_arg[p, i] = row_least_any(
                block,
                drow,
                dcol,
                s.weight[p],
                s.alpha[p],
                s.act_v[p],
                s.comp[p],
                wrow,
                i,
                s.buf,
                s.active[p],
                s.active_meta[p],
            )
    else:
        update_component(
            s.row_min[p],
            s.row_arg[p],
            s.wrow[p],
            s.stamps[p],
            block,
            drow,
            dcol,
            s.weight[p],
            s.alpha[p],
            s.act_v[p],
            s.comp[p],
            rows,
            s.buf,
            s.cols,
            s.work,
        )
    update_many(s.row_tree[p], s.row_min[p], rows)
