"""Schedules: routes plus the waits inserted before each leg, and their timing.

Vehicle ``k`` visits the nodes ``0 = depot, 1..L = route, L+1 = depot``.  Leg ``l``
goes from node ``l`` to node ``l + 1``; ``waits[k][l]`` is how long the vehicle
loiters at node ``l`` (after any service) before it starts leg ``l``.  This is
the object Algorithms 5-7 of the paper edit: time scheduling adds to a wait,
route modification moves a target between routes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from ...plan import Plan
from .clock import tour_timing

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Timing:
    """Arrival and departure times of one vehicle at each of its nodes (depot first and last)."""

    points: FloatArray  # (L + 2, 3) node positions
    arrive: FloatArray  # (L + 2,)
    depart: FloatArray  # (L + 2,); the last entry equals the final arrival

    @property
    def legs(self) -> int:
        """Number of legs (0 for a vehicle that stays home)."""
        return len(self.points) - 1

    def node_at(self, t: float) -> tuple[int, bool]:
        """``(l, moving)``: the leg ``l`` flown at time ``t``, or the node ``l`` it stays at."""
        if self.legs == 0 or t >= self.arrive[-1]:
            return self.legs, False
        for node in range(self.legs + 1):
            if t < self.depart[node]:
                return node, False
            if t < self.arrive[node + 1]:
                return node, True
        return self.legs, False


@dataclass
class Schedule:
    """Mutable routes and waits of every vehicle of an instance."""

    instance: Instance
    routes: list[list[int]]
    waits: list[list[float]]

    @classmethod
    def unscheduled(cls, instance: Instance, routes: list[list[int]]) -> Schedule:
        """Routes flown at full speed with no waiting."""
        routes = [list(map(int, r)) for r in routes]
        return cls(instance, routes, [[0.0] * (len(r) + 1) for r in routes])

    def copy(self) -> Schedule:
        return Schedule(self.instance, [list(r) for r in self.routes], [list(w) for w in self.waits])

    def key(self) -> tuple[tuple[int, ...], ...]:
        """The routes as a hashable value (to detect route modifications that cycle)."""
        return tuple(tuple(r) for r in self.routes)

    def timing(self, k: int) -> Timing:
        inst = self.instance
        pts, arrive, depart = tour_timing(  # the node-by-node clock, compiled (the last node has no wait)
            inst.depots[k],
            inst.targets,
            np.array(self.routes[k], dtype=np.int64),
            inst.service_time,
            np.array(self.waits[k], dtype=float),
            float(inst.speed[k]),
        )
        return Timing(pts, arrive, depart)

    def timings(self) -> list[Timing]:
        return [self.timing(k) for k in range(self.instance.m)]

    def makespan(self) -> float:
        return max(float(t.arrive[-1]) for t in self.timings())

    def tour_times(self) -> list[float]:
        """Each vehicle's tour time without waiting (travel plus service)."""
        return [self.instance.tour_time(k, r) for k, r in enumerate(self.routes)]

    def total_wait(self) -> float:
        return float(sum(sum(w) for w in self.waits))

    def to_plan(self, method: str, stats: dict | None = None) -> Plan:
        return Plan.from_routes(self.instance, self.routes, self.waits, method=method, stats=stats or {})

    def remove(self, k: int, pos: int) -> int:
        """Remove the target at route position ``pos`` of vehicle ``k``; its wait goes with it."""
        target = self.routes[k].pop(pos)
        self.waits[k].pop(pos + 1)
        return target

    def insert(self, k: int, pos: int, target: int) -> None:
        """Insert ``target`` at route position ``pos`` of vehicle ``k`` with no wait."""
        self.routes[k].insert(pos, target)
        self.waits[k].insert(pos + 1, 0.0)
