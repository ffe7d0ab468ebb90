"""The compiled main loop (heuristic/primal_dual/loop.py) against results of the first, pure-Python loop.

The expected numbers below were produced by the Python implementation that the compiled loop
replaced (``forest.py`` with ``growth.py`` of commit 794a348): event counts, the final time,
a digest of the forests, duals, depot trees and marks, and two plans of the whole heuristic.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from tetherplan.generate import generate_instance
from tetherplan.heuristic.primal_dual.certificate import pd_costs
from tetherplan.heuristic.primal_dual.costs import vehicle_costs
from tetherplan.heuristic.primal_dual.forest import ForestResult, PrimalDualForest
from tetherplan.heuristic.primal_dual.loop import cost_stack
from tetherplan.heuristic.primal_dual.solve import chain_order, solve_primal_dual
from tetherplan.instance import Instance


def _instance(n: int, m: int, seed: int) -> Instance:
    inst = generate_instance(n, m, seed=seed)
    rng = np.random.default_rng(1000 + seed)
    return Instance(
        depots=inst.depots,
        targets=inst.targets,
        speed=rng.uniform(0.5, 2.0, size=m),
        service_time=rng.uniform(0.0, 0.5, size=n) if seed % 2 else 0.0,
        name="x",
    )


def _chain(n: int, m: int, seed: int, reading: str) -> tuple[list[np.ndarray], list[float]]:
    inst = _instance(n, m, seed)
    w = np.random.default_rng(seed).uniform(0.3, 1.0, size=m)
    order = chain_order(w, inst.speed, reading)  # type: ignore[arg-type]
    return [pd_costs(inst, k) for k in order], [float(w[k]) for k in order]


def _digest(res: ForestResult) -> str:
    duals = [sorted((sorted(k), v) for k, v in d.items()) for d in res.duals]
    text = repr((res.forests, duals, [sorted(t) for t in res.depot_trees], [sorted(t) for t in res.marked]))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


CASES = [
    # (n, m, seed, reading, stop, cascade), (edge events, bound events, time, digest) of the Python loop
    ((8, 3, 1, "monotone", "inactive", False), (13, 4, 0.5788459323545674, "2a771e8df0f13d40")),
    ((8, 3, 2, "printed", "inactive", False), (8, 16, 0.40855551469318957, "5655857608e99260")),
    ((20, 4, 3, "printed", "inactive", True), (20, 60, 0.5028373307684628, "5073538e909cb3d6")),
    ((20, 4, 4, "monotone", "covered", False), (21, 0, 0.16722018122872717, "a24bf75fb5450dd6")),
    ((40, 6, 5, "printed", "inactive", False), (40, 200, 0.22887278173687045, "bcb514ab9c49b467")),
]


@pytest.mark.parametrize(("case", "want"), CASES)
def test_loop_gives_the_results_of_the_python_loop(case: tuple, want: tuple) -> None:
    n, m, seed, reading, stop, cascade = case
    costs, weights = _chain(n, m, seed, reading)
    res = PrimalDualForest(costs, weights, stop=stop, cascade=cascade).run()
    assert (res.edge_events, res.bound_events, res.time, _digest(res)) == want


# equal weights and speeds: bound events deactivate components of many targets, whose rows
# kernels.update_component rewrites from their column lists; the values are those of the
# compiled loop before the trees and column lists (commit 0aa994b)
BIG_COMPONENTS = [
    ((150, 8, 1), (1163, 108, 0.04933665715040947, "5008ce11ee33a716")),
    ((200, 10, 2), (1864, 133, 0.035084099125322975, "774e42f60ae06bcb")),
]


@pytest.mark.parametrize(("case", "want"), BIG_COMPONENTS)
def test_rewrites_of_large_components_keep_the_results(case: tuple, want: tuple) -> None:
    n, m, seed = case
    inst = generate_instance(n, m, seed=seed)
    res = PrimalDualForest([pd_costs(inst, k) for k in range(m)], [1.0 / m] * m).run()
    assert (res.edge_events, res.bound_events, res.time, _digest(res)) == want


def test_forests_of_a_small_case() -> None:
    costs, weights = _chain(8, 3, 1, "monotone")
    res = PrimalDualForest(costs, weights).run()
    assert res.forests == (
        ((1, 2), (6, 7), (1, 5), (5, 6)),
        ((1, 2), (0, 4), (6, 7), (1, 5), (3, 4), (5, 6), (3, 6), (7, 8)),
        ((1, 2),),
    )


def test_stepping_and_one_call_agree() -> None:
    costs, weights = _chain(20, 4, 3, "printed")
    stepped = PrimalDualForest(costs, weights, cascade=True)
    steps = 0
    while stepped.step():
        steps += 1
    whole = PrimalDualForest(costs, weights, cascade=True)
    assert whole.finish() == steps == stepped.events
    assert stepped.result() == whole.result()
    assert stepped.dual_total(0) == whole.dual_total(0)


def test_a_shared_stack_gives_the_same_loop() -> None:
    """Equal targets' blocks are read once (one group); the results do not change."""
    inst = generate_instance(30, 4, seed=2)  # one speed: one block for all vehicles
    stack, _ = vehicle_costs(inst)
    shared = cost_stack(stack)
    assert len(shared.reps) == 1
    order = (2, 0, 3, 1)
    weights = [0.4, 0.3, 0.2, 0.1]
    a = PrimalDualForest(shared, weights, layers=order).run()
    b = PrimalDualForest([pd_costs(inst, k) for k in order], weights).run()
    assert a == b


@pytest.mark.parametrize(("n", "m", "seed", "want"), [(30, 3, 0, 10.909749577502348), (60, 5, 1, 8.87408210934298)])
def test_plans_are_those_of_the_python_loop(n: int, m: int, seed: int, want: float) -> None:
    res = solve_primal_dual(generate_instance(n, m, seed=seed))
    assert res.makespan == want
    assert (res.events, res.trials) == {30: (420, 5), 60: (2593, 9)}[n]
    assert res.dual_bound == {30: 6.007230985262474, 60: 5.2564670582048185}[n]


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("service_in_costs", [True, False])
def test_vehicle_costs_are_pd_costs_and_cost_matrix(seed: int, service_in_costs: bool) -> None:
    inst = _instance(25 + seed, 3, seed)  # odd seeds have service times
    stack, travel = vehicle_costs(inst, service_in_costs=service_in_costs)
    for k in range(inst.m):
        assert np.array_equal(stack[k], pd_costs(inst, k, service_in_costs=service_in_costs))
        assert np.array_equal(travel[k], inst.cost_matrix(k))
