"""Vehicle trajectories for the conflict search, built fast and with their mission boxes at hand.

:func:`tetherplan.plan.route_trajectory` spends most of its time on one
``np.linalg.norm`` per leg; a vehicle's legs recur from one resolution to the next
(a move changes one or two legs of a route), so :class:`Tracks` keeps each leg's flight
time and builds the rows from them with the same float operations in the same order:
the trajectory is bit for bit ``route_trajectory``'s.  With each trajectory it keeps
the suffix minima and maxima of its places, so the mission box of
:func:`tetherplan.check.mission_boxes` from any ``start`` on is a look-up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from .clock import track_rows

FloatArray = NDArray[np.float64]
Key = tuple[tuple[int, ...], tuple[float, ...]]


@dataclass(frozen=True)
class Track:
    """One vehicle's trajectory (rows ``[t, x, y, z]``) and the suffix bounds of its places."""

    version: int  # distinct per (vehicle, route and waits): equal versions mean equal trajectories
    trajectory: FloatArray
    times: FloatArray
    low: FloatArray  # low[r] = min over rows r.. of the places and the depot
    high: FloatArray

    @property
    def end(self) -> float:
        return float(self.trajectory[-1, 0])

    def box(self, start: float) -> tuple[FloatArray, FloatArray]:
        """``mission_boxes(...)[k]``: the box of the depot and of every place from ``start`` on."""
        rows = len(self.times)
        first = int(np.searchsorted(self.times, start, side="left"))  # the first row at or after start
        last = max(first - 1, 0) if first < rows else rows - 1
        return self.low[last], self.high[last]


class Tracks:
    """Trajectories of the vehicles of ``instance``, cached by route and waits."""

    def __init__(self, instance: Instance) -> None:
        self.instance = instance
        self._legs: list[dict[tuple[int, int], float]] = [{} for _ in range(instance.m)]
        self._tracks: list[dict[Key, Track]] = [{} for _ in range(instance.m)]
        self._count = 0

    def get(self, k: int, key: Key) -> Track:
        """The track of vehicle ``k`` flying ``key = (route, waits)``."""
        track = self._tracks[k].get(key)
        if track is None:
            track = self._build(k, key)
            self._tracks[k][key] = track
        return track

    def _flight(self, k: int, a: int, b: int) -> float:
        """``route_trajectory``'s flight time from node ``a`` to ``b`` (-1: the depot)."""
        legs = self._legs[k]
        time = legs.get((a, b))
        if time is None:
            inst = self.instance
            here = inst.depots[k] if a < 0 else inst.targets[a]
            goal = inst.depots[k] if b < 0 else inst.targets[b]
            time = float(np.linalg.norm(goal - here)) / float(inst.speed[k])
            legs[(a, b)] = time
        return time

    def _build(self, k: int, key: Key) -> Track:
        inst = self.instance
        route, waits = key
        depot = inst.depots[k]
        if route:
            legs = self._legs[k]
            ids = [-1, *route, -1]
            ends = list(zip(ids[:-1], ids[1:], strict=True))
            flights = [legs.get(e) for e in ends]
            for i, f in enumerate(flights):
                if f is None:
                    flights[i] = self._flight(k, *ends[i])
            # route_trajectory's arithmetic, term for term (clock.trajectory_rows), in one compiled call
            traj, low, high = track_rows(
                depot,
                inst.targets,
                np.array(route, dtype=np.int64),
                np.array(flights, dtype=float),
                inst.service_time,
                np.array(waits, dtype=float),
            )
        else:
            traj = np.empty((1, 4))
            traj[0, 0], traj[0, 1:] = 0.0, depot
            low, high = depot[None, :].copy(), depot[None, :].copy()
        self._count += 1
        return Track(self._count, traj, traj[:, 0].copy(), low, high)
