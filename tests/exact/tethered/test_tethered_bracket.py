"""Tests of the bracket of the tethered optimum by route sets (``exact/tethered/bracket.py``, ``restricted.py``).

Tiny instances; no wall-clock limits (``time_limit=None``): every MILP here solves in well
under a second, and the route-set count is capped where a test needs a fixed amount of work.
"""

from __future__ import annotations

import math

import pytest
from tethered_cases import apart as apart_instance
from tethered_cases import detour as detour_instance

from tetherplan.check import check_plan
from tetherplan.errors import TetherplanError
from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.exact.tethered.bracket import tethered_bracket
from tetherplan.exact.tethered.grid import make_grid
from tetherplan.exact.tethered.params import TetheredParams
from tetherplan.exact.tethered.regions import conflict_table
from tetherplan.exact.tethered.restricted import (
    RestrictedGrid,
    allowed_arcs,
    full_speed_plan,
    own_regions,
    restricted_plan,
    restricted_table,
)
from tetherplan.exact.tethered.solve import solve_tethered
from tetherplan.generate import generate_instance
from tetherplan.plan import Plan

NODES = 20000


def test_allowed_arcs_fixed_and_free() -> None:
    n = 4
    assert allowed_arcs(n, [2, 0], fixed=True) == {(4, 2), (2, 0), (0, 5), (4, 0), (0, 2), (2, 5)}
    free = allowed_arcs(n, [2, 0, 3], fixed=False)
    assert len(free) == 3 + 3 + 6  # out of the depot, home, and the ordered pairs among the three
    assert allowed_arcs(n, [], fixed=False) == frozenset()


def test_restricted_grid_drops_arcs_and_their_starts() -> None:
    inst = generate_instance(4, 2, 0)
    base = make_grid(inst, 0.5, 40)
    allowed = (allowed_arcs(4, [0, 1], fixed=True), allowed_arcs(4, [2, 3], fixed=False))
    grid = RestrictedGrid(base.delta, base.horizon, base.duration, allowed)
    assert set(grid.arcs(0)) == allowed[0]
    assert set(grid.arcs(1)) == allowed[1]
    assert len(grid.starts(0, 4, 2)) == 0  # target 2 is not vehicle 0's
    assert grid.starts(0, 4, 0) == base.starts(0, 4, 0)


def test_restricted_table_agrees_with_the_full_table_on_own_regions() -> None:
    inst = generate_instance(5, 2, 1)
    routes = [[0, 3], [1, 2, 4]]
    full, part = conflict_table(inst), restricted_table(inst, routes)
    rows, cols = own_regions(5, routes[0]), own_regions(5, routes[1])
    assert (full.pairs[(0, 1)][rows][:, cols] == part.pairs[(0, 1)][rows][:, cols]).all()
    assert part.pairs[(0, 1)].sum() == full.pairs[(0, 1)][rows][:, cols].sum()  # nothing outside


def test_apart_is_proven_at_the_mdtsp_optimum_at_full_speed() -> None:
    inst = apart_instance()
    res = tethered_bracket(inst, time_limit=None)
    opt = solve_brute(inst).makespan
    assert res.status == "optimal"
    assert res.lower == pytest.approx(opt) and res.upper == pytest.approx(opt)
    assert res.extra["log"][0]["how"] == "full_speed"
    assert check_plan(inst, res.plan, tethers=True).ok
    plan = res.to_plan()
    assert plan.stats["bracket"] == [res.lower, res.upper] and plan.stats["status"] == "optimal"


def test_detour_brackets_the_optimum_and_every_plan_checks() -> None:
    """The MDTSP optimum (each vehicle its own target) tangles: the bracket stays sound and open."""
    inst = detour_instance()
    res = tethered_bracket(inst, time_limit=None, time_step=1.0, escalate=())
    assert check_plan(inst, res.plan, tethers=True).ok
    assert res.lower == pytest.approx(solve_brute(inst).makespan)  # nothing above the MDTSP optimum is claimed
    assert res.lower <= res.upper
    exact = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=30.0, node_limit=NODES))
    assert exact.plan is not None
    assert res.lower <= exact.plan.makespan + 1e-9  # the lower end is below every tangle-free plan
    assert res.status == "open"


@pytest.mark.parametrize(("n", "m", "seed"), [(5, 2, 0), (6, 2, 1), (5, 3, 2)])
def test_agrees_with_the_exact_tethered_solve(n: int, m: int, seed: int) -> None:
    """lower <= every tangle-free plan (here the time-indexed MILP's); a proven upper end is no worse."""
    inst = generate_instance(n, m, seed)
    exact = solve_tethered(
        inst, TetheredParams(time_step=0.5, horizon=3 * solve_brute(inst).makespan, node_limit=NODES)
    )
    assert exact.plan is not None
    res = tethered_bracket(inst, incumbent=exact.plan, time_limit=None, escalate=(), max_route_sets=20)
    assert check_plan(inst, res.plan, tethers=True).ok
    assert solve_brute(inst).makespan - 1e-9 <= res.lower <= res.upper <= exact.plan.makespan + 1e-12
    if res.status == "optimal":
        assert res.upper == pytest.approx(res.lower, rel=1e-9)


def test_a_failing_incumbent_is_ignored_and_a_cap_stops_with_the_bound() -> None:
    inst = detour_instance()
    tangled = Plan.from_routes(inst, [[0], [1]])  # both tethers hang down 0.6 m apart: fails the checker
    assert not check_plan(inst, tangled, tethers=True).ok
    res = tethered_bracket(inst, incumbent=tangled, time_limit=None, max_route_sets=0, escalate=())
    assert res.plan is None and math.isinf(res.upper)
    assert res.status == "time_limit" and res.tried == 0
    assert res.lower == pytest.approx(solve_brute(inst).makespan)
    with pytest.raises(TetherplanError, match="no plan"):
        res.to_plan()


def test_full_speed_and_restricted_plans_pass_the_checker() -> None:
    inst = detour_instance()
    assert full_speed_plan(inst, [[0], [1]]) is None
    assert full_speed_plan(inst, [[0, 1], []]) is not None  # one vehicle alone cannot tangle
    table = restricted_table(inst, [[0], [1]])
    for rule in ("region", "swept"):  # region: the trips may not overlap at all (48 steps, test_tethered.py)
        plan, info = restricted_plan(
            inst, table, [[0], [1]], time_step=1.0, horizon=50.0, lower=22.0, time_limit=None, rule=rule
        )
        assert plan is not None, info
        assert check_plan(inst, plan, tethers=True).ok
        assert plan.makespan >= 22.0
