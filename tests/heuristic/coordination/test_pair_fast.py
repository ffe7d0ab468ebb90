"""The allocation-free pair test (pair_fast.py) gives the grids and hits of pair_kernel.py, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan import Instance, generate_instance
from tetherplan.heuristic.coordination import pair_fast, pair_kernel
from tetherplan.heuristic.coordination.schedule import Schedule
from tetherplan.heuristic.coordination.tracks import Tracks
from tetherplan.tours import simple_tour


def _trajectory(rng: np.random.Generator, rows: int) -> np.ndarray:
    t = np.cumsum(rng.choice([0.0, 0.1, 0.5, 1.0], size=rows))  # repeated times: waits of length 0
    t[0] = 0.0
    return np.column_stack([t, rng.normal(size=(rows, 3))])


def _same(one: tuple, two: tuple) -> bool:
    return all(a.shape == b.shape and np.array_equal(a, b) for a, b in zip(one, two, strict=True))


def test_random_pairs() -> None:
    rng = np.random.default_rng(5)
    for case in range(600):
        traj_i, traj_j = _trajectory(rng, int(rng.integers(1, 30))), _trajectory(rng, int(rng.integers(1, 30)))
        end = max(traj_i[-1, 0], traj_j[-1, 0])
        horizon = end * 0.5 if case % 50 == 7 else end + float(rng.choice([0.0, 0.0, 1.0]))
        grid = pair_kernel.pair_grid(traj_i, traj_j, horizon)
        assert _same(pair_fast.pair_grid(traj_i, traj_j, horizon), grid)
        d_i, d_j = rng.normal(size=3), rng.normal(size=3)
        for start, after, until in ((0.0, -np.inf, np.inf), (rng.uniform(0, 3), rng.uniform(-1, 2), rng.uniform(1, 9))):
            args = (d_i, d_j, horizon, 0.0, 1e-9, start, after, until)
            assert pair_fast.grid_hit(*grid, *args) == pair_kernel.grid_hit(*grid, *args)


@pytest.mark.parametrize("clearance", [0.0, 0.05])  # with a clearance both bisect (pair_kernel's own code)
def test_the_pairs_of_an_instance(clearance: float) -> None:
    inst = generate_instance(24 if clearance else 60, 4 if clearance else 6, seed=1)
    inst = Instance(depots=inst.depots, targets=inst.targets, clearance=clearance)
    owner = np.random.default_rng(1).integers(inst.m, size=inst.n)
    routes = [
        simple_tour(inst.cost_matrix(k), inst.n, [int(t) for t in np.flatnonzero(owner == k)]) for k in range(inst.m)
    ]
    schedule = Schedule.unscheduled(inst, routes)
    tracks = Tracks(inst)
    trajs = [tracks.get(k, (tuple(r), tuple(schedule.waits[k]))).trajectory for k, r in enumerate(routes)]
    horizon = max(float(t[-1, 0]) for t in trajs)
    hits = 0
    for i in range(inst.m):
        for j in range(i + 1, inst.m):
            grid = pair_kernel.pair_grid(trajs[i], trajs[j], horizon)
            assert _same(pair_fast.pair_grid(trajs[i], trajs[j], horizon), grid)
            args = (inst.depots[i], inst.depots[j], horizon, clearance, 1e-9 * inst.scale, 0.0, -np.inf, np.inf)
            found = pair_fast.grid_hit(*grid, *args)
            assert found == pair_kernel.grid_hit(*grid, *args)
            hits += found[0]
    assert hits > 0  # random allocations cross
