"""``solve --method exact``: what it returns when its MILP runs out of time."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from tetherplan.check import check_plan
from tetherplan.errors import TetherplanError
from tetherplan.exact.tethered import solve as tethered_solve
from tetherplan.generate import generate_instance
from tetherplan.methods.registry import solve


def test_a_milp_without_a_plan_gives_the_checked_start(monkeypatch: pytest.MonkeyPatch) -> None:
    # the MILP ends its time before its first plan (as at n = 12 with a 1 s limit on a slow machine)
    def no_plan(*args: object, **kwargs: object) -> SimpleNamespace:
        return SimpleNamespace(plan=None, status="time_limit", model_makespan=None, model_bound=1.0, gap=None)

    monkeypatch.setattr(tethered_solve, "solve_tethered_cascade", no_plan)
    inst = generate_instance(6, 2, seed=1)
    plan = solve(inst, "exact", time_limit=2.0, race=False)
    assert plan.stats["source"] == "start" and plan.stats["status"] == "time_limit"
    assert plan.stats["model_plan"] is False
    assert plan.makespan == pytest.approx(plan.stats["heuristic_makespan"])
    assert check_plan(inst, plan, tethers=True).ok
    lower, upper = plan.stats["bracket"]
    assert lower <= upper == pytest.approx(plan.makespan)


def test_a_milp_that_fails_without_a_limit_is_an_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def failed(*args: object, **kwargs: object) -> SimpleNamespace:
        return SimpleNamespace(plan=None, status="no_solution", model_makespan=None, model_bound=None, gap=None)

    monkeypatch.setattr(tethered_solve, "solve_tethered_cascade", failed)
    with pytest.raises(TetherplanError, match=r"found no plan \(no_solution\)"):
        solve(generate_instance(6, 2, seed=1), "exact", time_limit=2.0, race=False)
