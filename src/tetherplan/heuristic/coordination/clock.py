"""The running clocks of a vehicle's tour, compiled: :meth:`.Schedule.timing` and :class:`.tracks.Tracks`.

Both walk the tour node by node adding flight, service and wait times; these kernels do
the same float64 additions in the same order (only the loop left Python), so the times
are bit for bit the ones of the loops they replace.  A leg's length is
``sqrt((dx*dx + dy*dy) + dz*dz)``, the sum in the order ``np.linalg.norm`` adds three squares.
"""

from __future__ import annotations

import math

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


@njit(cache=True)
def tour_timing(
    depot: FloatArray, targets: FloatArray, route: IntArray, service_time: FloatArray, waits: FloatArray, speed: float
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """``Schedule.timing``'s node places, arrivals and departures in one call.

    ``waits`` are the schedule's waits of the vehicle (missing ones count as 0, the last node has none).
    """
    legs = route.shape[0] + 1 if route.shape[0] else 0
    pts = np.empty((legs + 1, 3))
    pts[0] = depot
    for i in range(route.shape[0]):
        pts[i + 1] = targets[route[i]]
    if legs:
        pts[legs] = depot
    service = np.zeros(legs + 1)
    for i in range(route.shape[0]):
        service[i + 1] = service_time[route[i]]
    travel = np.empty(legs)
    for i in range(legs):
        dx, dy, dz = pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1], pts[i + 1, 2] - pts[i, 2]
        travel[i] = math.sqrt((dx * dx + dy * dy) + dz * dz) / speed
    pad = np.zeros(legs + 1)
    for i in range(min(waits.shape[0], legs)):
        pad[i] = waits[i]
    arrive, depart = arrive_depart(travel, service, pad)
    return pts, arrive, depart


@njit(cache=True)
def track_rows(
    depot: FloatArray,
    targets: FloatArray,
    route: IntArray,
    flights: FloatArray,
    service_time: FloatArray,
    waits: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:  # pragma: no cover - compiled
    """A :class:`.tracks.Track`'s rows ``[t, x, y, z]`` and the suffix minima and maxima of its places.

    ``flights[i]`` is leg ``i``'s flight time, ``waits`` the vehicle's waits (missing ones 0).
    """
    legs = flights.shape[0]
    service = np.zeros(legs)
    for i in range(route.shape[0]):
        service[i + 1] = service_time[route[i]]
    pad = np.zeros(legs)
    for i in range(min(waits.shape[0], legs)):
        pad[i] = waits[i]
    times, where = trajectory_rows(flights, service, pad)
    rows = times.shape[0]
    traj = np.empty((rows, 4))
    for r in range(rows):
        w = where[r]
        traj[r, 0] = times[r]
        for c in range(3):
            traj[r, 1 + c] = depot[c] if w == 0 or w == legs else targets[route[w - 1], c]
    low, high = np.empty((rows, 3)), np.empty((rows, 3))
    for c in range(3):
        lo, hi = traj[rows - 1, 1 + c], traj[rows - 1, 1 + c]
        for r in range(rows - 1, -1, -1):
            lo = min(lo, traj[r, 1 + c])
            hi = max(hi, traj[r, 1 + c])
            low[r, c] = min(lo, depot[c])
            high[r, c] = max(hi, depot[c])
    return traj, low, high
