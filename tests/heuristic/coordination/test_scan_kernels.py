"""The compiled scans of time scheduling and route modification answer as the code they replace."""

from __future__ import annotations

import numpy as np
from numba import types
from numba.typed import Dict

from tetherplan import generate_instance
from tetherplan.heuristic.coordination import tri_distance
from tetherplan.heuristic.coordination.cable_planes import DEPOT, CablePlanes
from tetherplan.heuristic.coordination.move import Insertions, best_insertion
from tetherplan.heuristic.coordination.schedule import Schedule


def _schedule(seed: int) -> Schedule:
    inst = generate_instance(40, 4, seed=seed)
    rng = np.random.default_rng(seed)
    parts = np.array_split(rng.permutation(inst.n), inst.m)
    return Schedule.unscheduled(inst, [list(map(int, p)) for p in parts])


def test_insertions_match_best_insertion() -> None:
    schedule = _schedule(0)
    inst = schedule.instance
    costs = [inst.cost_matrix(k) for k in range(inst.m)]
    insertions = Insertions(schedule, costs)
    for target in range(0, inst.n, 3):
        owner = next(k for k, r in enumerate(schedule.routes) if target in r)
        positions, added = insertions.table(schedule, target, owner)
        for k in range(inst.m):
            if k != owner:
                assert (int(positions[k]), float(added[k])) == best_insertion(schedule, costs, k, target)


def test_remembered_reach_matches_the_plain_scan() -> None:
    schedule = _schedule(1)
    planes = CablePlanes(schedule.instance)
    memo = Dict.empty(key_type=types.int64, value_type=types.int8)
    for y in range(4):
        for p in range(4):
            if y == p:
                continue
            scan = planes.yield_scan(y, p, 1, len(schedule.routes[p]) + 1, schedule)
            y_tris, y_ids, ahead, ahead_ids, home, home_id = scan
            for high in range(len(y_tris)):
                for reach in (-1, 2):
                    plain = tri_distance.reach_down(y_tris, high, 0, ahead, home[None], reach, planes.threshold)
                    args = (y_tris, y_ids, high, 0, ahead, ahead_ids, home, home_id, reach, planes.threshold)
                    assert tri_distance.reach_down_memo(*args, memo) == plain
                    assert tri_distance.reach_down_memo(*args, memo) == plain  # now from memory


def test_tether_against_many_legs_matches_the_cached_test() -> None:
    schedule = _schedule(2)
    planes, fresh = CablePlanes(schedule.instance), CablePlanes(schedule.instance)
    for y in range(4):
        for p in range(4):
            if y == p:
                continue
            route = schedule.routes[p]
            ids = [DEPOT, *route, DEPOT]
            for node in [DEPOT, *schedule.routes[y]]:
                for legs in ([], [0], list(range(len(ids) - 1)), list(range(2, len(ids) - 1, 2))):
                    want = any(fresh.tether_conflicts_leg(y, node, p, ids[lp], ids[lp + 1]) for lp in legs)
                    assert planes.tether_meets_route(y, node, p, route, legs) == want
