"""The compiled event-clock kernels (heuristic/primal_dual/kernels.py) against plain numpy."""

from __future__ import annotations

import numpy as np

from tetherplan.heuristic.primal_dual import kernels

INF = np.inf


def _reference_rows(cost, weight, alpha, act_v, idx, same, act):  # type: ignore[no-untyped-def]
    """The numpy expression of the first implementation for rows ``idx`` of activity ``act``."""
    slack = weight * cost.take(idx, axis=0) - alpha.take(idx)[:, None] - alpha
    tt = slack * (1.0 / (1.0 + act_v)) if act > 0 else slack + np.where(act_v > 0, 0.0, INF)
    tt[:, same] = INF
    return tt


def _matrix(cost, weight, alpha, act_v, comp, wrow):  # type: ignore[no-untyped-def]
    """The whole implicit matrix: fresh rows, ``inf`` inside components and in retired columns."""
    size = cost.shape[0]
    tm = np.empty((size, size))
    for i in range(size):
        tm[i] = _reference_rows(cost, weight, alpha, act_v, np.array([i]), comp == comp[i], act_v[i])[0]
    return np.where(wrow[None, :] > wrow[:, None], INF, tm)


def _start_matrix(cost: np.ndarray, weight: float) -> np.ndarray:
    """Algorithm 2's tight times as the first implementation built them."""
    n = cost.shape[0] - 1
    tm = weight * cost
    tm /= 2.0
    tm[n, :] = weight * cost[n, :]
    tm[:, n] = weight * cost[:, n]
    np.fill_diagonal(tm, INF)
    return tm


def _split(cost: np.ndarray, rng: np.random.Generator):  # type: ignore[no-untyped-def]
    """``cost`` as the kernels read it: a block whose depot row and column are another vehicle's, and its own."""
    block = cost.copy()
    block[-1, :] = rng.uniform(0.1, 2.0, size=cost.shape[0])
    block[:, -1] = rng.uniform(0.1, 2.0, size=cost.shape[0])
    return block, cost[-1].copy(), cost[:, -1].copy()


def _state(rng: np.random.Generator, size: int):  # type: ignore[no-untyped-def]
    cost = rng.uniform(0.1, 2.0, size=(size, size))
    cost = cost + cost.T
    cost[:, -1] += 0.5  # not symmetric in the depot
    alpha = rng.uniform(0.0, 0.2, size=size)
    comp = rng.integers(0, size // 2, size=size)
    act_v = (rng.uniform(size=size) > 0.4).astype(float)[comp]  # one activity per component
    wrow = rng.integers(0, 4, size=size)
    return cost, alpha, act_v, comp, wrow


def test_update_rows_gives_the_exact_minima_of_the_fresh_rows() -> None:
    rng = np.random.default_rng(0)
    size = 30
    cost, alpha, act_v, comp, wrow = _state(rng, size)
    row_min, row_arg = np.zeros(size), np.zeros(size, dtype=np.int64)
    block, drow, dcol = _split(cost, rng)
    comp[size - 1], act_v[size - 1] = comp[3], act_v[3]  # the depot's component too
    for stamp, at in ((5, 5), (6, 3)):
        idx = np.flatnonzero(comp == comp[at]).astype(np.int64)
        buf = np.empty(size)
        kernels.update_rows(row_min, row_arg, wrow, stamp, block, drow, dcol, 0.7, alpha, act_v, comp, idx, buf)
        want = _reference_rows(cost, 0.7, alpha, act_v, idx, comp == comp[idx[0]], act_v[idx[0]])
        assert np.all(wrow[idx] == stamp)
        assert np.array_equal(row_min[idx], want.min(axis=1))
        assert np.array_equal(row_arg[idx], want.argmin(axis=1))
        full = _matrix(cost, 0.7, alpha, act_v, comp, wrow)
        assert np.array_equal(full[idx], want)  # nothing newer: the rows are entirely fresh
        older = wrow < stamp
        assert np.all(np.isinf(full[np.ix_(older, idx)]))  # their columns retire in older rows


def test_next_edge_is_the_matrix_argmin_even_with_stale_rows() -> None:
    rng = np.random.default_rng(1)
    size = 25
    for _ in range(20):
        cost, alpha, act_v, comp, wrow = _state(rng, size)
        cost = np.round(cost * 2) / 2  # ties on purpose
        alpha[:] = 0.0
        old = wrow.copy()
        old[old == 3] = 2  # the caches were taken before the rows of stamp 3 were rewritten
        before = _matrix(cost, 1.0, alpha, act_v, comp, old)
        row_arg = before.argmin(axis=1).astype(np.int64)
        row_min = before.min(axis=1)
        now = _matrix(cost, 1.0, alpha, act_v, comp, wrow)
        fresh = wrow == 3
        row_arg[fresh] = now[fresh].argmin(axis=1)
        row_min[fresh] = now[fresh].min(axis=1)
        i, j = divmod(int(now.argmin()), size)
        block, drow, dcol = _split(cost, rng)
        buf = np.empty(size)
        t, ki, kj = kernels.next_edge(row_min, row_arg, wrow, block, drow, dcol, 1.0, alpha, act_v, comp, buf)
        if np.isfinite(now[i, j]):
            assert (t, ki, kj) == (now[i, j], i, j)
        else:
            assert t == INF


def test_first_rows_are_the_argmin_of_the_start_values() -> None:
    rng = np.random.default_rng(2)
    n = 20
    pts = rng.integers(0, 4, size=(n + 1, 2)).astype(float)  # a grid: many equal costs
    cost = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    stack = np.stack([cost, 3.0 * cost])
    ptr, idx = kernels.nearest(stack, np.array([0, 1]))
    alpha, comp, wrow = np.zeros(n + 1), np.arange(n + 1), np.zeros(n + 1, dtype=np.int64)
    act_v = np.ones(n + 1)
    act_v[n] = 0.0  # the depot does not grow
    for k in range(2):
        for weight in (0.1, 1.0 / 3.0, 0.77):
            want = _start_matrix(stack[k], weight)
            assert np.array_equal(_matrix(stack[k], weight, alpha, act_v, comp, wrow), want)
            row_min, row_arg = np.empty(n + 1), np.empty(n + 1, dtype=np.int64)
            drow, dcol = stack[k][n].copy(), stack[k][:, n].copy()
            buf = np.empty(n + 1)
            kernels.first_rows(
                row_min, row_arg, stack[k], drow, dcol, weight, alpha, act_v, comp, wrow, ptr[k], idx, buf
            )
            assert np.array_equal(row_arg, want.argmin(axis=1))
            assert np.array_equal(row_min, want.min(axis=1))


def test_first_min_is_the_first_least_entry() -> None:
    """Ties, zeros of both signs (equal), infinities."""
    rng = np.random.default_rng(3)
    values = np.array([-1.5, -0.0, 0.0, 0.5, 1e-300, -1e-300, 2.0, INF, 7.0])
    for trial in range(400):
        size = int(rng.integers(1, 200))
        x = rng.choice(values, size=size) if trial % 2 else rng.normal(size=size)
        if trial % 9 == 0:
            x[:] = INF
        least, at = kernels.first_min(x)
        assert at == int(np.argmin(x))  # numpy's argmin: the first of equal entries
        assert least == x.min() and np.signbit(least) == np.signbit(x[at])
