"""Tests of the time-indexed tethered MILP (tiny instances, coarse steps, node limits only)."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from tethered_cases import detour as detour_instance

from tetherplan.check import check_plan
from tetherplan.errors import InstanceError, TetherplanError
from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.exact.tethered.grid import make_grid
from tetherplan.exact.tethered.params import TetheredParams
from tetherplan.exact.tethered.regions import conflict_table, leg_region, region_triangles, target_pairs
from tetherplan.exact.tethered.schedule import first_conflict, slot_regions
from tetherplan.exact.tethered.solve import export_tethered, solve_tethered, solve_tethered_cascade
from tetherplan.generate import generate_instance
from tetherplan.geometry import triangle_distance
from tetherplan.instance import Instance
from tetherplan.plan import Plan

NODES = 20000  # a machine-independent cap; every model here solves at the root or close to it


def test_leg_region_index_matches_pair_order() -> None:
    n = 5
    for e, (i, j) in enumerate(target_pairs(n)):
        assert leg_region(n, i, j) == leg_region(n, j, i) == 1 + n + e
    assert leg_region(n, n, 2) == leg_region(n, 2, n) == 3


@pytest.mark.parametrize(("n", "m", "seed", "clearance"), [(6, 2, 0, 0.0), (7, 3, 3, 0.4)])
def test_compiled_conflict_distances_match_the_reference_geometry(n: int, m: int, seed: int, clearance: float) -> None:
    inst = generate_instance(n, m, seed=seed, clearance=clearance)
    table = conflict_table(inst)
    tris = [region_triangles(inst, k) for k in range(m)]
    exact = 0
    for (k, j), dist in table.distance.items():
        for r, q in itertools.product(range(len(tris[k])), range(len(tris[j]))):
            ref = triangle_distance(tris[k][r], tris[j][q])
            assert table.pairs[(k, j)][r, q] == (ref <= table.threshold)
            assert dist[r, q] <= ref * (1 + 1e-12) + 1e-12  # a box distance below, or the distance itself
            if ref <= table.threshold:  # computed exactly, not by its box
                assert dist[r, q] == pytest.approx(ref, rel=1e-12, abs=1e-12)
                exact += 1
    assert exact > 20


def test_conflicts_are_symmetric_geometry() -> None:
    inst = detour_instance()
    table = conflict_table(inst)
    mat = table.pairs[(0, 1)]
    seg0, seg1 = 1 + 0, 1 + 1  # vehicle 0 at target 0, vehicle 1 at target 1
    assert mat[seg0, seg1]  # 0.6 m apart < clearance 0.9 m
    assert not mat[0, 0]  # the depots are 10 m apart
    tris = region_triangles(inst, 0)
    assert tris.shape == (1 + 2 + 1, 3, 3)


def test_hand_derived_detour() -> None:
    """Hand-derived model optimum with delta = 1 s.

    Own targets: vehicle 0's whole trip occupies the segment (d_0, t_0) which conflicts with
    vehicle 1's (d_1, t_1), so the trips cannot overlap at all: 2 * (12 + 12) = 48 steps
    (ceil(11.049) = 12).  The swap crosses (worse).  One vehicle serving both:
    ceil(11.049) + ceil(0.6) + ceil(11.318) = 12 + 1 + 12 = 25 steps, and the idle vehicle's
    depot is far from every tether of the other.  So the optimum is 25 s, one vehicle serving
    both, while the MDTSP (tethers ignored) gives each vehicle its own target (22.1 s).
    """
    inst = detour_instance()
    res = solve_tethered(inst, TetheredParams(time_step=1.0, horizon=30.0, node_limit=NODES))
    assert res.status == "optimal"
    assert res.model_makespan == pytest.approx(25.0)
    assert res.model_bound == pytest.approx(25.0)
    assert sorted(len(r) for r in res.plan.routes) == [0, 2]
    assert check_plan(inst, res.plan, tethers=True).ok
    assert res.makespan <= res.model_makespan + 1e-9
    brute = solve_brute(inst)
    assert brute.makespan < res.makespan  # tethers cost something here


def _schedules(
    grid, k: int, route: tuple[int, ...], horizon: int, waits: bool = True
) -> list[list[tuple[int, int, int]]]:
    """Every grid schedule of vehicle ``k`` flying ``route`` and home by ``horizon`` (``waits=False``:
    only the one that leaves at once and never waits)."""
    n = grid.n
    if not route:
        return [[]]
    nodes = [n, *route, n + 1]
    arcs = list(zip(nodes[:-1], nodes[1:], strict=True))
    out = []

    def rec(i: int, ready: int, legs: list) -> None:
        if i == len(arcs):
            out.append(list(legs))
            return
        a, b = arcs[i]
        rest = sum(grid.leg(k, x, y) for x, y in arcs[i:])
        for s in range(ready, horizon - rest + 1 if waits else min(ready + 1, horizon - rest + 1)):
            legs.append((a, b, s))
            rec(i + 1, s + grid.leg(k, a, b), legs)
            legs.pop()

    rec(0, 0, [])
    return out


def brute_grid_optimum(
    inst: Instance, delta: float, horizon: int, *, tethers: bool = True, waits: bool = True
) -> int | None:
    """The model optimum (steps) by enumerating every assignment, order and grid timing (m = 2).

    ``tethers=False`` drops the conflict rule (the MDTSP on the grid); ``waits=False`` allows
    no waiting at all (every leg starts as soon as the vehicle is ready).
    """
    assert inst.m == 2
    grid = make_grid(inst, delta, horizon)
    table = conflict_table(inst)
    mat = table.pairs[(0, 1)] & tethers
    best = None
    n = inst.n
    for mask in range(1 << n):
        mine = [i for i in range(n) if mask >> i & 1]
        other = [i for i in range(n) if not mask >> i & 1]
        for r0 in itertools.permutations(mine):
            s0 = _schedules(grid, 0, r0, horizon, waits)
            if not s0:
                continue
            reg0 = np.array([slot_regions(grid, [s, []])[0] for s in s0])
            end0 = np.array([s[-1][2] + grid.leg(0, s[-1][0], s[-1][1]) if s else 0 for s in s0])
            for r1 in itertools.permutations(other):
                s1 = _schedules(grid, 1, r1, horizon, waits)
                if not s1:
                    continue
                reg1 = np.array([slot_regions(grid, [[], s])[1] for s in s1])
                end1 = np.array([s[-1][2] + grid.leg(1, s[-1][0], s[-1][1]) if s else 0 for s in s1])
                clash = mat[reg0[:, None, :], reg1[None, :, :]].any(axis=2)
                span = np.maximum(end0[:, None], end1[None, :])
                span = np.where(clash, horizon + 1, span)
                value = int(span.min())
                if value <= horizon and (best is None or value < best):
                    best = value
    return best


@pytest.mark.parametrize(
    ("half_width", "clearance", "delta", "horizon", "seed", "binds", "must_wait"),
    [
        (0.6, 0.2, 0.75, 11, 0, False, False),
        (0.6, 0.2, 0.75, 11, 2, True, False),
        (0.4, 0.3, 0.5, 14, 3, True, False),
        (0.4, 0.3, 0.5, 14, 9, True, False),
    ],
)
def test_milp_equals_grid_brute_force(
    half_width: float, clearance: float, delta: float, horizon: int, seed: int, binds: bool, must_wait: bool
) -> None:
    """Two engines agree: HiGHS on the MILP and enumeration of every grid schedule.

    The cases flagged ``binds`` were picked (by scanning seeds) so that the conflict rule
    changes the grid optimum, and ``must_wait`` so that every optimum waits (no plan without
    waiting is as good): the test checks that they still do.
    """
    rng = np.random.default_rng(seed)
    inst = Instance(
        depots=[[-half_width, 0.0, 0.0], [half_width, 0.0, 0.0]],
        targets=rng.uniform([-1, -1, -1.5], [1, 1, -0.3], size=(3, 3)),
        clearance=clearance,
        name=f"tiny{seed}",
    )
    expected = brute_grid_optimum(inst, delta, horizon)
    free = brute_grid_optimum(inst, delta, horizon, tethers=False)
    assert free is not None and (expected is None or free <= expected)
    assert binds == (expected != free)
    no_wait = brute_grid_optimum(inst, delta, horizon, waits=False)
    assert must_wait == (no_wait is None or (expected is not None and no_wait > expected))
    res = solve_tethered(inst, TetheredParams(time_step=delta, horizon=delta * horizon, node_limit=NODES))
    if expected is None:
        assert res.status == "infeasible" and res.plan is None
        return
    assert res.status == "optimal"
    assert res.model_makespan == pytest.approx(delta * expected)
    assert check_plan(inst, res.plan, tethers=True).ok
    # the plan flies full speed inside its steps: never later than the model says
    assert res.makespan <= res.model_makespan + 1e-9
    assert res.makespan >= solve_brute(inst).makespan - 1e-9


def test_pairwise_and_aggregated_agree() -> None:
    inst = generate_instance(4, 2, seed=3)
    res = [
        solve_tethered(inst, TetheredParams(time_step=1.0, horizon=12.0, conflicts=form, node_limit=NODES))
        for form in ("aggregated", "pairwise")
    ]
    assert [r.status for r in res] == ["optimal", "optimal"]
    assert res[0].model_makespan == pytest.approx(res[1].model_makespan)
    assert res[0].extra["conflict_rows"] != res[1].extra["conflict_rows"]


def test_no_conflicts_matches_mdtsp_up_to_the_grid() -> None:
    """Vehicles on opposite sides far apart: no region of one comes near the other's, so the
    MILP is the MDTSP on the grid: within [MDTSP, MDTSP + legs * delta]."""
    inst = Instance(
        depots=[[-10.0, 0.0, 0.0], [10.0, 0.0, 0.0]],
        targets=[[-11.0, 1.0, -1.0], [-9.0, -1.0, -2.0], [11.0, 0.5, -1.0], [9.5, -1.0, -1.5]],
        name="apart",
    )
    brute = solve_brute(inst)
    opt = brute.makespan
    own = [sorted(r) for r in brute.routes]
    assert own == [[0, 1], [2, 3]]
    # no region a vehicle uses on its own side comes near one of the other's
    n = inst.n
    regions = [{0, *(1 + i for i in r), leg_region(n, r[0], r[1])} for r in own]
    mat = conflict_table(inst).pairs[(0, 1)]
    assert not any(mat[a, b] for a in regions[0] for b in regions[1])
    delta = 0.5
    res = solve_tethered(inst, TetheredParams(time_step=delta, horizon=20.0, node_limit=NODES))
    assert res.status == "optimal"
    legs = max(len(r) + 1 for r in brute.routes)  # rounding adds < delta per leg to the optimal routes
    assert opt - 1e-9 <= res.model_makespan <= opt + legs * delta + 1e-9
    assert opt - 1e-9 <= res.makespan
    assert check_plan(inst, res.plan, tethers=True).ok
    # nothing to order: the continuous re-timing removes every wait of the grid
    tours = max(inst.tour_time(k, r) for k, r in enumerate(res.plan.routes))
    assert res.makespan == pytest.approx(tours)
    assert res.makespan <= res.extra["grid_plan_makespan"] + 1e-9


@pytest.mark.parametrize("seed", [0, 1])
def test_generated_instances_bracket_and_warm_start(seed: int) -> None:
    from tetherplan.methods.registry import solve

    inst = generate_instance(4, 2, seed=seed)
    heur = solve(inst, "proposed", seed=seed)
    res = solve_tethered(inst, TetheredParams(time_step=0.5, node_limit=NODES), warm=heur)
    assert res.plan is not None
    assert check_plan(inst, res.plan, tethers=True).ok
    assert res.makespan >= solve_brute(inst).makespan - 1e-9  # MDTSP optimum: the lower end
    assert res.makespan <= res.extra["grid_plan_makespan"] + 1e-9  # re-timing never delays
    if res.warm_start in ("grid", "sequential"):
        # the warm start is a point of the model: the optimum is no worse
        assert res.model_makespan <= res.warm_makespan + 1e-9
    if res.warm_start == "grid":
        grid_end = 0.5 * np.ceil(heur.makespan / 0.5 - 1e-9)
        assert res.warm_makespan >= grid_end - 1e-9  # rounding up never shortens


@pytest.mark.parametrize(
    ("n", "m", "seed", "clearance", "service"),
    [(5, 2, 120, 0.25, 0.3), (5, 3, 124, 0.1, 0.3), (3, 3, 121, 0.25, 0.3)],
)
def test_clearance_and_service_plans_pass_the_checker(
    n: int, m: int, seed: int, clearance: float, service: float
) -> None:
    from tetherplan.methods.registry import solve

    inst = generate_instance(n, m, seed=seed, clearance=clearance, service_time=service)
    heur = solve(inst, "proposed", seed=seed)
    res = solve_tethered(inst, TetheredParams(time_step=0.5, node_limit=NODES), warm=heur)
    assert res.plan is not None
    assert check_plan(inst, res.plan, tethers=True).ok
    assert solve_brute(inst).makespan - 1e-9 <= res.makespan <= res.model_makespan + 1e-9


def test_warm_schedule_is_recorded_and_model_feasible() -> None:
    inst = detour_instance()
    warm = Plan.from_routes(inst, [[0, 1], []], method="hand")
    assert check_plan(inst, warm).ok
    res = solve_tethered(inst, TetheredParams(time_step=1.0, node_limit=NODES), warm=warm)
    assert res.warm_start == "grid"
    assert res.warm_makespan == pytest.approx(25.0)
    assert res.horizon_steps == 25
    assert res.model_makespan == pytest.approx(25.0)


def test_cascade_refines_the_coarse_optimum() -> None:
    """Hand-derived at delta = 0.5 s: 23 + 2 + 23 = 48 steps (22.098, 1.2 and 22.635 rounded up),
    so 24 s, below the 25 s of delta = 1 s; the coarse schedule seeds the fine model."""
    inst = detour_instance()
    res = solve_tethered_cascade(inst, TetheredParams(time_step=0.5, horizon=30.0, node_limit=NODES), levels=1)
    levels = res.extra["cascade"]
    assert [lv["time_step"] for lv in levels] == [1.0, 0.5]
    assert levels[0]["model_makespan"] == pytest.approx(25.0)
    assert res.warm_start == "coarse"
    # the coarse legs start at 0, 12, 13 s; refined (steps 0, 24, 26) the last one ends at 26 + 23
    assert res.horizon_steps == 49
    assert res.status == "optimal"
    assert res.model_makespan == pytest.approx(24.0)
    assert check_plan(inst, res.plan, tethers=True).ok


def test_lower_bound_cut() -> None:
    inst = detour_instance()
    lb = solve_brute(inst).makespan  # 22.1 s: valid for the tethered problem
    res = solve_tethered(inst, TetheredParams(time_step=1.0, horizon=30.0, node_limit=NODES), lower_bound=lb)
    assert res.status == "optimal" and res.model_makespan == pytest.approx(25.0)
    assert res.model_bound >= 23.0 - 1e-9  # ceil(22.1)
    # an invalid "bound" above the horizon makes the model infeasible: the cut is in the model
    bad = solve_tethered(inst, TetheredParams(time_step=1.0, horizon=30.0, node_limit=NODES), lower_bound=30.5)
    assert bad.status == "infeasible"


def test_horizon_too_short_is_infeasible() -> None:
    inst = detour_instance()
    res = solve_tethered(inst, TetheredParams(time_step=1.0, horizon=24.0, node_limit=NODES))
    assert res.status == "infeasible"
    assert res.plan is None and res.makespan is None


def test_milp_schedule_obeys_the_conflict_rule_and_plan_departs_on_the_grid() -> None:
    inst = generate_instance(4, 3, seed=5)
    delta = 0.5
    res = solve_tethered(inst, TetheredParams(time_step=delta, horizon=14.0, node_limit=NODES, retime=False))
    assert res.plan is not None and res.schedule is not None
    grid = make_grid(inst, delta, res.horizon_steps)
    assert first_conflict(conflict_table(inst), slot_regions(grid, res.schedule)) is None
    for k, (legs, vehicle) in enumerate(zip(res.schedule, res.plan.vehicles, strict=True)):
        traj = vehicle.trajectory
        moving = np.flatnonzero(np.linalg.norm(np.diff(traj[:, 1:], axis=0), axis=1) > 1e-9)
        starts = traj[moving, 0]  # flight start times
        assert len(starts) == len(legs)
        for (a, _b, s), t in zip(legs, starts, strict=True):
            service = inst.service_time[a] if a < inst.n else 0.0
            assert t == pytest.approx(s * delta + service, abs=1e-9), k
    assert check_plan(inst, res.plan, tethers=True).ok


def test_bad_input() -> None:
    inst = detour_instance()
    with pytest.raises(TetherplanError):
        solve_tethered(inst, TetheredParams(time_step=1.0))  # neither horizon nor warm plan
    with pytest.raises(TetherplanError):
        solve_tethered(inst, TetheredParams(time_step=0.0, horizon=10.0))
    with pytest.raises(TetherplanError):
        solve_tethered(inst, TetheredParams(time_step=1.0, horizon=30.0, conflicts="nope"))
    shared = Instance(depots=[[0, 0, 0], [0, 0, 0]], targets=[[1, 0, -1]])
    with pytest.raises(InstanceError):
        solve_tethered(shared, TetheredParams(time_step=1.0, horizon=10.0))


@pytest.mark.parametrize("suffix", [".lp", ".mps"])
def test_export_resolves_to_the_model_optimum(tmp_path, suffix: str) -> None:
    """HiGHS, reading the written file, finds the optimum the package's own solve finds (25 steps,
    hand-derived in test_hand_derived_detour), and the file has the model's columns and rows."""
    import highspy

    params = TetheredParams(time_step=1.0, horizon=30.0)
    path = export_tethered(detour_instance(), tmp_path / f"tethered{suffix}", params)
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    assert h.readModel(str(path)) == highspy.HighsStatus.kOk
    h.run()
    assert h.getModelStatus() == highspy.HighsModelStatus.kOptimal
    own = solve_tethered(detour_instance(), replace(params, node_limit=NODES))
    assert h.getInfo().objective_function_value == pytest.approx(own.model_makespan / own.time_step) == 25.0
    assert h.getNumRow() == own.extra["constraints"]
    assert h.getNumCol() == own.extra["binaries"] + own.extra["continuous"] + 1  # + Z


