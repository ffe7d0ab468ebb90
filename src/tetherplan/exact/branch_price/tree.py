"""Branch-and-price at one trial makespan ``T``: is there a plan whose every route lasts ``<= T``?

A node is a set of assignment rules ``allow[k, i]`` (may vehicle ``k`` serve target ``i``).  Its
LP is the covering master restricted to allowed columns, priced with prize 0 on the forbidden
targets (:meth:`tetherplan.exact.setpart.search.ColumnSearch.trial`), so a certificate at a node
proves that no plan obeying its rules fits ``T``.  Otherwise the node branches on a pair
``(k, i)``: ``i`` not served by ``k`` | ``i`` served by ``k`` (forbidden to every other vehicle).
Both children partition the node's plans, and the pricing stays the same problem with fewer
targets.  When every target is fixed to a vehicle the node is decided exactly by each vehicle's
shortest route through its targets (:mod:`.leaf`).  Depth-first, the likelier child first.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from ..mdtsp.result import route_makespan
from ..setpart.pricing import feasible_limit
from ..setpart.search import ColumnSearch
from .leaf import shortest_route
from .rounding import SHARE_EPS, integral_routes, master_mip, remaining, rounded_routes, shares

logger = logging.getLogger(__name__)

MIP_EVERY = 20  # nodes between two restricted-master MIPs (over all columns of duration <= T)
MIP_CAP = 5.0  # seconds, at most, per such MIP


@dataclass(frozen=True)
class Decision:
    """Outcome of :func:`decide`: ``"infeasible"`` (proven), ``"feasible"`` (``routes`` fit ``T``)
    or ``"time_limit"``; ``nodes`` explored."""

    outcome: str
    routes: list[list[int]] | None
    nodes: int


@dataclass
class _Node:
    allow: NDArray[np.bool_]  # allow[k, i]
    fixed: NDArray[np.int64]  # fixed[i] = k, or -1

    def child(self, k: int, i: int, serve: bool, twins: list[int]) -> _Node:
        """The child "``i`` served by ``k``" (``serve``) or "not by ``k``".  ``twins`` are the vehicles
        interchangeable with ``k`` here (``k`` among them, see :func:`_twins`): "by one of them" is
        "by the first" up to renaming them, and "not by ``k``" becomes "by none of them"."""
        allow, fixed = self.allow.copy(), self.fixed.copy()
        if serve:
            k = twins[0]
            allow[:, i] = False
            allow[k, i] = True
            fixed[i] = k
        else:
            allow[twins, i] = False
            if allow[:, i].sum() == 1:  # one vehicle left: fixed
                fixed[i] = int(np.flatnonzero(allow[:, i])[0])
        return _Node(allow, fixed)


def _twins(instance: Instance, node: _Node, k: int) -> list[int]:
    """Vehicles interchangeable with ``k`` at ``node``, ``k`` included, in index order: same depot and
    speed, no target fixed to them, the same rules.  Swapping the routes of two of them maps the
    node's plans onto themselves, so branching may treat them as one (symmetry breaking)."""
    used = set(node.fixed[node.fixed >= 0].tolist())
    if k in used:
        return [k]
    same = [
        e
        for e in range(instance.m)
        if e not in used
        and np.array_equal(instance.depots[e], instance.depots[k])
        and instance.speed[e] == instance.speed[k]
        and np.array_equal(node.allow[e], node.allow[k])
    ]
    return same


def decide(
    search: ColumnSearch,
    t: float,
    node_limit: int | None = None,
    offer: Callable[[list[list[int]]], None] = lambda routes: None,
) -> Decision:
    """Branch-and-price for the decision "some plan has makespan ``<= t``" (module docstring).

    ``offer`` receives every plan the tree builds on the way (rounded LP shares), so the caller
    may keep the best even when it does not fit ``t``.
    """
    instance = search.instance
    n, m = instance.n, instance.m
    limit = feasible_limit(t)
    stack = [_Node(np.ones((m, n), dtype=bool), np.full(n, -1, dtype=np.int64))]
    nodes = 0
    while stack:
        if time.perf_counter() > search.deadline or (node_limit is not None and nodes >= node_limit):
            return Decision("time_limit", None, nodes)
        node = stack.pop()
        nodes += 1
        if np.all(node.fixed >= 0):
            verdict = _leaf(instance, node.fixed, limit, search.deadline)
            if verdict == "time_limit":
                return Decision("time_limit", None, nodes)
            if isinstance(verdict, list):
                return Decision("feasible", verdict, nodes)
            continue
        root = nodes == 1
        if nodes % MIP_EVERY == 0:  # now and then the columns found so far may already hold a plan
            found = master_mip(instance, search.master, limit, min(MIP_CAP, 0.1 * remaining(search.deadline)))
            if found is not None and found[1] <= limit:
                return Decision("feasible", found[0], nodes)
        trial, _ = search.trial(t, None if root else node.allow)
        if trial.outcome == "time_limit":
            return Decision("time_limit", None, nodes)
        if trial.outcome == "infeasible":
            continue
        sol = search.last
        assert sol is not None
        y = shares(sol, n, m)
        failing: list[int] = []
        rounded = rounded_routes(instance, y, node.allow)
        offer(rounded)
        if route_makespan(instance, rounded) <= limit:
            return Decision("feasible", rounded, nodes)
        if trial.outcome == "feasible":
            routes, failing = integral_routes(instance, sol, y, limit, search.deadline)
            if routes is not None:
                return Decision("feasible", routes, nodes)
            if any(np.all(node.fixed[y[k] >= 1.0 - SHARE_EPS] == k) for k in failing):
                continue  # a vehicle's fixed targets alone do not fit: no plan at this node
        k, i = _branch_pair(y, node, failing)
        serve_first = y[k, i] >= 0.5
        twins = _twins(instance, node, k)
        kids = [node.child(k, i, False, twins), node.child(k, i, True, twins)]
        stack.extend(kids if serve_first else kids[::-1])  # the last pushed is explored first
    return Decision("infeasible", None, nodes)


def _branch_pair(y: NDArray[np.float64], node: _Node, failing: list[int]) -> tuple[int, int]:
    """The pair to branch on: the most fractional share among unfixed targets; without one, an
    unfixed target of a vehicle whose targets do not fit; else the unfixed target with the largest share."""
    free = node.fixed < 0
    open_pairs = node.allow & free[None, :]
    frac = np.where(open_pairs & (y > SHARE_EPS) & (y < 1.0 - SHARE_EPS), np.abs(y - 0.5), np.inf)
    if np.isfinite(frac).any():
        a, b = np.unravel_index(int(np.argmin(frac)), frac.shape)
        return int(a), int(b)
    for k in failing:
        cand = np.flatnonzero(open_pairs[k] & (y[k] > SHARE_EPS))
        if cand.size:
            return k, int(cand[0])
    score = np.where(open_pairs, y, -1.0)
    a, b = np.unravel_index(int(np.argmax(score)), score.shape)
    return int(a), int(b)


def _leaf(instance: Instance, fixed: NDArray[np.int64], limit: float, deadline: float) -> list[list[int]] | str:
    """Every target fixed: the plan of shortest routes if each fits ``limit``, else ``"infeasible"``
    (or ``"time_limit"`` when a shortest route was not proven in time)."""
    routes = []
    for k in range(instance.m):
        found = shortest_route(instance, k, np.flatnonzero(fixed == k).tolist(), remaining(deadline))
        if found is None:
            return "time_limit"
        if found[1] > limit:
            return "infeasible"
        routes.append(found[0])
    return routes
