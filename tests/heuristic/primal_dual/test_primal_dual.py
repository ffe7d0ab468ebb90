"""Tests of the primal-dual heuristic (Algorithms 1-4) and of its dual certificate."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from scipy.optimize import linprog

from tetherplan.check import check_plan
from tetherplan.errors import TetherplanError
from tetherplan.generate import generate_instance
from tetherplan.heuristic.primal_dual.certificate import DualSolution, dual_feasibility, dual_objective, pd_costs
from tetherplan.heuristic.primal_dual.forest import PrimalDualForest, grow_forests, max_events
from tetherplan.heuristic.primal_dual.params import PrimalDualParams
from tetherplan.heuristic.primal_dual.prune import Allocation, fill_empty, minimum_spanning_tree, prune
from tetherplan.heuristic.primal_dual.solve import (
    chain_order,
    grid_primal_dual,
    grid_weights,
    initial_weights,
    solve_primal_dual,
)
from tetherplan.instance import Instance
from tetherplan.tours import simple_tour

TOL = 1e-9


def _random_instance(n: int, m: int, seed: int, *, speeds: bool = False, service: bool = False) -> Instance:
    inst = generate_instance(n, m, seed=seed)
    rng = np.random.default_rng(1000 + seed)
    return Instance(
        depots=inst.depots,
        targets=inst.targets,
        speed=rng.uniform(0.5, 2.0, size=m) if speeds else 1.0,
        service_time=rng.uniform(0.0, 0.5, size=n) if service else 0.0,
        name=f"rand{seed}",
    )


def _chain_costs(inst: Instance, order: tuple[int, ...]) -> list[np.ndarray]:
    return [pd_costs(inst, k) for k in order]


def _snapshot(loop: PrimalDualForest, weights: list[float]) -> DualSolution:
    m = len(weights)
    return DualSolution(
        order=tuple(range(m)),
        weights=tuple(weights),
        duals=loop.duals(),
        forests=loop.forests(),
        components=loop.components(),
    )


def _nx_mst_weight(cost: np.ndarray) -> float:
    g = nx.Graph()
    size = cost.shape[0]
    for i in range(size):
        for j in range(i + 1, size):
            g.add_edge(i, j, weight=float(cost[i, j]))
    return float(sum(d["weight"] for _, _, d in nx.minimum_spanning_tree(g).edges(data=True)))


# -- m = 1: a single growing tree ---------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_single_vehicle_pruned_tree_is_a_minimum_spanning_tree(seed: int) -> None:
    inst = _random_instance(12, 1, seed)
    cost = inst.cost_matrix(0)
    forest = grow_forests([cost], [1.0])
    assert forest.depot_trees[0] == frozenset(range(inst.n))
    alloc = prune([cost], forest.depot_trees)
    assert alloc.sets == (tuple(range(inst.n)),)
    assert alloc.tree_costs[0] == pytest.approx(_nx_mst_weight(cost), rel=1e-12)
    edges, weight = minimum_spanning_tree(cost, range(inst.n + 1))
    assert weight == pytest.approx(_nx_mst_weight(cost), rel=1e-12)
    assert len(edges) == inst.n


@pytest.mark.parametrize("seed", range(4))
def test_single_vehicle_forest_is_a_spanning_tree_between_dual_and_twice_dual(seed: int) -> None:
    """GW with all vertices terminals: sum Y <= MST <= w(F) <= 2 sum Y (W = 1)."""
    inst = _random_instance(12, 1, seed)
    cost = inst.cost_matrix(0)
    forest = grow_forests([cost], [1.0])
    g = nx.Graph()
    g.add_nodes_from(range(inst.n + 1))
    g.add_edges_from(forest.forests[0])
    assert nx.is_tree(g)
    weight = sum(cost[i, j] for i, j in forest.forests[0])
    total = sum(forest.duals[0].values())
    mst = _nx_mst_weight(cost)
    assert total <= mst + TOL
    assert mst <= weight + TOL
    assert weight <= 2 * total + TOL


def test_single_vehicle_forest_is_not_always_a_minimum_spanning_tree() -> None:
    """Depot r, targets a, b with c(r,a) = c(r,b) = 1, c(a,b) = 1.9.  Only the targets grow
    (the depot is inactive, Algorithm 2 line 5): ab is tight at 2t = 1.9, t = 0.95, before
    ra at t = 1, so the forest {ab, ra} weighs 2.9 while the MST {ra, rb} weighs 2."""
    half = math.asin(0.95)
    a = [1.0, 0.0, -1.0]
    b = [math.cos(2 * half), math.sin(2 * half), -1.0]
    inst = Instance(depots=[[0.0, 0.0, -1.0]], targets=[a, b])
    cost = inst.cost_matrix(0)
    assert cost[0, 1] == pytest.approx(1.9)
    forest = grow_forests([cost], [1.0])
    assert forest.forests[0][0] == (0, 1)  # ab first, then the depot (node 2) joins
    assert len(forest.forests[0]) == 2 and forest.forests[0][1] in ((0, 2), (1, 2))
    assert sum(cost[i, j] for i, j in forest.forests[0]) == pytest.approx(2.9)
    assert forest.time == pytest.approx(1.0)
    assert forest.duals[0][frozenset({0})] == pytest.approx(0.95)
    assert forest.duals[0][frozenset({0, 1})] == pytest.approx(0.05)
    assert prune([cost], forest.depot_trees).tree_costs[0] == pytest.approx(2.0)


# -- dual feasibility after every event ----------------------------------------------


CASES = [
    # (n, m, seed, speeds, descending chain)
    (7, 2, 0, False, False),
    (7, 3, 1, False, True),
    (8, 3, 2, True, False),
    (8, 3, 3, True, True),
    (6, 4, 4, False, True),
    (9, 2, 5, True, True),
]


@pytest.mark.parametrize("cascade", [False, True])
@pytest.mark.parametrize(("n", "m", "seed", "speeds", "desc"), CASES)
def test_duals_feasible_after_every_event(n: int, m: int, seed: int, speeds: bool, desc: bool, cascade: bool) -> None:
    inst = _random_instance(n, m, seed, speeds=speeds, service=seed % 2 == 1)
    rng = np.random.default_rng(seed)
    weights = list(rng.uniform(0.3, 1.0, size=m))
    order = chain_order(weights, inst.speed, "printed" if desc else "monotone")
    costs = _chain_costs(inst, order)
    w_chain = [weights[k] for k in order]
    loop = PrimalDualForest(costs, w_chain, cascade=cascade)
    steps = 0
    while loop.step():
        steps += 1
        feas = dual_feasibility(costs, _snapshot(loop, w_chain))
        assert feas.edge <= TOL, f"(2) violated by {feas.edge} after event {steps}"
        assert feas.forest <= TOL, f"forest edge not tight ({feas.forest}) after event {steps}"
        assert feas.chain <= TOL, f"(3) violated by {feas.chain} after event {steps}"
        assert feas.negative <= TOL
    assert steps == loop.events <= max_events(n, m)


def test_bound_events_occur_in_the_feasibility_cases() -> None:
    """The cases above must exercise constraint (3): some bound events happen."""
    total = 0
    for n, m, seed, speeds, desc in CASES:
        inst = _random_instance(n, m, seed, speeds=speeds, service=seed % 2 == 1)
        weights = list(np.random.default_rng(seed).uniform(0.3, 1.0, size=m))
        order = chain_order(weights, inst.speed, "printed" if desc else "monotone")
        total += grow_forests(_chain_costs(inst, order), [weights[k] for k in order]).bound_events
    assert total > 0


@pytest.mark.parametrize(("n", "m", "seed"), [(20, 3, 0), (30, 5, 1), (40, 10, 2)])
def test_termination_and_coverage(n: int, m: int, seed: int) -> None:
    inst = _random_instance(n, m, seed)
    for reading in ("monotone", "printed"):
        order = chain_order(initial_weights(m), inst.speed, reading)
        loop = PrimalDualForest(_chain_costs(inst, order), [initial_weights(m)[k] for k in order])
        res = loop.run()
        assert res.events == res.edge_events + res.bound_events <= max_events(n, m)
        assert all(len(f) <= n for f in res.forests)
        covered = frozenset().union(*res.depot_trees)
        assert covered == frozenset(range(n))  # every target reaches some depot
        assert not np.any(loop.state.act[loop.state.alive] > 0)  # nothing left active


# -- the dual bound against the enumerated LP and brute force ------------------------


def _subsets(n: int) -> list[frozenset[int]]:
    return [frozenset(c) for r in range(1, n + 1) for c in itertools.combinations(range(n), r)]


def _dual_lp(costs: list[np.ndarray]) -> float:
    """Optimum of (1)-(4) with every S ⊆ T enumerated (vehicles in the order of ``costs``)."""
    m = len(costs)
    n = costs[0].shape[0] - 1
    sets = _subsets(n)
    ns = len(sets)
    nvar = m * ns + m
    rows, rhs = [], []
    for k in range(m):  # (2)
        for i in range(n + 1):
            for j in range(i + 1, n + 1):
                row = np.zeros(nvar)
                for s, S in enumerate(sets):
                    if (i in S) != (j in S):
                        row[k * ns + s] = 1.0
                row[m * ns + k] = -costs[k][i, j]
                rows.append(row)
                rhs.append(0.0)
    for k in range(m - 1):  # (3)
        for U in sets:
            row = np.zeros(nvar)
            for s, S in enumerate(sets):
                if S <= U:
                    row[k * ns + s] += 1.0
                    row[(k + 1) * ns + s] -= 1.0
            rows.append(row)
            rhs.append(0.0)
    row = np.zeros(nvar)
    row[m * ns :] = 1.0  # (4)
    rows.append(row)
    rhs.append(1.0)
    obj = np.zeros(nvar)
    obj[:ns] = -2.0  # (1): maximise 2 sum Y_1
    lp = linprog(obj, A_ub=np.array(rows), b_ub=np.array(rhs), bounds=(0, None), method="highs")
    assert lp.status == 0
    return float(-lp.fun)


def _brute_force_makespan(inst: Instance) -> float:
    n, m = inst.n, inst.m
    best_tour: dict[tuple[int, tuple[int, ...]], float] = {}
    for k in range(m):
        for r in range(n + 1):
            for subset in itertools.combinations(range(n), r):
                best_tour[(k, subset)] = min(inst.tour_time(k, list(p)) for p in itertools.permutations(subset))
    best = math.inf
    for owner in itertools.product(range(m), repeat=n):
        spans = [best_tour[(k, tuple(t for t in range(n) if owner[t] == k))] for k in range(m)]
        best = min(best, max(spans))
    return best


@pytest.mark.parametrize("seed", range(4))
def test_dual_objective_below_lp_below_optimum(seed: int) -> None:
    inst = _random_instance(5, 2, seed, speeds=seed % 2 == 1)
    opt = _brute_force_makespan(inst)
    rng = np.random.default_rng(seed)
    for reading in ("monotone", "printed"):
        for _ in range(2):
            weights = list(rng.uniform(0.2, 1.0, size=2))
            order = chain_order(weights, inst.speed, reading)
            costs = _chain_costs(inst, order)
            w_chain = [weights[k] for k in order]
            res = grow_forests(costs, w_chain)
            dual = DualSolution(tuple(range(2)), tuple(w_chain), res.duals, res.forests, res.components)
            assert dual_feasibility(costs, dual).ok()
            lp = _dual_lp(costs)
            assert dual_objective(dual) <= lp + TOL
            assert lp <= opt + TOL


@pytest.mark.parametrize("seed", range(3))
def test_reported_dual_bound_is_below_the_optimum(seed: int) -> None:
    inst = _random_instance(6, 2, seed + 10, service=True)
    opt = _brute_force_makespan(inst)
    res = solve_primal_dual(inst)
    assert res.dual_bound <= opt + TOL <= res.makespan + 2 * TOL
    assert res.dual_bound == pytest.approx(max(t.dual_bound for t in res.history))
    costs = [pd_costs(inst, k) for k in range(inst.m)]
    assert dual_feasibility(costs, res.dual).ok()


# -- pruning and the empty-vehicle fix -----------------------------------------------


def test_prune_splits_shared_targets_and_keeps_exclusive_ones() -> None:
    inst = _random_instance(10, 3, 7)
    costs = [inst.cost_matrix(k) for k in range(3)]
    trees = [frozenset({0, 1, 2, 3}), frozenset({3, 4, 5, 6}), frozenset({6, 7, 8, 9, 0})]
    for rule in ("balance", "closest"):
        alloc = prune(costs, trees, rule=rule)
        assert alloc.shared == 3  # targets 0, 3 and 6 are in two trees each
        flat = sorted(t for s in alloc.sets for t in s)
        assert flat == list(range(10))
        assert {1, 2} <= set(alloc.sets[0]) and {4, 5} <= set(alloc.sets[1]) and {7, 8, 9} <= set(alloc.sets[2])


def test_fill_empty_gives_the_closest_spare_target() -> None:
    depots = [[0, 0, 0], [5, 0, 0], [10, 0, 0]]
    targets = [[0, 0, -1], [1, 0, -1], [9, 0, -1]]
    inst = Instance(depots=depots, targets=targets)
    costs = [inst.cost_matrix(k) for k in range(3)]
    alloc = Allocation(sets=((0, 1, 2), (), ()), trees=((), (), ()), tree_costs=(0, 0, 0), shared=0, refilled=0)
    out = fill_empty(costs, alloc)
    # vehicle 1 (x = 5) is sqrt(17) from targets 1 (x = 1) and 2 (x = 9): a tie, broken by
    # the lower index; vehicle 0 keeps two, so target 1 can be spared
    assert out.sets[1] == (1,)
    assert out.sets[2] == (2,)  # then vehicle 2 takes 2 (its vehicle keeps 0)
    assert out.sets[0] == (0,)
    assert out.refilled == 2


def test_fill_empty_never_empties_a_vehicle() -> None:
    inst = Instance(depots=[[0, 0, 0], [1, 0, 0], [2, 0, 0]], targets=[[0, 0, -1], [1, 0, -1]])
    costs = [inst.cost_matrix(k) for k in range(3)]
    alloc = Allocation(sets=((0, 1), (), ()), trees=((), (), ()), tree_costs=(0, 0, 0), shared=0, refilled=0)
    out = fill_empty(costs, alloc)
    assert sum(1 for s in out.sets if s) == 2
    assert sorted(t for s in out.sets for t in s) == [0, 1]


# -- Algorithm 1 and the plans -------------------------------------------------------


def test_chain_order_of_the_two_readings() -> None:
    w = initial_weights(4)
    assert w[0] > w[1] > w[2] > w[3]
    assert sum(w) == pytest.approx(1.0)
    assert chain_order(w, [1, 1, 1, 1], "monotone") == (3, 2, 1, 0)
    assert chain_order(w, [1, 1, 1, 1], "printed") == (0, 1, 2, 3)
    # W_k / speed_k decides: vehicle 0 is four times as fast, so the cheapest effectively
    assert chain_order([1.0, 0.5], [4.0, 1.0], "monotone") == (0, 1)


@pytest.mark.parametrize("reading", ["monotone", "printed"])
@pytest.mark.parametrize(("n", "m", "seed", "speeds"), [(15, 3, 0, False), (20, 4, 1, True), (12, 5, 2, True)])
def test_plans_are_valid_partitions(reading: str, n: int, m: int, seed: int, speeds: bool) -> None:
    inst = _random_instance(n, m, seed, speeds=speeds, service=seed == 1)
    res = solve_primal_dual(inst, PrimalDualParams(reading=reading, max_trials=5))
    flat = sorted(t for r in res.routes for t in r)
    assert flat == list(range(n))
    assert all(len(r) > 0 for r in res.routes)  # n >= m: nobody is left empty
    assert res.makespan == pytest.approx(max(inst.tour_time(k, list(r)) for k, r in enumerate(res.routes)))
    assert res.makespan == min(t.makespan for t in res.history)
    assert 1 <= res.trials <= 5 and res.trials == len(res.history)
    plan = res.to_plan(inst)
    assert check_plan(inst, plan, tethers=False).ok
    assert plan.makespan == pytest.approx(res.makespan)
    assert plan.stats["w_trials"] == res.trials and plan.stats["reading"] == reading
    assert res.dual_bound <= res.makespan


def test_unequal_speeds_give_the_fast_vehicle_more_work() -> None:
    """Same depot for both; vehicle 1 is ten times as fast: it should get most targets."""
    inst0 = generate_instance(30, 2, seed=3)
    inst = Instance(depots=[inst0.depots[0], inst0.depots[0]], targets=inst0.targets, speed=[1.0, 10.0])
    res = solve_primal_dual(inst)
    assert check_plan(inst, res.to_plan(inst), tethers=False).ok
    assert len(res.routes[1]) > len(res.routes[0])


def test_same_inputs_same_plan() -> None:
    inst = _random_instance(25, 4, 5, speeds=True)
    a, b = solve_primal_dual(inst), solve_primal_dual(inst)
    assert a.routes == b.routes and a.makespan == b.makespan and a.weights == b.weights
    ga = grid_primal_dual(inst, max_points=6, seed=3)
    gb = grid_primal_dual(inst, max_points=6, seed=3)
    assert ga.routes == gb.routes and [t.weights for t in ga.history] == [t.weights for t in gb.history]


def test_grid_weights() -> None:
    pts = grid_weights(3, [1.0, 1.0, 1.0], (0.5, 1.0, 2.0), max_points=100, seed=0)
    assert len(pts) == 9 and len(set(pts)) == 9
    assert all(sum(p) == pytest.approx(1.0) for p in pts)
    few = grid_weights(6, [1.0] * 6, (0.5, 1.0, 2.0), max_points=7, seed=0)
    assert len(few) == 7 and len(set(few)) == 7
    assert few[0] == pytest.approx((1 / 6,) * 6)


def test_route_callable_is_used() -> None:
    inst = _random_instance(12, 3, 4)
    calls = []
    returned: set[tuple[int, ...]] = set()

    def reversed_tour(cost: np.ndarray, start: int, nodes: list[int]) -> list[int]:
        calls.append(start)
        tour = simple_tour(cost, start, nodes)[::-1]
        returned.add(tuple(tour))
        return tour

    res = solve_primal_dual(inst, route=reversed_tour)
    assert calls and all(s == inst.n for s in calls)
    assert all(tuple(r) in returned for r in res.routes)  # every route is one the callable made
    assert check_plan(inst, res.to_plan(inst), tethers=False).ok


def test_fewer_targets_than_vehicles() -> None:
    inst = _random_instance(2, 4, 6)
    res = solve_primal_dual(inst)
    assert sorted(t for r in res.routes for t in r) == [0, 1]
    assert check_plan(inst, res.to_plan(inst), tethers=False).ok


def test_bad_parameters_raise() -> None:
    with pytest.raises(TetherplanError):
        PrimalDualParams(reading="backwards")  # type: ignore[arg-type]
    with pytest.raises(TetherplanError):
        PrimalDualParams(max_trials=0)
    with pytest.raises(TetherplanError):
        solve_primal_dual(_random_instance(5, 2, 0), weights=[1.0, -1.0])


def test_covered_stop_ends_when_every_target_reaches_a_depot() -> None:
    inst = _random_instance(15, 3, 8)
    order = chain_order(initial_weights(3), inst.speed, "monotone")
    costs = _chain_costs(inst, order)
    w_chain = [initial_weights(3)[k] for k in order]
    early = PrimalDualForest(costs, w_chain, stop="covered")
    res = early.run()
    assert frozenset().union(*res.depot_trees) == frozenset(range(inst.n))
    assert res.events <= grow_forests(costs, w_chain).events
    assert dual_feasibility(costs, _snapshot(early, w_chain)).ok()
    plan = solve_primal_dual(inst, PrimalDualParams(stop="covered")).to_plan(inst)
    assert check_plan(inst, plan, tethers=False).ok


def test_polish_keeps_the_sets_and_never_lengthens_a_tour() -> None:
    inst = _random_instance(14, 3, 9)

    def exact(cost: np.ndarray, start: int, nodes: list[int]) -> list[int]:
        if len(nodes) > 7:
            return simple_tour(cost, start, nodes)
        best = min(
            itertools.permutations(nodes),
            key=lambda p: cost[start, p[0]] + cost[p[-1], start] + sum(cost[a, b] for a, b in itertools.pairwise(p)),
        )
        return list(best)

    plain = solve_primal_dual(inst)
    polished = solve_primal_dual(inst, polish=exact)
    assert [sorted(r) for r in plain.routes] == [sorted(r) for r in polished.routes]
    for k in range(inst.m):
        assert inst.tour_time(k, list(polished.routes[k])) <= inst.tour_time(k, list(plain.routes[k])) + TOL
    assert polished.makespan <= plain.makespan + TOL