def test_tie_break_keeps_the_model_optimum_and_ends_no_later() -> None:
    """With Z fixed at its optimum, the second solve picks a schedule whose grid plan ends earlier."""
    inst = generate_instance(6, 2, seed=1)
    plain = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=8.0, node_limit=NODES))
    tied = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=8.0, node_limit=NODES, tie_break=30.0))
    assert plain.optimal and tied.optimal
    assert tied.model_makespan == pytest.approx(plain.model_makespan)
    assert check_plan(inst, tied.plan, tethers=True).ok
    extra = tied.extra
    assert extra["tie_break_after"] <= extra["tie_break_before"] + 1e-9
    assert extra["grid_plan_makespan"] == pytest.approx(extra["tie_break_after"])
    # the first solve is the plain one (same model, same seed), so the tie-break can only help
    assert extra["tie_break_before"] == pytest.approx(plain.extra["grid_plan_makespan"])
    assert extra["grid_plan_makespan"] <= plain.extra["grid_plan_makespan"] + 1e-9


def test_tie_break_never_lengthens_the_final_plan() -> None:
    """A stress-test find: the tie-broken schedule's grid plan ends earlier, but once compacted the
    first solution ends earlier still; the solve keeps the better one."""
    from pathlib import Path

    from tetherplan.io import read_instance

    inst = read_instance(Path(__file__).parents[2] / "data" / "tie_break_proxy.json")
    plain = solve_tethered(inst, TetheredParams(time_step=0.5, horizon=4.5, rule="swept", node_limit=NODES))
    tied = solve_tethered(
        inst, TetheredParams(time_step=0.5, horizon=4.5, rule="swept", node_limit=NODES, tie_break=5.0)
    )
    assert plain.optimal and tied.optimal and tied.model_makespan == pytest.approx(plain.model_makespan)
    assert tied.extra["tie_break_after"] < tied.extra["tie_break_before"]
    assert tied.makespan <= plain.makespan + 1e-9
    assert tied.extra["tie_break_kept"] == "first"
    assert check_plan(inst, tied.plan, tethers=True).ok


def test_depots_within_the_margin_are_refused() -> None:
    """Depots 1e-8 m farther apart than the clearance pass the instance check but not the model's
    margin: every region contains its depot, so the MILP would only say "infeasible"."""
    inst = Instance([[0.0, 0.0, 0.0], [0.1 + 1e-8, 0.0, 0.0]], [[0.0, 0.0, -1.0], [0.1, 0.0, -1.0]], clearance=0.1)
    with pytest.raises(TetherplanError, match="within the clearance plus the model's margin"):
        solve_tethered(inst, TetheredParams(time_step=0.5, horizon=10.0))
