"""The swept conflict rule, and the hand-derived case in which one vehicle must wait.

The must-wait instance (all numbers by hand; the tests recompute them):

- Vehicle A (speed 1) at ``d_A = (0, 0, 0)`` serves ``a1 = (-2, 0, -1.5)`` and ``a2 = (2, 0, -1.5)``,
  5 s each.  Its tour ``d_A a1 a2 d_A`` takes ``T_A = 2.5 + 5 + 4 + 5 + 2.5 = 19`` s, and its whole
  motion lies in the plane ``y = 0``; on the leg ``a1 -> a2`` its tether sweeps the triangle
  ``(d_A, a1, a2)``, passing ``P = (0, 0, -1.2)`` once, at ``t* = 2.5 + 5 + 2 = 9.5`` s (either order).
- Vehicle B (speed 3) at ``d_B = (0, -20, 0)`` serves ``b = d_B + 1.4 (P - d_B) = (0, 8, -1.68)``
  (no service).  Its tether is on the line ``d_B P``, which meets the plane ``y = 0`` only at ``P``;
  it covers ``P`` from ``x_B = |d_B P| / 3 = sqrt(401.44) / 3 = 6.679`` s until
  ``T_B - x_B = 12.022`` s, ``T_B = 2.8 sqrt(401.44) / 3 = 18.700`` s.
- So with these routes the tethers meet at ``P`` unless A passes ``P`` outside B's cover: B
  reaches ``P`` after ``t*`` (B waits, ends at ``t* + T_B - x_B``) or A passes after B is back
  (A waits, ends at ``T_B - x_B + (T_A - t*)``).  Both give ``W = 9.5 + 1.8 sqrt(401.44) / 3 =
  21.5216`` s, an infimum (touching is a crossing).  Every other assignment takes at least
  ``23.818`` s even without tethers (B serving ``a1`` and ``b``), so the optimum is ``W`` and it
  needs a wait; the MDTSP optimum (tethers ignored) is ``max(T_A, T_B) = 19``.
- The region rule forbids B's segment (which meets A's triangle) during the whole leg
  ``a1 -> a2`` (``[2.5, 11.5]``, service included), so waiting costs at least ``11.5 + 18.7``
  and its optimum is one of the other assignments: at least ``23.818``.
- The swept rule at ``delta = 0.5``: A's pieces that contain ``P`` are those of slots 18 and 19
  (``t* = 9.5`` is a slot boundary); B's piece contains ``P`` once B is past it by the slot's end,
  so B may leave at step 7 at the earliest (``3.5 + 6.679 > 10``) and is home at ``3.5 + 2 * 9.5``
  (``ceil(9.350 / 0.5) = 19`` steps per leg) ``= 22.5``.  A waiting instead: B's return passes
  ``P`` at ``9.5 + 2.67 = 12.17`` (slot 24), so A's passage must fall after ``12.5``: the leg
  ``a1 -> a2`` starts at step 12 and A is home at ``6 + 9 + 7.5 = 22.5``.  The model optimum is 22.5.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tetherplan.check import check_plan
from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.exact.tethered.grid import make_grid, region_of_arc
from tetherplan.exact.tethered.params import TetheredParams
from tetherplan.exact.tethered.regions import conflict_table, region_triangles
from tetherplan.exact.tethered.solve import solve_tethered, solve_tethered_cascade
from tetherplan.exact.tethered.swept import swept_table
from tetherplan.geometry import point_triangle_distance
from tetherplan.instance import Instance
from tetherplan.plan import Plan

NODES = 20000
ROOT = math.sqrt(401.44)  # |d_B P|
X_B = ROOT / 3
T_B = 2.8 * ROOT / 3
W = 9.5 + T_B - X_B  # the optimum (an infimum)


def must_wait_instance() -> Instance:
    p = np.array([0.0, 0.0, -1.2])
    d_b = np.array([0.0, -20.0, 0.0])
    return Instance(
        depots=[[0.0, 0.0, 0.0], d_b],
        targets=[[-2.0, 0.0, -1.5], [2.0, 0.0, -1.5], d_b + 1.4 * (p - d_b)],
        speed=[1.0, 3.0],
        service_time=[5.0, 5.0, 0.0],
        name="must-wait",
    )


def _best_other_assignment(inst: Instance) -> float:
    """Least tether-free makespan over every assignment but A: {a1, a2}, B: {b}."""
    best = math.inf
    for owner in itertools.product(range(2), repeat=3):
        if owner == (0, 0, 1):
            continue
        span = 0.0
        for k in range(2):
            mine = [i for i in range(3) if owner[i] == k]
            tours = [inst.tour_time(k, list(order)) for order in itertools.permutations(mine)] if mine else [0.0]
            span = max(span, min(tours))
        best = min(best, span)
    return best


def test_reference_file_is_this_instance() -> None:
    from pathlib import Path

    from tetherplan.io import read_instance

    stored = read_instance(Path(__file__).parents[3] / "instances" / "must-wait.json")
    assert stored.to_dict() == must_wait_instance().to_dict()


def test_hand_numbers() -> None:
    inst = must_wait_instance()
    assert inst.tour_time(0, [0, 1]) == pytest.approx(19.0)
    assert inst.tour_time(1, [2]) == pytest.approx(T_B)
    assert solve_brute(inst).makespan == pytest.approx(19.0)  # MDTSP: the lower end
    other = _best_other_assignment(inst)
    assert other == pytest.approx(23.818, abs=1e-3)
    assert 19.0 < W < other  # tethers cost something, and waiting beats every reassignment


@pytest.mark.parametrize("route_a", [[0, 1], [1, 0]])
def test_waiting_is_necessary_and_the_hand_wait_is_tight(route_a: list[int]) -> None:
    inst = must_wait_instance()
    wait = 9.5 - X_B  # B leaves when it reaches P just as A's tether has passed it
    for eps, ok in ((1e-3, True), (-1e-3, False)):
        plan = Plan.from_routes(inst, [route_a, [2]], [[0.0] * 3, [wait + eps, 0.0]])
        assert check_plan(inst, plan, tethers=True).ok is ok
        if ok:
            assert plan.makespan == pytest.approx(W + eps)
    no_wait = Plan.from_routes(inst, [route_a, [2]], [[0.0] * 3, [0.0, 0.0]])
    assert not check_plan(inst, no_wait, tethers=True).ok
    # A waiting at its first target instead, until B is back past P
    a_wait = (T_B - X_B) - 9.5 + 1e-3
    plan = Plan.from_routes(inst, [route_a, [2]], [[0.0, a_wait, 0.0], [0.0, 0.0]])
    assert check_plan(inst, plan, tethers=True).ok and plan.makespan == pytest.approx(W + 1e-3)


def test_region_rule_cannot_wait_here() -> None:
    inst = must_wait_instance()
    res = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=32.0, node_limit=NODES))
    assert res.status == "optimal"
    assert res.makespan >= _best_other_assignment(inst) - 1e-9
    assert res.plan.routes != [[0, 1], [2]] and res.plan.routes != [[1, 0], [2]]


def test_swept_rule_finds_the_wait() -> None:
    inst = must_wait_instance()
    res = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=32.0, rule="swept", node_limit=NODES))
    assert res.status == "optimal"
    assert res.model_makespan == pytest.approx(22.5)  # hand-derived model optimum (module docstring)
    assert sorted(map(sorted, res.plan.routes)) == [[0, 1], [2]]
    assert check_plan(inst, res.plan, tethers=True).ok
    assert W - 1e-9 <= res.makespan <= res.extra["grid_plan_makespan"] + 1e-9 <= 22.5 + 1e-9
    idle = res.makespan - max(inst.tour_time(k, r) for k, r in enumerate(res.plan.routes))
    assert idle > 2.0  # the tours take 19 s; someone waits about 2.5 s
    assert res.extra["conflict_rule"] == "swept" and res.extra["retimed"] == "compacted"


def test_swept_cascade_is_monotone() -> None:
    inst = must_wait_instance()
    res = solve_tethered_cascade(
        inst, TetheredParams(time_step=0.5, horizon=32.0, rule="swept", node_limit=NODES), levels=1
    )
    steps = res.extra["cascade"]
    assert [h["time_step"] for h in steps] == [1.0, 0.5]
    assert steps[1]["model_makespan"] <= steps[0]["model_makespan"] + 1e-9
    assert res.model_makespan == pytest.approx(22.5)


def test_pieces_lie_in_their_leg_regions() -> None:
    inst = must_wait_instance()
    grid = make_grid(inst, 0.5, 0)
    table = conflict_table(inst)
    swept = swept_table(inst, grid, table)
    n = inst.n
    for k in range(inst.m):
        regions = region_triangles(inst, k)
        assert len(swept.triangles[k]) == 1 + n + sum(grid.leg(k, a, b) for a, b in grid.arcs(k))
        for (a, b), first in swept.base[k].items():
            parent = regions[region_of_arc(n, a, b)]
            for o in range(grid.leg(k, a, b)):
                for vertex in swept.triangles[k][first + o]:
                    assert point_triangle_distance(vertex, *parent) < 1e-9
    mat = swept.pairs[(0, 1)]
    assert mat.shape == (len(swept.triangles[0]), len(swept.triangles[1]))
    assert mat.any() and not mat.all()
    parents = [
        np.array(
            [0, *range(1, n + 1)] + [region_of_arc(n, a, b) for a, b in grid.arcs(k) for _ in range(grid.leg(k, a, b))]
        )
        for k in range(2)
    ]
    rows, cols = np.nonzero(mat)
    assert table.pairs[(0, 1)][parents[0][rows], parents[1][cols]].all()  # pieces conflict only inside conflicts


@pytest.mark.parametrize("seed", range(6))
def test_swept_is_never_worse_than_region_and_sound(seed: int) -> None:
    """Random tiny instances; seeds 4 and 5 with unequal speeds and service times."""
    rng = np.random.default_rng(100 + seed)
    varied = seed >= 4
    inst = Instance(
        depots=[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        targets=rng.uniform([-1.5, -1, -1.5], [1.5, 1, -0.3], size=(3, 3)),
        speed=rng.choice([0.5, 1.0, 2.0], size=2) if varied else 1.0,
        service_time=rng.choice([0.0, 0.5, 1.0], size=3) if varied else 0.0,
        clearance=float(rng.choice([0.0, 0.1])),
        name=f"swept{seed}",
    )
    horizon = 16.0 if not varied else 40.0
    region = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=horizon, node_limit=NODES))
    swept = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=horizon, rule="swept", node_limit=NODES))
    lower = solve_brute(inst).makespan
    for res in (region, swept):
        assert res.plan is not None and check_plan(inst, res.plan, tethers=True).ok
        assert res.makespan >= lower - 1e-9
    if region.optimal and swept.optimal:
        assert swept.model_makespan <= region.model_makespan + 1e-9


def test_cli_solve_exact_swept_and_export(tmp_path, capsys) -> None:
    import json

    from tetherplan.cli import main
    from tetherplan.io import read_plan, write_instance

    path = tmp_path / "must-wait.json"
    write_instance(path, must_wait_instance())
    out = tmp_path / "plan.json"
    args = ["solve", str(path), "--method", "exact", "--time-step", "0.5", "--conflict-rule", "swept"]
    assert main([*args, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    # the bracket's lower end is the MDTSP bound, proven to within its relative gap 1e-6 of 19
    assert "model optimal (delta 0.5, swept rule, model makespan 22.5000); optimum in [" in printed
    low = float(printed.split("optimum in [")[1].split(",")[0])
    assert 19.0 * (1 - 1e-6) - 1e-9 <= low <= 19.0 + 1e-9
    plan = read_plan(out)
    stats = json.loads(out.read_text())["stats"]
    assert stats["conflict_rule"] == "swept" and stats["check"] == "ok"
    assert W - 1e-9 <= plan.makespan <= 22.5 + 1e-9
    assert stats["bracket"][0] == pytest.approx(19.0, rel=2e-6)  # the MDTSP optimum, to its 1e-6 gap
    assert main(["check", str(path), str(out)]) == 0
    lp = tmp_path / "swept.lp"
    exported = ["export-model", str(path), "--model", "tethered", "--time-step", "1", "--conflict-rule", "swept"]
    assert main([*exported, "--out", str(lp)]) == 0
    assert lp.stat().st_size > 1000
    with pytest.raises(SystemExit) as bad:  # argparse: one usage line, exit code 2
        main(["solve", str(path), "--method", "exact", "--conflict-rule", "nope", "--out", str(out)])
    assert bad.value.code == 2


@pytest.mark.parametrize("method", ["proposed", "ts", "rm", "improved"])
def test_heuristics_are_no_better_than_the_hand_optimum(method: str) -> None:
    from tetherplan.methods.registry import solve

    inst = must_wait_instance()
    plan = solve(inst, method, seed=0)
    assert check_plan(inst, plan, tethers=True).ok
    assert plan.makespan >= W - 1e-9
