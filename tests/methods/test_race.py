"""The heuristic raced beside the MDTSP engines: it returns valid routes by its deadline, failures
leave the engine's plan, and a time-limited ``mdtsp`` is never worse than the race's routes."""

from __future__ import annotations

import time

import pytest

from tetherplan.check import check_plan
from tetherplan.exact.mdtsp.result import route_makespan
from tetherplan.generate import generate_instance
from tetherplan.heuristic.relaxed import relaxed_routes
from tetherplan.methods import race as race_module
from tetherplan.methods.exact import mdtsp_result
from tetherplan.methods.race import HeuristicRace
from tetherplan.methods.registry import solve
from tetherplan.plan import Plan


def test_the_race_returns_checked_routes_no_worse_than_the_construction() -> None:
    inst = generate_instance(15, 3, 2)
    got = HeuristicRace(inst, seed=4, deadline=time.perf_counter() + 2.0).result()
    assert got is not None
    assert check_plan(inst, Plan.from_routes(inst, got, method="race"), tethers=False).ok
    built, _ = relaxed_routes(inst, seed=4)
    assert route_makespan(inst, got) <= route_makespan(inst, built) + 1e-9  # local search never worsens


def test_a_past_deadline_still_gives_the_construction() -> None:
    inst = generate_instance(10, 2, 0)
    got = HeuristicRace(inst, seed=0, deadline=time.perf_counter()).result()
    built, _ = relaxed_routes(inst, seed=0)
    assert got is not None and route_makespan(inst, got) <= route_makespan(inst, built) + 1e-9


def test_a_failing_race_gives_none_and_the_engine_plan_stands(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("boom")

    monkeypatch.setattr(race_module, "improve_relaxed", broken)  # the forked child sees the patch
    inst = generate_instance(12, 3, 1)
    assert HeuristicRace(inst, seed=0, deadline=time.perf_counter() + 1.0).result() is None
    res = mdtsp_result(inst, time_limit=0.5, solver="highs")
    assert res.routes is not None and res.extra["source"] in ("engine", "start")


@pytest.mark.parametrize("solver", ["bp", "highs"])
def test_a_time_limited_run_is_no_worse_than_its_race(solver: str) -> None:
    inst = generate_instance(25, 3, 0)
    res = mdtsp_result(inst, time_limit=2.0, solver=solver, seed=1)
    raced = HeuristicRace(inst, seed=1, deadline=time.perf_counter() + 2.0).result()
    assert res.makespan is not None and raced is not None
    # the race is deterministic in its seed up to where its clock stops it; allow that slack
    assert res.makespan <= route_makespan(inst, raced) * 1.02
    assert res.extra["source"] in ("engine", "start", "race")
    assert res.lower_bound <= res.makespan * (1 + 1e-9)


def test_without_race_or_limit_no_child_runs(monkeypatch: pytest.MonkeyPatch) -> None:
    def forbidden(*args: object, **kwargs: object) -> None:
        raise AssertionError("no race expected")

    monkeypatch.setattr(race_module, "start_race", forbidden)
    inst = generate_instance(8, 2, 0)
    assert mdtsp_result(inst, time_limit=2.0, race=False).status == "optimal"
    assert mdtsp_result(inst).status == "optimal"


def test_a_daemonic_process_runs_no_race(monkeypatch: pytest.MonkeyPatch) -> None:
    class Daemon:
        daemon = True

    monkeypatch.setattr(race_module.mp, "current_process", lambda: Daemon())
    inst = generate_instance(8, 2, 0)
    assert race_module.start_race(inst, seed=0, deadline=time.perf_counter() + 1.0) is None
    assert mdtsp_result(inst, time_limit=2.0).status == "optimal"


def test_the_improved_race_returns_a_checked_tangle_free_plan() -> None:
    inst = generate_instance(8, 3, 2)
    got = HeuristicRace(inst, seed=0, deadline=time.perf_counter() + 1.0, kind="improved").result()
    assert isinstance(got, Plan) and check_plan(inst, got, tethers=True).ok


def test_an_unknown_race_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="race kind"):
        HeuristicRace(generate_instance(4, 2, 0), seed=0, deadline=time.perf_counter(), kind="nope")


def test_improved_race_keeps_the_shorter_checked_plan() -> None:
    inst = generate_instance(8, 2, 1)
    sequential = solve(inst, "sequential")  # tangle-free, and long: the race beats it
    with race_module.ImprovedRace(inst, seed=0, time_limit=1.0, start=time.perf_counter()) as rival:
        plan, source = rival.better(sequential, closed=False)
    assert source == "race" and plan.makespan < sequential.makespan
    assert check_plan(inst, plan, tethers=True).ok
    with race_module.ImprovedRace(inst, seed=0, time_limit=1.0, start=time.perf_counter()) as rival:
        assert rival.better(sequential, closed=True) == (sequential, "method")  # proven: no wait
    with race_module.ImprovedRace(inst, seed=0, time_limit=None, start=time.perf_counter()) as rival:
        assert rival.race is None and rival.better(sequential, closed=False) == (sequential, "method")


@pytest.mark.parametrize("method", ["bracket", "exact"])
def test_tethered_exact_methods_record_the_source_and_honour_no_race(method: str) -> None:
    inst = generate_instance(5, 2, 0)
    plan = solve(inst, method, time_limit=3.0)
    assert plan.stats["source"] in ("method", "race")
    assert plan.stats["bracket"][0] <= plan.makespan * (1 + 1e-9)
    assert solve(inst, method, time_limit=3.0, race=False).stats["source"] == "method"
