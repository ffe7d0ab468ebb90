"""Bidirectional pricing: join the half-routes of one labeling run into bounds on whole routes (numba).

With symmetric travel times a label ``depot -> ... -> j`` of duration ``t`` read backwards is a
path ``j -> ... -> depot`` of the same duration, counting the service at ``j``.  So one labeling
run limited to labels with ``t - s_j <= H`` (``H = t_max / 2``, :func:`.labeling.label_routes`
with ``half``) gives the forward halves (``t <= H``) and the backward halves at once.

Soundness of the join.  Let ``P = depot, v_1 .. v_r, depot`` be an elementary route of duration
``D <= t_max`` and ``a_q`` the forward duration up to ``v_q`` (its service included).  Split at
the largest ``q*`` with ``a_{q*} <= H``.  The backward part from ``v_{q*+1}`` has duration
``b = D - a_{q*} - c(v_{q*}, v_{q*+1})`` and ``b - s_{v_{q*+1}} = D - a_{q*+1} < t_max - H = H``;
every label of the two chains (prefixes of both halves) satisfies the same limits.  By the
labeling's dominance argument a processed label at ``v_{q*}`` has time ``<= a_{q*}`` and prize
``>=`` the forward half's, and one at ``v_{q*+1}`` time ``<= b`` and prize ``>=`` the backward
half's.  The join below takes, for every forward label ``f`` at ``i`` and every target
``j != i``, the largest prize among processed labels at ``j`` of time ``<= t_max - t_f -
c(i, j)``, ``j`` not in the memory of ``f``, and no backward label that remembers ``i``: a
dominating label's memory is a subset of the targets of its half of ``P``, and ``v_{q*+1}`` is not
on the forward half nor ``v_{q*}`` on the backward one.  So it finds such a pair and returns at
least ``prize(P)``.  (``q* = 0`` or ``q* = r``: ``P`` is one half alone, a closable label itself.)
The memories are not compared beyond that, so the join may count a target on both halves: a
relaxation, still an upper bound.  With subset-row charges (:mod:`.labeling`) a pair pays, on top
of its halves' own charges, ``sigma_c`` for every cut where both halves visited its targets an
odd number of times (``floor((a + b) / 2) = floor(a / 2) + floor(b / 2) + [a, b odd]``), so the
pair's value is the joined walk's exact prize (once ``budget`` groups and pairs have been looked at, the rest
count by the prefix maximum of their prizes, an upper bound); a processed label "covers" the half it stands for
(every continuation is worth at least as much after it, :mod:`.labeling`), so the pair of covers
is worth at least the route.  When the label cap stops the run early, the heap's bounds are
folded in as for the one-directional labeling: the first unprocessed label of either chain is in
the heap, and its bound covers the rest of ``P``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba import njit

from .labeling import cut_charge

JOIN_BUDGET = 1_000_000_000  # groups and pairs looked at per charged call; beyond, the rest count as a bound
NO_BUDGET = 1 << 62  # uncharged joins scan as far as they need


@njit(cache=True)
def _prefix_max(
    s_lab: np.ndarray, g_start: np.ndarray, time: np.ndarray, prize: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per group ``g_start[g] .. g_start[g + 1]`` of labels ``s_lab`` (in time order): their times,
    the running maximum of their prizes and its label, and each group's maximum (``-inf`` if empty)."""
    n_lab = s_lab.shape[0]
    s_time = np.empty(n_lab)
    s_pmax = np.empty(n_lab)
    s_arg = np.empty(n_lab, dtype=np.int64)
    n_grp = g_start.shape[0] - 1
    g_max = np.full(n_grp, -np.inf)
    for g in range(n_grp):
        for pos in range(g_start[g], g_start[g + 1]):
            lab = s_lab[pos]
            s_time[pos] = time[lab]
            if pos > g_start[g] and s_pmax[pos - 1] >= prize[lab]:
                s_pmax[pos] = s_pmax[pos - 1]
                s_arg[pos] = s_arg[pos - 1]
            else:
                s_pmax[pos] = prize[lab]
                s_arg[pos] = lab
        if g_start[g + 1] > g_start[g]:
            g_max[g] = s_pmax[g_start[g + 1] - 1]
    return s_time, s_pmax, s_arg, g_max


def group_by_parity(node: np.ndarray, par: np.ndarray, proc_ids: np.ndarray, n: int) -> tuple[np.ndarray, ...]:
    """The processed labels sorted by (node, parities), in processing order within a group, for
    :func:`join_halves`: labels, group starts, each group's parities, each node's first group."""
    keys_node, keys_par = node[proc_ids], par[proc_ids]
    order = np.lexsort((np.arange(len(proc_ids)), keys_par, keys_node))
    s_lab = proc_ids[order]
    sn, sp = keys_node[order], keys_par[order]
    new = np.ones(len(s_lab), dtype=bool)
    new[1:] = (sn[1:] != sn[:-1]) | (sp[1:] != sp[:-1])
    g_start = np.append(np.flatnonzero(new), len(s_lab)).astype(np.int64)
    g_node, g_par = sn[new], sp[new]
    node_g = np.searchsorted(g_node, np.arange(n + 1)).astype(np.int64)
    return s_lab.astype(np.int64), g_start, g_par.astype(np.int64), node_g


