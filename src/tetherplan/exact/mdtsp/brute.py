"""Brute force for the min-max multi-depot TSP (tethers ignored): an exact oracle for tiny n.

Two dynamic programmes, both exact:

1. Per vehicle ``k``, Held-Karp (:func:`tetherplan.tours.held_karp_tables`) over every
   subset ``S`` of targets: ``g_k(S)`` = the least time for vehicle ``k`` to leave its
   depot, serve all of ``S`` and return (travel ``cost^k`` plus the service times of ``S``);
   ``g_k(∅) = 0`` (a vehicle may stay home).
2. The best assignment: ``F_k(S) = min over U ⊆ S of max(F_{k-1}(S \\ U), g_k(U))``, the
   least makespan with which vehicles ``0..k`` serve exactly ``S``; the optimum is
   ``F_{m-1}(T)``.

Time ``O(m 2^n n^2 + m 3^n)``: instant for ``n <= 8``, seconds at ``n = 11``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError
from ...instance import Instance
from ...plan import Plan
from ...tours import subset_tours

logger = logging.getLogger(__name__)

MAX_BRUTE_N = 12  # beyond this the 3^n assignment DP takes minutes in pure Python


@dataclass(frozen=True)
class BruteResult:
    """Optimal min-max routes found by :func:`solve_brute`.

    Attributes
    ----------
    routes : list of list of int
        One route per vehicle (possibly empty).
    makespan : float
        The optimal makespan (largest tour time).
    tour_times : list of float
        Tour time of each vehicle.
    runtime : float
        Wall-clock seconds.
    """

    routes: list[list[int]]
    makespan: float
    tour_times: list[float] = field(default_factory=list)
    runtime: float = 0.0

    def summary(self) -> str:
        """One line: optimum and runtime."""
        return f"brute force: optimal makespan {self.makespan:.6f} in {self.runtime:.3f} s"

    def to_plan(self, instance: Instance) -> Plan:
        """The routes as a :class:`~tetherplan.plan.Plan` (method ``brute``; tethers ignored)."""
        stats: dict[str, Any] = {
            "status": "optimal",
            "makespan": self.makespan,
            "lower_bound": self.makespan,
            "runtime_s": self.runtime,
        }
        return Plan.from_routes(instance, self.routes, method="brute", stats=stats)


def solve_brute(instance: Instance, *, max_n: int = MAX_BRUTE_N) -> BruteResult:
    """Solve the min-max multi-depot TSP of ``instance`` exactly by dynamic programming.

    Parameters
    ----------
    instance : Instance
        Any instance; tethers and clearance are ignored, speeds and service times are used.
    max_n : int
        Refuse instances with more targets (the DP is exponential).

    Returns
    -------
    BruteResult

    Raises
    ------
    TetherplanError
        If ``instance.n > max_n``.
    """
    n, m = instance.n, instance.m
    if n > max_n:
        raise TetherplanError(f"brute force handles at most {max_n} targets, the instance has {n}")
    start = time.perf_counter()
    tables = subset_tours(instance)
    size = 1 << n
    full = size - 1
    # F[k][S]: best makespan of vehicles 0..k serving exactly S; choice[k][S]: the part U of vehicle k
    best = tables[0].time.copy()
    choices: list[NDArray[np.int64]] = [np.arange(size, dtype=np.int64)]
    for k in range(1, m):
        g = tables[k].time
        new = np.empty(size)
        pick = np.zeros(size, dtype=np.int64)
        for s in range(size):
            # enumerate all submasks u of s (including 0 and s) for vehicle k
            top, arg = best[s], 0  # u = 0: vehicle k stays home
            u = s
            while u:
                val = max(best[s ^ u], g[u])
                if val < top:
                    top, arg = val, u
                u = (u - 1) & s
            new[s] = top
            pick[s] = arg
        best = new
        choices.append(pick)
    routes: list[list[int]] = [[] for _ in range(m)]
    s = full
    for k in range(m - 1, -1, -1):
        u = int(choices[k][s])
        routes[k] = tables[k].route(u)
        s ^= u
    times = [instance.tour_time(k, r) for k, r in enumerate(routes)]
    makespan = max(times)
    runtime = time.perf_counter() - start
    logger.debug("brute force n=%d m=%d: makespan %.6f (DP %.6f) in %.3f s", n, m, makespan, best[full], runtime)
    return BruteResult(routes=routes, makespan=makespan, tour_times=times, runtime=runtime)
