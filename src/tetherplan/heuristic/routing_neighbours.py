"""Local search for long tours: 2-opt and Or-opt over neighbour lists with don't-look bits.

The best-improvement scans of :mod:`.routing_moves` cost ``O(L^2)`` per move, and a descent
from a kicked tour re-scans everything for a handful of moves: at ``L`` = 333 (n = 1000,
m = 3) that was 27 ms per descent and 87 % of ``relaxed`` (``results/scale_profile.md``).
Here the moves follow Bentley ("Fast algorithms for geometric traveling salesman problems",
1992) and Johnson & McGeoch ("The traveling salesman problem: a case study in local
optimization", 1997):

* a move must join a node to one of its ``K`` nearest nodes (``neigh``, sorted by cost), and a
  scan stops at the first neighbour that is no closer than the edge it would replace (the
  gain criterion: an improving 2-opt move shortens the edge at one of its endpoints);
* nodes sit in a queue (the don't-look bits): a node whose scan finds nothing leaves it, the
  endpoints of every edge a move changes rejoin it, so a descent after a double-bridge kick
  examines the nodes near the kick only;
* the first improving move found is applied (2-opt by reversing the shorter side of the
  cycle, Or-opt by rebuilding the array), with ``pos`` kept as the inverse of ``tour``.

The tour is a cycle of local indices ``0 .. L-1`` (the depot is one of them; the caller
rotates it back to the front).  ``cost`` must be symmetric.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True, nogil=True)
def sub_matrix(cost: FloatArray, nodes: IntArray) -> FloatArray:  # pragma: no cover - compiled
    """``cost[np.ix_(nodes, nodes)]``, gathered row by row: a tour's block of a large matrix.

    The min-max search builds this block after every move on both routes it changed; numpy's
    fancy indexing took several times longer for the same copy.
    """
    size = nodes.shape[0]
    out = np.empty((size, size), dtype=np.float64)
    for a in range(size):
        row = cost[nodes[a]]
        for b in range(size):
            out[a, b] = row[nodes[b]]
    return out


@njit(cache=True, nogil=True)
def _nearest_in_row(cost: FloatArray, v: int, k: int, out: IntArray, keys: FloatArray) -> None:  # pragma: no cover
    """Row ``v`` of :func:`neighbour_lists`: the ``k`` nearest other nodes, nearest first, ties by index."""
    filled = 0
    for u in range(cost.shape[0]):
        if u == v:
            continue
        c = cost[v, u]
        if filled == k and c >= keys[k - 1]:
            continue
        at = filled if filled < k else k - 1
        while at > 0 and keys[at - 1] > c:
            if at < k:
                keys[at] = keys[at - 1]
                out[v, at] = out[v, at - 1]
            at -= 1
        keys[at] = c
        out[v, at] = u
        if filled < k:
            filled += 1


@njit(cache=True, nogil=True)
def tour_neighbour_lists(
    full: FloatArray, cost: FloatArray, nodes: IntArray, near: IntArray, k: int
) -> IntArray:  # pragma: no cover - compiled
    """:func:`neighbour_lists` of ``cost``, the block of ``full`` on ``nodes``, read off global lists.

    ``near[v]`` (``v`` below ``near.shape[0]``: the targets) are :func:`neighbour_lists` rows
    of ``full`` restricted to those nodes.  ``nodes[0]`` is the depot; the others must be
    distinct and covered by ``near`` (if one is not, the lists are computed in full).

    For local node ``a``, the members of ``near[nodes[a]]`` in the tour, with local node 0
    (the depot, which ``near`` does not cover) added, are sorted by (cost, local index); if
    the ``k``-th of them costs less than the last entry of ``near[nodes[a]]``, every tour
    node at most as far is among them and the first ``k`` are the exact row.  Otherwise (and
    for the depot) the row is scanned in full.  So the result is :func:`neighbour_lists`
    ``(cost, k)`` exactly, in ``O(L k)`` for most rows instead of ``O(L^2)``.
    """
    size = nodes.shape[0]
    for a in range(1, size):
        if nodes[a] >= near.shape[0]:  # a node past the depot that near does not cover
            return neighbour_lists(cost, k)
    local = np.full(full.shape[0], -1, dtype=np.int64)  # a node of full -> its index in nodes
    for a in range(size):
        local[nodes[a]] = a
    k = min(k, size - 1)
    out = np.empty((size, k), dtype=np.int64)
    keys = np.empty(k, dtype=np.float64)
    width = near.shape[1]
    cand = np.empty(width + 1, dtype=np.int64)
    cand_cost = np.empty(width + 1, dtype=np.float64)
    for a in range(size):
        v = nodes[a]
        if a == 0 or width == 0:  # the depot, or no global lists
            _nearest_in_row(cost, a, k, out, keys)
            continue
        count = 0
        for c in range(width + 1):
            b = 0 if c == width else local[near[v, c]]  # the depot last
            if b <= 0 and c < width:
                continue
            ce = cost[a, b]
            at = count  # insertion by (cost, local index)
            while at > 0 and (cand_cost[at - 1] > ce or (cand_cost[at - 1] == ce and cand[at - 1] > b)):
                cand[at] = cand[at - 1]
                cand_cost[at] = cand_cost[at - 1]
                at -= 1
            cand[at] = b
            cand_cost[at] = ce
            count += 1
        # every node nearer to v than the far end of its global list is in that list
        if count >= k and cand_cost[k - 1] < full[v, near[v, width - 1]]:
            for j in range(k):
                out[a, j] = cand[j]
        else:
            _nearest_in_row(cost, a, k, out, keys)
    return out


@njit(cache=True, nogil=True)  # routes are polished on threads (primal_dual/solve.py)
def neighbour_lists(cost: FloatArray, k: int) -> IntArray:  # pragma: no cover - compiled
    """The ``k`` nearest other nodes of every node, nearest first (ties: lower index first).

    One pass per row keeping the ``k`` best by insertion: ``O(L^2 k)`` at worst, but the
    long-tour search calls it after every re-route, where ``argpartition`` on the ``L x L``
    block cost more than the descents themselves.
    """
    size = cost.shape[0]
    k = min(k, size - 1)
    out = np.empty((size, k), dtype=np.int64)
    keys = np.empty(k, dtype=np.float64)
    for v in range(size):
        _nearest_in_row(cost, v, k, out, keys)
    return out


@njit(cache=True)
def _reverse(tour: IntArray, pos: IntArray, x: int, y: int) -> None:  # pragma: no cover - compiled
    """2-opt on edges ``x`` = (t[x], t[x+1]) and ``y`` (cyclic): reverse the shorter side."""
    size = tour.shape[0]
    inner = (y - x) % size  # nodes t[x+1 .. y]
    if inner <= size - inner:
        lo, hi, count = (x + 1) % size, y, inner
    else:
        lo, hi, count = (y + 1) % size, x, size - inner
    for _ in range(count // 2):
        a, b = tour[lo], tour[hi]
        tour[lo], tour[hi] = b, a
        pos[b], pos[a] = lo, hi
        lo = (lo + 1) % size
        hi = (hi - 1) % size


@njit(cache=True)
def _move_segment(
    tour: IntArray, pos: IntArray, i: int, s: int, after: int, forward: bool
) -> None:  # pragma: no cover - compiled
    """Move the ``s`` nodes from position ``i`` (cyclic) to just after node ``after``.

    ``forward`` keeps their order; otherwise they are inserted reversed.
    """
    size = tour.shape[0]
    seg = np.empty(s, dtype=tour.dtype)
    for r in range(s):
        seg[r] = tour[(i + r) % size]
    out = np.empty(size, dtype=tour.dtype)
    at = 0
    for r in range(size - s):
        v = tour[(i + s + r) % size]
        out[at] = v
        at += 1
        if v == after:
            for q in range(s):
                out[at] = seg[q] if forward else seg[s - 1 - q]
                at += 1
    for r in range(size):
        tour[r] = out[r]
        pos[out[r]] = r


@njit(cache=True)
def _push(queue: IntArray, queued: NDArray[np.bool_], tail: int, v: int) -> int:  # pragma: no cover - compiled
    if not queued[v]:
        queued[v] = True
        queue[tail % queue.shape[0]] = v
        tail += 1
    return tail


@njit(cache=True)
def _try_two_opt(
    cost: FloatArray, tour: IntArray, pos: IntArray, neigh: IntArray, a: int, eps: float
) -> IntArray:  # pragma: no cover - compiled
    """First improving 2-opt move adding an edge (a, c), c a neighbour of a; its four endpoints."""
    size = tour.shape[0]
    i = pos[a]
    for side in range(2):  # 0: replace (a, succ a); 1: replace (pred a, a)
        b = tour[(i + 1) % size] if side == 0 else tour[(i - 1) % size]
        d_ab = cost[a, b]
        for r in range(neigh.shape[1]):
            c = neigh[a, r]
            d_ac = cost[a, c]
            if d_ac >= d_ab:
                break
            j = pos[c]
            d = tour[(j + 1) % size] if side == 0 else tour[(j - 1) % size]
            if c == b or d == a:
                continue
            delta = d_ac + cost[b, d] - d_ab - cost[c, d]
            if delta < -eps:
                if side == 0:
                    _reverse(tour, pos, i, j)
                else:
                    _reverse(tour, pos, (i - 1) % size, (j - 1) % size)
                return np.array([a, b, c, d], dtype=np.int64)
    return np.empty(0, dtype=np.int64)


@njit(cache=True)
def _try_or_opt(
    cost: FloatArray, tour: IntArray, pos: IntArray, neigh: IntArray, a: int, max_len: int, eps: float
) -> IntArray:  # pragma: no cover - compiled
    """First improving move of a segment of 1-``max_len`` nodes ending at ``a`` next to a neighbour of ``a``."""
    size = tour.shape[0]
    i_a = pos[a]
    for s in range(1, max_len + 1):
        if s + 3 > size:
            break
        for end in range(2 if s > 1 else 1):  # a is the segment's first (0) or last (1) node
            i = i_a if end == 0 else (i_a - s + 1) % size  # segment t[i .. i+s-1]
            first, last = tour[i], tour[(i + s - 1) % size]
            p, nx = tour[(i - 1) % size], tour[(i + s) % size]
            other = last if end == 0 else first
            gain = cost[p, first] + cost[last, nx] - cost[p, nx]
            for r in range(neigh.shape[1]):
                c = neigh[a, r]
                d_ca = cost[c, a]
                if d_ca >= gain:
                    break
                if (pos[c] - i) % size < s:  # c inside the segment
                    continue
                j = pos[c]
                for side in range(2):  # insert between c and succ c (0) or pred c and c (1)
                    d = tour[(j + 1) % size] if side == 0 else tour[(j - 1) % size]
                    if (pos[d] - i) % size < s:
                        continue
                    delta = d_ca + cost[other, d] - cost[c, d] - gain
                    if delta < -eps:
                        # order after the move: c, a, ..., other, d (side 0) or d, other, ..., a, c (side 1)
                        a_first = a == first
                        if side == 0:
                            _move_segment(tour, pos, i, s, c, a_first)
                        else:
                            _move_segment(tour, pos, i, s, d, not a_first)
                        return np.array([p, nx, first, last, c, d], dtype=np.int64)
    return np.empty(0, dtype=np.int64)


@njit(cache=True, nogil=True)  # routes are polished on threads (primal_dual/solve.py)
def local_search(
    cost: FloatArray, tour: IntArray, neigh: IntArray, active: IntArray, eps: float, max_moves: int
) -> IntArray:  # pragma: no cover - compiled
    """2-opt and Or-opt (1-3 nodes) from the nodes ``active`` until the queue is empty.

    Parameters
    ----------
    cost : ndarray, shape (L, L)
        Symmetric costs between the tour's local indices.
    tour : ndarray of int, shape (L,)
        A cyclic order of ``0 .. L-1``; not modified.
    neigh : ndarray of int, shape (L, K)
        Nearest nodes of each node, nearest first (:func:`neighbour_lists`).
    active : ndarray of int
        The nodes whose don't-look bits start off (all nodes for a fresh descent, the
        endpoints of the changed edges after a kick).
    eps : float
        Least improvement a move must make.
    max_moves : int
        Most moves applied.

    Returns
    -------
    ndarray of int
        The improved cyclic order (same nodes).
    """
    tour = tour.copy()
    size = tour.shape[0]
    pos = np.empty(size, dtype=np.int64)
    for r in range(size):
        pos[tour[r]] = r
    queue = np.empty(size, dtype=np.int64)
    queued = np.zeros(size, dtype=np.bool_)
    head, tail = 0, 0
    for v in active:
        tail = _push(queue, queued, tail, v)
    moves = 0
    while head < tail and moves < max_moves:
        a = queue[head % size]
        head += 1
        queued[a] = False
        touched = _try_two_opt(cost, tour, pos, neigh, a, eps)
        if touched.shape[0] == 0:
            touched = _try_or_opt(cost, tour, pos, neigh, a, 3, eps)
        if touched.shape[0] == 0:
            continue
        moves += 1
        tail = _push(queue, queued, tail, a)
        for v in touched:
            tail = _push(queue, queued, tail, v)
    return tour
