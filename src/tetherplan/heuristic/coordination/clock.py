"""The running clocks of a vehicle's tour, compiled: :meth:`.Schedule.timing` and :class:`.tracks.Tracks`.

Both walk the tour node by node adding flight, service and wait times; these kernels do
the same float64 additions in the same order (only the loop left Python), so the times
are bit for bit the ones of the loops they replace.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def arrive_depart(travel: FloatArray, service: FloatArray, waits: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Arrival and departure at each node (``Schedule.timing``): ``waits[node]`` after the service."""  # noqa: D401
    nodes = service.shape[0]
    arrive = np.zeros(nodes)
    depart = np.zeros(nodes)
    for node in range(nodes):
        if node > 0:
            arrive[node] = depart[node - 1] + travel[node - 1]
        last = node == nodes - 1
        depart[node] = arrive[node] + (0.0 if last else service[node] + waits[node])
    return arrive, depart


@njit(cache=True)
def trajectory_rows(flights: FloatArray, service: FloatArray, waits: FloatArray) -> tuple[FloatArray, IntArray]:
    """Row times of ``route_trajectory`` and, per row, the tour position it stands at (0 = depot).

    ``flights[i]`` is the flight of leg ``i``, ``service[i]`` the service time at the
    start of leg ``i`` (0 at the depot) and ``waits[i]`` the wait before it (0 if none).
    """
    legs = flights.shape[0]
    times = np.empty(2 * legs + 1)
    where = np.empty(2 * legs + 1, dtype=np.int64)
    times[0], where[0] = 0.0, 0
    rows = 1
    t = 0.0
    for i in range(legs):
        w = waits[i]
        hold = service[i] + (w if w > 0.0 else 0.0)  # Python's max(0.0, w)
        if hold > 0:
            t += hold
            times[rows], where[rows] = t, i
            rows += 1
        t += flights[i]
        times[rows], where[rows] = t, i + 1
        rows += 1
    return times[:rows].copy(), where[:rows].copy()
