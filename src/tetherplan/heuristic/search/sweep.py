"""A sweep start for the min-max search when every vehicle leaves from one depot.

With a shared depot, good min-max tours are petals: each vehicle serves one angular sector
around the depot (the classic sweep of Gillett & Miller, Operations Research 22(2), 1974).
On pr1002 with m = 10, LKH-3's best-known tours form ten clean sectors; the search started
from a split TSP tour ended 1.5-2.6 % above them in 5 of its 10 runs of 60 s, with routes that
cross each other, and started from these sectors within 0.7 % in 6 of 6 (``results/mtsp/README.md``,
"The sweep start").

:func:`sweep_routes` orders the targets by their angle around the depot, starting after the
widest empty angle (behind a depot on the edge of the area), and cuts that order into at most
``m`` consecutive sectors: each sector's tour is built by cheapest insertion, and a sector is
closed when the next target would take its tour time above ``T`` (the last vehicle takes the
rest).  ``T`` is bisected between a value at which the last sector does not fit and one at which
it does.  The search then re-routes and improves the tours; only the sectors matter.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ...errors import TetherplanError
from ...instance import Instance
from .state import long_routes, node_distances

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BISECTIONS = 50  # halvings of the bracket on T: its width ends below 1e-15 of the one-tour time


def one_depot(instance: Instance) -> bool:
    """Whether all depots stand at one point (within :attr:`Instance.depot_separation`)."""
    gaps = np.linalg.norm(instance.depots - instance.depots[0], axis=1)
    return bool(np.all(gaps < instance.depot_separation))


def angular_order(instance: Instance) -> IntArray:
    """The targets by angle around depot 0 (horizontal plane), starting after the widest empty angle."""
    rel = instance.targets[:, :2] - instance.depots[0, :2]
    angle = np.arctan2(rel[:, 1], rel[:, 0])
    order = np.lexsort((np.hypot(rel[:, 0], rel[:, 1]), angle))  # by angle, ties by distance
    ordered = angle[order]
    gaps = np.diff(np.concatenate([ordered, [ordered[0] + 2 * np.pi]]))
    return np.roll(order, -(int(np.argmax(gaps)) + 1)).astype(np.int64)


@njit(cache=True)
def _sectors(
    dist: FloatArray, speed: FloatArray, serv: FloatArray, order: IntArray, m: int, limit: float, out: IntArray
) -> float:  # pragma: no cover - compiled
    """Cut ``order`` into sectors for vehicles 0, 1, ... by tour time ``limit`` (the last takes the rest).

    Returns the longest tour time and writes the tours into ``out``: row ``k`` holds vehicle ``k``'s
    count, then its tour.  Node ``n + k`` is vehicle ``k``'s depot.
    """
    n = order.shape[0]
    tour = np.empty(n, dtype=np.int64)
    size = 0
    k = 0
    travel = 0.0  # of the open sector, in distance
    service = 0.0
    longest = 0.0
    for idx in range(n):
        v = order[idx]
        depot = n + k
        best, at = np.inf, 0
        for p in range(size + 1):  # cheapest insertion between tour[p - 1] and tour[p] (depot at the ends)
            a = depot if p == 0 else tour[p - 1]
            b = depot if p == size else tour[p]
            extra = dist[a, v] + dist[v, b] - dist[a, b]
            if extra < best:
                best, at = extra, p
        time = (travel + best) / speed[k] + service + serv[v]
        if size > 0 and time > limit and k < m - 1:
            longest = max(longest, travel / speed[k] + service)
            out[k, 0] = size
            out[k, 1 : size + 1] = tour[:size]
            k += 1
            size, at = 0, 0
            best = 2.0 * dist[n + k, v]
            travel, service = 0.0, 0.0
        for p in range(size, at, -1):
            tour[p] = tour[p - 1]
        tour[at] = v
        size += 1
        travel += best
        service += serv[v]
    out[k, 0] = size
    out[k, 1 : size + 1] = tour[:size]
    out[k + 1 :, 0] = 0
    return max(longest, travel / speed[k] + service)


Arrays = tuple[FloatArray, FloatArray, FloatArray, IntArray]  # distances, speeds, service times, order


def _arrays(instance: Instance, dist: FloatArray | None = None) -> Arrays:
    dist = node_distances(instance) if dist is None else dist
    # writable copies, as the search's own: the instance's arrays are read-only, and numba would
    # compile a second version of the kernel for them
    speed = np.array(instance.speed, dtype=np.float64)
    serv = np.array(instance.service_time, dtype=np.float64)
    return dist, speed, serv, angular_order(instance)


def _bisect(arrays: Arrays, m: int, out: IntArray) -> tuple[float, float]:
    dist, speed, serv, order = arrays
    # with every target on vehicle 0 the tour fits its own time: insertions never shorten a tour
    hi = _sectors(dist, speed, serv, order, 1, np.inf, out)
    lo = 0.0
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        if _sectors(dist, speed, serv, order, m, mid, out) <= mid:
            hi = mid
        else:
            lo = mid
    return lo, hi


def bisect_limit(instance: Instance) -> tuple[float, float]:
    """The bracket ``(lo, hi)`` on the sector limit ``T``.

    The sectors cut at ``hi`` have tour times at most ``hi``; those cut at ``lo`` have one above
    ``lo`` (unless every tour takes no time, when both are 0); and ``hi - lo`` is at most
    ``2 ** -BISECTIONS`` times the time of one tour through all targets.  Fitting need not be
    monotone in ``T``, so a lower ``T`` may fit again: the bisection keeps the bracket, it does
    not find a global least.
    """
    out = np.zeros((instance.m, instance.n + 1), dtype=np.int64)
    return _bisect(_arrays(instance), instance.m, out)


def sweep_routes(instance: Instance, dist: FloatArray | None = None) -> list[list[int]]:
    """Sectors around the shared depot, one per vehicle (some may be empty), as target lists.

    ``dist`` is :func:`.state.node_distances` of ``instance`` if the caller has it (the search
    does); else it is computed.

    The sectors are those cut at the ``hi`` of :func:`bisect_limit`.  Each list is its sector's
    cheapest-insertion tour, which the search then improves.  Every depot is taken to stand where
    depot 0 does (see :func:`one_depot`); tour times use each vehicle's own depot, speed and the
    service times.
    """
    arrays = _arrays(instance, dist)
    out = np.zeros((instance.m, instance.n + 1), dtype=np.int64)
    _, hi = _bisect(arrays, instance.m, out)
    dist, speed, serv, order = arrays
    _sectors(dist, speed, serv, order, instance.m, hi, out)
    return [[int(v) for v in out[k, 1 : out[k, 0] + 1]] for k in range(instance.m)]


def use_sweep(instance: Instance, start: str) -> bool:
    """Whether the search starts from :func:`sweep_routes` for ``start`` (see :class:`.ils.ImproveParams`).

    ``"auto"``: with one depot and long routes (the granular regime of :func:`.state.long_routes`),
    where it was measured; ``"sweep"``: with one depot, else an error; ``"input"``: never.
    """
    if start == "input":
        return False
    shared = one_depot(instance)
    if start == "sweep" and not shared:
        raise TetherplanError("the sweep start needs every vehicle at one depot; use start 'input' or 'auto'")
    return shared and (start == "sweep" or long_routes(instance.n, instance.m))
