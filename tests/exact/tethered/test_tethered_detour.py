"""Tests of the detour search of one route set (``exact/tethered/detour.py``).

gaps-n12-m3-s9 is the instance that needs it: target 4 lies near the surface beyond the line of
depots 0 and 2, so vehicle 0's straight legs to it sweep its tether through vehicle 2's for almost
all of vehicle 2's tour, and no schedule of waits flies the MDTSP-optimal route set near its
makespan.  Budgets are counts of checks, never seconds.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tetherplan.check import check_plan
from tetherplan.exact.tethered.bracket import tethered_bracket
from tetherplan.exact.tethered.detour import Flight, detour_plan, orders_within, route_flight, via_points
from tetherplan.exact.tethered.restricted import full_speed_plan
from tetherplan.exact.tethered.routesets import SubsetRouteSets
from tetherplan.generate import generate_instance
from tetherplan.instance import Instance
from tetherplan.plan import Plan


@pytest.fixture(scope="module")
def s9() -> Instance:
    return generate_instance(12, 3, 9, name="gaps-n12-m3-s9")


def test_flight_rows_are_the_full_speed_trajectory() -> None:
    inst = generate_instance(6, 2, 3)
    timed = Instance.from_dict({**inst.to_dict(), "service_time": [0.5, 0.0, 1.0, 0.25, 0.0, 2.0]})
    for k, route in enumerate(([0, 2, 4], [5, 1, 3])):
        rows = route_flight(timed, k, route).rows
        expected = Plan.from_routes(timed, [[0, 2, 4], [5, 1, 3]]).vehicles[k].trajectory
        np.testing.assert_allclose(rows, expected, rtol=0, atol=1e-12)


def test_leg_window_names_the_leg_flown() -> None:
    inst = generate_instance(6, 2, 3)
    timed = Instance.from_dict({**inst.to_dict(), "service_time": [1.0] * 6})
    flight = route_flight(timed, 0, [0, 2, 4])
    rows = flight.rows  # depot, 0 (arrive, leave), 2 (arrive, leave), 4 (arrive, leave), depot
    assert flight.leg_window(float(rows[0:2, 0].mean()))[0] == 0
    assert flight.leg_window(float(rows[1:3, 0].mean()))[0] == -1  # serving target 0
    leg, depart, arrive = flight.leg_window(float(rows[2:4, 0].mean()))
    assert (leg, depart, arrive) == (1, rows[2, 0], rows[3, 0])
    assert flight.leg_window(float(rows[-2:, 0].mean()))[0] == 3


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-2, 2), min_size=6, max_size=6),
    st.floats(1e-3, 2.0),
)
def test_via_points_keep_within_the_extra_length_and_below_the_surface(coords: list[float], extra: float) -> None:
    a = np.array([coords[0], coords[1], -abs(coords[2])])
    b = np.array([coords[3], coords[4], -abs(coords[5])])
    for x in via_points(a, b, extra):
        added = np.linalg.norm(a - x) + np.linalg.norm(x - b) - np.linalg.norm(a - b)
        assert added <= extra * (1 + 1e-9) + 1e-12
        assert x[2] <= 0


def test_a_via_lengthens_the_flight_by_its_detour() -> None:
    inst = generate_instance(6, 2, 3)
    flight = route_flight(inst, 0, [0, 2])
    a, b = (np.asarray(flight.points[s]) for s in (1, 2))
    x = (a + b) / 2 + np.array([0.0, 0.0, -0.1])
    via: Flight = flight.with_via(1, x)
    added = np.linalg.norm(a - x) + np.linalg.norm(x - b) - np.linalg.norm(a - b)
    assert via.end == pytest.approx(flight.end + added / inst.speed[0], abs=1e-12)
    assert len(via.points) == len(flight.points) + 1


def test_orders_within_are_sorted_and_within_the_limit(s9: Instance) -> None:
    route = (5, 8, 1, 7, 4)
    limit = s9.tour_time(0, list(route)) + 0.3
    orders = orders_within(s9, 0, route, limit)
    times = [s9.tour_time(0, list(o)) for o in orders]
    assert route in orders and route[::-1] in orders
    assert times == sorted(times) and max(times) <= limit
    assert all(sorted(o) == sorted(route) for o in orders)


def test_detours_settle_the_route_set_that_waits_cannot(s9: Instance) -> None:
    first = next(iter(SubsetRouteSets(s9)))
    assert full_speed_plan(s9, first.routes) is None  # straight flights tangle in every orientation
    plan = detour_plan(s9, first, first.makespan, max_checks=2000)
    assert plan is not None
    assert check_plan(s9, plan, tethers=True).ok
    assert plan.makespan <= first.makespan * (1 + 1e-12)
    assert [sorted(v.route) for v in plan.vehicles] == [sorted(r) for r in first.routes]
    assert detour_plan(s9, first, first.makespan, max_checks=1) is None  # the budget is honoured


def test_the_bracket_closes_with_detours_and_stays_open_without(s9: Instance) -> None:
    closed = tethered_bracket(s9, time_limit=None, escalate=(), max_route_sets=1)
    assert closed.status == "optimal"
    assert closed.plan is not None and check_plan(s9, closed.plan, tethers=True).ok
    assert closed.lower == pytest.approx(closed.upper, rel=1e-9)
    without = tethered_bracket(s9, time_limit=None, escalate=(), max_route_sets=1, detour_checks=0)
    assert without.status != "optimal"
    assert without.lower <= closed.lower * (1 + 1e-9)
