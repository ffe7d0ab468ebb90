"""The events of the primal-dual main loop (Algorithm 3), compiled with numba over flat arrays.

:class:`tetherplan.heuristic.primal_dual.forest.PrimalDualForest` owns one :class:`LoopState`
and calls :func:`advance`; its module docstring states the algorithm.  Here every vehicle
(chain position ``p``) is a row of the ``(m, N)`` arrays:

* components are slots: ``comp[p, v]`` is the slot of vertex ``v``; a slot's members are a
  linked list (``head``, ``tail``, ``nxt``) and a merge appends the smaller part's list to
  the larger one's, so the members of every earlier set stay one run of the list (the dual
  history stores a set as its first vertex and its length);
* each dual is affine in the global time ``t`` between events: ``dual(v) = alpha + act_v t``,
  ``Y(C) = y0 + act t``, ``cum(C) = c0 + act t``, ``bound(C) = b0 + rate t``;
* the times at which edges between two components become tight are an implicit matrix
  per vehicle with a cached minimum per row and a stamp per row rewrite (:mod:`.kernels`);
  ``gap[p]`` holds the bound-event time per slot;
* after an event only the vehicles it touched look for their next events, each from a
  tournament tree over its row minima and one over its gaps (:mod:`.selection`), so
  :func:`advance` compares ``m`` candidates per event.

Every step is the same floating-point operation in the same order as the Python loop this
replaced (commit 794a348, ``forest.py`` and ``growth.py``), and every scan keeps its first
minimum as ``argmin`` did, so the events, forests, duals and plans are identical.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from . import kernels, selection

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]
OVERFLOW = -1  # returned by advance when the event limit is reached (a bug)
# slots of LoopState.counts
EDGE_EVENTS, BOUND_EVENTS, COVERED, HISTORY = 0, 1, 2, 3
# rows of LoopState.scratch
ROWS, SLOTS, DONE, STAMP = 0, 1, 2, 3


class CostStack(NamedTuple):
    """Cost matrices ``cost`` ``(K, N, N)``, read without copies, and what the trials need of them.

    Matrices whose targets' blocks are equal (vehicles of one speed) share one: matrix ``k``
    reads block ``cost[reps[group[k]]]`` and its own depot row ``drow[k]`` and column
    ``dcol[k]``, so the loop touches one ``N x N`` array per group, not per vehicle.
    ``ptr, idx`` are the nearest targets of each block's rows (:func:`.kernels.nearest`).
    Built once per instance by :func:`cost_stack` and shared by the trials.
    """

    cost: FloatArray
    reps: IntArray
    group: IntArray
    drow: FloatArray
    dcol: FloatArray
    ptr: IntArray
    idx: IntArray


def cost_stack(costs: FloatArray | Sequence[FloatArray]) -> CostStack:
    """A :class:`CostStack` of ``costs`` (one matrix per vehicle; no copy of a C-contiguous float64 stack)."""
    if isinstance(costs, np.ndarray) and costs.ndim == 3:
        stack = np.ascontiguousarray(costs, dtype=np.float64)
    else:
        stack = np.ascontiguousarray(np.stack([np.asarray(c, dtype=np.float64) for c in costs]))
    reps: list[int] = []
    group = np.empty(len(stack), dtype=np.int64)
    for k in range(len(stack)):
        g = next((g for g, r in enumerate(reps) if kernels.same_block(stack[k], stack[r])), len(reps))
        if g == len(reps):
            reps.append(k)
        group[k] = g
    rep = np.array(reps, dtype=np.int64)
    n = stack.shape[1] - 1
    ptr, idx = kernels.nearest(stack, rep)
    return CostStack(stack, rep, group, stack[:, n, :].copy(), stack[:, :, n].copy(), ptr, idx)


class LoopState(NamedTuple):
    """The flat state of one run of the main loop (``m`` vehicles in chain order, ``N = n + 1`` nodes).

    Per vehicle and node or slot, shape ``(m, N)`` unless noted: ``comp, size, head, tail, nxt``
    (components), ``par`` (slot of the previous vehicle holding this slot, or -1), ``alive``,
    ``marked``, ``act`` (per slot), ``act_v`` (per vertex), ``alpha, y0, c0, b0, rate, gap``
    (module docstring); ``row_min, row_arg, wrow`` and the last stamp ``stamps[p]`` of the
    tight times (:mod:`.kernels`); the trees ``row_tree, gap_tree`` ``(m, 2 P)`` over
    ``row_min`` and ``gap``, and the active targets ``active[p, :active_meta[p, 0]]``
    (relisted when ``active_meta[p, 1]`` is set, :func:`.kernels.active_columns`); the fields of a
    :class:`CostStack`, with ``layer[p]`` the matrix of position ``p`` and ``weight[p]`` its
    ``W_p``.  The next event of each vehicle: ``edge_t, edge_i, edge_j, bound_t, bound_c``
    ``(m,)``.  ``cover[v]`` counts the depot trees holding target ``v``; ``clock[0]`` is ``t``;
    ``counts`` holds the edge events, bound events, covered targets and history length.  The
    dual history: ``hist_p, hist_head, hist_len, hist_y`` and ``hist_total[p]`` (their sum, in
    order).  ``forest[p, :forest_len[p]]`` are the edges of vehicle ``p``.  ``scratch``,
    ``cols``, ``buf`` and ``work`` are work space.
    """

    cost: FloatArray
    reps: IntArray
    group: IntArray
    drow: FloatArray
    dcol: FloatArray
    ptr: IntArray
    idx: IntArray
    layer: IntArray
    weight: FloatArray
    row_min: FloatArray
    row_arg: IntArray
    row_tree: IntArray
    wrow: IntArray
    stamps: IntArray
    comp: IntArray
    size: IntArray
    head: IntArray
    tail: IntArray
    nxt: IntArray
    par: IntArray
    alive: BoolArray
    marked: BoolArray
    act: FloatArray
    act_v: FloatArray
    alpha: FloatArray
    y0: FloatArray
    c0: FloatArray
    b0: FloatArray
    rate: FloatArray
    gap: FloatArray
    gap_tree: IntArray
    edge_t: FloatArray
    edge_i: IntArray
    edge_j: IntArray
    bound_t: FloatArray
    bound_c: IntArray
    cover: IntArray
    clock: FloatArray
    counts: IntArray
    hist_p: IntArray
    hist_head: IntArray
    hist_len: IntArray
    hist_y: FloatArray
    hist_total: FloatArray
    forest: IntArray
    forest_len: IntArray
    scratch: IntArray
    cols: IntArray
    active: IntArray
    active_meta: IntArray
    buf: FloatArray
    work: FloatArray


def new_state(costs: CostStack, layer: IntArray, weight: FloatArray) -> LoopState:
    """Algorithm 2: every vertex its own component, all active but the depots, the first events found.

    ``layer`` is the matrix of each chain position and ``weight`` its ``W_p``.
    """
    m, N = len(layer), costs.cost.shape[1]
    n = N - 1
    tree = selection.tree_size(N)
    ar = np.arange(N, dtype=np.int64)
    act = np.ones((m, N))
    act[:, n] = 0.0  # Algorithm 2, line 5: the depot does not grow
    rate = np.zeros((m, N))
    rate[: m - 1, :n] = 1.0  # Algorithm 2, line 6: child {v} of {v}, active
    par = np.full((m, N), -1, dtype=np.int64)
    par[1:, :n] = ar[:n]
    state = LoopState(
        cost=costs.cost,
        reps=costs.reps,
        group=costs.group,
        drow=costs.drow,
        dcol=costs.dcol,
        ptr=costs.ptr,
        idx=costs.idx,
        layer=np.asarray(layer, dtype=np.int64),
        weight=np.asarray(weight, dtype=np.float64),
        row_min=np.empty((m, N)),
        row_arg=np.empty((m, N), dtype=np.int64),
        row_tree=np.empty((m, tree), dtype=np.int64),
        wrow=np.zeros((m, N), dtype=np.int64),
        stamps=np.zeros(m, dtype=np.int64),
        comp=np.tile(ar, (m, 1)),
        size=np.ones((m, N), dtype=np.int64),
        head=np.tile(ar, (m, 1)),
        tail=np.tile(ar, (m, 1)),
        nxt=np.full((m, N), -1, dtype=np.int64),
        par=par,
        alive=np.ones((m, N), dtype=np.bool_),
        marked=np.zeros((m, N), dtype=np.bool_),
        act=act,
        act_v=act.copy(),
        alpha=np.zeros((m, N)),
        y0=np.zeros((m, N)),
        c0=np.zeros((m, N)),
        b0=np.zeros((m, N)),
        rate=rate,
        gap=np.full((m, N), np.inf),
        gap_tree=np.empty((m, tree), dtype=np.int64),
        edge_t=np.full(m, np.inf),
        edge_i=np.zeros(m, dtype=np.int64),
        edge_j=np.zeros(m, dtype=np.int64),
        bound_t=np.full(m, np.inf),
        bound_c=np.full(m, -1, dtype=np.int64),
        cover=np.zeros(N, dtype=np.int64),
        clock=np.zeros(1),
        counts=np.zeros(4, dtype=np.int64),
        hist_p=np.empty(2 * m * N, dtype=np.int64),  # at most two sets close per merge
        hist_head=np.empty(2 * m * N, dtype=np.int64),
        hist_len=np.empty(2 * m * N, dtype=np.int64),
        hist_y=np.empty(2 * m * N),
        hist_total=np.zeros(m),
        forest=np.empty((m, N, 2), dtype=np.int64),
        forest_len=np.zeros(m, dtype=np.int64),
        scratch=np.zeros((4, N), dtype=np.int64),
        cols=np.empty(N, dtype=np.int64),
        active=np.empty((m, N), dtype=np.int64),
        active_meta=np.tile(np.array([0, 1], dtype=np.int64), (m, 1)),
        buf=np.empty(N),
        work=np.empty((2, N)),
    )
    selection.start(state)
    return state


@njit(cache=True)
def _members(s: LoopState, p: int, c: int, out: IntArray) -> int:  # pragma: no cover - compiled
    """Write the members of slot ``c`` of vehicle ``p`` to ``out`` in list order; return their number."""
    v = s.head[p, c]
    k = s.size[p, c]
    for q in range(k):
        out[q] = v
        v = s.nxt[p, v]
    return k


@njit(cache=True)
def members(s: LoopState, p: int, c: int) -> IntArray:  # pragma: no cover - compiled
    """The members of slot ``c`` of vehicle ``p``, in list order."""
    out = np.empty(s.size[p, c], dtype=np.int64)
    _members(s, p, c, out)
    return out


@njit(cache=True)
def _sync_gap(s: LoopState, p: int, c: int) -> None:  # pragma: no cover - compiled
    """Bound-event time of slot ``c``: finite only for an active slot with no active child."""
    if p < s.comp.shape[0] - 1 and s.alive[p, c] and s.act[p, c] > 0 and s.rate[p, c] == 0:
        s.gap[p, c] = s.b0[p, c] - s.c0[p, c]  # tight when c0 + t = b0 (rate 0)
    else:
        s.gap[p, c] = np.inf
    selection.update(s.gap_tree[p], s.gap[p], c)


@njit(cache=True)
def _change_rate(s: LoopState, p: int, c: int, delta: float, t: float) -> None:  # pragma: no cover - compiled
    """Change the growth rate of ``bound(c)`` at time ``t``, keeping its value."""
    s.b0[p, c] -= delta * t
    s.rate[p, c] += delta
    _sync_gap(s, p, c)


@njit(cache=True)
def _deactivate(s: LoopState, p: int, slots: IntArray) -> None:  # pragma: no cover - compiled
    """Stop the growth of the active components ``slots`` of vehicle ``p`` at the current time."""
    t = s.clock[0]
    done = s.scratch[DONE]
    k = 0
    for c in slots:
        if s.act[p, c] == 0:
            continue
        s.y0[p, c] += t
        s.c0[p, c] += t
        s.act[p, c] = 0.0
        s.active_meta[p, 1] = 1  # act_v changes below
        _sync_gap(s, p, c)
        if p > 0 and s.par[p, c] >= 0:
            _change_rate(s, p - 1, s.par[p, c], -1.0, t)
        v = s.head[p, c]
        for _ in range(s.size[p, c]):
            s.alpha[p, v] += t
            s.act_v[p, v] = 0.0
            v = s.nxt[p, v]
        done[k] = c
        k += 1
    if k == 0:
        return
    rows = s.scratch[ROWS]
    for q in range(k):  # after all activities changed, so that every pair is fresh
        c = done[q]
        size = _members(s, p, c, rows)
        selection.rewrite(s, p, rows[:size])
    selection.refresh_edge(s, p)
    selection.refresh_bound(s, p)
    selection.refresh_bound(s, p - 1)


@njit(cache=True)
def _record(s: LoopState, p: int, x: int, y: float) -> None:  # pragma: no cover - compiled
    """A set closes with dual ``y``: keep it (first vertex and length of its run) in the history."""
    h = s.counts[HISTORY]
    s.hist_p[h] = p
    s.hist_head[h] = s.head[p, x]
    s.hist_len[h] = s.size[p, x]
    s.hist_y[h] = y
    s.hist_total[p] += y
    s.counts[HISTORY] = h + 1


@njit(cache=True)
def _edge_event(s: LoopState, p: int, i: int, j: int, cascade: bool) -> None:  # pragma: no cover - compiled
    """Algorithm 3, lines 18-32: add edge ``(i, j)`` of vehicle ``p`` and merge its two components."""
    m, N = s.comp.shape[0], s.comp.shape[1]
    n = N - 1
    t = s.clock[0]
    a, b = s.comp[p, i], s.comp[p, j]
    f = s.forest_len[p]
    s.forest[p, f, 0] = min(i, j)  # line 20
    s.forest[p, f, 1] = max(i, j)
    s.forest_len[p] = f + 1
    act_a, act_b = s.act[p, a], s.act[p, b]
    y = s.y0[p, a] + act_a * t
    if y > 0:
        _record(s, p, a, y)
    y = s.y0[p, b] + act_b * t
    if y > 0:
        _record(s, p, b, y)
    cum = (s.c0[p, a] + s.c0[p, b]) + (act_a + act_b) * t  # line 22
    rate_a, rate_b = s.rate[p, a], s.rate[p, b]
    bnd = (s.b0[p, a] + s.b0[p, b]) + (rate_a + rate_b) * t  # line 24
    if s.size[p, a] >= s.size[p, b]:
        c, d, act_c, act_d = a, b, act_a, act_b
    else:
        c, d, act_c, act_d = b, a, act_b, act_a
    size_c, size_d = s.size[p, c], s.size[p, d]
    head_c, head_d = s.head[p, c], s.head[p, d]
    depot_slot = s.comp[p, n]
    if depot_slot in (c, d):  # the other part joins the depot's tree
        v, k = (head_d, size_d) if depot_slot == c else (head_c, size_c)
        for _ in range(k):
            s.cover[v] += 1
            if s.cover[v] == 1:
                s.counts[COVERED] += 1
            v = s.nxt[p, v]
    # the merge: c's list, then d's
    s.nxt[p, s.tail[p, c]] = head_d
    s.tail[p, c] = s.tail[p, d]
    v = head_d
    for _ in range(size_d):
        s.comp[p, v] = c
        v = s.nxt[p, v]
    s.size[p, c] = size_c + size_d
    s.alive[p, d] = False
    has_depot = s.comp[p, n] == c
    new_act = 0.0 if has_depot else 1.0  # lines 26-32
    if p > 0:  # this vehicle is the children's side of vehicle p-1
        pa, pb = s.par[p, a], s.par[p, b]
        if pa >= 0 and act_a > 0:
            _change_rate(s, p - 1, pa, -1.0, t)
        if pb >= 0 and act_b > 0:
            _change_rate(s, p - 1, pb, -1.0, t)
        pc = pa if (pa == pb and pa >= 0) else -1
        s.par[p, d] = -1
        s.par[p, c] = pc
        if pc >= 0 and new_act > 0:
            _change_rate(s, p - 1, pc, 1.0, t)
    s.act[p, c] = new_act
    s.act[p, d] = 0.0
    s.rate[p, d] = 0.0
    # only the part whose activity changed has new tight times; otherwise the smaller
    # part's rows (d's: size_d <= size_c) suffice to close the edges between the two parts
    if act_c != new_act:
        head_rows, n_rows = head_c, size_c
    else:
        head_rows, n_rows = head_d, size_d
    if act_c != new_act or act_d != new_act:
        s.active_meta[p, 1] = 1  # act_v changes below
    if act_c != new_act:
        v = head_c
        for _ in range(size_c):
            s.alpha[p, v] += (act_c - new_act) * t
            s.act_v[p, v] = new_act
            v = s.nxt[p, v]
    if act_d != new_act:
        v = head_d
        for _ in range(size_d):
            s.alpha[p, v] += (act_d - new_act) * t
            s.act_v[p, v] = new_act
            v = s.nxt[p, v]
    s.y0[p, c] = -new_act * t  # a new set's own dual starts at 0
    s.c0[p, c] = cum - new_act * t
    rows = s.scratch[ROWS]
    v = head_rows
    for q in range(n_rows):
        rows[q] = v
        v = s.nxt[p, v]
    selection.rewrite(s, p, rows[:n_rows])
    n_kids = 0
    if p < m - 1:
        q1 = p + 1
        npar = s.par[q1]
        for x in range(N):
            npar[x] = c if npar[x] == d else npar[x]  # a select: the loop vectorises
        # straddlers: components of the next vehicle inside c but in neither part; they
        # meet both parts, so look among those meeting the part d (not its depot, node n)
        rate = rate_a + rate_b  # rate = number of active children, kept by change_rate
        nd = s.comp[q1, n]
        stamp = s.scratch[STAMP]
        token = s.counts[EDGE_EVENTS] + s.counts[BOUND_EVENTS] + 1  # unique per event
        v = head_d
        for _ in range(size_d):
            if v != n:
                lab = s.comp[q1, v]
                if npar[lab] == -1 and stamp[lab] != token and lab != nd:
                    stamp[lab] = token
                    inside = True
                    u = s.head[q1, lab]
                    for _ in range(s.size[q1, lab]):
                        if s.comp[p, u] != c:
                            inside = False
                            break
                        u = s.nxt[q1, u]
                    if inside:
                        npar[lab] = c
                        rate += s.act[q1, lab]
            v = s.nxt[p, v]
        s.rate[p, c] = rate
        s.b0[p, c] = bnd - rate * t
        if has_depot and rate > 0:
            kids = s.scratch[SLOTS]
            for x in range(N):
                if npar[x] == c and s.act[q1, x] > 0:
                    kids[n_kids] = x  # line 29
                    n_kids += 1
    _sync_gap(s, p, c)
    _sync_gap(s, p, d)
    selection.refresh_edge(s, p)
    selection.refresh_bound(s, p)
    selection.refresh_bound(s, p - 1)
    if n_kids:
        _deactivate(s, p + 1, s.scratch[SLOTS][:n_kids])
    if has_depot and cascade:
        _cascade(s, p, c)


@njit(cache=True)
def _cascade(s: LoopState, p: int, c: int) -> None:  # pragma: no cover - compiled
    """The notation table's ``Children_k``: deactivate the components of every later vehicle inside ``c``."""
    m, N = s.comp.shape[0], s.comp.shape[1]
    n = N - 1
    count = s.scratch[STAMP]
    slots = s.scratch[SLOTS]
    for q in range(p + 2, m):
        count[:] = 0
        v = s.head[p, c]
        for _ in range(s.size[p, c]):
            if v != n:
                count[s.comp[q, v]] += 1
            v = s.nxt[p, v]
        k = 0
        for lab in range(N):  # ascending, as np.unique
            if count[lab] > 0 and s.size[q, lab] == count[lab] and s.act[q, lab] > 0:
                slots[k] = lab
                k += 1
        count[:] = 0
        if k:
            _deactivate(s, q, slots[:k])


