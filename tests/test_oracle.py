"""The oracle's vectorised samples (tests/oracle.py) against the scalar functions they replace."""

from __future__ import annotations

import numpy as np
import pytest

from oracle import positions, sampled_distances, segment_distances
from tetherplan.generate import generate_instance
from tetherplan.geometry import segment_distance
from tetherplan.methods.registry import solve


def test_segment_distances_match_the_scalar_one_in_every_branch() -> None:
    rng = np.random.default_rng(5)
    p1, q1, p2, q2 = (rng.normal(size=(4000, 3)) for _ in range(4))
    q1[::5] = p1[::5]  # a point
    q2[1::7] = p2[1::7]  # a point
    q2[2::9], p2[2::9] = p1[2::9], p1[2::9]  # both points at once, sometimes
    q2[3::11] = p2[3::11] + 2.0 * (q1[3::11] - p1[3::11])  # parallel
    q2[4::13] = p1[4::13]  # touching
    # a shared endpoint, the second folding back along the first 1e-8 rad off parallel: there the
    # interior formula is off by about 3e-8 (the reference's endpoint branch)
    tilt = 1e-8 * rng.normal(size=(len(p1[5::17]), 3))
    p2[5::17], q2[5::17] = q1[5::17], q1[5::17] - 0.5 * (q1[5::17] - p1[5::17]) + tilt
    got = segment_distances(p1, q1, p2, q2)
    want = np.array([segment_distance(*rows) for rows in zip(p1, q1, p2, q2, strict=True)])
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert np.all(got[5::17] == 0.0)


def test_sampled_distances_match_positions_of_the_plan() -> None:
    inst = generate_instance(8, 3, seed=4)
    plan = solve(inst, "proposed", seed=0)
    grid = np.union1d(np.linspace(-1.0, plan.end_time() + 1.0, 300), plan.vehicles[1].trajectory[:, 0])
    for v in plan.vehicles:
        assert positions(v.trajectory, grid) == pytest.approx(np.array([v.position(t) for t in grid]), abs=1e-12)
    want = [
        segment_distance(inst.depots[0], plan.vehicles[0].position(t), inst.depots[2], plan.vehicles[2].position(t))
        for t in grid
    ]
    assert sampled_distances(inst, plan, 0, 2, grid) == pytest.approx(np.array(want), rel=1e-9, abs=1e-12)
