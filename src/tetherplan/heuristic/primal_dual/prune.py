"""Pruning of the primal-dual forests into one target set per vehicle (Algorithm 4).

Patil, Park & Bae 2023, Algorithm 4, as read in models/primal_dual.md, 'Pruning (Algorithm 4)':

1. Keep of each forest ``F_k`` only the tree holding the depot ``d_k`` (lines 1-3).
2. ``P_k`` = targets in that tree of vehicle ``k`` only; ``P_c`` = targets in the depot
   trees of several vehicles (lines 4-6).  (Targets in no depot tree cannot occur
   when the main loop runs until no component is active; they would join ``P_c``.)
3. ``T_k`` = a minimum spanning tree of ``P_k ∪ {d_k}`` in ``cost^k`` (line 7).
4. While ``P_c`` is not empty, a target of ``P_c`` joins a tree by its shortest edge
   (lines 8-11).  Two rules:

   * ``"balance"`` (models/primal_dual.md, 'Pruning (Algorithm 4)'; default): the tree of least cost takes the
     ``P_c`` target nearest to it (workload = ``W_k`` times the tree's cost);
   * ``"closest"`` (the printed line 9): the globally shortest (target, tree) edge is
     used, ties going to the tree of least cost.  Since nearly every target is shared
     under the default reading, this grows one tree greedily; on 5 instances each it gave
     2.0 (n = 50, m = 3) and 3.2 (n = 100, m = 10) times the makespan of ``"balance"``.

5. A vehicle left with no target takes the target closest to its depot among the
   vehicles that keep at least one after giving it (lines 15-17).

The trees are spanning trees built by Prim's rule, so for ``m = 1`` the tree is a
minimum spanning tree of all targets plus the depot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
PruneRule = Literal["balance", "closest"]


@dataclass(frozen=True)
class Allocation:
    """One target set per vehicle after Algorithm 4.

    Attributes
    ----------
    sets : tuple of tuple of int
        Targets of each vehicle (sorted), by vehicle index.
    trees : tuple of tuple of (int, int)
        Edges of each vehicle's tree ``T_k`` (node ``n`` is its depot), before the
        empty-vehicle fix.
    tree_costs : tuple of float
        Weight of each ``T_k`` in ``cost^k``.
    shared : int
        Size of ``P_c`` (targets connected to several depots, or to none).
    refilled : int
        Targets moved to vehicles left empty.
    """

    sets: tuple[tuple[int, ...], ...]
    trees: tuple[tuple[tuple[int, int], ...], ...]
    tree_costs: tuple[float, ...]
    shared: int
    refilled: int


def minimum_spanning_tree(cost: FloatArray, nodes: Sequence[int]) -> tuple[list[tuple[int, int]], float]:
    """Prim's minimum spanning tree of ``nodes`` under ``cost``; returns (edges, weight)."""
    nodes = list(nodes)
    if len(nodes) <= 1:
        return [], 0.0
    idx = np.array(nodes)
    sub = cost[np.ix_(idx, idx)]
    k = len(nodes)
    intree = np.zeros(k, dtype=bool)
    intree[0] = True
    best = sub[0].copy()
    link = np.zeros(k, dtype=np.int64)
    best[0] = np.inf
    edges: list[tuple[int, int]] = []
    weight = 0.0
    for _ in range(k - 1):
        j = int(np.argmin(np.where(intree, np.inf, best)))
        edges.append((int(idx[link[j]]), int(idx[j])))
        weight += float(best[j])
        intree[j] = True
        closer = ~intree & (sub[j] < best)
        best[closer] = sub[j][closer]
        link[closer] = j
    return edges, weight


@njit(cache=True)
def _hand_out(
    cost: FloatArray,
    pc: IntArray,
    near: FloatArray,
    frm: IntArray,
    tree_cost: FloatArray,
    scale: FloatArray,
    balance: bool,
) -> IntArray:  # pragma: no cover - compiled
    """Algorithm 4, lines 8-11: hand out the shared targets ``pc`` one by one; rows ``(tree, target, from)``.

    ``near``, ``frm`` and ``tree_cost`` are updated in place.  Every choice is the first
    minimum, as the ``argmin`` of the numpy loop this replaced (taken targets count as ``inf``).
    """
    m, size = near.shape
    left = np.ones(size, dtype=np.bool_)
    flat = np.empty(m)
    out = np.empty((size, 3), dtype=np.int64)
    for step in range(size):
        if balance:  # the tree of least workload
            k = 0
            for q in range(1, m):
                if scale[q] * tree_cost[q] < scale[k] * tree_cost[k]:
                    k = q
        else:  # the globally shortest edge, ties to the tree of least workload
            for q in range(m):
                flat[q] = np.inf
                for i in range(size):
                    if left[i] and near[q, i] < flat[q]:
                        flat[q] = near[q, i]
            best = flat.min()
            k = -1
            for q in range(m):
                if flat[q] <= best and (k < 0 or scale[q] * tree_cost[q] < scale[k] * tree_cost[k]):
                    k = q
        i, low = 0, np.inf
        for q in range(size):
            if left[q] and near[k, q] < low:
                i, low = q, near[k, q]
        t = pc[i]
        left[i] = False
        out[step, 0], out[step, 1], out[step, 2] = k, t, frm[k, i]
        tree_cost[k] += near[k, i]
        for q in range(size):
            c = cost[k, t, pc[q]]
            if c < near[k, q]:
                near[k, q] = c
                frm[k, q] = t
    return out


