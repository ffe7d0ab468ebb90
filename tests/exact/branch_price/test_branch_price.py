"""Branch-and-price against brute force, the MILP and CP-SAT; bounds, limits and its plans."""

from __future__ import annotations

import numpy as np
import pytest
from mdtsp_cases import CASES, case_id, make_case

from tetherplan.check import check_plan
from tetherplan.exact.branch_price import solve_branch_price
from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.exact.mdtsp.cpsat import solve_cpsat
from tetherplan.exact.mdtsp.milp import solve_mdtsp
from tetherplan.exact.mdtsp.params import MdtspParams
from tetherplan.generate import generate_instance
from tetherplan.instance import Instance
from tetherplan.plan import Plan

TOL = 1e-5


def _hetero(n: int, m: int, seed: int) -> Instance:
    """Paper positions with unequal speeds and service times (fixed seed)."""
    base = generate_instance(n, m, seed)
    rng = np.random.default_rng(seed)
    return Instance(
        base.depots,
        base.targets,
        speed=rng.uniform(0.5, 2.0, m),
        service_time=rng.uniform(0.0, 0.5, n),
        name=f"hetero-n{n}-m{m}-s{seed}",
    )


def _assert_sound(inst: Instance, res: object, optimum: float) -> None:
    from tetherplan.exact.mdtsp.result import MdtspResult

    assert isinstance(res, MdtspResult) and res.routes is not None and res.makespan is not None
    assert res.lower_bound <= optimum * (1 + 1e-9) + 1e-9
    assert res.makespan >= optimum * (1 - 1e-9) - 1e-9
    assert check_plan(inst, Plan.from_routes(inst, res.routes, method="bp"), tethers=False).ok


@pytest.mark.parametrize("case", CASES, ids=case_id)
def test_equals_brute_force_on_the_shared_cases(case: tuple[int, int, int, str]) -> None:
    inst = make_case(*case)
    res = solve_branch_price(inst)
    optimum = solve_brute(inst).makespan
    _assert_sound(inst, res, optimum)
    assert res.status == "optimal"
    assert res.makespan == pytest.approx(optimum, rel=TOL)


@pytest.mark.parametrize("seed", range(12))
def test_equals_brute_force_on_unequal_vehicles(seed: int) -> None:
    n, m = 5 + seed % 4, 2 + seed % 3
    inst = _hetero(n, m, seed)
    res = solve_branch_price(inst)
    optimum = solve_brute(inst).makespan
    _assert_sound(inst, res, optimum)
    assert res.status == "optimal" and res.makespan == pytest.approx(optimum, rel=TOL)


def test_three_engines_agree() -> None:
    inst = _hetero(9, 3, 42)
    bp = solve_branch_price(inst)
    milp = solve_mdtsp(inst, MdtspParams())
    cpsat = solve_cpsat(inst, MdtspParams())
    assert bp.status == milp.status == cpsat.status == "optimal"
    assert bp.makespan == pytest.approx(milp.makespan, rel=TOL)
    # CP-SAT works on travel times rounded to its integer scale: agreement within that
    assert bp.makespan == pytest.approx(cpsat.makespan, rel=1e-3)


def test_branching_is_needed_and_sound() -> None:
    """An instance whose LP bound is below the optimum: the trees close the gap to brute force."""
    inst = _hetero(10, 2, 2)
    res = solve_branch_price(inst)
    optimum = solve_brute(inst).makespan
    _assert_sound(inst, res, optimum)
    assert res.extra["lp_bound"] < optimum * (1 - 1e-3)
    assert res.extra["trees"] > 1 and res.extra["nodes"] > res.extra["trees"]
    assert res.makespan == pytest.approx(optimum, rel=TOL)


def test_node_limit_keeps_a_valid_bound_and_the_incumbent() -> None:
    inst = _hetero(10, 2, 2)
    optimum = solve_brute(inst).makespan
    res = solve_branch_price(inst, MdtspParams(node_limit=1))
    _assert_sound(inst, res, optimum)
    assert res.status == "node_limit" and res.lower_bound < res.makespan


def test_zero_time_limit_returns_the_start_and_a_valid_bound() -> None:
    inst = _hetero(8, 3, 3)
    optimum = solve_brute(inst).makespan
    res = solve_branch_price(inst, MdtspParams(time_limit=0.0))
    _assert_sound(inst, res, optimum)
    assert res.status in ("time_limit", "optimal")


def test_a_given_incumbent_is_never_made_worse() -> None:
    inst = _hetero(7, 2, 5)
    best = solve_brute(inst)
    res = solve_branch_price(inst, MdtspParams(time_limit=0.0), incumbent=[list(r) for r in best.routes])
    assert res.makespan == pytest.approx(best.makespan, rel=1e-12)


def test_leaf_milp_path_equals_held_karp(monkeypatch: pytest.MonkeyPatch) -> None:
    from tetherplan.exact.branch_price import leaf

    inst = _hetero(7, 2, 11)
    targets = [0, 2, 3, 5, 6]
    hk = leaf.shortest_route(inst, 1, targets)
    monkeypatch.setattr(leaf, "HELD_KARP_MAX", 2)
    milp = leaf.shortest_route(inst, 1, targets)
    assert hk is not None and milp is not None
    (route_hk, dur_hk), (route_milp, dur_milp) = hk, milp
    assert sorted(route_milp) == sorted(route_hk) == targets
    assert dur_milp == pytest.approx(dur_hk, rel=1e-9)


def test_decide_brackets_the_optimum() -> None:
    from tetherplan.exact.branch_price import decide
    from tetherplan.exact.setpart.search import ColumnSearch

    inst = _hetero(10, 2, 2)
    optimum = solve_brute(inst).makespan
    below = decide(ColumnSearch(inst, 10, float("inf"), lambda *a: None), optimum * (1 - 1e-4))
    at = decide(ColumnSearch(inst, 10, float("inf"), lambda *a: None), optimum * (1 + 1e-6))
    assert below.outcome == "infeasible"
    assert at.outcome == "feasible" and at.routes is not None
    assert max(inst.tour_time(k, r) for k, r in enumerate(at.routes)) <= optimum * (1 + 1e-6) + 1e-9
