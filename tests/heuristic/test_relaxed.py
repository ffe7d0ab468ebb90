"""relaxed_routes: the primal-dual routes and the knobs of their min-max search."""

from __future__ import annotations

import pytest

from tetherplan.generate import generate_instance
from tetherplan.heuristic.relaxed import relaxed_routes
from tetherplan.heuristic.search import ils
from tetherplan.heuristic.search.state import NEIGHBOURS


def test_the_search_knobs_reach_the_search(monkeypatch: pytest.MonkeyPatch) -> None:
    seen: list[ils.ImproveParams] = []
    original = ils.improve_routes

    def record(instance, routes, params):  # type: ignore[no-untyped-def]
        seen.append(params)
        return original(instance, routes, params)

    monkeypatch.setattr(ils, "improve_routes", record)
    inst = generate_instance(12, 3, seed=2)
    relaxed_routes(inst, seed=1, improve=0.05)
    relaxed_routes(inst, seed=1, improve=0.05, accept=0.02, neighbours=7)
    relaxed_routes(inst, seed=1)  # no search: nothing recorded
    assert [(p.accept, p.neighbours, p.seed) for p in seen] == [(None, NEIGHBOURS, 1), (0.02, 7, 1)]
