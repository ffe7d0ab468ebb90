"""The flow bound: validity against brute force, the min-sum/m floor, any-time validity and its pieces."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse.csgraph import minimum_spanning_tree

from tetherplan.exact.flow import flow_bound
from tetherplan.exact.flow.dual import dual_bound
from tetherplan.exact.flow.model import EdgeIndex, FlowModel
from tetherplan.exact.flow.separation import component_cuts, cut_value, mincut_cuts
from tetherplan.exact.mdtsp.brute import solve_brute
from tetherplan.instance import Instance


def _mixed(n: int, m: int, seed: int, *, equal: bool = False) -> Instance:
    rng = np.random.default_rng(seed)
    return Instance(
        rng.uniform(0, 3, (m, 3)),
        rng.uniform(0, 3, (n, 3)),
        speed=1.0 if equal else rng.uniform(0.5, 2.0, m),
        service_time=rng.uniform(0, 1, n),
    )


def _contracted_mst(inst: Instance) -> float:
    """MST length over the targets and one node standing for all depots (distance to the nearest)."""
    pts = inst.targets
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    to_depot = np.linalg.norm(pts[:, None, :] - inst.depots[None, :, :], axis=2).min(axis=1)
    full = np.zeros((inst.n + 1, inst.n + 1))
    full[: inst.n, : inst.n] = d
    full[: inst.n, inst.n] = full[inst.n, : inst.n] = to_depot
    return float(minimum_spanning_tree(np.maximum(full, 1e-300) * (full > 0)).sum())


def test_one_target_is_the_round_trip() -> None:
    inst = Instance([[0, 0, 0], [10, 0, 0]], [[3, 0, 0]], speed=[1.0, 2.0], service_time=[0.5])
    b = flow_bound(inst)
    assert b.value == pytest.approx(6.5)
    assert b.status == "converged"


def test_two_far_groups_need_both_vehicles() -> None:
    # a vehicle at 0 and one at 100; targets at 1, 2 (left) and 99, 98 (right): optimum 4 each side.
    # The round trip is 4 too, so the LP cannot be weaker; one side alone may not be split away.
    inst = Instance([[0, 0, 0], [100, 0, 0]], [[1, 0, 0], [2, 0, 0], [99, 0, 0], [98, 0, 0]])
    b = flow_bound(inst)
    assert b.value == pytest.approx(4.0, rel=1e-3)
    assert b.value <= 4.0 + 1e-9


def test_one_vehicle_beats_the_round_trip() -> None:
    # a square of targets around the depot: the tour is 4 sides, the round trip only a diagonal and back
    inst = Instance([[0, 0, 0]], [[1, 1, 0], [1, -1, 0], [-1, -1, 0], [-1, 1, 0]])
    b = flow_bound(inst)
    tour = 2 * np.sqrt(2) + 6.0  # depot -> corner, three sides, corner -> depot
    assert b.round_trip == pytest.approx(2 * np.sqrt(2))
    assert b.value <= tour + 1e-9
    assert b.value >= 8.0 - 1e-6  # the subtour LP of a square with its centre: at least the 4 sides' worth


@pytest.mark.parametrize("seed", range(40))
def test_bound_below_brute_force(seed: int) -> None:
    rng = np.random.default_rng(500 + seed)
    inst = _mixed(int(rng.integers(2, 9)), int(rng.integers(1, 5)), seed)
    opt = solve_brute(inst).makespan
    b = flow_bound(inst, time_limit=None)
    assert b.status == "converged"
    assert inst.round_trip_time() <= b.value <= opt * (1 + 1e-7) + 1e-9
    assert b.value <= b.limit


@pytest.mark.parametrize("seed", range(12))
def test_at_least_min_sum_over_m_with_equal_speeds(seed: int) -> None:
    # every target is joined to some depot with connectivity 2, so the vehicles' summed travel is at
    # least the MST with the depots contracted; the makespan is at least a 1/m share of it plus service
    rng = np.random.default_rng(900 + seed)
    m = int(rng.integers(1, 4))
    inst = _mixed(int(rng.integers(4, 12)), m, seed, equal=True)
    b = flow_bound(inst, time_limit=None)
    floor = (_contracted_mst(inst) + float(inst.service_time.sum())) / m
    assert b.value >= floor * (1 - 1e-6) - 1e-9


def test_stopping_at_once_is_still_valid() -> None:
    inst = _mixed(7, 2, 3)
    b = flow_bound(inst, time_limit=0.0)
    assert b.status == "time_limit"
    assert b.value == pytest.approx(inst.round_trip_time())
    assert b.value <= solve_brute(inst).makespan


def test_dual_bound_meets_the_lp_optimum() -> None:
    model = FlowModel(_mixed(6, 2, 4))
    model.h.run()
    solution = model.h.getSolution()
    value = dual_bound(model, np.asarray(solution.row_dual))
    assert value == pytest.approx(model.h.getInfo().objective_function_value, rel=1e-7, abs=1e-9)
    assert dual_bound(model, np.zeros(len(model.row_lo))) == pytest.approx(0.0)  # y = 0: c >= 0 on x >= 0


def test_separators_find_a_detached_triangle() -> None:
    # targets 0, 1, 2 a triangle with no depot edge; targets 3, 4 on a round trip from the depot (5)
    edges = EdgeIndex(5)
    xk = np.zeros(len(edges))
    pairs = {(0, 1): 1.0, (1, 2): 1.0, (0, 2): 1.0, (3, 4): 1.0, (3, 5): 1.0, (4, 5): 1.0}
    for (a, b), val in pairs.items():
        xk[np.flatnonzero((edges.u == a) & (edges.v == b))] = val
    for separator in (component_cuts, mincut_cuts):
        cuts = separator(edges, xk, 1e-6)
        assert len(cuts) == 1
        inside, j = cuts[0]
        assert set(np.flatnonzero(inside)) == {0, 1, 2} and j in {0, 1, 2}
        assert cut_value(edges, xk, inside) == 0.0


def test_cut_row_is_delta_minus_degree() -> None:
    edges = EdgeIndex(4)
    inside = np.array([True, True, False, False, False])
    idx, coef = edges.cut_row(inside, 0)
    row = dict(zip(idx.tolist(), coef.tolist(), strict=True))
    # edge (0, 1) is inside S: 0 - 1; edges from 0 to outside: 1 - 1 = 0; edges from 1 to outside: 1
    e01 = int(np.flatnonzero((edges.u == 0) & (edges.v == 1))[0])
    e12 = int(np.flatnonzero((edges.u == 1) & (edges.v == 2))[0])
    assert row[e01] == -1.0 and row[e12] == 1.0
    assert len(row) == 1 + 3  # (0, 1) and the three edges from 1 to 2, 3 and the depot
