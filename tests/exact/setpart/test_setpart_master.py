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
    n, twins = 9, [0, 0, 0, 3]  # vehicles 0-2 are twins, 3 is alone
    routes = {k: _routes(rng, n, 3) for k in (0, 3)}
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


def test_a_pooled_master_takes_no_assignment_rules() -> None:
    master = Master(3, 2, [0, 0])
    with pytest.raises(TetherplanError):
        master.restrict(10.0, np.ones((2, 3), dtype=bool))
