"""Every allocation of a tiny instance, with optimal tours, in order of tether-free makespan.

On a handful of targets the tether-free walk (:mod:`.walk`) keeps returning to the same few
local optima of the (makespan, total) descent: on the certified-gap instance gaps-n8-m3-s4 it
resolved 4 distinct route sets in 14 080 rounds and ended 20 % above the optimum, and on
gaps-n6-m3-s2 the tether-free search itself missed the tether-free optimum.  Yet with ``m ** n``
allocations in the thousands, all of them can be listed: Held-Karp over every subset gives each
vehicle's optimal tour of each target set (:func:`tetherplan.tours.held_karp_tables`), an
allocation's tether-free makespan is the longest of its vehicles' tours, and the anytime search
resolves the allocations in increasing order of it while that is below its incumbent (a plan is
never shorter than its routes' tether-free makespan, and the optimal tours give the least of
those for an allocation), then the same allocations with other orders of their short tours
(:func:`order_variants`).  It remains a heuristic: each route set is resolved once, by
Algorithm 5, while a tangle-free optimum may need waits or moves that Algorithm 5 does not make.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import numpy as np

from ...instance import Instance
from ...tours import subset_tours

LIMIT = 20_000  # allocations (m ** n) up to which they are listed: n <= 9 at m = 3, n <= 14 at m = 2
MAX_TARGETS = 14  # and targets: the Held-Karp tables hold 2 ** n subsets per vehicle (one vehicle: any n)
CELLS = 20 * LIMIT  # and allocations times vehicles: the tables below hold m ** n * m entries each


def listable(instance: Instance, limit: int = LIMIT) -> bool:
    """Whether the allocations of ``instance`` are few enough to list.

    That is ``1 <= n <= 14``, ``m ** n <= limit`` and ``m ** n * m <= CELLS`` (one target on
    thousands of vehicles has few allocations, but a table of them per vehicle).
    """
    n, m = int(instance.n), int(instance.m)
    return 1 <= n <= MAX_TARGETS and m**n <= limit and m**n * m <= CELLS


def ranked_route_sets(instance: Instance) -> Iterator[tuple[float, list[list[int]]]]:
    """``(tether-free makespan, routes)`` of every allocation, with optimal tours, makespan ascending.

    Ties keep the allocations' order as base-``m`` numbers (target 0 the lowest digit), so the
    sequence is deterministic.  Meant for :func:`listable` instances: it holds every allocation.
    """
    n, m = instance.n, instance.m
    tables = subset_tours(instance)
    codes = np.arange(m**n, dtype=np.int64)
    owner = (codes[:, None] // (m ** np.arange(n, dtype=np.int64))[None, :]) % m  # (allocations, n)
    bits = np.int64(1) << np.arange(n, dtype=np.int64)
    masks = np.stack([((owner == k) * bits).sum(axis=1) for k in range(m)], axis=1)  # each vehicle's set
    times = np.stack([tables[k].time[masks[:, k]] for k in range(m)], axis=1)
    makespan = times.max(axis=1)
    for a in np.argsort(makespan, kind="stable").tolist():
        yield float(makespan[a]), [tables[k].route(int(masks[a, k])) for k in range(m)]


ORDER_LIMIT = 6  # routes of at most this many targets get their other orders too (6! = 720)


def order_variants(instance: Instance, routes: list[list[int]], bound: float) -> Iterator[list[list[int]]]:
    """``routes`` with other visiting orders, each route in its own order or in one whose tour is below ``bound``.

    The combination of the routes' own orders (optimal, from :func:`ranked_route_sets`) is left
    out; routes of more than :data:`ORDER_LIMIT` targets keep their order.
    A tangle-free plan may need a non-optimal order on a vehicle that is not the longest: on the
    certified-gap instance gaps-n6-m2-s0 the optimum came from the fifth combination tried.
    """
    options = []
    for k, route in enumerate(routes):
        if len(route) > ORDER_LIMIT:
            options.append([route])
            continue
        others = [list(o) for o in itertools.permutations(route) if list(o) != route]
        options.append([route, *(o for o in others if instance.tour_time(k, o) < bound)])
    combos = itertools.product(*options)
    next(combos)  # the routes as given
    for combo in combos:
        yield [list(r) for r in combo]