@njit(cache=True)
def _by_node(node: np.ndarray, proc_ids: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The processed labels by node (a counting sort, processing order within a node) and the
    nodes' starts."""
    count = np.zeros(n + 1, dtype=np.int64)
    for q in range(proc_ids.shape[0]):
        count[node[proc_ids[q]] + 1] += 1
    start = np.cumsum(count)  # start[j] .. start[j + 1]: processed labels at j, by time
    fill = start[:-1].copy()
    s_lab = np.empty(proc_ids.shape[0], dtype=np.int64)
    for q in range(proc_ids.shape[0]):  # processing order is non-decreasing in time
        lab = proc_ids[q]
        s_lab[fill[node[lab]]] = lab
        fill[node[lab]] += 1
    return s_lab, start.astype(np.int64)


def node_groups(node: np.ndarray, proc_ids: np.ndarray, n: int) -> tuple[Any, ...]:
    """The charge and grouping arguments of :func:`join_halves` without subset-row charges: no
    parities, no charges, no budget, one group per target."""
    s_lab, start = _by_node(node, proc_ids, n)
    no_par = np.zeros(node.shape[0], dtype=np.int64)
    return no_par, np.zeros(1), NO_BUDGET, s_lab, start, np.zeros(n, dtype=np.int64), np.arange(n + 1, dtype=np.int64)


def parity_groups(
    node: np.ndarray, par: np.ndarray, proc_ids: np.ndarray, n: int, sigma: np.ndarray, budget: int
) -> tuple[Any, ...]:
    """The charge and grouping arguments of :func:`join_halves` under subset-row charges ``sigma``:
    the labels' parities, the charges, the budget, groups by target and parities."""
    return (par, sigma, int(budget), *group_by_parity(node, par, proc_ids, n))


@njit(cache=True)
def join_halves(
    cost: np.ndarray,
    node: np.ndarray,
    time: np.ndarray,
    prize: np.ndarray,
    mask: np.ndarray,
    ng_pos: np.ndarray,
    proc_ids: np.ndarray,
    n: int,
    half: float,
    t_max: float,
    theta: float,
    par: np.ndarray,
    sigma: np.ndarray,
    budget: int,
    s_lab: np.ndarray,
    g_start: np.ndarray,
    g_par: np.ndarray,
    node_g: np.ndarray,
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, bool]:
    """Best joins of processed forward labels (``time <= half``) with processed backward labels.

    The backward labels come in groups (:func:`node_groups` without subset-row charges, one per
    target; :func:`parity_groups` with them, by target and parities): within a group the pair's
    charge is one number, so each group's prefix maximum of prizes gives the best pair at once.
    Past ``budget`` groups and pairs the rest count by a bound and ``cut_short`` is set.

    Returns
    -------
    best : float
        The largest joined prize (``-inf`` when no pair fits).
    vals, fwd, bwd : ndarray
        For every forward label with a join above ``theta``: the joined prize and the two labels.
    cut_short : bool
        True when the budget stopped the exact scan (``best`` is still an upper bound).
    """
    s_time, s_pmax, s_arg, g_max = _prefix_max(s_lab, g_start, time, prize)
    best = -np.inf
    vals = np.empty(proc_ids.shape[0])
    fwd = np.empty(proc_ids.shape[0], dtype=np.int64)
    bwd = np.empty(proc_ids.shape[0], dtype=np.int64)
    n_out = 0
    scanned = 0
    cut_short = False
    for q in range(proc_ids.shape[0]):
        f = proc_ids[q]
        if time[f] > half:
            break  # processing order: every later label is longer
        if scanned >= budget:  # the remaining forward labels only as a bound: their best prize plus any
            cut_short = True
            top_f = -np.inf
            for r in range(q, proc_ids.shape[0]):
                if time[proc_ids[r]] <= half and prize[proc_ids[r]] > top_f:
                    top_f = prize[proc_ids[r]]
            top_b = -np.inf
            for g in range(g_max.shape[0]):
                if g_max[g] > top_b:
                    top_b = g_max[g]
            if top_f + top_b > best:
                best = top_f + top_b
            break
        i = node[f]
        pf = prize[f]
        top = -np.inf
        arg = -1
        loose_top = -np.inf
        for j in range(n):
            if j == i:
                continue
            b = ng_pos[i, j]
            if b >= 0 and (mask[f] >> b) & 1:
                continue  # j is in the forward half's memory
            rem = t_max - time[f] - cost[i, j]
            c = ng_pos[j, i]  # the backward half must not remember i
            for g in range(node_g[j], node_g[j + 1]):
                scanned += 1  # a group looked at counts against the budget too
                ch = cut_charge(par[f] & g_par[g], sigma)
                if pf + g_max[g] - ch <= top:
                    continue
                lo = g_start[g]
                hi = g_start[g + 1]
                if s_time[lo] > rem:
                    continue
                while hi - lo > 1:  # the last index with s_time <= rem
                    mid = (lo + hi) // 2
                    if s_time[mid] <= rem:
                        lo = mid
                    else:
                        hi = mid
                if c < 0 or not (mask[s_arg[lo]] >> c) & 1:
                    if pf + s_pmax[lo] - ch > top:
                        top = pf + s_pmax[lo] - ch
                        arg = s_arg[lo]
                    continue
                idx = lo
                while idx >= g_start[g] and pf + s_pmax[idx] - ch > top:
                    if scanned >= budget:  # the rest only as a bound
                        cut_short = True
                        if pf + s_pmax[idx] - ch > loose_top:
                            loose_top = pf + s_pmax[idx] - ch
                        break
                    scanned += 1
                    lab = s_lab[idx]
                    if not (mask[lab] >> c) & 1 and pf + prize[lab] - ch > top:
                        top = pf + prize[lab] - ch
                        arg = lab
                    idx -= 1
        if loose_top > best:
            best = loose_top
        if arg >= 0:
            if top > best:
                best = top
            if top > theta:
                vals[n_out] = top
                fwd[n_out] = f
                bwd[n_out] = arg
                n_out += 1
    return best, vals[:n_out], fwd[:n_out], bwd[:n_out], cut_short
