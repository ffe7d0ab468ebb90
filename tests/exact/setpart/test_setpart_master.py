"""The restricted master: pooling twins leaves the phase-1 optimum unchanged."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan.errors import TetherplanError
from tetherplan.exact.setpart.master import Master


def _routes(rng: np.random.Generator, n: int, count: int) -> list[tuple[int, ...]]:
    found = [tuple(rng.choice(n, size=int(rng.integers(1, 4)), replace=False).tolist()) for _ in range(count)]
    return list(dict.fromkeys(found))


@pytest.mark.parametrize("seed", range(10))
def test_pooled_twins_have_the_per_vehicle_phase1_optimum(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n, twins = 12, [0, 0, 0, 3]  # vehicles 0-2 are twins, 3 is alone
    routes = {0: _routes(rng, n, 8), 3: _routes(rng, n, 2)}  # more routes than twins: the group row binds
    plain, pooled = Master(n, 4), Master(n, 4, twins)
    for k in range(4):
        for route in routes[twins[k]]:
            plain.add(k, route, 1.0)
            pooled.add(k, route, 1.0)  # a twin's copy is the group's column
    assert len(pooled) == len(routes[0]) + len(routes[3])
    assert len(plain) == 3 * len(routes[0]) + len(routes[3])
    a, b = plain.solve(), pooled.solve()
    assert b.objective == pytest.approx(a.objective, abs=1e-9)
    assert b.mu[0] == b.mu[1] == b.mu[2]  # the members share the group row's dual
    # LP duality with the members' duals: sum pi + sum_k mu_k is the phase-1 optimum (what the
    # search's pricing thresholds rely on)
    for sol in (a, b):
        assert sol.pi.sum() + sol.mu.sum() == pytest.approx(sol.objective, abs=1e-9)


def test_the_group_row_binds_in_these_cases() -> None:
    # the test above is only worth something if pooling matters: here a group row is tight
    tight = 0
    for seed in range(10):
        rng = np.random.default_rng(seed)
        routes = {0: _routes(rng, 12, 8), 3: _routes(rng, 12, 2)}
        pooled = Master(12, 4, [0, 0, 0, 3])
        for k in (0, 3):
            for route in routes[k]:
                pooled.add(k, route, 1.0)
        tight += int(pooled.solve().mu[0] < -1e-9)
    assert tight >= 5


def test_a_pooled_master_takes_no_assignment_rules() -> None:
    master = Master(3, 2, [0, 0])
    with pytest.raises(TetherplanError):
        master.restrict(10.0, np.ones((2, 3), dtype=bool))


def test_dropped_walks_stay_out_until_priced_again() -> None:
    # three targets, two vehicles: the walk (0, 1, 0) covers targets 0 and 1 (a_ir capped at 1)
    master = Master(3, 2)
    assert master.add(0, (0, 1, 0), 2.0)
    assert master.add(1, (2,), 1.0)
    assert not master.add(1, (2,), 1.0)  # a column enters once
    master.restrict(5.0)
    assert master.solve().objective == pytest.approx(0.0, abs=1e-9)  # the walk's one route covers 0, 1
    assert master.drop_walks() == 1
    assert master.active == [False, True]
    assert master.solve().objective == pytest.approx(2.0, abs=1e-9)  # 0 and 1 now uncovered
    assert not master.add(0, (0, 1, 0), 9.0)  # priced again but too long for this trial
    assert master.add(0, (0, 1, 0), 2.0)  # priced again at this trial: back
    assert master.active == [True, True]
    assert master.solve().objective == pytest.approx(0.0, abs=1e-9)
    master.drop_walks()
    master.restrict(5.0)  # a new trial counts every column that fits
    assert master.active == [True, True]
    assert master.solve().objective == pytest.approx(0.0, abs=1e-9)


def test_a_dropped_walk_banned_by_the_rules_stays_out() -> None:
    master = Master(3, 2)
    master.add(0, (0, 1, 0), 2.0)
    allow = np.ones((2, 3), dtype=bool)
    master.restrict(5.0, allow)
    master.drop_walks()
    allow[0, 1] = False
    master.allow = allow  # as a node's rules would have it
    assert not master.add(0, (0, 1, 0), 2.0)
