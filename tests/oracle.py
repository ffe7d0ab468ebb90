"""An independent tether oracle: dense time sampling plus local minimisation.

It never uses equation (7): it samples the distance between every pair of
tethers on a fine time grid (plus every trajectory breakpoint), then refines each
sampled local minimum with bounded Brent minimisation (SciPy).  Between
breakpoints the distance is a continuous function of time, so a crossing shows
as a sampled local minimum whose refinement reaches zero.  The samples are taken
at once with numpy (:func:`sampled_distances`, closest points of two segments as in
Ericson 2005, Section 5.1.9, branch by branch); the refinement calls the scalar
functions, which ``tests/test_oracle.py`` also compares the samples with.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.optimize import minimize_scalar

from tetherplan import Instance, Plan
from tetherplan.geometry import segment_distance

_EPS = 1e-30  # as in tetherplan.geometry
_PARALLEL = 1e-12


def positions(trajectory: np.ndarray, times: np.ndarray) -> np.ndarray:
    """``VehiclePlan.position`` at every time: linear between rows, the last row at or before ``t``."""
    stamps = trajectory[:, 0]
    if len(stamps) == 1:
        return np.repeat(trajectory[:1, 1:], len(times), axis=0)
    i = np.clip(np.searchsorted(stamps, times, side="right") - 1, 0, len(stamps) - 2)
    span = stamps[i + 1] - stamps[i]
    w = np.clip(np.where(span > 0, (times - stamps[i]) / np.where(span > 0, span, 1.0), 0.0), 0.0, 1.0)
    out = trajectory[i, 1:] + w[:, None] * (trajectory[i + 1, 1:] - trajectory[i, 1:])
    out[times >= stamps[-1]] = trajectory[-1, 1:]
    out[times <= stamps[0]] = trajectory[0, 1:]  # last, as VehiclePlan.position tests it first
    return out


def segment_distances(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Distance of segments ``[p1, q1]`` and ``[p2, q2]``, row by row (rows broadcast)."""
    p1, q1, p2, q2 = np.broadcast_arrays(*(np.atleast_2d(np.asarray(x, dtype=float)) for x in (p1, q1, p2, q2)))
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = (d1 * d1).sum(1), (d2 * d2).sum(1), (d2 * r).sum(1)
    c, b = (d1 * r).sum(1), (d1 * d2).sum(1)
    safe_a, safe_e = np.where(a > _EPS, a, 1.0), np.where(e > _EPS, e, 1.0)

    def apart(s: np.ndarray, t: np.ndarray) -> np.ndarray:
        gap = r + d1 * s[:, None] - d2 * t[:, None]
        return np.sqrt((gap * gap).sum(1))

    denom = a * e - b * b
    # both proper: the closest points of the lines, clamped to the segments
    s = np.where(denom != 0, np.clip((b * f - c * e) / np.where(denom != 0, denom, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / safe_e
    low, high = t < 0, t > 1
    s = np.where(low, np.clip(-c / safe_a, 0.0, 1.0), np.where(high, np.clip((b - c) / safe_a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    # the first a point: s = 0; the second a point: t = 0; both points: s = t = 0
    point1, point2 = a <= _EPS, e <= _EPS
    s = np.where(point1, 0.0, np.where(point2, np.clip(-c / safe_a, 0.0, 1.0), s))
    t = np.where(point1 & point2, 0.0, np.where(point1, np.clip(f / safe_e, 0.0, 1.0), np.where(point2, 0.0, t)))
    out = apart(s, t)
    # (nearly) parallel proper segments: a closest pair has an endpoint, so the best of the four
    # endpoint projections (the interior formula loses its precision there)
    parallel = ~point1 & ~point2 & (denom <= _PARALLEL * a * e)
    if parallel.any():
        zero, one = np.zeros_like(a), np.ones_like(a)
        ends = [
            apart(zero, np.clip(f / safe_e, 0.0, 1.0)),
            apart(one, np.clip((b + f) / safe_e, 0.0, 1.0)),
            apart(np.clip(-c / safe_a, 0.0, 1.0), zero),
            apart(np.clip((b - c) / safe_a, 0.0, 1.0), one),
        ]
        out = np.where(parallel, np.minimum.reduce(ends), out)
    return out


def sampled_distances(instance: Instance, plan: Plan, i: int, j: int, grid: np.ndarray) -> np.ndarray:
    """The distance of the tethers of vehicles ``i`` and ``j`` at every time of ``grid``."""
    pi, pj = positions(plan.vehicles[i].trajectory, grid), positions(plan.vehicles[j].trajectory, grid)
    return segment_distances(instance.depots[i][None, :], pi, instance.depots[j][None, :], pj)


def golden_minima(
    f: Callable[[np.ndarray], np.ndarray], lo: np.ndarray, hi: np.ndarray, steps: int = 90
) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section search on every bracket ``[lo_k, hi_k]`` at once: the least value seen and its time.

    90 steps shrink a bracket by 0.618^90, below 1e-18 of its width.
    """
    inv = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo.astype(float).copy(), hi.astype(float).copy()
    c, d = b - inv * (b - a), a + inv * (b - a)
    fc, fd = f(c), f(d)
    best_f, best_t = np.minimum(fc, fd), np.where(fc <= fd, c, d)
    for _ in range(steps):
        left = fc < fd  # the minimum lies in [a, d] (else in [c, b])
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        x = np.where(left, b - inv * (b - a), a + inv * (b - a))  # the one new point of each bracket
        fx = f(x)
        c, d, fc, fd = (
            np.where(left, x, d),
            np.where(left, c, x),
            np.where(left, fx, fd),
            np.where(left, fc, fx),
        )
        lower = fx < best_f
        best_f, best_t = np.where(lower, fx, best_f), np.where(lower, x, best_t)
    return best_f, best_t


def min_tether_distance(instance: Instance, plan: Plan, samples: int = 600) -> tuple[float, float]:
    """Least distance between any two tethers over ``[0, makespan]`` and a time where it occurs."""
    horizon = plan.end_time()
    grid = np.union1d(np.linspace(0.0, horizon, samples), np.concatenate([v.trajectory[:, 0] for v in plan.vehicles]))
    best = (np.inf, 0.0)
    for i in range(instance.m):
        for j in range(i + 1, instance.m):
            vi, vj = plan.vehicles[i], plan.vehicles[j]
            di, dj = instance.depots[i], instance.depots[j]

            def dist(t: float, vi=vi, vj=vj, di=di, dj=dj) -> float:
                return segment_distance(di, vi.position(t), dj, vj.position(t))

            values = sampled_distances(instance, plan, i, j, grid)
            slack = 1e-9 * max(1.0, float(values[np.isfinite(values)].max(initial=1.0)))
            left = np.concatenate([[np.inf], values[:-1]])
            right = np.concatenate([values[1:], [np.inf]])
            # a plateau (the closest points pinned at a depot) with round-off noise is no local
            # maximum: the distance can dip to a contact between its samples (a CI find)
            minima = np.flatnonzero((values <= left + slack) & (values <= right + slack))
            lo, hi = grid[np.maximum(minima - 1, 0)], grid[np.minimum(minima + 1, len(grid) - 1)]
            found, when = values[minima].copy(), grid[minima].copy()
            wide = np.flatnonzero(hi > lo)
            f, t = golden_minima(lambda ts, i=i, j=j: sampled_distances(instance, plan, i, j, ts), lo[wide], hi[wide])
            better = f < found[wide]
            found[wide[better]], when[wide[better]] = f[better], t[better]
            if len(found) == 0:
                continue
            k = int(np.argmin(found))
            cand = (float(found[k]), float(when[k]))
            if hi[k] > lo[k]:  # the winner once more with the scalar functions and Brent's method
                res = minimize_scalar(dist, bounds=(lo[k], hi[k]), method="bounded", options={"xatol": 1e-12})
                if res.fun < cand[0]:
                    cand = (float(res.fun), float(res.x))
            if cand[0] < best[0]:
                best = cand
    return best
