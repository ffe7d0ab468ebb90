"""The tangle-free cost of route sets (heuristic/search/tangle_cost.py): checked schedules only, cached."""

from __future__ import annotations

import numpy as np

from tetherplan import check_plan, generate_instance
from tetherplan.heuristic.coordination.schedule import Schedule
from tetherplan.heuristic.search.tangle_cost import TangleCost
from tetherplan.instance import Instance
from tetherplan.tours import simple_tour


def _routes(inst: Instance, seed: int) -> list[list[int]]:
    owner = np.random.default_rng(seed).integers(0, inst.m, inst.n)  # interleaved: tangles likely
    groups = [[int(t) for t in np.flatnonzero(owner == k)] for k in range(inst.m)]
    return [simple_tour(inst.cost_matrix(k), inst.n, g) for k, g in enumerate(groups)]


def test_cost_is_the_makespan_of_a_checked_schedule_and_is_cached() -> None:
    for seed in range(4):
        inst = generate_instance(12, 3, seed)
        cost = TangleCost(inst)
        routes = _routes(inst, seed)
        ms, schedule = cost(routes)
        assert schedule is not None
        plan = schedule.to_plan("draft")
        assert check_plan(inst, plan, tethers=True).ok
        assert ms == plan.makespan
        assert ms >= max(inst.tour_time(k, r) for k, r in enumerate(schedule.routes)) - 1e-12
        assert cost(routes) == (ms, schedule) and cost.evaluations == 1


def test_a_tangled_schedule_is_not_admitted() -> None:
    for seed in range(10):
        inst = generate_instance(12, 3, seed)
        tangled = Schedule.unscheduled(inst, _routes(inst, seed))
        if not check_plan(inst, tangled.to_plan("draft")).ok:
            assert TangleCost(inst).admit(tangled) == (float("inf"), None)
            return
    raise AssertionError("no tangled routes among the seeds tried")
