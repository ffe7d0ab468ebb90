"""Trials run ahead on threads (pool.py): the same search, whatever the number of workers."""

from __future__ import annotations

import multiprocessing
import threading
from collections.abc import Callable
from functools import partial
from multiprocessing import Queue

import numpy as np
import pytest

from tetherplan.errors import TetherplanError
from tetherplan.generate import generate_instance
from tetherplan.heuristic.primal_dual import forest
from tetherplan.heuristic.primal_dual.certificate import pd_costs
from tetherplan.heuristic.primal_dual.forest import PrimalDualForest
from tetherplan.heuristic.primal_dual.params import PrimalDualParams, PrimalDualResult
from tetherplan.heuristic.primal_dual.pool import THREADS_ENV, TrialPool, default_workers, one_thread
from tetherplan.heuristic.primal_dual.solve import grid_primal_dual, solve_primal_dual
from tetherplan.heuristic.routing import route
from tetherplan.instance import Instance


def _signature(res: PrimalDualResult) -> tuple:
    trials = tuple((t.weights, t.order, t.routes, t.makespan, t.dual_bound, t.events) for t in res.history)
    return res.routes, res.makespan, res.dual_bound, res.weights, trials


def _speeds(n: int, m: int, seed: int) -> Instance:
    inst = generate_instance(n, m, seed=seed)
    rng = np.random.default_rng(seed)
    return Instance(depots=inst.depots, targets=inst.targets, speed=rng.uniform(0.5, 2.0, size=m))


@pytest.mark.parametrize(("n", "m", "seed"), [(30, 3, 0), (60, 6, 1), (120, 10, 2), (80, 4, 5)])
def test_two_workers_give_the_search_of_one(n: int, m: int, seed: int) -> None:
    for inst in (generate_instance(n, m, seed=seed), _speeds(n, m, seed)):
        one = solve_primal_dual(inst, workers=1)
        assert len(one.history) >= 4  # the rule ran, with trials that did and did not improve
        assert _signature(solve_primal_dual(inst, workers=2)) == _signature(one)
        assert _signature(solve_primal_dual(inst, workers=3)) == _signature(one)


def test_polishing_on_threads_gives_the_tours_of_one_thread() -> None:
    for seed, n in ((0, 60), (1, 130)):
        inst = generate_instance(n, 2, seed=seed)  # the short-tour and long-tour searches

        polish = partial(route, seed=seed)

        one = solve_primal_dual(inst, polish=polish, workers=1)
        assert one.routes != min(one.history, key=lambda t: t.makespan).routes  # the polish changed tours
        assert _signature(solve_primal_dual(inst, polish=polish, workers=2)) == _signature(one)


def test_a_grid_on_threads_is_the_grid_in_order() -> None:
    inst = _speeds(50, 4, 7)
    one = grid_primal_dual(inst, workers=1, max_points=8)
    assert len(one.history) == 8
    assert _signature(grid_primal_dual(inst, workers=2, max_points=8)) == _signature(one)


def test_patience_and_trial_limits_hold_with_workers() -> None:
    inst = generate_instance(40, 4, seed=3)
    for prm in (PrimalDualParams(patience=1), PrimalDualParams(max_trials=3), PrimalDualParams(neutral=False)):
        one = solve_primal_dual(inst, prm, workers=1)
        assert len(one.history) <= prm.max_trials
        assert _signature(solve_primal_dual(inst, prm, workers=2)) == _signature(one)


def test_a_cancelled_loop_stops_between_chunks_and_an_uncancelled_one_matches_one_call(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(forest, "CHUNK", 64)
    inst = generate_instance(60, 5, seed=0)
    costs = [pd_costs(inst, k) for k in range(inst.m)]
    weights = [1.0 / (k + 1) for k in range(inst.m)]
    whole = PrimalDualForest(costs, weights)
    total = whole.finish()
    assert total is not None and total > 3 * forest.CHUNK  # so that chunks are exercised
    chunked = PrimalDualForest(costs, weights)
    assert chunked.finish(lambda: False) == total
    assert chunked.dual_total(0) == whole.dual_total(0) and chunked.forests() == whole.forests()
    asked = []
    stopped = PrimalDualForest(costs, weights)
    assert stopped.finish(lambda: asked.append(1) or len(asked) > 1) is None
    assert stopped.events == forest.CHUNK  # one chunk, then the second question said stop


def test_the_pool_runs_ahead_takes_in_order_and_cancels_what_it_drops() -> None:
    running, release = threading.Event(), threading.Event()
    cancelled: list[float] = []

    def run(w: np.ndarray, cancel: Callable[[], bool] | None) -> float | None:
        if w[0] == 3.0 and cancel is not None:  # b on a worker: runs until released or cancelled
            running.set()
            while not release.wait(0.001):
                if cancel():
                    cancelled.append(float(w.sum()))
                    return None
        if w[0] < 0:
            raise ValueError("a failing trial")
        return float(w.sum())

    a, b = np.array([1.0, 2.0]), np.array([3.0, 4.0])
    with TrialPool(run, workers=2) as pool:
        pool.start(b)
        assert running.wait(30)  # b is running, so drop() must stop it from inside
        assert pool.take(a) == 3.0  # on the other worker, while b runs
        pool.drop()
    assert cancelled == [7.0]
    release.set()
    with TrialPool(run, workers=2) as pool:
        pool.start(b)
        assert pool.take(b) == 7.0  # the run started ahead
        with pytest.raises(ValueError, match="failing"):
            pool.take(np.array([-1.0, 0.0]))
    with TrialPool(run, workers=1) as pool:
        pool.start(b)  # no worker: nothing runs ahead, the run is inline
        assert pool.take(b) == 7.0
    with pytest.raises(ValueError, match="workers"):
        TrialPool(run, workers=0)


def test_default_workers_follow_the_environment_and_refuse_nonsense(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(THREADS_ENV, raising=False)
    assert default_workers() in (1, 2)
    monkeypatch.setenv(THREADS_ENV, "3")
    assert default_workers() == 3
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv(THREADS_ENV, bad)
        with pytest.raises(TetherplanError, match=THREADS_ENV):
            default_workers()


def test_one_thread_wins_inside_its_block(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(THREADS_ENV, "2")
    with one_thread():
        assert default_workers() == 1
    assert default_workers() == 2


def _workers_in_child(out: Queue) -> None:
    out.put(default_workers())


def test_a_child_process_runs_its_trials_on_one_thread(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(THREADS_ENV, raising=False)
    ctx = multiprocessing.get_context("fork")
    out = ctx.Queue()
    child = ctx.Process(target=_workers_in_child, args=(out,))
    child.start()
    assert out.get(timeout=60) == 1
    child.join(timeout=60)
