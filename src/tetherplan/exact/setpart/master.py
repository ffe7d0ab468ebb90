"""The restricted master: the phase-1 covering LP over the columns found so far (HiGHS).

For a trial makespan ``T``::

    min  sum_i s_i
    s.t. sum_r a_ir x_r + s_i >= 1        (pi_i >= 0)   every target i
         sum_{r of k} x_r     <= 1        (mu_k <= 0)   every vehicle k
         x, s >= 0

over the columns of duration ``<= T`` (the others get upper bound 0, so columns found at a
larger ``T`` come back when ``T`` grows again).  A pooled master (``twins``) has one row per group
of interchangeable vehicles instead, ``sum_{r of the group} x_r <= size of the group``, under the
group's first vehicle; its ``support`` names that vehicle, with values up to the group's size.
The optimum is 0 exactly when the restricted covering LP is feasible.  Its duals only steer the
search: the infeasibility proof recomputes everything from ``pi`` alone (:mod:`.certificate`).
"""

from __future__ import annotations

import logging
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field

import highspy
import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError
from .cuts import coefficient

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class MasterSolution:
    """Optimum of the restricted master: objective, duals and the positive route columns."""

    objective: float
    pi: FloatArray
    mu: FloatArray
    support: tuple[tuple[int, tuple[int, ...], float], ...]  # (vehicle, route, value)
    sigma: FloatArray = field(default_factory=lambda: np.zeros(0))  # subset-row cuts' charges, >= 0


