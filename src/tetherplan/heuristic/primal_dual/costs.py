"""Every vehicle's cost matrices at once, for the trials of the primal-dual heuristic.

:func:`.certificate.pd_costs` and :meth:`tetherplan.instance.Instance.cost_matrix` build one
``(n+1) x (n+1)`` matrix per call, each from an ``(n+1) x (n+1) x 3`` array of differences; at
n = 1000, m = 20 the two calls per vehicle took about 2 s.  The targets' block of the distances
is the same for every vehicle (only row and column ``n``, the depot, differ), so here it is
computed once, and each vehicle's depot distances on their own, with the same operations
(``np.linalg.norm`` of the same differences, then the division by the speed and the service
terms): the matrices are equal to those of the two functions, entry for entry (tested).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance

FloatArray = NDArray[np.float64]


def vehicle_costs(instance: Instance, *, service_in_costs: bool = True) -> tuple[FloatArray, list[FloatArray]]:
    """``pd_costs(instance, k)`` of every vehicle as one ``(m, n+1, n+1)`` stack, and every ``cost_matrix(k)``.

    The travel-time matrices are views of the stack when no service time is folded in.
    """
    n, m = instance.n, instance.m
    dist = instance.distance_matrix(0)
    stack = np.empty((m, n + 1, n + 1))
    travel: list[FloatArray] = []
    service = service_in_costs and bool(np.any(instance.service_time > 0))
    half = np.append(instance.service_time, 0.0) / 2.0
    for k in range(m):
        pts = np.vstack([instance.targets, instance.depots[k : k + 1]])
        depot = np.linalg.norm(pts[n:, None, :] - pts[None, :, :], axis=2)[0]  # row n of distance_matrix(k)
        dist[n, :] = depot
        dist[:, n] = depot  # the differences negated: the same squares
        if service:
            cost = dist / instance.speed[k]
            travel.append(cost)
            stack[k] = cost + half[:, None] + half[None, :]
            np.fill_diagonal(stack[k], 0.0)
        else:
            np.divide(dist, instance.speed[k], out=stack[k])
            travel.append(stack[k])
    return stack, travel
