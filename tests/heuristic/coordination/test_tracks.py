"""Cached trajectories (tracks.py) are route_trajectory's rows; their boxes are the checker's mission boxes."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan import generate_instance
from tetherplan.check import mission_boxes
from tetherplan.heuristic.coordination.tracks import Tracks
from tetherplan.plan import Plan, route_trajectory


@pytest.mark.parametrize("service_time", [0.0, 0.07])
def test_tracks_are_route_trajectory_bit_for_bit(service_time: float) -> None:
    inst = generate_instance(30, 3, seed=2, service_time=service_time)
    rng = np.random.default_rng(2)
    tracks = Tracks(inst)
    for _ in range(20):
        routes = [list(map(int, part)) for part in np.array_split(rng.permutation(inst.n), inst.m)]
        routes[int(rng.integers(inst.m))] = []  # a vehicle that stays home
        waits = [[float(rng.choice([0.0, 0.0, rng.uniform(0, 2)])) for _ in range(len(r) + 1)] for r in routes]
        plan = Plan.from_routes(inst, routes, waits)
        for k in range(inst.m):
            track = tracks.get(k, (tuple(routes[k]), tuple(waits[k])))
            want = route_trajectory(inst, k, routes[k], waits[k])
            assert track.trajectory.shape == want.shape and np.array_equal(track.trajectory, want)
        ends = [tracks.get(k, (tuple(routes[k]), tuple(waits[k]))).end for k in range(inst.m)]
        for start in (0.0, float(rng.uniform(0, max(ends))), max(ends) + 1.0):
            boxes = mission_boxes(inst, plan, start)
            for k in range(inst.m):
                lo, hi = tracks.get(k, (tuple(routes[k]), tuple(waits[k]))).box(start)
                assert np.array_equal(lo, boxes[k][0]) and np.array_equal(hi, boxes[k][1])


@pytest.mark.parametrize("service_time", [0.0, 0.07])
def test_schedule_timing_is_the_node_by_node_clock(service_time: float) -> None:
    """Schedule.timing's compiled clock against the Python loop it replaced (numpy's leg lengths)."""
    from tetherplan.heuristic.coordination.schedule import Schedule

    inst = generate_instance(30, 3, seed=4, service_time=service_time)
    rng = np.random.default_rng(4)
    routes = [list(map(int, part)) for part in np.array_split(rng.permutation(inst.n), inst.m)]
    routes[1] = []  # a vehicle that stays home
    schedule = Schedule.unscheduled(inst, routes)
    schedule.waits = [[float(rng.uniform(0, 1)) for _ in w] for w in schedule.waits]
    for k in range(inst.m):
        timing = schedule.timing(k)
        points = (
            np.vstack([inst.depots[k], inst.targets[routes[k]], inst.depots[k]])
            if routes[k]
            else inst.depots[k : k + 1]
        )
        assert np.array_equal(timing.points, points)
        travel = np.linalg.norm(np.diff(points, axis=0), axis=1) / inst.speed[k]
        service = np.concatenate([[0.0], inst.service_time[routes[k]], [0.0]]) if routes[k] else np.zeros(1)
        arrive, depart = np.zeros(len(service)), np.zeros(len(service))
        for node in range(len(service)):
            if node > 0:
                arrive[node] = depart[node - 1] + travel[node - 1]
            last = node == len(service) - 1
            depart[node] = arrive[node] + (0.0 if last else service[node] + schedule.waits[k][node])
        assert np.array_equal(timing.arrive, arrive) and np.array_equal(timing.depart, depart)