def prune(
    costs: Sequence[FloatArray] | FloatArray,
    depot_trees: Sequence[frozenset[int]],
    *,
    rule: PruneRule = "balance",
    weights: Sequence[float] | None = None,
) -> Allocation:
    """Algorithm 4: turn the depot trees of the main loop into disjoint target sets.

    Parameters
    ----------
    costs : sequence of ndarray, shape (n+1, n+1), or ndarray, shape (m, n+1, n+1)
        Cost matrix of each vehicle (by vehicle index); node ``n`` is its depot.  A stack is
        read without a copy.
    depot_trees : sequence of frozenset of int
        Targets in the depot's component of each vehicle's forest.
    rule : {"balance", "closest"}
        How the targets of several depots are handed out (see the module docstring).
    weights : sequence of float, optional
        ``W_k`` by vehicle: a tree's workload is ``W_k`` times its cost (Algorithm 4
        takes ``W`` as an argument; a larger ``W_k`` makes vehicle ``k`` look busier).
        Unweighted when omitted.

    Returns
    -------
    Allocation
        Before the empty-vehicle fix (``refilled = 0``); see :func:`fill_empty`.
    """
    if rule not in ("balance", "closest"):
        raise ValueError(f"unknown pruning rule {rule!r}")
    m = len(costs)
    n = costs[0].shape[0] - 1
    count = np.zeros(n, dtype=np.int64)
    for tree in depot_trees:
        count[list(tree)] += 1
    shared = [int(t) for t in np.flatnonzero(count != 1)]
    sets = [sorted(int(t) for t in tree if count[t] == 1) for tree in depot_trees]
    trees: list[list[tuple[int, int]]] = []
    tree_cost = np.zeros(m)
    for k in range(m):
        edges, weight = minimum_spanning_tree(costs[k], [n, *sets[k]])  # line 7
        trees.append(edges)
        tree_cost[k] = weight
    scale = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
    if shared:
        pc = np.array(shared, dtype=np.int64)
        # near[k][i]: shortest edge from tree k to shared target i; from[k][i]: its tree end
        near = np.empty((m, len(pc)))
        frm = np.empty((m, len(pc)), dtype=np.int64)
        for k in range(m):
            tree_nodes = np.array([n, *sets[k]])
            sub = costs[k][np.ix_(tree_nodes, pc)]
            near[k] = sub.min(axis=0)
            frm[k] = tree_nodes[sub.argmin(axis=0)]
        stack = costs if isinstance(costs, np.ndarray) and costs.ndim == 3 else np.stack(list(costs))
        stack = np.ascontiguousarray(stack, dtype=np.float64)
        given = _hand_out(stack, pc, near, frm, tree_cost, scale, rule == "balance")
        for k, t, f in given.tolist():  # lines 8-11
            sets[k].append(t)
            trees[k].append((f, t))
    return Allocation(
        sets=tuple(tuple(sorted(s)) for s in sets),
        trees=tuple(tuple(e) for e in trees),
        tree_costs=tuple(float(c) for c in tree_cost),
        shared=len(shared),
        refilled=0,
    )


def fill_empty(costs: Sequence[FloatArray] | FloatArray, allocation: Allocation) -> Allocation:
    """Algorithm 4, lines 15-17: give each vehicle without a target the closest one that can be spared.

    A target can be spared when its vehicle keeps at least one other.  With fewer
    targets than vehicles some vehicles stay empty.
    """
    n = costs[0].shape[0] - 1
    sets = [list(s) for s in allocation.sets]
    moved = 0
    while True:
        empty = [k for k, s in enumerate(sets) if not s]
        donors = [t for s in sets if len(s) >= 2 for t in s]
        if not empty or not donors:
            break
        k = empty[0]
        t = min(donors, key=lambda x: (costs[k][n, x], x))
        for s in sets:
            if t in s:
                s.remove(t)
        sets[k].append(t)
        moved += 1
    return Allocation(
        sets=tuple(tuple(sorted(s)) for s in sets),
        trees=allocation.trees,
        tree_costs=allocation.tree_costs,
        shared=allocation.shared,
        refilled=moved,
    )
