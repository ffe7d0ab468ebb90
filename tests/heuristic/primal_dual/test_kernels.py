"""The compiled event-clock kernels (heuristic/primal_dual/kernels.py) against plain numpy."""

from __future__ import annotations

import numpy as np

from tetherplan.heuristic.primal_dual import kernels

INF = np.inf


def _reference_rows(cost, weight, alpha, act_v, idx, same, act):  # type: ignore[no-untyped-def]
    """The numpy expression the kernel replaced (VehicleGrowth.update_rows before numba)."""
    slack = weight * cost.take(idx, axis=0) - alpha.take(idx)[:, None] - alpha
    tt = slack * (1.0 / (1.0 + act_v)) if act > 0 else slack + np.where(act_v > 0, 0.0, INF)
    tt[:, same] = INF
    return tt


def test_update_rows_writes_the_same_values_and_exact_row_minima() -> None:
    rng = np.random.default_rng(0)
    n = 30
    cost = rng.uniform(0.1, 2.0, size=(n, n))
    cost = cost + cost.T
    tm = rng.uniform(0.0, 5.0, size=(n, n))
    row_arg = tm.argmin(axis=1).astype(np.int64)
    row_min = tm[np.arange(n), row_arg]
    alpha = rng.uniform(0.0, 0.2, size=n)
    act_v = (rng.uniform(size=n) > 0.4).astype(float)
    for act in (1.0, 0.0):
        idx = np.array([3, 7, 11], dtype=np.int64)
        same = np.array([3, 7, 11, 12])
        mask = np.zeros(n, dtype=np.bool_)
        mask[same] = True
        want = tm.copy()
        want[:, idx] = INF
        want[idx, :] = _reference_rows(cost, 0.7, alpha, act_v, idx, same, act)
        kernels.update_rows(tm, row_min, row_arg, cost, 0.7, alpha, act_v, idx, mask, act)
        assert np.array_equal(tm, want)
        assert np.array_equal(row_min[idx], want[idx].min(axis=1))
        assert np.array_equal(row_arg[idx], want[idx].argmin(axis=1))


def test_next_edge_is_the_matrix_argmin_even_with_stale_rows() -> None:
    rng = np.random.default_rng(1)
    n = 25
    for _ in range(20):
        tm = rng.choice([0.5, 1.0, 1.5, 2.0, INF], size=(n, n))  # ties on purpose
        row_arg = tm.argmin(axis=1).astype(np.int64)
        row_min = tm[np.arange(n), row_arg]
        cols = rng.choice(n, size=5, replace=False)
        tm[:, cols] = INF  # columns retired after the cache was taken: some rows are stale
        flat = int(tm.argmin())
        i, j = divmod(flat, n)
        t, ki, kj = kernels.next_edge(tm, row_min, row_arg)
        if np.isfinite(tm[i, j]):
            assert (t, ki, kj) == (tm[i, j], i, j)
        else:
            assert t == INF
