"""The flow bound: a search over trial makespans ``T``, each an edge LP with cuts (``models/flow_bound.md``).

At a trial ``T`` vehicle ``k`` may serve target ``i`` only if its round trip
``r^k_i = 2 cost^k(d_k, i) + s_i`` is at most ``T``.  If the optimum ``OPT`` is at most ``T``, an
optimal plan is feasible for that LP, so ``OPT >= v(T)``, the LP's value; otherwise ``OPT > T``.
Either way ``OPT >= min(T, v(T))``, and a weak-duality bound ``b(T) <= v(T)`` from any dual vector
(:mod:`.dual`, with any subset of the valid cuts) can stand in for ``v(T)``.  The LP is the same for
every ``T`` between two consecutive round trips ``r_j <= T < r_{j+1}``, so one solve at ``r_j``
proves ``min(r_{j+1}, b(r_j))``.  ``v`` does not grow with ``T``; the search bisects over the
``r_j`` above the round-trip bound for the last one with ``b(r_j) >= r_j``.  Converged, the result
is at least ``max(round trip, v(inf))`` (the min-max LP without restrictions: min-sum/m
generalised); stopped early it is the best ``min(r_{j+1}, b(r_j))`` proven so far, still valid.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import highspy
import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from .dual import dual_bound
from .model import FlowModel
from .result import FlowBound
from .separation import component_cuts, mincut_cuts

logger = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]

CUT_TOL = 1e-6  # a cut counts as violated beyond this
UNRESTRICTED_FIRST = 0.8  # start without restrictions when the cut-free LP reaches this share of the round trip


@dataclass
class _Clock:
    deadline: float
    rounds: int = 0

    def left(self) -> float:
        return self.deadline - time.perf_counter()


def reach_times(instance: Instance) -> FloatArray:
    """``r^k_i = 2 cost^k(d_k, i) + s_i``, shape ``(m, n)``: the shortest tour of ``k`` that serves ``i``."""
    dist = np.linalg.norm(instance.targets[None, :, :] - instance.depots[:, None, :], axis=2)
    return 2.0 * dist / instance.speed[:, None] + instance.service_time[None, :]


def flow_bound(instance: Instance, *, time_limit: float | None = 10.0, cut_tol: float = CUT_TOL) -> FlowBound:
    """The min-max edge LP bound with generalised subtour cuts, searched over trial makespans.

    Parameters
    ----------
    instance : Instance
        The instance (tethers ignored, so the bound holds for the tethered problem too).
    time_limit : float, optional
        Wall-clock budget; the bound proven by then is returned (valid at any stopping time).
    cut_tol : float
        Violation a cut needs to be added.

    Returns
    -------
    FlowBound
        The bound, at least the round trip.
    """
    start = time.perf_counter()
    clock = _Clock(math.inf if time_limit is None else start + time_limit)
    reach = reach_times(instance)
    round_trip = float(reach.min(axis=0).max())
    # the trial makespans: the round trips r^k_i from the round-trip bound up, then infinity (no restriction)
    steps = np.append(np.unique(reach[reach >= round_trip]), math.inf)
    model = FlowModel(instance)
    proven, limit, status = round_trip, math.inf, "converged"
    lo_idx, hi_idx = 0, len(steps) - 1  # v(r_lo) >= r_lo holds (or lo is the round trip); v(inf) < inf
    # Which end to start from only decides the speed.  When the LP without cuts and restrictions is
    # near the round trip already, the cuts are likely to lift the unrestricted LP above it
    # (min-sum/m dominates: few vehicles): solve that first, then search above its value.  Otherwise
    # (many vehicles) start at the round trip, whose LP value caps what any trial can prove.
    plain, outcome = _cut_loop(model, clock, stop_at=-math.inf, tol=cut_tol)
    trials = 1
    proven = max(proven, plain)  # no restriction: OPT >= the LP's bound directly
    unrestricted_first = outcome == "ok" and plain >= UNRESTRICTED_FIRST * round_trip
    if unrestricted_first:
        value, outcome = _cut_loop(model, clock, stop_at=math.inf, tol=cut_tol)
        proven = max(proven, value)
        lo_idx = max(0, int(np.searchsorted(steps, proven, side="right")) - 1)  # v(r_lo) >= v(inf) >= r_lo
    idx = (lo_idx + hi_idx) // 2 if unrestricted_first else 0
    pending = not unrestricted_first  # the first trial at the round trip, solved to the end
    while outcome == "ok" and (pending or hi_idx - lo_idx > 1):
        first, pending = pending, False
        trial, after = float(steps[idx]), float(steps[idx + 1])
        # a hair above T, so a plan of makespan exactly T (up to rounding) keeps its assignments
        model.restrict(reach, trial * (1.0 + 1e-9) + 1e-9)
        value, outcome = _cut_loop(model, clock, stop_at=math.inf if first else after, tol=cut_tol)
        trials += 1
        step = after if math.isinf(after) else (after - 1e-9) / (1.0 + 1e-9)  # the same LP below it
        proven = max(proven, min(step, value))  # OPT >= min(T, b(T)) for every T of this LP
        logger.info("flow trial %d: T = %.6f, LP bound %.6f (%s), proven %.6f", trials, trial, value, outcome, proven)
        if outcome != "ok":
            break
        if first:
            limit = value  # v(T) <= v(round trip) for every larger T: nothing beyond it can be proven
            hi_idx = min(hi_idx, int(np.searchsorted(steps, value, side="right")))
        elif value >= trial:
            lo_idx = idx
            if value < after:  # the cuts converged below the next step: every later trial fails
                hi_idx = idx + 1
        else:
            hi_idx = idx
        idx = (lo_idx + hi_idx) // 2
    if outcome != "ok":
        status = outcome
    return FlowBound(
        value=proven,
        round_trip=round_trip,
        status=status,
        limit=max(proven, limit),
        trials=trials,
        cuts=model.cuts,
        rounds=clock.rounds,
        runtime_s=time.perf_counter() - start,
    )


def _cut_loop(model: FlowModel, clock: _Clock, *, stop_at: float, tol: float) -> tuple[float, str]:
    """Solve, add violated cuts, repeat, until none is violated (``"ok"``), the bound reaches ``stop_at``
    (``"ok"``: more cuts only raise it), or the time runs out; returns the best weak-duality bound."""
    best = -math.inf
    while True:
        left = clock.left()
        if left <= 0:
            return best, "time_limit"
        # HiGHS's time limit counts its run time over all solves of this object
        model.h.setOptionValue("time_limit", float(model.h.getRunTime() + min(left, 1e9)))
        model.h.run()
        clock.rounds += 1
        solution = model.h.getSolution()
        if solution.dual_valid:
            best = max(best, dual_bound(model, np.asarray(solution.row_dual)))
        state = model.h.getModelStatus()
        if state != highspy.HighsModelStatus.kOptimal:
            return best, "time_limit" if clock.left() <= 0 else f"lp_{model.h.modelStatusToString(state)}"
        if best >= stop_at:
            return best, "ok"
        if not _separate(model, np.asarray(solution.col_value), tol):
            return best, "ok"


def _separate(model: FlowModel, x: FloatArray, tol: float) -> int:
    """Add the violated cuts of every vehicle: component cuts, or minimum cuts when there are none."""
    added = 0
    for separator in (component_cuts, mincut_cuts):
        for k in range(model.m):
            for inside, j in separator(model.edges, model.vehicle_x(x, k), tol):
                model.add_cut(k, inside, j)
                added += 1
        if added:
            return added
    return added
