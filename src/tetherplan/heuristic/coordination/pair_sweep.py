"""The conflict finder's sweep over the pairs to re-examine, in one compiled call.

:class:`.conflicts.ConflictFinder` sorts the pairs of vehicles into "cached answer" and
"to examine"; this kernel examines the latter in rank order, each only up to the
earliest conflict known so far, with the pair test of :mod:`.pair_kernel`, and writes
each answer into the finder's cache arrays, exactly as the Python loop it replaces did.
A pair's time grid (:func:`.pair_kernel.pair_grid`) is kept while both trajectories and
the plan's end stay the same, so a pair examined again further on (its cached answer
only said "clean up to the last bound") scans only the new intervals.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.typed import List
from numpy.typing import NDArray

from .pair_fast import grid_hit, pair_grid

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@njit(cache=True)
def empty_grids(pairs: int) -> List:  # pragma: no cover - compiled
    """A grid slot per pair (filled on first use); compiled, as appending from Python costs ~30 us a slot."""
    grids = List()
    for _ in range(pairs):
        grids.append((np.zeros(0), np.zeros((0, 3)), np.zeros((0, 3))))
    return grids


@njit(cache=True)
def sweep(
    flat: FloatArray,
    offsets: IntArray,
    versions: IntArray,
    depots: FloatArray,
    pair_i: IntArray,
    pair_j: IntArray,
    todo: IntArray,
    clean: FloatArray,
    horizon: float,
    clearance: float,
    tol: float,
    start: float,
    best_t: float,
    best_r: int,
    grids: List,
    grid_key: FloatArray,
    ver: IntArray,
    at_horizon: FloatArray,
    at_start: FloatArray,
    has: NDArray[np.bool_],
    hit_t: FloatArray,
    hit_d: FloatArray,
    hit_end: FloatArray,
    until_arr: FloatArray,
) -> tuple[float, int, int]:  # pragma: no cover - compiled
    """Examine the pairs ``todo`` (ascending ranks); returns the best ``(time, rank)`` and the tests run.

    ``flat[offsets[k]:offsets[k + 1]]`` is vehicle ``k``'s trajectory, ``versions[k]`` its
    version; ``clean[r]`` is how far pair ``r``'s intervals are known to be clean.  The
    cache arrays (``ver`` .. ``until_arr``) are updated for every pair examined.
    """
    tests = 0
    for q in range(todo.shape[0]):
        r = todo[q]
        until = best_t
        if clean[r] >= until:
            continue
        i, j = pair_i[r], pair_j[r]
        vi, vj = versions[i], versions[j]
        if not (grid_key[r, 0] == vi and grid_key[r, 1] == vj and grid_key[r, 2] == horizon):
            traj_i = flat[offsets[i] : offsets[i + 1]]
            traj_j = flat[offsets[j] : offsets[j + 1]]
            grids[r] = pair_grid(traj_i, traj_j, horizon)
            grid_key[r, 0], grid_key[r, 1], grid_key[r, 2] = vi, vj, horizon
        times, p_i, p_j = grids[r]
        found, t, dist, end = grid_hit(
            times, p_i, p_j, depots[i], depots[j], horizon, clearance, tol, start, clean[r], until
        )
        tests += 1
        ver[r, 0], ver[r, 1] = vi, vj
        at_horizon[r] = horizon
        at_start[r] = start
        has[r] = found
        until_arr[r] = until
        if found:
            hit_t[r], hit_d[r], hit_end[r] = t, dist, end
            if t < best_t or (t == best_t and r < best_r):
                best_t, best_r = t, r
    return best_t, best_r, tests


@njit(cache=True)
def near_pairs(
    times: FloatArray,
    low: FloatArray,
    high: FloatArray,
    offsets: IntArray,
    start: float,
    pair_i: IntArray,
    pair_j: IntArray,
    limit: float,
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], FloatArray, FloatArray]:  # pragma: no cover - compiled
    """The checker's mission-box filter (``mission_boxes`` from ``start`` on) for every pair at once.

    ``times``, ``low`` and ``high`` hold each vehicle's row times and suffix bounds
    (:class:`.tracks.Track`) one after the other.  Returns ``(near, unsure, lo, hi)``:
    ``near`` where the box gap is within ``limit``, ``unsure`` where the caller's
    ``np.linalg.norm`` could round to the other side, and the boxes.
    """
    m = offsets.shape[0] - 1
    lo, hi = np.empty((m, 3)), np.empty((m, 3))
    for k in range(m):
        a, b = offsets[k], offsets[k + 1]
        rows = b - a
        first = np.searchsorted(times[a:b], start, side="left")
        last = max(first - 1, 0) if first < rows else rows - 1
        lo[k], hi[k] = low[a + last], high[a + last]
    pairs = pair_i.shape[0]
    near = np.zeros(pairs, dtype=np.bool_)
    unsure = np.zeros(pairs, dtype=np.bool_)
    for r in range(pairs):
        i, j = pair_i[r], pair_j[r]
        gap2 = 0.0
        for c in range(3):
            g = max(0.0, max(lo[j, c] - hi[i, c], lo[i, c] - hi[j, c]))
            gap2 += g * g
        norm = np.sqrt(gap2)
        near[r] = norm <= limit
        unsure[r] = abs(norm - limit) <= 1e-9 * max(limit, norm)
    return near, unsure, lo, hi
