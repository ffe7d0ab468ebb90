"""The next-event search (heuristic/primal_dual/selection.py) and the column-list rewrite against the scans."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan.heuristic.primal_dual import kernels, selection


def _tree(val: np.ndarray) -> np.ndarray:
    tree = np.empty(selection.tree_size(len(val)), dtype=np.int64)
    selection.build(tree, val)
    return tree


@pytest.mark.parametrize("size", [1, 2, 3, 7, 8, 9, 33, 100])
def test_the_tree_gives_the_first_least_entry_under_updates(size: int) -> None:
    rng = np.random.default_rng(size)
    choices = np.array([np.inf, 0.0, -0.0, 1.0, 2.0, 0.5, -1.0])
    val = rng.choice(choices, size=size)  # many ties, zeros of both signs, inf
    tree = _tree(val)
    assert selection.first(tree) == kernels.first_min(val)[1]
    for _ in range(300):
        i = int(rng.integers(size))
        val[i] = rng.choice(choices) if rng.uniform() < 0.7 else rng.uniform(-1.0, 2.0)
        selection.update(tree, val, i)
        assert selection.first(tree) == kernels.first_min(val)[1]
    val[:] = np.inf
    selection.update_many(tree, val, np.arange(size, dtype=np.int64))
    assert selection.first(tree) == 0 == kernels.first_min(val)[1]


def _case(rng: np.random.Generator, size: int, inside: float, active: bool, depot_inside: bool):  # type: ignore[no-untyped-def]
    """A block, the depot's own row and column, duals and components; the component ``0`` to rewrite."""
    cost = rng.uniform(0.1, 2.0, size=(size, size))
    cost = np.round(cost + cost.T, 1)  # rounded: equal entries, so ties between columns
    block = cost.copy()
    block[-1, :] = rng.uniform(0.1, 2.0, size=size)  # another vehicle's depot row and column
    block[:, -1] = rng.uniform(0.1, 2.0, size=size)
    drow, dcol = cost[-1].copy(), cost[:, -1].copy() + 0.5
    comp = rng.integers(1, max(size // 3, 2), size=size)
    comp[rng.uniform(size=size) < inside] = 0
    comp[0] = 0
    comp[-1] = 0 if depot_inside else size  # the depot's component
    act_v = (rng.uniform(size=size) > 0.5).astype(float)[comp % size]  # one activity per component
    act_v[comp == 0] = 1.0 if active and not depot_inside else 0.0
    act_v[comp == comp[-1]] = 0.0  # the depot's component does not grow
    alpha = np.round(rng.uniform(-0.2, 0.2, size=size), 2)
    wrow = rng.integers(0, 4, size=size)
    return block, drow, dcol, alpha, act_v, comp, wrow


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("inside", [0.05, 0.5, 0.9])
@pytest.mark.parametrize(("active", "depot_inside"), [(True, False), (False, False), (False, True)])
def test_update_component_gives_the_rows_of_update_rows(
    seed: int, inside: float, active: bool, depot_inside: bool
) -> None:
    rng = np.random.default_rng(seed)
    size = 41
    block, drow, dcol, alpha, act_v, comp, wrow = _case(rng, size, inside, active, depot_inside)
    idx = np.flatnonzero(comp == 0).astype(np.int64)
    rows = []
    for fn in ("rows", "component"):
        row_min, row_arg, w = np.full(size, -7.0), np.full(size, -7, dtype=np.int64), wrow.copy()
        buf = np.empty(size)
        if fn == "rows":
            kernels.update_rows(row_min, row_arg, w, 9, block, drow, dcol, 0.7, alpha, act_v, comp, idx, buf)
        else:
            cols, work = np.empty(size, dtype=np.int64), np.empty((2, size))
            kernels.update_component(
                row_min, row_arg, w, 9, block, drow, dcol, 0.7, alpha, act_v, comp, idx, buf, cols, work
            )
        rows.append((row_min, row_arg, w))
    (a_min, a_arg, a_w), (b_min, b_arg, b_w) = rows
    assert np.array_equal(a_w, b_w)
    assert np.array_equal(a_min, b_min)
    assert np.array_equal(np.signbit(a_min), np.signbit(b_min))
    assert np.array_equal(a_arg, b_arg)


def test_update_component_with_no_finite_column_gives_column_zero() -> None:
    """An inactive component when nothing else grows: all ``inf``, column 0 as first_min returns."""
    size = 9
    rng = np.random.default_rng(1)
    block = rng.uniform(0.1, 2.0, size=(size, size))
    drow, dcol = block[-1].copy(), block[:, -1].copy()
    comp = np.array([0, 0, 0, 0, 1, 1, 2, 3, 3])
    act_v = np.zeros(size)
    alpha = np.zeros(size)
    idx = np.arange(4, dtype=np.int64)
    row_min, row_arg, wrow = np.zeros(size), np.full(size, 5, dtype=np.int64), np.zeros(size, dtype=np.int64)
    cols, work, buf = np.empty(size, dtype=np.int64), np.empty((2, size)), np.empty(size)
    args = (block, drow, dcol, 1.0, alpha, act_v, comp, idx, buf, cols, work)
    kernels.update_component(row_min, row_arg, wrow, 1, *args)
    assert np.all(np.isinf(row_min[:4])) and np.all(row_arg[:4] == 0)


@pytest.mark.parametrize("seed", range(5))
def test_next_edge_from_the_tree_is_the_scan_result(seed: int) -> None:
    rng = np.random.default_rng(seed)
    size = 30
    block, drow, dcol, alpha, act_v, comp, wrow = _case(rng, size, 0.2, True, False)
    row_min, row_arg, buf = np.empty(size), np.empty(size, dtype=np.int64), np.empty(size)
    kernels.update_rows(row_min, row_arg, wrow, 5, block, drow, dcol, 1.0, alpha, act_v, comp, np.arange(size), buf)
    wrow[:] = rng.integers(0, 6, size=size)  # stale rows: columns retired since
    comp[rng.integers(size, size=4)] = comp[0]  # and merged components
    a_min, a_arg = row_min.copy(), row_arg.copy()
    tree = _tree(a_min)
    want = kernels.next_edge(row_min, row_arg, wrow, block, drow, dcol, 1.0, alpha, act_v, comp, buf)
    active, meta = np.empty(size, dtype=np.int64), np.array([0, 1], dtype=np.int64)
    args = (block, drow, dcol, 1.0, alpha, act_v, comp, buf, active, meta)
    got = selection.next_edge(a_min, a_arg, tree, wrow, *args)
    assert got == want
    assert np.isfinite(got[0])
    assert selection.first(tree) == kernels.first_min(a_min)[1]


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("growing", [0.0, 0.1, 0.5, 0.9])
def test_rows_from_the_active_targets_are_the_full_rows(seed: int, growing: float) -> None:
    """Inactive rows, stale or fresh, from the list of active targets; active rows as before."""
    rng = np.random.default_rng(seed)
    size = 41
    block, drow, dcol, alpha, act_v, comp, wrow = _case(rng, size, 0.3, False, seed % 2 == 0)
    act_v[:-1] = (rng.uniform(size=size - 1) < growing).astype(float)[comp[:-1] % (size - 1)]
    act_v[comp == comp[-1]] = 0.0
    cols, meta, buf = np.empty(size, dtype=np.int64), np.array([0, 1], dtype=np.int64), np.empty(size)
    count = kernels.active_columns(act_v, cols, meta)
    assert meta[1] == 0 and np.array_equal(cols[:count], np.flatnonzero(act_v[:-1] > 0))
    for i in range(size):
        want = kernels.row_least(block, drow, dcol, 0.7, alpha, act_v, comp, wrow, i, buf)
        got = kernels.row_least_any(block, drow, dcol, 0.7, alpha, act_v, comp, wrow, i, buf, cols, meta)
        assert got == want
        if act_v[i] <= 0:
            sparse = kernels.row_least_inactive(block, drow, dcol, 0.7, alpha, act_v, comp, wrow, i, buf, cols, count)
            assert sparse == want and np.signbit(sparse[0]) == np.signbit(want[0])
