"""The min-max multi-depot edge LP of the flow bound, held in HiGHS (``models/flow_bound.md``).

Per vehicle ``k`` one undirected edge variable ``x^k_e`` for every pair of targets (in ``[0, 1]``)
and for every target and the vehicle's own depot (in ``[0, 2]``: a single-target round trip uses
its depot edge twice); the assignment share of target ``i`` to vehicle ``k`` is
``y^k_i = x^k(delta(i)) / 2``, substituted out.  Rows::

    sum_k x^k(delta(i))                 = 2      every target i        (covered once)
    x^k(delta(d_k))                    <= 2      every vehicle k       (one tour)
    T - sum_e w^k_e x^k_e              >= 0      every vehicle k       (its duration <= T)
    x^k(delta(S)) - x^k(delta(j))      >= 0      cuts, added later     (generalised subtour elimination)

with ``w^k_ij = cost^k_ij + (s_i + s_j) / 2`` (the service of a target is split over its two edges)
and ``w^k_{d i} = cost^k_{d i} + s_i / 2``.  Objective: minimise ``T``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from ..setpart.master import _quiet_highs

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


class EdgeIndex:
    """The edges of one vehicle's graph over targets ``0..n-1`` and its depot ``n``.

    Attributes
    ----------
    u, v : ndarray of int
        Endpoints of edge ``e`` (``u < v``; ``v == n`` for a depot edge).
    incident : list of ndarray of int
        The edges at node ``i`` (``incident[n]``: the depot edges).
    """

    def __init__(self, n: int) -> None:
        iu, ju = np.triu_indices(n + 1, k=1)
        self.n = n
        self.u: IntArray = iu.astype(np.int64)
        self.v: IntArray = ju.astype(np.int64)
        self.depot_edge = self.v == n
        self.incident = [np.flatnonzero((self.u == i) | (self.v == i)) for i in range(n + 1)]

    def __len__(self) -> int:
        return len(self.u)

    def cut_row(self, inside: NDArray[np.bool_], j: int) -> tuple[IntArray, FloatArray]:
        """Coefficients of ``x(delta(S)) - x(delta(j))`` over this vehicle's edges (``S`` = ``inside``)."""
        coef = (inside[self.u] != inside[self.v]).astype(float)
        coef[self.incident[j]] -= 1.0
        idx = np.flatnonzero(coef)
        return idx, coef[idx]


class FlowModel:
    """The edge LP of an instance, its rows kept here too so a dual bound can be recomputed.

    Parameters
    ----------
    instance : Instance
        The instance (tethers ignored).
    """

    def __init__(self, instance: Instance) -> None:
        n, m = instance.n, instance.m
        self.n, self.m = n, m
        self.edges = EdgeIndex(n)
        size = len(self.edges)
        self.size = size
        self.t_col = m * size  # the makespan column T
        svc = np.append(np.asarray(instance.service_time, dtype=float), 0.0)  # the depot serves nothing
        weights = [
            instance.cost_matrix(k)[self.edges.u, self.edges.v] + (svc[self.edges.u] + svc[self.edges.v]) / 2
            for k in range(m)
        ]
        self.weights = np.concatenate(weights)
        upper_edge = np.where(self.edges.depot_edge, 2.0, 1.0)
        self.lower = np.zeros(self.t_col + 1)
        # T's upper bound: vehicle k serving every target by one tour costs at most its round trips
        # (triangle inequality), so the optimum lies below it; a finite bound keeps the dual bound finite
        trips = np.array([2 * self.weights[k * size : (k + 1) * size][self.edges.depot_edge].sum() for k in range(m)])
        self.upper = np.append(np.tile(upper_edge, m), float(trips.min()) + 1.0)
        self.base_upper = self.upper.copy()
        self.cost = np.zeros(self.t_col + 1)
        self.cost[self.t_col] = 1.0
        self.row_idx: list[IntArray] = []
        self.row_val: list[FloatArray] = []
        self.row_lo: list[float] = []
        self.row_hi: list[float] = []
        self.h = _quiet_highs()
        self.h.setOptionValue("solver", "simplex")
        self.h.setOptionValue("presolve", "off")  # each round is a warm start from the last basis
        self.h.addVars(self.t_col + 1, self.lower, self.upper)
        self.h.changeColsCost(self.t_col + 1, np.arange(self.t_col + 1, dtype=np.int32), self.cost)
        for i in range(n):
            cols = np.concatenate([k * size + self.edges.incident[i] for k in range(m)])
            self.add_row(cols, np.ones(len(cols)), 2.0, 2.0)
        for k in range(m):
            cols = k * size + self.edges.incident[n]
            self.add_row(cols, np.ones(len(cols)), -np.inf, 2.0)
        for k in range(m):
            cols = np.append(np.arange(k * size, (k + 1) * size), self.t_col)
            vals = np.append(-self.weights[k * size : (k + 1) * size], 1.0)
            self.add_row(cols, vals, 0.0, np.inf)
        self.base_rows = len(self.row_lo)

    @property
    def cuts(self) -> int:
        """Cut rows added so far."""
        return len(self.row_lo) - self.base_rows

    def add_row(self, cols: IntArray, vals: FloatArray, lo: float, hi: float) -> None:
        """Add the row ``lo <= sum vals x[cols] <= hi`` to HiGHS and to the copy kept here."""
        cols = np.asarray(cols, dtype=np.int64)
        vals = np.asarray(vals, dtype=float)
        self.row_idx.append(cols)
        self.row_val.append(vals)
        self.row_lo.append(lo)
        self.row_hi.append(hi)
        inf = 1e30  # HiGHS's infinity (kHighsInf) is larger; anything beyond 1e20 counts as infinite
        self.h.addRow(max(lo, -inf), min(hi, inf), len(cols), cols.astype(np.int32), vals)

    def add_cut(self, k: int, inside: NDArray[np.bool_], j: int) -> None:
        """Add the cut ``x^k(delta(S)) >= x^k(delta(j))`` for the target set ``S`` = ``inside`` and ``j`` in it."""
        idx, coef = self.edges.cut_row(inside, j)
        self.add_row(k * self.size + idx, coef, 0.0, np.inf)

    def restrict(self, reach: FloatArray, limit: float) -> None:
        """Allow vehicle ``k`` at target ``i`` only if ``reach[k, i] <= limit``: the edges of ``k`` at every
        other target get upper bound 0 (all edges again for ``limit = inf``)."""
        allowed = np.append(reach <= limit, np.ones((self.m, 1), dtype=bool), axis=1)  # the depot: always
        ok = np.concatenate([allowed[k][self.edges.u] & allowed[k][self.edges.v] for k in range(self.m)])
        upper = self.base_upper.copy()
        upper[: self.t_col][~ok] = 0.0
        change = np.flatnonzero(upper != self.upper)
        if change.size:
            self.h.changeColsBounds(len(change), change.astype(np.int32), self.lower[change], upper[change])
        self.upper = upper

    def vehicle_x(self, x: FloatArray, k: int) -> FloatArray:
        """Vehicle ``k``'s edge values out of the full column vector ``x``."""
        return x[k * self.size : (k + 1) * self.size]
