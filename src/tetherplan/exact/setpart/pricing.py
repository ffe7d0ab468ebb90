"""Pricing for one vehicle: its best routes for a prize vector, and an upper bound on the best prize.

The routes come from the ng-route labeling (:mod:`.labeling`); an ng-route may revisit a target.
Each is returned as found (a column of the ng-relaxed master, a target counted per visit) and
shortcut to its first visits, which by the triangle inequality (Euclidean travel, service times
``>= 0``) is an elementary route that is no longer.  Durations are recomputed here from the
instance's cost matrix, so a column's duration does not depend on the labeling's sums.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from .bidir import JOIN_BUDGET, join_halves, node_groups, parity_groups
from .completion import MAX_NG, completion_tables, ng_neighbourhoods, ng_tables
from .cuts import RowCuts
from .labeling import label_routes

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

DEFAULT_NG_SIZE = 10
EXACT_LABEL_CAP = 20_000_000  # labels per exact call; beyond it the bound folds in the heap's bounds


def twin_of(instance: Instance) -> list[int]:
    """Per vehicle, the first vehicle with the same depot and speed (itself if none comes before).

    Such twins have the same travel-time matrix (it is computed from the depot and the speed
    alone) and the same service times, so the same pricing problem for the same prizes.
    """
    out: list[int] = []
    for k in range(instance.m):
        out.append(
            next(
                e
                for e in range(k + 1)
                if np.array_equal(instance.depots[e], instance.depots[k]) and instance.speed[e] == instance.speed[k]
            )
        )
    return out


def feasible_limit(t: float) -> float:
    """The duration limit used for ``T``: routes up to ``T (1 + 1e-9) + 1e-9`` count as feasible."""
    return t * (1.0 + 1e-9) + 1e-9


@dataclass(frozen=True)
class Priced:
    """The outcome of one pricing call.

    Attributes
    ----------
    routes : tuple of tuple of int
        Routes (target order, depot implied) whose prize may exceed ``theta``, best first: the
        ng-routes found (a target may repeat) and their elementary shortcuts.
    durations, prizes : tuple of float
        Their durations and prizes (a repeated target counts each time), recomputed here.
    ub : float
        Upper bound on the prize of every elementary route of duration ``<= T`` (only when ``exact``).
    exact : bool
        True when the call was exact (no per-node cap), so ``ub`` is valid.
    complete : bool
        False when the label cap or the join's budget stopped an exact call (``ub`` is still valid,
        only weaker, and improving routes may be missing).
    labels : int
        Labels created.
    """

    routes: tuple[tuple[int, ...], ...]
    durations: tuple[float, ...]
    prizes: tuple[float, ...]
    ub: float
    exact: bool
    complete: bool
    labels: int


class VehiclePricer:
    """The pricing problem of vehicle ``k``: prize-collecting orienteering from its depot.

    Parameters
    ----------
    instance : Instance
        The instance.
    k : int
        The vehicle.
    ng_size : int
        Size of the ng-neighbourhoods (nearest targets, itself included).
    ng_sets : sequence of sequence of int, optional
        Explicit neighbourhoods (``ng_sets[j][0] == j``) instead of the ``ng_size`` nearest.
    bidirectional : bool
        Label half-routes and join them (:mod:`.bidir`); ignored when the travel times are not
        symmetric.

    Attributes
    ----------
    parity : bool
        Under subset-row charges, also drop labels dominated parity-wise (:mod:`.labeling`); True
        by default, False only to measure what that saves (``benchmarks/setpart_parity.py``).
    """

    def __init__(
        self,
        instance: Instance,
        k: int,
        ng_size: int = DEFAULT_NG_SIZE,
        bidirectional: bool = True,
        ng_sets: Sequence[Sequence[int]] | None = None,
    ) -> None:
        self.k = k
        self.cost: FloatArray = np.ascontiguousarray(instance.cost_matrix(k), dtype=np.float64)
        self.service: FloatArray = np.ascontiguousarray(instance.service_time, dtype=np.float64)
        if ng_sets is None:
            ng_list, _ = ng_neighbourhoods(self.cost, ng_size)
            ng_sets = ng_list.tolist()
        self.sets: list[list[int]] = [list(map(int, s)) for s in ng_sets]
        self.ng_list, self.ng_pos = ng_tables(self.sets, instance.n)
        # the bidirectional join reads a label backwards: only sound for symmetric travel times
        self.bidirectional = bidirectional and bool(np.array_equal(self.cost, self.cost.T))
        self.calls = 0
        self.parity = True

    def neighbourhoods(self) -> tuple[tuple[int, ...], ...]:
        """The current ng-neighbourhoods (each led by its own target)."""
        return tuple(tuple(s) for s in self.sets)

    def forbid_cycles(self, walk: Sequence[int]) -> int:
        """Decremental state-space relaxation: remember every revisited target along its cycle.

        For each pair of consecutive visits of a target ``u`` in ``walk``, ``u`` joins the
        neighbourhood of every target visited in between (while it has room, ``MAX_NG``), so the
        labeling no longer allows that cycle.  Any neighbourhoods containing their own target give a
        valid relaxation, so this only tightens the bound.  Returns the number of additions.
        """
        added = 0
        last: dict[int, int] = {}
        for pos, u in enumerate(walk):
            if u in last:
                for v in walk[last[u] + 1 : pos]:
                    if u not in self.sets[v] and len(self.sets[v]) < MAX_NG:
                        self.sets[v].append(u)
                        added += 1
            last[u] = pos
        if added:
            self.ng_list, self.ng_pos = ng_tables(self.sets, len(self.sets))
        return added

    def duration(self, route: tuple[int, ...]) -> float:
        """Duration of ``route`` (travel from and back to the depot plus service)."""
        if not route:
            return 0.0
        depot = self.cost.shape[0] - 1
        nodes = [depot, *route, depot]
        travel = float(sum(self.cost[a, b] for a, b in zip(nodes[:-1], nodes[1:], strict=True)))
        return travel + float(self.service[list(route)].sum())

    def price(
        self,
        prize: FloatArray,
        t: float,
        theta: float,
        *,
        per_node_cap: int = 0,
        loose: bool = False,
        label_cap: int = EXACT_LABEL_CAP,
        max_routes: int = 20,
        cuts: RowCuts | None = None,
        join_budget: int = JOIN_BUDGET,
    ) -> Priced:
        """Routes of duration ``<= T`` with prize above ``theta``, and (exact mode) an upper bound.

        Parameters
        ----------
        prize : ndarray, shape (n,)
            Prize of each target; negative values are treated as 0.
        t : float
            The trial makespan ``T``.
        theta : float
            Threshold: only labels that may still beat it are kept; ``ub >= theta``.
        per_node_cap : int
            0 for an exact call; otherwise a heuristic keeping that many labels per target.
        loose : bool
            Heuristic dominance that ignores the ng-memories (far fewer labels).
        label_cap : int
            Labels after which an exact call stops (its bound stays valid).
        max_routes : int
            Most routes returned.
        cuts : RowCuts, optional
            Subset-row cuts and their charges: a route's prize is its targets' prizes minus
            ``sigma[c]`` per second visit of cut ``c``'s targets (:mod:`.cuts`).
        join_budget : int
            Groups and pairs the charged bidirectional join looks at exactly; beyond, the rest count
            by a looser bound and the call reports itself incomplete.
        """
        self.calls += 1
        gain = np.ascontiguousarray(np.maximum(np.asarray(prize, dtype=np.float64), 0.0))
        cb_off, cum_w, cum_p = completion_tables(self.cost, self.service, gain)
        t_max = feasible_limit(t)
        half = 0.5 * t_max if self.bidirectional else np.inf
        rows = cuts if cuts is not None else RowCuts.none(len(gain))
        node, parent, time, close_ids, close_prize, ub, complete, labels, lab_prize, lab_mask, proc_ids, par = (
            label_routes(
                self.cost,
                self.service,
                gain,
                t_max,
                self.ng_list,
                self.ng_pos,
                cb_off,
                cum_w,
                cum_p,
                float(theta),
                int(per_node_cap),
                int(label_cap),
                bool(loose),
                float(half),
                rows.vcuts,
                rows.sigma,
                rows.vmem,
                self.parity,
            )
        )
        walks = [_path(node, parent, int(i)) for i in close_ids[np.argsort(-close_prize, kind="stable")][:max_routes]]
        if self.bidirectional:
            args = (
                self.cost,
                node,
                time,
                lab_prize,
                lab_mask,
                self.ng_pos,
                proc_ids,
                len(gain),
                half,
                t_max,
                float(theta),
            )
            if bool(np.any(rows.sigma > 0.0)):  # charged: pairs grouped by the backward labels' parities
                groups = parity_groups(node, par, proc_ids, len(gain), rows.sigma, join_budget)
            else:
                groups = node_groups(node, proc_ids, len(gain))
            joined, vals, fwd, bwd, cut_short = join_halves(*args, *groups)
            ub = max(float(ub), float(joined))
            complete = complete and not cut_short  # like a label cap: valid bound, columns may be missing
            for q in np.argsort(-vals, kind="stable")[:max_routes]:
                back = _path(node, parent, int(bwd[q]))
                walks.append(_path(node, parent, int(fwd[q])) + back[::-1])
        found: dict[tuple[int, ...], float] = {}
        for path in walks:
            walk = tuple(path)
            for route in (walk, tuple(dict.fromkeys(walk))):  # the ng-route and its elementary shortcut
                if route not in found:
                    found[route] = float(gain[list(route)].sum()) - rows.charge(route)
        ordered = sorted(found.items(), key=lambda item: -item[1])
        routes = tuple(r for r, _ in ordered)
        return Priced(
            routes=routes,
            durations=tuple(self.duration(r) for r in routes),
            prizes=tuple(p for _, p in ordered),
            ub=max(float(ub), 0.0),  # the empty route (the vehicle stays home) has prize 0
            exact=per_node_cap == 0 and not loose,
            complete=bool(complete),
            labels=int(labels),
        )


def _path(node: NDArray[np.int64], parent: NDArray[np.int64], idx: int) -> list[int]:
    """Targets of label ``idx`` from the depot on."""
    path: list[int] = []
    while idx >= 0:
        path.append(int(node[idx]))
        idx = int(parent[idx])
    return path[::-1]
