"""The ``mdtsp`` method's engines: they agree where they finish, and never return worse than their start."""

from __future__ import annotations

import pytest

from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.generate import generate_instance
from tetherplan.heuristic.relaxed import relaxed_routes
from tetherplan.methods.exact import mdtsp_result
from tetherplan.methods.registry import solve


@pytest.mark.parametrize("solver", ["bp", "cpsat", "highs"])
def test_every_engine_finds_the_brute_force_optimum(solver: str) -> None:
    inst = generate_instance(7, 2, 3)
    plan = solve(inst, "mdtsp", solver=solver)
    assert plan.stats["status"] == "optimal"
    # CP-SAT works on travel times rounded to its integer scale
    assert plan.makespan == pytest.approx(solve_brute(inst).makespan, rel=1e-3 if solver == "cpsat" else 1e-6)


@pytest.mark.parametrize("solver", ["bp", "cpsat", "highs"])
def test_no_time_means_the_start_and_a_valid_bound(solver: str) -> None:
    inst = generate_instance(12, 3, 1)
    start, _ = relaxed_routes(inst)
    res = mdtsp_result(inst, time_limit=0.0, solver=solver)
    assert res.routes is not None and res.makespan is not None
    assert res.makespan <= max(inst.tour_time(k, r) for k, r in enumerate(start)) + 1e-9
    assert res.lower_bound <= solve_brute(inst).makespan * (1 + 1e-9)


def test_bp_is_the_default_engine() -> None:
    plan = solve(generate_instance(6, 2, 0), "mdtsp")
    assert plan.stats["engine"] == "bp"
