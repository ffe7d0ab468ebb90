"""Tests of the min-max improvement phase: never worse, valid, deterministic, locally optimal."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from tetherplan.check import check_plan
from tetherplan.errors import TetherplanError
from tetherplan.generate import generate_instance
from tetherplan.heuristic.search.ils import ImproveParams, improve_routes
from tetherplan.heuristic.search.state import Search
from tetherplan.instance import Instance
from tetherplan.plan import Plan


def _random_instance(n: int, m: int, seed: int, *, mixed: bool = True) -> Instance:
    rng = np.random.default_rng(seed)
    return Instance(
        depots=rng.random((m, 3)) * [2.0, 2.0, 0.0],
        targets=rng.random((n, 3)) * [2.0, 2.0, 3.2],
        speed=rng.uniform(0.5, 2.0, m) if mixed else 1.0,
        service_time=rng.uniform(0.0, 0.3, n) if mixed else 0.0,
    )


def _random_routes(instance: Instance, seed: int) -> list[list[int]]:
    rng = np.random.default_rng(seed)
    owner = rng.integers(0, instance.m, instance.n)
    return [[int(t) for t in rng.permutation(np.flatnonzero(owner == k))] for k in range(instance.m)]


def _key(instance: Instance, routes) -> tuple[float, float]:
    times = [instance.tour_time(k, list(r)) for k, r in enumerate(routes)]
    return max(times), sum(times)


@pytest.mark.parametrize("seed", range(6))
def test_never_worse_valid_and_checked(seed: int) -> None:
    inst = _random_instance(14, 3, seed)
    routes = _random_routes(inst, seed)
    res = improve_routes(inst, routes, ImproveParams(iterations=5, seed=seed))
    assert sorted(t for r in res.routes for t in r) == list(range(inst.n))
    ms, total = _key(inst, res.routes)
    ms0, total0 = _key(inst, routes)
    assert ms == pytest.approx(res.makespan, abs=1e-9)
    assert total == pytest.approx(res.total, abs=1e-9)
    assert (ms, total) <= (ms0 + 1e-12, total0 + 1e-12)
    assert res.initial_makespan == pytest.approx(ms0)
    plan = Plan.from_routes(inst, [list(r) for r in res.routes], method="improve")
    check = check_plan(inst, plan, tethers=False)
    assert check.ok, check.violation
    assert plan.makespan == pytest.approx(ms)


def test_optimal_input_comes_back_unchanged_in_value() -> None:
    # one target per vehicle right below its own depot: nothing can improve the makespan
    inst = Instance(depots=[[0, 0, 0], [5, 0, 0]], targets=[[0, 0, 1], [5, 0, 1]])
    res = improve_routes(inst, [[0], [1]], ImproveParams(iterations=3))
    assert [list(r) for r in res.routes] == [[0], [1]]
    assert res.makespan == pytest.approx(2.0)


def test_deterministic_for_fixed_seed_and_budget() -> None:
    inst = generate_instance(30, 3, seed=4)
    routes = _random_routes(inst, 4)
    a = improve_routes(inst, routes, ImproveParams(iterations=8, seed=11))
    b = improve_routes(inst, routes, ImproveParams(iterations=8, seed=11))
    assert a.routes == b.routes
    assert a.makespan == b.makespan


def test_lowers_a_bad_allocation() -> None:
    # everything on vehicle 0 of two identical vehicles at one depot: moving work must help
    inst = _random_instance(12, 2, 3, mixed=False)
    routes = [list(range(12)), []]
    res = improve_routes(inst, routes, ImproveParams(iterations=2))
    assert res.makespan < _key(inst, routes)[0] - 1e-6
    assert all(res.routes)


def test_result_is_a_local_optimum_for_relocation() -> None:
    inst = _random_instance(9, 3, 21)
    res = improve_routes(inst, _random_routes(inst, 21), ImproveParams(iterations=0))
    best = (res.makespan, res.total)
    routes = [list(r) for r in res.routes]
    for p in range(inst.m):
        for i in range(len(routes[p])):
            for q in range(inst.m):
                if q == p:
                    continue
                for pos in range(len(routes[q]) + 1):
                    new = [list(r) for r in routes]
                    t = new[p].pop(i)
                    new[q].insert(pos, t)
                    ms, total = _key(inst, new)
                    assert not (ms < best[0] - 1e-7 or (ms <= best[0] + 1e-12 and total < best[1] - 1e-7))


@pytest.mark.parametrize("seed", range(40))
def test_move_evaluations_match_recomputed_times(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 10)), int(rng.integers(2, 4))
    inst = _random_instance(n, m, 1000 + seed)
    routes = _random_routes(inst, seed)
    for p in range(m):
        for q in range(m):
            if p == q:
                continue
            for name in ("relocate", "swap", "two_opt_star"):
                if name != "relocate" and p > q:
                    continue
                search = Search(inst, routes)
                found = getattr(search, name)(p, q)
                if found is None:
                    continue
                key, apply = found
                apply()
                assert sorted(t for r in search.routes for t in r) == list(range(n))
                assert _key(inst, search.routes) == pytest.approx(key, abs=1e-9), name


def test_ortools_engine_never_worse_and_valid() -> None:
    inst = _random_instance(15, 3, 5)
    routes = _random_routes(inst, 5)
    res = improve_routes(inst, routes, ImproveParams(iterations=30, engine="ortools"))
    assert sorted(t for r in res.routes for t in r) == list(range(inst.n))
    assert res.makespan <= _key(inst, routes)[0] + 1e-12
    plan = Plan.from_routes(inst, [list(r) for r in res.routes], method="improve")
    assert check_plan(inst, plan, tethers=False).ok


def test_bad_routes_are_refused() -> None:
    inst = _random_instance(4, 2, 0)
    with pytest.raises(TetherplanError):
        improve_routes(inst, [[0, 1], [2]])
    with pytest.raises(TetherplanError):
        improve_routes(inst, [[0, 1, 2, 3]])
    with pytest.raises(TetherplanError):
        ImproveParams(engine="nope")


@pytest.mark.parametrize(("kick", "accept"), [("ruin", 0.0), ("random", 0.0), ("ruin", 0.02)])
def test_kick_and_acceptance_options_are_deterministic_and_never_worse(kick: str, accept: float) -> None:
    inst = _random_instance(16, 3, 8)
    routes = _random_routes(inst, 8)
    params = ImproveParams(iterations=6, seed=2, kick=kick, accept=accept)
    a = improve_routes(inst, routes, params)
    b = improve_routes(inst, routes, params)
    assert a.routes == b.routes
    assert sorted(t for r in a.routes for t in r) == list(range(inst.n))
    assert (a.makespan, a.total) <= _key(inst, routes)


def test_zero_time_budget_still_returns_a_valid_plan() -> None:
    inst = _random_instance(10, 2, 9)
    routes = _random_routes(inst, 9)
    res = improve_routes(inst, routes, ImproveParams(iterations=50, time_limit=0.0))
    assert sorted(t for r in res.routes for t in r) == list(range(inst.n))
    assert res.makespan <= _key(inst, routes)[0] + 1e-12


def test_kicks_grow_while_the_search_stalls_unless_the_growth_is_zero(monkeypatch: pytest.MonkeyPatch) -> None:
    sizes: list[int] = []
    kick = Search.ruin_kick

    def recording(self: Search, rng: np.random.Generator, size: int) -> None:
        sizes.append(size)
        kick(self, rng, size)

    monkeypatch.setattr(Search, "ruin_kick", recording)
    inst = _random_instance(40, 3, 2)
    routes = _random_routes(inst, 2)
    improve_routes(inst, routes, ImproveParams(iterations=60, seed=3, kick_size=2, kick_growth=0))
    assert sizes == [2] * 60
    sizes.clear()
    improve_routes(inst, routes, ImproveParams(iterations=60, seed=3, kick_size=2, kick_growth=1))
    assert len(sizes) == 60 and max(sizes) > 2  # a round without a new best already grows the next kick
    assert all(size % 2 == 0 and size <= inst.n // 4 for size in sizes)
    for bad in ({"kick_size": 0}, {"kick_growth": -1}):
        with pytest.raises(TetherplanError, match="kick"):
            ImproveParams(**bad)


def test_a_kick_past_the_limit_returns_to_the_best_routes_and_kicks_small(monkeypatch: pytest.MonkeyPatch) -> None:
    sizes: list[int] = []
    keys: list[float] = []  # the makespan each kick starts from
    kick = Search.ruin_kick

    def recording(self: Search, rng: np.random.Generator, size: int) -> None:
        sizes.append(size)
        keys.append(self.key()[0])
        kick(self, rng, size)

    monkeypatch.setattr(Search, "ruin_kick", recording)
    inst = _random_instance(40, 3, 2)
    routes = _random_routes(inst, 2)
    improve_routes(
        inst, routes, ImproveParams(iterations=80, seed=3, kick_size=2, kick_growth=1, kick_limit=0, accept=0.05)
    )
    assert max(sizes) > 6  # without a limit the kick outgrows 6 on this run
    sizes.clear()
    keys.clear()
    params = ImproveParams(iterations=80, seed=3, kick_size=2, kick_growth=1, kick_limit=6, accept=0.05)
    best = improve_routes(inst, routes, params)
    assert len(sizes) == 80 and set(sizes) <= {2, 4, 6}
    after_limit = [i for i in range(1, len(sizes)) if sizes[i] == 2 and sizes[i - 1] == 6]
    assert after_limit  # the kick grew to the limit, then started small again ...
    assert all(keys[i] == min(keys[: i + 1]) for i in after_limit)  # ... from the best routes so far
    assert improve_routes(inst, routes, params).routes == best.routes  # fixed rounds: deterministic
    with pytest.raises(TetherplanError, match="kick_limit must be 0 or at least kick_size"):
        ImproveParams(kick_size=4, kick_limit=3)


def test_a_long_search_logs_its_progress(monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    import tetherplan.heuristic.search.ils as ils

    monkeypatch.setattr(ils, "PROGRESS_EVERY", 0.0)  # a line every round
    inst = _random_instance(20, 3, 1)
    with caplog.at_level(logging.INFO, logger="tetherplan.heuristic.search.ils"):
        res = improve_routes(inst, _random_routes(inst, 1), ImproveParams(iterations=4, seed=0))
    lines = [r.getMessage() for r in caplog.records if r.getMessage().startswith("improve: round")]
    assert len(lines) == res.rounds == 4
    assert lines[0].startswith("improve: round 1, best makespan ")
