"""The refinement step of ``improved`` (heuristic/coordination/refine.py): never invalid, never longer."""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from tetherplan import check_plan, generate_instance
from tetherplan.heuristic.coordination.refine import RefineParams, refine, shorten_waits
from tetherplan.heuristic.coordination.resolve import coordinate
from tetherplan.tours import simple_tour

refine_module = importlib.import_module("tetherplan.heuristic.coordination.refine")  # the module, not the function


def _resolved(seed: int, clearance: float = 0.0, mode: str = "proposed"):
    inst = generate_instance(12, 3, seed, clearance=clearance, service_time=0.05)
    owner = np.random.default_rng(seed).integers(0, inst.m, inst.n)  # interleaved: waits and moves needed
    routes = [simple_tour(inst.cost_matrix(k), inst.n, [int(t) for t in np.flatnonzero(owner == k)]) for k in range(3)]
    return inst, coordinate(inst, routes, mode).schedule


@pytest.mark.parametrize(("seed", "clearance"), [(0, 0.0), (1, 0.0), (2, 0.05), (3, 0.0), (4, 0.05), (5, 0.0)])
def test_refine_is_checked_and_never_lengthens_the_makespan(seed: int, clearance: float) -> None:
    inst, schedule = _resolved(seed, clearance)
    assert check_plan(inst, schedule.to_plan("proposed")).ok
    before = schedule.makespan()
    refined, stats = refine(inst, schedule, RefineParams(max_attempts=8))
    plan = refined.to_plan("improved")
    assert check_plan(inst, plan).ok
    assert plan.makespan <= before + 1e-12
    assert sorted(t for r in plan.routes for t in r) == list(range(inst.n))
    assert stats["refine_attempts"] <= 8 and stats["refine_accepted"] <= stats["refine_attempts"]
    assert schedule.makespan() == before  # the input is not modified


@pytest.mark.parametrize("seed", range(4))
def test_shortened_waits_stay_clean_and_never_grow(seed: int) -> None:
    inst, schedule = _resolved(seed)
    short = shorten_waits(inst, schedule)
    assert check_plan(inst, short.to_plan("draft")).ok
    assert short.routes == schedule.routes
    for mine, theirs in zip(short.waits, schedule.waits, strict=True):
        assert all(0.0 <= a <= b for a, b in zip(mine, theirs, strict=True))
    assert short.makespan() <= schedule.makespan() + 1e-12


def test_some_seed_is_actually_improved() -> None:
    """The step is not a no-op: on these seeds at least one wait is cut or one relocation accepted."""
    gains = []
    for seed in range(6):
        inst, schedule = _resolved(seed)
        refined, _ = refine(inst, schedule, RefineParams(max_attempts=8))
        gains.append(schedule.makespan() - refined.makespan())
    assert max(gains) > 1e-6


@pytest.mark.parametrize(("seed", "clearance"), [(0, 0.0), (2, 0.05), (3, 0.0), (6, 0.0)])
def test_the_screened_bisection_cuts_the_waits_the_checker_would(seed: int, clearance: float) -> None:
    inst, schedule = _resolved(seed, clearance)
    by_checker = refine_module._shorten(schedule, 6, lambda s: check_plan(inst, s.to_plan("draft")).ok)
    assert shorten_waits(inst, schedule).waits == by_checker.waits


def test_the_checker_has_the_last_word_when_the_screen_is_wrong(monkeypatch: pytest.MonkeyPatch) -> None:
    """A screen that calls everything tangle-free cannot make either step return a tangled schedule."""
    cases = [_resolved(seed, mode=mode) for seed in range(6) for mode in ("ts", "proposed")]  # before the lie
    monkeypatch.setattr(refine_module.ConflictFinder, "first", lambda self, schedule, start=0.0: None)
    lied = 0
    for inst, schedule in cases:
        assert check_plan(inst, schedule.to_plan("draft")).ok
        lied += not check_plan(inst, refine_module._shorten(schedule, 6, lambda s: True).to_plan("draft")).ok
        assert check_plan(inst, shorten_waits(inst, schedule).to_plan("draft")).ok
        refined, _ = refine(inst, schedule, RefineParams(max_attempts=4))
        assert check_plan(inst, refined.to_plan("improved")).ok
    assert lied  # the screen's answer alone would have been wrong somewhere
