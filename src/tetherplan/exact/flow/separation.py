"""Separation of the generalised subtour elimination cuts ``x^k(delta(S)) >= x^k(delta(j))``, ``j in S``.

For vehicle ``k`` the cut says: if its tour visits ``j`` (share ``y^k_j = x^k(delta(j)) / 2``), it
leaves its depot, enters the target set ``S`` and comes back, crossing ``delta(S)`` at least twice.
Two separators on the fractional support of ``x^k``:

- components: a connected component ``S`` of the support without the depot has ``x^k(delta(S)) = 0``,
  so the cut is violated by the largest degree in ``S`` (cheap, finds most cuts early);
- minimum cuts: for each target ``j`` of positive degree, a minimum ``j``-depot cut ``S`` of the
  support (``scipy.sparse.csgraph.maximum_flow`` on capacities scaled to integers); the cut is
  violated when its value is below the degree of ``j``.  The scaled flow only proposes ``S``: the
  violation is recomputed from the exact values, so a cut is never added wrongly, and every cut is
  valid whatever ``S`` is.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components, maximum_flow

from .model import EdgeIndex

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

SUPPORT_EPS = 1e-9
FLOW_SCALE = 1e7  # capacities in units of 1e-7 (int32 holds the degrees, at most 2 per node)


def degrees(edges: EdgeIndex, xk: FloatArray) -> FloatArray:
    """``x^k(delta(i))`` for every node (targets, then the depot)."""
    deg = np.zeros(edges.n + 1)
    np.add.at(deg, edges.u, xk)
    np.add.at(deg, edges.v, xk)
    return deg


def cut_value(edges: EdgeIndex, xk: FloatArray, inside: BoolArray) -> float:
    """``x^k(delta(S))``."""
    return float(xk[inside[edges.u] != inside[edges.v]].sum())


def component_cuts(edges: EdgeIndex, xk: FloatArray, tol: float) -> list[tuple[BoolArray, int]]:
    """Violated cuts ``(S, j)`` from the components of the support among the targets (depot edges left
    out; a component reached only by little depot flow is violated too)."""
    n = edges.n
    deg = degrees(edges, xk)
    on = (xk > SUPPORT_EPS) & ~edges.depot_edge
    graph = csr_matrix((np.ones(int(on.sum())), (edges.u[on], edges.v[on])), shape=(n + 1, n + 1))
    count, label = connected_components(graph, directed=False)
    out = []
    for c in range(count):
        inside = label == c
        inside[n] = False
        if not inside.any():
            continue
        j = int(np.argmax(np.where(inside, deg, -1.0)))
        if deg[j] > tol and cut_value(edges, xk, inside) < deg[j] - tol:
            out.append((inside, j))
    return out


def mincut_cuts(edges: EdgeIndex, xk: FloatArray, tol: float) -> list[tuple[BoolArray, int]]:
    """Violated cuts ``(S, j)`` from minimum ``j``-depot cuts, targets by decreasing degree; a target
    inside a set found in this call is not tried again."""
    n = edges.n
    deg = degrees(edges, xk)
    on = xk > SUPPORT_EPS
    cap = np.floor(xk[on] * FLOW_SCALE).astype(np.int32)
    u, v = edges.u[on], edges.v[on]
    graph = csr_matrix(
        (np.concatenate([cap, cap]), (np.concatenate([u, v]), np.concatenate([v, u]))), shape=(n + 1, n + 1)
    )
    graph.sum_duplicates()
    graph.indices = graph.indices.astype(np.int32)
    graph.indptr = graph.indptr.astype(np.int32)
    covered = np.zeros(n + 1, dtype=bool)
    out = []
    for j in np.argsort(-deg[:n]):
        j = int(j)
        if deg[j] <= tol:
            break
        if covered[j]:
            continue
        res = maximum_flow(graph, j, n)
        if res.flow_value / FLOW_SCALE >= deg[j] - tol:
            continue
        residual = graph - res.flow  # what is left on each arc; the source side is what j still reaches
        residual.data[residual.data < 0] = 0
        residual.eliminate_zeros()
        order = breadth_first_order(residual, j, directed=True, return_predecessors=False)
        inside = np.zeros(n + 1, dtype=bool)
        inside[order] = True
        if inside[n]:  # cannot happen at a maximum flow; guard against it all the same
            continue
        best = int(np.argmax(np.where(inside, deg, -1.0)))
        if cut_value(edges, xk, inside) < deg[best] - tol:
            out.append((inside, best))
            covered |= inside
    return out
