"""Property tests: the checker against an independent oracle, and its symmetries."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

from oracle import min_tether_distance
from tetherplan import Instance, Plan, check_plan

SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])


@st.composite
def plans(draw, clearance=False):
    m = draw(st.integers(2, 3))
    n = draw(st.integers(2, 6))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    depots = np.column_stack([rng.uniform(0, 2, m), rng.uniform(0, 2, m), np.zeros(m)])
    gaps = np.linalg.norm(depots[:, None] - depots[None], axis=2) + np.eye(m) * 9
    assume(gaps.min() > 0.3)
    targets = rng.uniform([0, 0, -2], [2, 2, 0], size=(n, 3))
    cl = draw(st.floats(0.02, 0.25)) if clearance else 0.0
    inst = Instance(depots, targets, speed=rng.uniform(0.5, 1.5, m), clearance=cl)
    owner = rng.integers(0, m, n)
    routes = [[int(t) for t in rng.permutation(np.flatnonzero(owner == k))] for k in range(m)]
    waits = [list(rng.choice([0.0, 0.0, 1.0], len(r) + 1) * rng.uniform(0, 2, len(r) + 1)) for r in routes]
    return inst, Plan.from_routes(inst, routes, waits)


@SETTINGS
@given(plans())
def test_checker_agrees_with_sampling_oracle(case):
    inst, plan = case
    gap, when = min_tether_distance(inst, plan)
    assume(gap < 1e-7 or gap > 1e-4)  # the oracle is ambiguous in between
    event("tethers meet" if gap < 1e-7 else "tethers stay apart")
    result = check_plan(inst, plan)
    if gap < 1e-7:
        assert not result.ok and result.violation.kind == "crossing"
        # the checker reports the earliest contact: no later than the oracle's, and a real one
        assert result.violation.time <= when + 1e-6
        i, j = result.violation.vehicles
        t = result.violation.time
        from tetherplan.geometry import segment_distance

        d = segment_distance(inst.depots[i], plan.vehicles[i].position(t), inst.depots[j], plan.vehicles[j].position(t))
        assert d < 1e-6
    else:
        assert result.ok, result.violation


def test_the_oracle_sees_a_contact_below_a_distance_plateau():
    # hypothesis found this: the tethers of vehicles 0 and 2 stay 0.0017 m apart for a while (the
    # closest points pinned at a depot) and then touch at t = 2.2478 between two samples; the old
    # oracle skipped the plateau's samples on round-off noise and called the plan clean
    inst = Instance(
        [[1.75121784, 1.8279309, 0.0], [0.53487643, 1.96631202, 0.0], [0.5068898, 0.7490226, 0.0]],
        [
            [1.44356904, 1.94919502, -0.37681654],
            [1.63045076, 0.54626746, -1.03126071],
            [1.05949025, 1.70074118, -1.85860174],
            [0.12467641, 0.46500309, -0.28530869],
            [1.71427873, 1.97563077, -1.16852644],
            [1.49376436, 1.22149099, -1.48309555],
        ],
        speed=[0.9545365, 1.39638581, 0.65646136],
    )
    plan = Plan.from_routes(inst, [[3, 1, 0], [5], [4, 2]], [[0, 0, 0, 0], [0, 0], [0, 1.82736944, 0]])
    gap, when = min_tether_distance(inst, plan)
    result = check_plan(inst, plan)
    assert gap < 1e-7 and abs(when - 2.24776) < 1e-3
    assert not result.ok and result.violation.kind == "crossing" and result.violation.vehicles == (0, 2)


@SETTINGS
@given(plans(clearance=True))
def test_clearance_agrees_with_sampling_oracle(case):
    inst, plan = case
    gap, _ = min_tether_distance(inst, plan)
    assume(abs(gap - inst.clearance) > 1e-5)
    result = check_plan(inst, plan)
    assert result.ok == (gap > inst.clearance), (gap, inst.clearance, result)


def _transform(inst, plan, f):
    new = Instance(f(inst.depots), f(inst.targets), inst.speed, inst.service_time, inst.clearance, inst.name)
    vehicles = []
    for v in plan.vehicles:
        traj = v.trajectory.copy()
        traj[:, 1:] = f(traj[:, 1:])
        vehicles.append(type(v)(v.route, traj))
    return new, Plan(tuple(vehicles), plan.instance_name, plan.method)


def _same(r1, r2):
    assert r1.ok == r2.ok
    if not r1.ok:
        assert r1.violation.kind == r2.violation.kind
        assert r1.violation.time == pytest.approx(r2.violation.time, abs=1e-6)


@SETTINGS
@given(plans(), st.floats(-5, 5), st.floats(-5, 5), st.floats(0, 2 * np.pi))
def test_invariant_under_translation_and_vertical_rotation(case, dx, dy, angle):
    inst, plan = case
    base = check_plan(inst, plan)
    shift = np.array([dx, dy, 0.3])
    _same(base, check_plan(*_transform(inst, plan, lambda p: p + shift)))
    c, s = np.cos(angle), np.sin(angle)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    _same(base, check_plan(*_transform(inst, plan, lambda p: p @ rot.T)))


@SETTINGS
@given(plans())
def test_invariant_under_swapping_vehicles(case):
    inst, plan = case
    order = list(range(inst.m))[::-1]
    swapped = Instance(inst.depots[order], inst.targets, inst.speed[order], inst.service_time, inst.clearance)
    swapped_plan = Plan(tuple(plan.vehicles[k] for k in order), plan.instance_name, plan.method)
    r1, r2 = check_plan(inst, plan), check_plan(swapped, swapped_plan)
    _same(r1, r2)
    if not r1.ok:
        assert sorted(order[k] for k in r2.violation.vehicles) == sorted(r1.violation.vehicles)


@SETTINGS
@given(plans(clearance=True))
def test_json_round_trip(case):
    inst, plan = case
    inst2 = Instance.from_dict(json.loads(json.dumps(inst.to_dict())))
    plan2 = Plan.from_dict(json.loads(json.dumps(plan.to_dict())))
    assert inst2.to_dict() == inst.to_dict()
    assert plan2.to_dict() == plan.to_dict()
    assert check_plan(inst2, plan2).ok == check_plan(inst, plan).ok
