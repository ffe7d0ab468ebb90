"""The main loop of the primal-dual heuristic (Patil, Park & Bae 2023, Algorithm 3).

Moat growing in m graphs at once, one per vehicle, for fixed weights ``W_k``.
The vehicles are taken in *chain order* (position ``p = 0 .. m-1``): constraint (3)
ties position ``p`` to position ``p + 1``.  The clean reading of the garbled
Algorithm 3 follows Bae & Chung, Sensors 19(11):2461, 2019, Algorithm 2:

* Every vehicle's components start as singletons of ``T ∪ {d_p}``; all are active
  except ``{d_p}`` (Algorithm 2, lines 1-6).
* Edge event (Algorithm 3, lines 2-4): for vehicle ``p`` and an edge ``(i, j)`` between
  two components, ``eps1 = (W_p c_ij - dual_p(i) - dual_p(j)) / (active(C_i) + active(C_j))``.
* Bound event (lines 5-8): for an active component ``R`` of vehicle ``p < m-1``,
  ``cum_p(R) = sum of Y_p over sets inside R`` must not exceed
  ``bound_p(R)``, a lower estimate of ``sum of Y_{p+1}`` over sets inside ``R``
  (constraint (3)).  ``bound_p(R)`` grows at the number of *active* components of
  vehicle ``p+1`` contained in ``R`` (the children); only when that number is 0 can
  the gap close, so ``eps2 = bound_p(R) - cum_p(R)`` over active ``R`` with no active
  child (our reading of the garbled set ``ℜ`` of line 6).
* All active components grow by the least ``eps`` (lines 9-17).  An edge event adds the
  edge and merges (lines 18-25); a merged component holding ``d_p`` becomes inactive,
  and so do its children in vehicle ``p+1`` (lines 26-30; with ``cascade`` those of
  every later vehicle, as the notation table defines ``Children_k``); otherwise it is
  active.
  A bound event deactivates and marks the component (line 34).
* The loop runs while any vehicle has an active component (the two-vehicle text
  tests the first vehicle only, which could leave targets connected to no depot);
  ``stop="covered"`` ends it instead as soon as every target is in some depot's tree,
  as the paper's prose says ("terminates once every target is connected to at least
  one depot").  Either way the duals are feasible at every moment.

``bound_p`` is kept as the paper keeps it: on a merge the two bounds add up (line 24)
and the rate counts the active children.  Components of vehicle ``p+1`` that lie
inside the merged set but in neither part (straddlers) become children, but their
earlier duals are not added, so ``bound_p(R) <= sum_{S ⊆ R} Y_{p+1}(S)`` always: the
duals stay feasible for (3), slightly conservatively.  :mod:`.certificate` checks this.

Implementation: time ``t`` is global; every dual is an affine function of ``t``
between events (``dual(v) = alpha_v + a_v t``), so an event costs only the update of
the vehicles it touches.  Each vehicle keeps the absolute time at which every edge
between two components becomes tight, with a row minimum per vertex, and the time
of its next bound event.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .growth import VehicleGrowth

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
INF = np.inf
StopRule = Literal["inactive", "covered"]


@dataclass(frozen=True)
class ForestResult:
    """What the main loop leaves behind, in chain positions ``p = 0 .. m-1``.

    Attributes
    ----------
    forests : tuple of tuple of (int, int)
        The edges ``F_p`` added by edge events, in order (node ``n`` is the depot).
    duals : tuple of dict
        ``duals[p][S]`` is ``Y_p(S)`` for every target set ``S`` (a frozenset) with a
        positive dual, in the units of ``W_p c`` (not normalised by ``sum W``).
    components : tuple of tuple of frozenset
        The final components of each vehicle that hold no depot (target sets).
    depot_trees : tuple of frozenset
        The targets in the component of each vehicle's depot (Algorithm 4, line 1).
    marked : tuple of frozenset
        Targets marked by a bound event of each vehicle (line 34).
    weights : tuple of float
        ``W_p`` as used (not normalised).
    events : int
        Edge events plus bound events.
    edge_events, bound_events : int
    time : float
        The final value of the growth parameter.
    """

    forests: tuple[tuple[tuple[int, int], ...], ...]
    duals: tuple[dict[frozenset[int], float], ...]
    components: tuple[tuple[frozenset[int], ...], ...]
    depot_trees: tuple[frozenset[int], ...]
    marked: tuple[frozenset[int], ...]
    weights: tuple[float, ...]
    events: int
    edge_events: int
    bound_events: int
    time: float


def max_events(n: int, m: int) -> int:
    """Most events the main loop can take: ``m n`` merges and ``2 n`` bound events per chained vehicle.

    Each merge removes a component (at most ``n`` per vehicle); each bound event
    deactivates an active component, and a component becomes active only when it is
    created (``n`` singletons plus one per merge), so at most ``2 n`` per vehicle
    ``p < m - 1``.
    """
    return m * n + 2 * n * (m - 1)


class PrimalDualForest:
    """The main loop of Algorithm 3, one event per :meth:`step`.

    Parameters
    ----------
    costs : sequence of ndarray, shape (n+1, n+1)
        ``cost^p`` of each vehicle in chain order; node ``n`` is that vehicle's depot.
    weights : sequence of float
        ``W_p`` in chain order, positive.
    stop : {"inactive", "covered"}, cascade : bool
        See :func:`grow_forests`.

    Examples
    --------
    >>> loop = PrimalDualForest(costs, weights)   # doctest: +SKIP
    >>> while loop.step(): pass                   # doctest: +SKIP
    >>> result = loop.result()                    # doctest: +SKIP
    """

    def __init__(
        self,
        costs: Sequence[FloatArray],
        weights: Sequence[float],
        *,
        stop: StopRule = "inactive",
        cascade: bool = False,
    ) -> None:
        if stop not in ("inactive", "covered"):
            raise ValueError(f"unknown stop rule {stop!r}")
        self.stop = stop
        self.cascade = cascade
        if len(costs) != len(weights) or len(costs) == 0:
            raise ValueError("one weight per cost matrix is needed")
        if any(w <= 0 or not np.isfinite(w) for w in weights):
            raise ValueError("weights must be positive and finite")
        self.m = len(costs)
        self.N = int(costs[0].shape[0])
        self.n = self.N - 1
        self.weights = tuple(float(w) for w in weights)
        self.t = 0.0
        m = self.m
        self.veh = [
            VehicleGrowth(np.asarray(c, dtype=float), float(w), p < m - 1, p > 0)
            for p, (c, w) in enumerate(zip(costs, weights, strict=True))
        ]
        self.edge_t = np.full(m, INF)
        self.edge_ij = [(0, 0)] * m
        self.bound_t = np.full(m, INF)
        self.bound_c = [-1] * m
        for p in range(m):
            self._refresh_edge(p)
            self._refresh_bound(p)
        self.edge_events = 0
        self.bound_events = 0
        self.limit = max_events(self.n, m)
        self.cover = np.zeros(self.N, dtype=np.int64)  # depots whose tree holds each target
        self.covered = 0

    # -- caches ---------------------------------------------------------------
    def _refresh_edge(self, p: int) -> None:
        tt, i, j = self.veh[p].next_edge()
        self.edge_t[p] = tt
        self.edge_ij[p] = (i, j)

    def _refresh_bound(self, p: int) -> None:
        if p < 0 or p >= self.m - 1:
            return
        tt, c = self.veh[p].next_bound()
        self.bound_t[p] = tt
        self.bound_c[p] = c

    @property
    def events(self) -> int:
        """Events processed so far."""
        return self.edge_events + self.bound_events

    # -- one event -------------------------------------------------------------
    def step(self) -> bool:
        """Process the next event (Algorithm 3, one pass of the while loop); False when none is left."""
        pe = int(self.edge_t.argmin())
        pb = int(self.bound_t.argmin())
        te, tb = float(self.edge_t[pe]), float(self.bound_t[pb])
        if not math.isfinite(min(te, tb)):
            return False
        if self.stop == "covered" and self.covered == self.n:
            return False
        if self.events >= self.limit:
            raise RuntimeError(f"primal-dual main loop exceeded its {self.limit} events (a bug)")
        if te <= tb:
            self.t = max(self.t, float(te))  # line 9: eps_min = eps1
            self._edge_event(pe, *self.edge_ij[pe])
            self.edge_events += 1
        else:
            self.t = max(self.t, float(tb))  # line 9: eps_min = eps2
            self._bound_event(pb, self.bound_c[pb])
            self.bound_events += 1
        return True

    def release(self) -> None:
        """Drop the tight-time matrices once the loop has ended (the results do not need them)."""
        for v in self.veh:
            v.tm = np.empty((0, 0))

    def run(self) -> ForestResult:
        """Run to the end and return the result."""
        while self.step():
            pass
        return self.result()

    def _deactivate(self, p: int, slots: Sequence[int]) -> None:
        """Stop the growth of active components ``slots`` of vehicle ``p`` at the current time."""
        v, t = self.veh[p], self.t
        mems = []
        for c in slots:
            if v.act[c] == 0:
                continue
            v.y0[c] += t
            v.c0[c] += t
            v.act[c] = 0.0
            v.sync_gap(c)
            if p > 0 and v.par[c] >= 0:
                self.veh[p - 1].change_rate(int(v.par[c]), -1.0, t)
            mem = v.members[c]
            v.alpha[mem] += t
            v.act_v[mem] = 0.0
            mems.append(mem)
        if not mems:
            return
        for mem in mems:  # after all activities changed, so that every pair is fresh
            v.update_rows(mem, mem, 0.0)
        self._refresh_edge(p)
        self._refresh_bound(p)
        self._refresh_bound(p - 1)

    def _bound_event(self, p: int, c: int) -> None:
        # line 34: the component stops growing; its vertices are marked
        v = self.veh[p]
        v.marked[v.members[c]] = True
        self._deactivate(p, [c])

    def _edge_event(self, p: int, i: int, j: int) -> None:
        v, t, n = self.veh[p], self.t, self.n
        a, b = int(v.comp[i]), int(v.comp[j])
        v.forest.append((min(i, j), max(i, j)))  # line 20
        act_a, act_b = float(v.act[a]), float(v.act[b])
        for x, ax in ((a, act_a), (b, act_b)):
            y = float(v.y0[x]) + ax * t
            if y > 0:
                v.history.append((v.members[x], y))
        cum = float(v.c0[a] + v.c0[b]) + (act_a + act_b) * t  # line 22
        rate_a, rate_b = float(v.rate[a]), float(v.rate[b])
        bnd = float(v.b0[a] + v.b0[b]) + (rate_a + rate_b) * t  # line 24
        if v.size[a] >= v.size[b]:
            c, d, act_c, act_d = a, b, act_a, act_b
        else:
            c, d, act_c, act_d = b, a, act_b, act_a
        part_c, part_d = v.members[c], v.members[d]
        depot_slot = int(v.comp[n])
        if depot_slot in (c, d):  # the other part joins the depot's tree
            joined = part_d if depot_slot == c else part_c
            self.cover[joined] += 1
            self.covered += int(np.count_nonzero(self.cover[joined] == 1))
        mem = np.concatenate([part_c, part_d])
        v.members[c] = mem
        v.comp[part_d] = c
        v.size[c] += v.size[d]
        v.alive[d] = False
        has_depot = int(v.comp[n]) == c
        new_act = 0.0 if has_depot else 1.0  # lines 26-32
        if p > 0:  # this vehicle is the children's side of vehicle p-1
            prev = self.veh[p - 1]
            pa, pb = int(v.par[a]), int(v.par[b])
            if pa >= 0 and act_a > 0:
                prev.change_rate(pa, -1.0, t)
            if pb >= 0 and act_b > 0:
                prev.change_rate(pb, -1.0, t)
            pc = pa if (pa == pb and pa >= 0) else -1
            v.par[d] = -1
            v.par[c] = pc
            if pc >= 0 and new_act > 0:
                prev.change_rate(pc, 1.0, t)
        v.act[c] = new_act
        v.act[d] = 0.0
        v.rate[d] = 0.0
        # only the part whose activity changed has new tight times; otherwise the
        # smaller part's rows suffice to close the edges between the two parts
        if act_c != new_act:
            changed = part_c
        elif act_d != new_act or len(part_d) <= len(part_c):
            changed = part_d
        else:
            changed = part_c
        if act_c != new_act:
            v.alpha[part_c] += (act_c - new_act) * t
            v.act_v[part_c] = new_act
        if act_d != new_act:
            v.alpha[part_d] += (act_d - new_act) * t
            v.act_v[part_d] = new_act
        v.y0[c] = -new_act * t  # a new set's own dual starts at 0
        v.c0[c] = cum - new_act * t
        v.update_rows(changed, mem, new_act)
        deactivate_children: list[int] = []
        if p < self.m - 1:
            nxt = self.veh[p + 1]
            npar = nxt.par
            npar[npar == d] = c
            # straddlers: components of the next vehicle inside c but in neither part;
            # they meet both parts, so look among those meeting the part d
            small = part_d[part_d != n] if depot_slot == d else part_d  # node n of the next vehicle is its depot
            labs = nxt.comp[small]
            labs = labs[npar[labs] == -1]
            rate = rate_a + rate_b  # rate = number of active children, kept by change_rate
            if len(labs):
                nd = int(nxt.comp[n])
                for lab in {int(x) for x in labs}:
                    if lab != nd and bool(np.all(v.comp[nxt.members[lab]] == c)):
                        npar[lab] = c
                        rate += float(nxt.act[lab])
            v.rate[c] = rate
            v.b0[c] = bnd - rate * t
            if has_depot and rate > 0:
                kids = np.flatnonzero((npar == c) & (nxt.act > 0))
                deactivate_children = [int(x) for x in kids]  # line 29
        v.sync_gap(c)
        v.sync_gap(d)
        self._refresh_edge(p)
        self._refresh_bound(p)
        self._refresh_bound(p - 1)
        if deactivate_children:
            self._deactivate(p + 1, deactivate_children)
        if has_depot and self.cascade:
            # the notation table's Children_k: components of every later vehicle inside c
            tmem = mem[mem != n]
            for q in range(p + 2, self.m):
                w = self.veh[q]
                labs, counts = np.unique(w.comp[tmem], return_counts=True)
                inside = labs[(w.size[labs] == counts) & (w.act[labs] > 0)]
                if len(inside):
                    self._deactivate(q, [int(x) for x in inside])

    # -- results ---------------------------------------------------------------
    def duals(self) -> tuple[dict[frozenset[int], float], ...]:
        """``Y_p(S)`` for every set with a positive dual, at the current time."""
        out = []
        for v in self.veh:
            ys: dict[frozenset[int], float] = {}
            for mem, y in v.history:
                ys[frozenset(int(x) for x in mem)] = y
            for c in np.flatnonzero(v.alive):
                y = v.own_y(int(c), self.t)
                if y > 0 and int(v.comp[self.n]) != c:
                    ys[frozenset(int(x) for x in v.members[c])] = y
            out.append(ys)
        return tuple(out)

    def dual_total(self, p: int) -> float:
        """``sum_S Y_p(S)`` at the current time (without building the sets)."""
        v = self.veh[p]
        total = sum(y for _, y in v.history)
        live = np.flatnonzero(v.alive)
        live = live[live != int(v.comp[self.n])]
        return float(total + np.sum(v.y0[live] + v.act[live] * self.t))

    def depot_trees(self) -> tuple[frozenset[int], ...]:
        """The targets in the component of each vehicle's depot."""
        n = self.n
        return tuple(frozenset(int(x) for x in v.members[int(v.comp[n])] if x != n) for v in self.veh)

    def components(self) -> tuple[tuple[frozenset[int], ...], ...]:
        """The current components of each vehicle that hold no depot."""
        return tuple(
            tuple(frozenset(int(x) for x in v.members[c]) for c in np.flatnonzero(v.alive) if int(v.comp[self.n]) != c)
            for v in self.veh
        )

    def forests(self) -> tuple[tuple[tuple[int, int], ...], ...]:
        """The edges added so far, per vehicle."""
        return tuple(tuple(v.forest) for v in self.veh)

    def result(self) -> ForestResult:
        """The forests, duals and depot trees at the current time."""
        n = self.n
        return ForestResult(
            forests=self.forests(),
            duals=self.duals(),
            components=self.components(),
            depot_trees=self.depot_trees(),
            marked=tuple(frozenset(int(x) for x in np.flatnonzero(v.marked[:n])) for v in self.veh),
            weights=self.weights,
            events=self.events,
            edge_events=self.edge_events,
            bound_events=self.bound_events,
            time=self.t,
        )


def grow_forests(
    costs: Sequence[FloatArray], weights: Sequence[float], *, stop: StopRule = "inactive", cascade: bool = False
) -> ForestResult:
    """Run the main loop (Algorithm 3) for fixed ``W`` on costs in chain order.

    Parameters
    ----------
    costs : sequence of ndarray, shape (n+1, n+1)
        One cost matrix per vehicle, in chain order; node ``n`` is that vehicle's depot.
    weights : sequence of float
        ``W_p`` in the same order.
    stop : {"inactive", "covered"}
        End when no component is active (default), or as soon as every target is in
        some depot's tree (the paper's prose).
    cascade : bool
        When a component joins vehicle ``p``'s depot, deactivate the components inside
        it of every later vehicle ``p+1 .. m-1`` (the notation table's ``Children_k``),
        not only of vehicle ``p+1`` (the two-vehicle source).

    Returns
    -------
    ForestResult
    """
    return PrimalDualForest(costs, weights, stop=stop, cascade=cascade).run()
