"""`improved` with and without a time limit (methods/run.py, methods/registry.py)."""

from __future__ import annotations

import pytest

from tetherplan import generate_instance
from tetherplan.errors import TetherplanError
from tetherplan.methods.registry import METHODS, method_options, solve
from tetherplan.methods.run import run_coordinated


def test_without_a_time_limit_improved_is_the_old_plan() -> None:
    inst = generate_instance(10, 3, 4)
    old = run_coordinated(inst, "proposed", seed=0, refine=True)
    new = solve(inst, "improved", seed=0)
    assert new.routes == old.routes
    assert [v.trajectory.tolist() for v in new.vehicles] == [v.trajectory.tolist() for v in old.vehicles]


def test_improved_keeps_its_options_and_tethers() -> None:
    assert METHODS["improved"].tethers
    assert method_options("improved") == ["improve"]


def test_a_tiny_time_limit_still_returns_a_checked_plan() -> None:
    # wall-clock budget, but nothing is asserted about time: only that the plan is checked (solve raises if not)
    inst = generate_instance(8, 2, 1)
    plan = solve(inst, "improved", seed=0, time_limit=0.01)
    assert plan.stats["check"] == "ok" and plan.stats["time_limit"] == 0.01
    assert plan.method == "improved"


def test_time_limit_and_improve_together_are_refused() -> None:
    with pytest.raises(TetherplanError):
        solve(generate_instance(6, 2, 0), "improved", time_limit=1.0, improve=1.0)
