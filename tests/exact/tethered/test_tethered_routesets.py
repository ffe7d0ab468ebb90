"""Tests of the MDTSP route sets in order of makespan (``exact/tethered/routesets.py``)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from tetherplan.errors import TetherplanError
from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.exact.tethered.routesets import MAX_SUBSET_N, SubsetRouteSets, submasks
from tetherplan.generate import generate_instance


def test_submasks_are_every_submask_once() -> None:
    mask = 0b101101
    got = sorted(int(s) for s in submasks(mask))
    want = sorted(s for s in range(mask + 1) if s & ~mask == 0)
    assert got == want


@pytest.mark.parametrize(("n", "m", "seed"), [(6, 2, 0), (6, 3, 1), (7, 3, 2), (5, 4, 3)])
def test_first_route_set_is_the_mdtsp_optimum_and_order_holds(n: int, m: int, seed: int) -> None:
    inst = generate_instance(n, m, seed)
    src = SubsetRouteSets(inst)
    sets = list(itertools.islice(iter(src), 40))
    assert sets[0].makespan == pytest.approx(solve_brute(inst).makespan, rel=1e-12)
    spans = [rs.makespan for rs in sets]
    assert spans == sorted(spans)
    assert src.lower >= spans[-1] - 1e-12  # the bound on what is left never undercuts what was yielded
    for rs in sets:  # every yielded route set serves each target once and has the stated makespan
        assert sorted(t for r in rs.routes for t in r) == list(range(n))
        assert max(inst.tour_time(k, list(r)) for k, r in enumerate(rs.routes)) == pytest.approx(rs.makespan)


def test_every_assignment_below_the_cutoff_is_yielded_once() -> None:
    inst = generate_instance(5, 2, 4)
    brute_tours = SubsetRouteSets(inst).tables
    values = []
    for owner in itertools.product(range(2), repeat=5):  # every assignment of 5 targets to 2 vehicles
        masks = [sum(1 << i for i in range(5) if owner[i] == k) for k in range(2)]
        values.append(max(float(brute_tours[k].time[s]) for k, s in enumerate(masks)))
    cutoff = float(np.quantile(values, 0.6))
    src = SubsetRouteSets(inst, cutoff=cutoff)
    got = [rs.makespan for rs in src]
    want = sorted(v for v in values if v < cutoff)
    assert got == pytest.approx(want)
    assert len({rs for rs in SubsetRouteSets(inst, cutoff=cutoff)}) == len(want)
    assert math.isinf(src.lower)  # exhausted below the cutoff


def test_too_many_targets_are_refused() -> None:
    inst = generate_instance(MAX_SUBSET_N + 1, 2, 0)
    with pytest.raises(TetherplanError, match="at most"):
        SubsetRouteSets(inst)
