"""Incremental conflict detection (heuristic/coordination/conflicts.py) against the checker."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan import Instance, generate_instance, geometry
from tetherplan.check import first_tether_violation
from tetherplan.heuristic.coordination import tri_distance
from tetherplan.heuristic.coordination.conflicts import ConflictFinder
from tetherplan.heuristic.coordination.schedule import Schedule
from tetherplan.tours import simple_tour


def _routes(n: int, m: int, seed: int) -> tuple[Instance, list[list[int]]]:
    inst = generate_instance(n, m, seed=seed)
    owner = np.random.default_rng(seed).integers(m, size=n)  # random allocation: tethers cross often
    routes = [simple_tour(inst.cost_matrix(k), n, [int(t) for t in np.flatnonzero(owner == k)]) for k in range(m)]
    return inst, routes


@pytest.mark.parametrize("compiled", [True, False])
@pytest.mark.parametrize(("clearance", "steps"), [(0.0, 40), (0.05, 4)])  # the checker bisects slowly with a clearance
def test_the_finder_agrees_with_the_checker_while_the_schedule_changes(
    compiled: bool, clearance: float, steps: int
) -> None:
    inst, routes = _routes(24, 4, seed=2)
    inst = Instance(depots=inst.depots, targets=inst.targets, clearance=clearance)
    schedule = Schedule.unscheduled(inst, routes)
    finder = ConflictFinder(inst, compiled=compiled)
    rng = np.random.default_rng(0)
    seen = 0
    for step in range(steps):
        start = float(rng.uniform(0.0, 3.0)) if step % 3 else 0.0
        want = first_tether_violation(inst, schedule.to_plan("draft"), start)
        got = finder.first(schedule, start)
        assert (want is None) == (got is None)
        if want is not None:
            assert got is not None
            seen += 1
            assert got.vehicles == want.vehicles and got.kind == want.kind
            assert got.time == pytest.approx(want.time, abs=1e-9)  # type: ignore[arg-type]
        k = int(rng.integers(inst.m))  # one vehicle changes: a wait somewhere on its tour
        schedule.waits[k][int(rng.integers(len(schedule.waits[k])))] += float(rng.uniform(0.0, 1.0))
    assert seen > 0  # the sequence did meet conflicts
    assert [list(t.arrive) for t in finder.timings(schedule)] == [list(t.arrive) for t in schedule.timings()]


def test_the_compiled_triangle_distance_matches_the_reference() -> None:
    rng = np.random.default_rng(1)
    for k in range(300):
        t1, t2 = rng.normal(size=(3, 3)), rng.normal(size=(3, 3))
        if k % 4 == 0:
            t1[2] = t1[0] + 0.5 * (t1[1] - t1[0])  # degenerate: a segment
        if k % 5 == 0:
            t2[1] = t2[2] = t2[0]  # a point
        assert tri_distance.triangle_distance(t1, t2) == pytest.approx(geometry.triangle_distance(t1, t2), abs=1e-12)
        p0, p1 = rng.normal(size=3), rng.normal(size=3)
        assert tri_distance.segment_triangle_distance(p0, p1, t1) == pytest.approx(
            geometry.segment_triangle_distance(p0, p1, t1), abs=1e-12
        )


def test_last_conflict_is_the_last_triangle_within_the_threshold() -> None:
    tri = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    far = tri + [0, 0, 5.0]
    near = tri + [0, 0, 0.5]
    others = np.array([near, far, near, far])
    assert tri_distance.last_conflict(tri, others, 0, 0.6) == 2
    assert tri_distance.last_conflict(tri, others, 3, 0.6) == -1
    assert tri_distance.last_conflict(tri, others, 0, 0.4) == -1