def _quiet_highs() -> highspy.Highs:
    """A silent ``Highs`` object: its constructor prints a banner on the C-level stdout, kept off here
    (a caller printing JSON on stdout must not get it)."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no usable stdout descriptor: nothing to protect
        h = highspy.Highs()
    else:
        try:
            with open(os.devnull, "w") as sink:
                os.dup2(sink.fileno(), 1)
                h = highspy.Highs()
        finally:
            os.dup2(saved, 1)
            os.close(saved)
    h.setOptionValue("output_flag", False)
    return h


class Master:
    """The phase-1 restricted master of ``n`` targets and ``m`` vehicles.

    Parameters
    ----------
    n, m : int
        Numbers of targets and vehicles.
    twins : sequence of int, optional
        ``twins[k]``: the first vehicle interchangeable with ``k`` (:func:`.pricing.twin_of`).  Given,
        the twins are pooled: a route enters once, under its group's first vehicle, whose row
        ``sum x_r <= size of the group`` stands for the group's rows.  That LP has the per-vehicle
        one's phase-1 optimum: capping every ``x_r`` at 1 changes no target's coverage below 1
        (a target of ``r`` stays covered by ``r`` alone), and a pooled solution with ``x_r <= 1``
        splits onto the members by filling them in turn, none above 1.  (The cap is not imposed as
        a column bound: a column at a bound would look improving to the pricing, whose thresholds
        use the row duals only.)  A group's columns are stored once instead of once per member.  A
        pooled master takes no assignment rules (:meth:`restrict` with ``allow``).
    """

    def __init__(self, n: int, m: int, twins: Sequence[int] | None = None) -> None:
        self.n, self.m = n, m
        self.h = _quiet_highs()
        # most re-solves follow added columns, which keep the last basis primal feasible, so the
        # primal simplex resumes from it (a lower T or a node's rules bound basic columns to 0,
        # and HiGHS then repairs the basis first); the default (dual) took 2-4 times as long in
        # the master on TSPLIB m = 3, 5 (models/set_partitioning.md, "Twins")
        self.h.setOptionValue("simplex_strategy", 4)
        inf = highspy.kHighsInf
        self.twins = list(twins) if twins is not None else list(range(m))
        self.pooled = twins is not None
        for _ in range(n):
            self.h.addRow(1.0, inf, 0, np.zeros(0, dtype=np.int32), np.zeros(0))
        for k in range(m):  # a pooled group's row holds the group; its other members' rows stay empty
            size = float(self.twins.count(k)) if self.pooled else 1.0
            self.h.addRow(-inf, size, 0, np.zeros(0, dtype=np.int32), np.zeros(0))
        for i in range(n):
            self.h.addCol(1.0, 0.0, inf, 1, np.array([i], dtype=np.int32), np.array([1.0]))
        self.vehicle: list[int] = []
        self.routes: list[tuple[int, ...]] = []
        self.durations: list[float] = []
        self.active: list[bool] = []
        self._index: dict[tuple[int, tuple[int, ...]], int] = {}  # (vehicle, route) -> column
        self._dropped: set[int] = set()  # walks switched off by drop_walks() until re-priced
        self._flat_col: list[int] = []  # (column, target) incidence, flattened, for restrict()
        self._flat_target: list[int] = []
        self.cuts: list[tuple[int, int, int]] = []  # subset-row cuts, rows n + m + c
        self.cut_memory: list[tuple[int, ...] | None] = []  # their memories (None: all targets)
        self.limit = inf
        self.allow: NDArray[np.bool_] | None = None

    def __len__(self) -> int:
        return len(self.routes)

    def add(self, k: int, route: tuple[int, ...], duration: float, *, per_visit: bool = False) -> bool:
        """Add route ``route`` of vehicle ``k`` (False if it is already there or empty).

        A target covers its row once however often ``route`` visits it (``a_ir`` capped at 1),
        or once per visit with ``per_visit`` (an ng-route column of the ng-relaxed master).
        In a pooled master the route is one of ``k``'s group.  A walk dropped by :meth:`drop_walks`
        and priced again comes back (True).
        """
        k = self.twins[k]
        key = (k, route)
        if not route:
            return False
        if key in self._index:
            c = self._index[key]
            if c not in self._dropped or duration > self.limit:
                return False
            if self.allow is not None and not self.allow[k, list(route)].all():
                return False  # a node's rules still ban it
            self._dropped.discard(c)
            col = np.array([c + self.n], dtype=np.int32)
            self.h.changeColsBounds(1, col, np.zeros(1), np.array([highspy.kHighsInf]))
            self.active[c] = True
            return True
        self._index[key] = len(self.routes)
        targets, visits = np.unique(np.asarray(route, dtype=np.int32), return_counts=True)
        rows = np.append(targets, np.int32(self.n + k)).astype(np.int32)
        values = np.append((visits if per_visit else np.minimum(visits, 1)).astype(float), 1.0)
        for c, triple in enumerate(self.cuts):  # its coefficients in the subset-row cuts so far
            if a := coefficient(route, triple, self.cut_memory[c]):
                rows = np.append(rows, np.int32(self.n + self.m + c))
                values = np.append(values, float(a))
        on = duration <= self.limit and (self.allow is None or bool(self.allow[k, targets].all()))
        self._flat_col.extend([len(self.routes)] * len(targets))
        self._flat_target.extend(targets.tolist())
        self.h.addCol(0.0, 0.0, highspy.kHighsInf if on else 0.0, len(rows), rows, values)
        self.vehicle.append(k)
        self.routes.append(route)
        self.durations.append(duration)
        self.active.append(on)
        return True

    def restrict(self, limit: float, allow: NDArray[np.bool_] | None = None) -> None:
        """Allow exactly the columns of duration ``<= limit`` (and, with ``allow``, whose targets
        vehicle ``k`` may serve: ``allow[k, i]``; a branch-and-price node's assignment rules)."""
        if allow is not None and self.pooled:
            raise TetherplanError("set-partitioning master: a pooled master takes no assignment rules")
        self.limit = limit
        self.allow = allow
        self._dropped.clear()  # a new trial: dropped walks count again where they fit
        want = np.asarray(self.durations) <= limit
        if allow is not None and self.routes:
            cols = np.asarray(self._flat_col, dtype=np.int64)
            vehicles = np.asarray(self.vehicle, dtype=np.int64)[cols]
            banned = ~allow[vehicles, np.asarray(self._flat_target, dtype=np.int64)]
            want &= np.bincount(cols, weights=banned, minlength=len(self.routes)) == 0
        change = np.flatnonzero(want != np.asarray(self.active, dtype=bool))
        if change.size:
            upper = np.where(want[change], highspy.kHighsInf, 0.0)
            idx = (change + self.n).astype(np.int32)
            self.h.changeColsBounds(len(idx), idx, np.zeros(len(idx)), upper)
            for c in change:
                self.active[int(c)] = bool(want[c])

    def add_cut(self, triple: tuple[int, int, int], memory: tuple[int, ...] | None = None) -> None:
        """Add the subset-row cut ``sum_r alpha(r) x_r <= 1`` over ``triple`` with ``memory``
        (:func:`.cuts.coefficient`; None: ``alpha = floor(v_S / 2)``), valid for every plan at every
        ``T``, so it stays for the later trials."""
        coef = [coefficient(route, triple, memory) for route in self.routes]
        cols = [c for c, a in enumerate(coef) if a]
        idx = (np.asarray(cols, dtype=np.int64) + self.n).astype(np.int32)
        vals = np.array([float(coef[c]) for c in cols])
        self.h.addRow(-highspy.kHighsInf, 1.0, len(idx), idx, vals)
        self.cuts.append(triple)
        self.cut_memory.append(memory)

    def drop_walks(self) -> int:
        """Switch off every active column that revisits a target (an ng-walk) until it is priced again
        (:meth:`add`) or the next :meth:`restrict`; returns how many.

        Walks found at other trials can make the relaxed master feasible at ``T`` although the
        pricing (whose completion bounds hold for elementary routes) could still prove ``T``
        infeasible; re-solving without them lets column generation at ``T`` decide."""
        cols = [c for c, route in enumerate(self.routes) if self.active[c] and len(set(route)) != len(route)]
        if cols:
            idx = (np.asarray(cols) + self.n).astype(np.int32)
            self.h.changeColsBounds(len(idx), idx, np.zeros(len(idx)), np.zeros(len(idx)))
            for c in cols:
                self.active[c] = False
            self._dropped.update(cols)
        return len(cols)

    def solve(self) -> MasterSolution:
        """Solve the restricted master and return its objective, duals and support."""
        self.h.run()
        status = self.h.getModelStatus()
        if status != highspy.HighsModelStatus.kOptimal:
            raise TetherplanError(f"set-partitioning master: HiGHS returned {self.h.modelStatusToString(status)}")
        sol = self.h.getSolution()
        duals = np.asarray(sol.row_dual, dtype=float)
        values = np.asarray(sol.col_value, dtype=float)[self.n :]
        support = tuple(
            (self.vehicle[c], self.routes[c], float(values[c])) for c in np.flatnonzero(values > 1e-9).tolist()
        )
        objective = float(self.h.getInfo().objective_function_value)
        mu = duals[self.n : self.n + self.m][self.twins]  # a pooled group's members share its row's dual
        sigma = np.maximum(-duals[self.n + self.m :], 0.0)  # a cut row's dual is <= 0: minus it, the charge
        return MasterSolution(objective, duals[: self.n].copy(), mu, support, sigma)
