"""Route modification (the paper's Algorithm 6): move the responsible target to another vehicle.

At a conflict between vehicles ``i`` and ``j`` the nodes of their current cable
planes are candidates (line 1); the responsible ones are those whose tether
segment meets the other vehicle's current cable plane (line 2).  The chosen
target leaves its route and goes, at its cheapest insertion position, to the
other vehicle that gives the lowest maximum tour time (line 4), waits kept.
Route sets seen before are skipped so that modifications cannot cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain

import numpy as np
from numba.typed import List

from ...tours import cheapest_position
from .cable_planes import DEPOT, CablePlanes
from .insert_kernel import cheapest_positions
from .schedule import Schedule, Timing
from .wait import node_id


@dataclass(frozen=True)
class MoveOption:
    """Move ``target`` from route position ``from_pos`` of ``source`` to ``to_pos`` of ``dest``."""

    target: int
    source: int
    from_pos: int
    dest: int
    to_pos: int
    makespan: float


def _current_nodes(timing: Timing, t_star: float) -> list[int]:
    at, moving = timing.node_at(t_star)
    return [at, at + 1] if moving else [at]


def _plane(schedule: Schedule, k: int, nodes: list[int]) -> tuple[int, int]:
    ids = [node_id(schedule, k, n) for n in nodes]
    return (ids[0], ids[-1])


def best_insertion(schedule: Schedule, costs: list, k: int, target: int) -> tuple[int, float]:
    """Cheapest position to insert ``target`` into vehicle ``k``'s route and the added time."""
    inst = schedule.instance
    pos, added = cheapest_position(costs[k], inst.n, schedule.routes[k], target)
    return pos, added + float(inst.service_time[target])


class Insertions:
    """:func:`best_insertion` into every other vehicle at once (:func:`.insert_kernel.cheapest_positions`).

    Each added cost is computed as :func:`tetherplan.tours.insertion_costs` computes it
    (``c[a, t] + c[t, b] - c[a, b]``, from the same matrix entries) and the first of equal
    minima wins, so the answers are the same to the last digit.
    """

    def __init__(self, schedule: Schedule, costs: list) -> None:
        self.depot = schedule.instance.n
        self.service = schedule.instance.service_time
        self.costs = List(costs) if costs else None

    def table(self, schedule: Schedule, target: int, skip: int) -> tuple[np.ndarray, np.ndarray]:
        """Per vehicle ``k != skip``: ``best_insertion(schedule, costs, k, target)`` as (positions, added times)."""
        assert self.costs is not None
        routes = schedule.routes
        offsets = np.zeros(len(routes) + 1, dtype=np.int64)
        np.cumsum([len(r) for r in routes], out=offsets[1:])
        flat = np.fromiter(chain.from_iterable(routes), dtype=np.int64, count=int(offsets[-1]))
        pos, added = cheapest_positions(self.costs, flat, offsets, self.depot, target, skip)
        return pos, added + float(self.service[target])


def _moved_key(key: tuple[tuple[int, ...], ...], option: MoveOption) -> tuple[tuple[int, ...], ...]:
    """The routes key after ``apply_move(schedule, option)``, from the key before it."""
    routes = list(key)
    src, dst = routes[option.source], routes[option.dest]
    routes[option.source] = src[: option.from_pos] + src[option.from_pos + 1 :]
    routes[option.dest] = dst[: option.to_pos] + (option.target,) + dst[option.to_pos :]
    return tuple(routes)


def route_modification(
    schedule: Schedule,
    timings: list[Timing],
    planes: CablePlanes,
    costs: list,
    i: int,
    j: int,
    t_star: float,
    visited: set,
    insertions: Insertions | None = None,
) -> MoveOption | None:
    """Algorithm 6 for the conflict of ``i`` and ``j`` at ``t_star``; ``None`` if no move is possible.

    ``insertions`` (made for ``costs``) may be kept by a caller that modifies routes again and again.
    """
    insertions = insertions or Insertions(schedule, costs)
    nodes = {k: _current_nodes(timings[k], t_star) for k in (i, j)}
    candidates: list[tuple[int, int]] = []  # (vehicle, node index in its tour)
    responsible: list[tuple[int, int]] = []
    for r, other in ((i, j), (j, i)):
        plane = _plane(schedule, other, nodes[other])
        for node in nodes[r]:
            if node_id(schedule, r, node) == DEPOT:
                continue
            candidates.append((r, node))
            if planes.tether_conflicts_leg(r, node_id(schedule, r, node), other, *plane):
                responsible.append((r, node))
    spans = [float(t.arrive[-1]) for t in timings]
    best: MoveOption | None = None
    key = schedule.key()
    for r, node in responsible or candidates:
        pos = node - 1
        target = schedule.routes[r][pos]
        c = costs[r]
        route = schedule.routes[r]
        prev = route[pos - 1] if pos > 0 else schedule.instance.n
        nxt = route[pos + 1] if pos + 1 < len(route) else schedule.instance.n
        saved = c[prev, target] + c[target, nxt] - c[prev, nxt] + float(schedule.instance.service_time[target])
        saved += schedule.waits[r][node]  # the wait after the target leaves with it
        positions, adds = insertions.table(schedule, target, r)
        # the makespan after moving the target to each k: the largest of r's shorter tour,
        # k's longer one and every other tour (a max of the same numbers as before)
        tours = np.array(spans)
        others = tours.copy()
        others[r] = -np.inf
        top = int(np.argmax(others))
        first, second = others[top], np.max(np.delete(others, top)) if len(others) > 1 else -np.inf
        makespans = np.maximum(np.maximum(spans[r] - saved, tours + adds), first)
        makespans[top] = max(spans[r] - saved, spans[top] + adds[top], second)
        for k in range(schedule.instance.m):
            if k == r:
                continue
            makespan = float(makespans[k])
            if best is not None and (makespan, target, k) >= (best.makespan, best.target, best.dest):
                continue
            option = MoveOption(target, r, pos, k, int(positions[k]), makespan)
            if _moved_key(key, option) in visited:
                continue
            best = option
    return best


def apply_move(schedule: Schedule, option: MoveOption) -> None:
    schedule.remove(option.source, option.from_pos)
    schedule.insert(option.dest, option.to_pos, option.target)