@njit(cache=True, nogil=True)  # the W trials run on threads (:mod:`.pool`)
def advance(s: LoopState, max_steps: int, covered_stop: bool, cascade: bool, limit: int) -> int:  # pragma: no cover
    """Process up to ``max_steps`` events (one pass of Algorithm 3's while loop each).

    Returns the number processed (fewer when no event is left, or with ``covered_stop`` when
    every target is in a depot's tree), or :data:`OVERFLOW` when ``limit`` events are exceeded.
    """
    n = s.comp.shape[1] - 1
    steps = 0
    while steps < max_steps:
        pe, pb = kernels.first_min(s.edge_t)[1], kernels.first_min(s.bound_t)[1]
        te, tb = s.edge_t[pe], s.bound_t[pb]
        low = tb if tb < te else te
        if not np.isfinite(low):
            return steps
        if covered_stop and s.counts[COVERED] == n:
            return steps
        if s.counts[EDGE_EVENTS] + s.counts[BOUND_EVENTS] >= limit:
            return OVERFLOW
        if te <= tb:
            if te > s.clock[0]:
                s.clock[0] = te  # line 9: eps_min = eps1
            _edge_event(s, pe, s.edge_i[pe], s.edge_j[pe], cascade)
            s.counts[EDGE_EVENTS] += 1
        else:
            if tb > s.clock[0]:
                s.clock[0] = tb  # line 9: eps_min = eps2
            c = s.bound_c[pb]
            v = s.head[pb, c]  # line 34: the component stops growing; its vertices are marked
            for _ in range(s.size[pb, c]):
                s.marked[pb, v] = True
                v = s.nxt[pb, v]
            slots = s.scratch[SLOTS]
            slots[0] = c
            _deactivate(s, pb, slots[:1])
            s.counts[BOUND_EVENTS] += 1
        steps += 1
    return steps


@njit(cache=True)
def list_order(s: LoopState, p: int) -> tuple[IntArray, IntArray]:  # pragma: no cover - compiled
    """The members of every live slot of vehicle ``p``, list after list, and each vertex's place in it.

    A set of the dual history is ``flat[place[head] : place[head] + length]``.
    """
    N = s.comp.shape[1]
    flat = np.empty(N, dtype=np.int64)
    place = np.empty(N, dtype=np.int64)
    k = 0
    for c in range(N):
        if s.alive[p, c]:
            v = s.head[p, c]
            for _ in range(s.size[p, c]):
                flat[k] = v
                place[v] = k
                k += 1
                v = s.nxt[p, v]
    return flat, place
