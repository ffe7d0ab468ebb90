"""Exact single-vehicle decisions: does vehicle ``k`` have a route through exactly these targets
within a duration limit?

Used where branch-and-price has fixed every target of a vehicle (:mod:`.tree`): then the
vehicle's shortest tour through its targets decides the node (by the triangle inequality no
route through a superset is shorter).  Held-Karp up to :data:`HELD_KARP_MAX` targets, else the
MDTSP MILP on the one-vehicle sub-instance, solved to optimality.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...instance import Instance
from ...tours import held_karp

HELD_KARP_MAX = 15  # 2^15 subsets: about 0.03 s; 16 takes about 0.3 s


def shortest_route(
    instance: Instance, k: int, targets: Sequence[int], time_limit: float | None = None
) -> tuple[list[int], float] | None:
    """The shortest route of vehicle ``k`` from its depot through ``targets`` and its duration
    (travel at its speed plus service); None when the MILP (beyond Held-Karp's size) did not
    prove it within ``time_limit`` seconds."""
    targets = sorted(int(i) for i in targets)
    if not targets:
        return [], 0.0
    if len(targets) <= HELD_KARP_MAX:
        cost = instance.cost_matrix(k)
        order, _ = held_karp(cost, instance.n, targets)
        return order, instance.tour_time(k, order)
    from ..mdtsp.milp import solve_mdtsp
    from ..mdtsp.params import MdtspParams

    sub = Instance(
        depots=instance.depots[[k]],
        targets=instance.targets[targets],
        speed=np.asarray(instance.speed)[[k]],
        service_time=np.asarray(instance.service_time)[targets],
        name=f"{instance.name}-vehicle{k}",
    )
    res = solve_mdtsp(sub, MdtspParams(time_limit=time_limit, gap=0.0))
    if res.routes is None or not res.optimal:
        return None
    order = [targets[i] for i in res.routes[0]]
    return order, instance.tour_time(k, order)
