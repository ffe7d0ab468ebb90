"""The set-partitioning bound: hand-checked cases, validity against brute force, limits and output."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from setpart_cases import long_routes, mixed

from tetherplan.errors import TetherplanError
from tetherplan.exact.setpart import round_trip, setpart_bound, verify_certificate
from tetherplan.instance import Instance

try:  # the exact oracles moved to tetherplan.exact.mdtsp
    from tetherplan.exact.mdtsp.brute import solve_brute
except ImportError:  # pragma: no cover - older tree
    from tetherplan.exact.brute import solve_brute  # type: ignore[no-redef]


def test_one_target_is_the_round_trip() -> None:
    # vehicle 0: 2 * 3 / 1 + 0.5 = 6.5; vehicle 1: 2 * 7 / 2 + 0.5 = 7.5
    inst = Instance([[0, 0, 0], [10, 0, 0]], [[3, 0, 0]], speed=[1.0, 2.0], service_time=[0.5])
    assert round_trip(inst) == pytest.approx(6.5)
    b = setpart_bound(inst, upper=6.5)
    assert b.value == pytest.approx(6.5)
    assert b.status == "optimal"


def test_two_vehicles_share_the_work() -> None:
    # two depots at the origin and at 10, targets at 1, 2 and 8, 9: each vehicle takes its side, makespan 4
    inst = Instance([[0, 0, 0], [10, 0, 0]], [[1, 0, 0], [2, 0, 0], [8, 0, 0], [9, 0, 0]])
    b = setpart_bound(inst, upper=4.0, tol=1e-6)
    assert 4.0 * (1 - 1e-5) <= b.value <= 4.0 + 1e-9
    assert b.status == "optimal"


def test_upper_below_lower_is_refused() -> None:
    inst = Instance([[0, 0, 0]], [[3, 0, 0]])
    with pytest.raises(TetherplanError):
        setpart_bound(inst, upper=1.0)


@pytest.mark.parametrize("dssr", [False, True])
@pytest.mark.parametrize("seed", range(8))
def test_bound_below_brute_force(seed: int, dssr: bool) -> None:
    rng = np.random.default_rng(100 + seed)
    inst = mixed(int(rng.integers(3, 8)), int(rng.integers(2, 4)), seed)
    opt = solve_brute(inst).makespan
    b = setpart_bound(inst, time_limit=20.0, dssr=dssr)
    assert b.value <= opt * (1 + 1e-9) + 1e-9
    assert b.value >= b.lower_start
    assert b.interval[0] == b.value <= b.interval[1]
    if b.certificate is not None:
        assert b.certificate.makespan == b.value
        assert verify_certificate(inst, b.certificate)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(2, 6), st.integers(1, 3), st.integers(0, 10_000))
def test_property_bound_is_valid(n: int, m: int, seed: int) -> None:
    inst = mixed(n, m, seed)
    assert setpart_bound(inst, time_limit=20.0).value <= solve_brute(inst).makespan * (1 + 1e-9) + 1e-9


def test_tiny_time_limit_returns_a_valid_bound() -> None:
    inst = mixed(8, 3, 7)
    b = setpart_bound(inst, time_limit=0.0)
    assert b.status == "time_limit"
    assert b.value == pytest.approx(round_trip(inst))
    assert b.value <= solve_brute(inst).makespan
    assert b.certificate is None


def test_lower_passed_in_is_a_floor_and_output_is_json() -> None:
    inst = mixed(6, 2, 3)
    b = setpart_bound(inst, lower=0.0, time_limit=20.0)
    assert b.lower_start == pytest.approx(round_trip(inst))  # never below the round trip
    data = json.loads(json.dumps(b.to_dict(certificate=True)))
    assert data["value"] == b.value and data["status"] == b.status
    assert data["proven"] == (b.certificate is not None)
    assert len(data["trials"]) == len(b.trials)


def _twins(seed: int) -> Instance:
    """Vehicles 0 and 1 share a depot and a speed (twins); vehicle 2 differs."""
    rng = np.random.default_rng(seed)
    depot = rng.uniform(0, 3, 3)
    return Instance(
        [depot, depot, rng.uniform(0, 3, 3)],
        rng.uniform(0, 3, (7, 3)),
        speed=[1.0, 1.0, 1.5],
        service_time=rng.uniform(0, 1, 7),
    )


def test_twins_share_one_pricer() -> None:
    from tetherplan.exact.setpart.pricing import twin_of
    from tetherplan.exact.setpart.search import ColumnSearch

    inst = _twins(0)
    assert twin_of(inst) == [0, 0, 2]
    search = ColumnSearch(inst, 10, float("inf"), lambda *a: None)
    assert search.pricers[0] is search.pricers[1] is not search.pricers[2]


@pytest.mark.parametrize("dssr", [False, True])
@pytest.mark.parametrize("seed", range(4))
def test_twins_priced_once_give_the_bound_of_separate_pricing(
    seed: int, dssr: bool, monkeypatch: pytest.MonkeyPatch
) -> None:
    import tetherplan.exact.setpart.search as search_module

    inst = _twins(seed)
    opt = solve_brute(inst).makespan
    shared = setpart_bound(inst, time_limit=30.0, tol=1e-6, dssr=dssr)
    monkeypatch.setattr(search_module, "twin_of", lambda instance: list(range(instance.m)))
    separate = setpart_bound(inst, time_limit=30.0, tol=1e-6, dssr=dssr)
    assert shared.columns < separate.columns  # pooled: a twin's route is one column, not two
    assert shared.status == separate.status == "converged" or shared.status == separate.status == "optimal"
    assert shared.value == pytest.approx(separate.value, rel=1e-5)
    assert shared.value <= opt * (1 + 1e-9) + 1e-9
    assert shared.pricing_calls < separate.pricing_calls
    if shared.certificate is not None:
        assert verify_certificate(inst, shared.certificate)


def test_a_label_cap_closing_the_interval_is_not_convergence(monkeypatch: pytest.MonkeyPatch) -> None:
    import tetherplan.exact.setpart.search as search_module

    inst = mixed(12, 2, 5)
    monkeypatch.setattr(search_module, "EXACT_LABEL_CAP", 30)  # every exact pricing call stops early
    b = setpart_bound(inst, time_limit=60.0)
    assert any(t.outcome == "unproven" for t in b.trials)
    assert b.status == "label_cap"
    feasible = [t.makespan for t in b.trials if t.outcome == "feasible"]
    assert b.interval[1] == min([*feasible, b.upper_start])  # where the LP was feasible, not an unproven T
    assert b.value <= solve_brute(inst).makespan * (1 + 1e-9) + 1e-9


def test_the_label_cap_parameter_caps_the_exact_pricing() -> None:
    inst = mixed(12, 2, 5)
    b = setpart_bound(inst, time_limit=60.0, label_cap=30)  # as the monkeypatched cap above
    assert b.status == "label_cap"
    assert any(t.outcome == "unproven" for t in b.trials)
    assert b.value <= solve_brute(inst).makespan * (1 + 1e-9) + 1e-9
    with pytest.raises(TetherplanError, match="label_cap"):
        setpart_bound(inst, label_cap=0)


def test_rechecking_walks_keeps_the_bound_valid(monkeypatch: pytest.MonkeyPatch) -> None:
    from tetherplan.exact.setpart.master import Master

    drops: list[int] = []
    real = Master.drop_walks

    def counted(self: Master) -> int:
        drops.append(real(self))
        return drops[-1]

    monkeypatch.setattr(Master, "drop_walks", counted)
    for inst in long_routes(6, 300):  # long routes: walks reach the support
        opt = solve_brute(inst).makespan
        b = setpart_bound(inst, time_limit=30.0, recheck_walks=True)
        assert b.value <= opt * (1 + 1e-9) + 1e-9
        if b.certificate is not None:
            assert b.certificate.makespan == b.value
            assert verify_certificate(inst, b.certificate)
    assert sum(drops) > 0  # the recheck ran: walks were dropped in some case


def test_a_long_trial_reports_its_progress(monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    from tetherplan.exact.setpart import search

    monkeypatch.setattr(search, "PROGRESS_EVERY", 0.0)  # every exact pricing round gets a line
    inst = next(iter(long_routes(8, 500)))
    with caplog.at_level("INFO", logger="tetherplan.exact.setpart"):
        b = setpart_bound(inst, time_limit=30.0, progress=True)
    running = [r.getMessage() for r in caplog.records if "running, round" in r.getMessage()]
    assert running and all(inst.name in line and "phase1=" in line for line in running)
    assert b.value <= solve_brute(inst).makespan * (1 + 1e-9) + 1e-9
