"""The continuous-time plan checker: the one place that decides whether a plan is valid.

It verifies coverage (every target in exactly one route), kinematics (start and
end at the depot, targets reached in route order, no leg faster than the
vehicle, service time spent), the reported makespan and, unless told not to,
that no two tethers meet or come closer than the clearance at any time in
``[0, makespan]``.

Crossings are found exactly: on every common time interval both vehicles fly
straight legs, so two tethers can only meet at a root of equation (7) (see
:mod:`tetherplan.geometry`); the segments are compared there.  Where the four
points stay coplanar for a while (for instance a vehicle resting at its depot,
whose tether is a point), and whenever the clearance is positive, the
distance is certified instead: it changes at most as fast as the sum of the two
vehicles' speeds on the interval (a point at fraction ``s`` of a tether moves
at ``s`` times its vehicle's speed), so bisection proves it stays above the
threshold or finds a time where it does not.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .errors import InstanceError, PlanError
from .geometry import coplanarity_times, segment_distance
from .instance import Instance
from .plan import Plan, VehiclePlan

FloatArray = NDArray[np.float64]
POS_TOL = 1e-6  # metres: how close a trajectory row must be to a target or depot


@dataclass(frozen=True)
class Violation:
    """The first thing found wrong with a plan.

    ``kind`` is one of ``coverage``, ``start``, ``end``, ``speed``, ``service``,
    ``makespan``, ``crossing`` and ``clearance``.
    """

    kind: str
    message: str
    vehicles: tuple[int, ...] = ()
    time: float | None = None

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class CheckResult:
    """Outcome of :func:`check_plan`."""

    ok: bool
    makespan: float
    violation: Violation | None = None
    tethers: bool = True

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        if self.ok:
            return f"ok makespan={self.makespan:.6f}"
        assert self.violation is not None
        return f"violation: {self.violation.message}"


def validate_plan(instance: Instance, plan: Plan) -> list[list[tuple[int, int]]]:
    """Check that ``plan`` fits ``instance`` structurally; raise :class:`PlanError` if not.

    Returns, per vehicle, the trajectory row spans ``(first, last)`` at which it
    stays at each routed target (the earliest spans long enough for service).
    Consecutive targets at one point may share a span: their services then
    add up within it.
    A trajectory that does not reach its route's targets in order disagrees
    with its route, which makes the plan malformed rather than infeasible.
    """
    if len(plan.vehicles) != instance.m:
        raise PlanError(f"the plan has {len(plan.vehicles)} vehicles but the instance has {instance.m}")
    spans = []
    for k, vehicle in enumerate(plan.vehicles):
        for i in vehicle.route:
            if not 0 <= i < instance.n:
                raise PlanError(f"vehicle {k}'s route names target {i}, but targets are 0..{instance.n - 1}")
        spans.append(_match_route(instance, k, vehicle))
    return spans


def _match_route(instance: Instance, k: int, vehicle: VehiclePlan) -> list[tuple[int, int]]:
    traj = vehicle.trajectory
    spans: list[tuple[int, int]] = []
    row = 0
    used = 0.0  # service already booked on the last span (consecutive targets at one point share a stay)
    for pos, target in enumerate(vehicle.route):
        same_point = bool(spans) and bool(
            np.linalg.norm(instance.targets[target] - instance.targets[vehicle.route[pos - 1]]) <= POS_TOL
        )
        if same_point:
            first, last = spans[-1]
            if traj[last, 0] - traj[first, 0] - used >= instance.service_time[target] - 1e-9:
                spans.append(spans[-1])  # served within the same stay, after the previous target
                used += float(instance.service_time[target])
                continue
            row = last + 1  # the stay is too short for both: look for a later one
        at = np.linalg.norm(traj[row:, 1:] - instance.targets[target], axis=1) <= POS_TOL
        found = None
        first_stay = None
        i = 0
        while i < len(at):
            if not at[i]:
                i += 1
                continue
            j = i
            while j + 1 < len(at) and at[j + 1]:
                j += 1
            first_stay = first_stay or (row + i, row + j)
            if traj[row + j, 0] - traj[row + i, 0] >= instance.service_time[target] - 1e-9:
                found = (row + i, row + j)
                break
            i = j + 1
        if found is None and first_stay is None and same_point:
            spans.append(spans[-1])  # no later stay: the shared one, too short (a service violation)
            row = spans[-1][1]
            used += float(instance.service_time[target])
            continue
        if found is None:
            if first_stay is None:
                raise PlanError(
                    f"route and trajectory disagree: vehicle {k}'s trajectory does not reach target {target} "
                    f"(position {pos} of its route) in route order"
                )
            found = first_stay  # reached, but too briefly: reported as a service violation
        spans.append(found)
        row = found[1]
        used = float(instance.service_time[target])
    return spans


def check_plan(instance: Instance, plan: Plan, *, tethers: bool = True) -> CheckResult:
    """Verify ``plan`` for ``instance`` in continuous time.

    Parameters
    ----------
    instance : Instance
    plan : Plan
    tethers : bool
        Also verify that tethers never meet or come closer than the clearance.

    Returns
    -------
    CheckResult
        ``ok`` with the makespan, or the first violation found.

    Raises
    ------
    PlanError
        If the plan does not fit the instance (vehicle count, target indices,
        trajectory disagreeing with its route).
    InstanceError
        If ``tethers`` is asked for on an instance whose depots coincide.
    """
    spans = validate_plan(instance, plan)
    makespan = plan.end_time()

    def fail(kind: str, message: str, vehicles: tuple[int, ...] = (), time: float | None = None) -> CheckResult:
        return CheckResult(False, makespan, Violation(kind, message, vehicles, time), tethers)

    owner: dict[int, int] = {}
    for k, vehicle in enumerate(plan.vehicles):
        for target in vehicle.route:
            if target in owner:
                who = "twice by vehicle" if owner[target] == k else f"by vehicles {owner[target]} and"
                return fail("coverage", f"target {target} is visited {who} {k}", (owner[target], k))
            owner[target] = k
    missing = sorted(set(range(instance.n)) - set(owner))
    if missing:
        return fail("coverage", f"target {missing[0]} is in no route ({len(missing)} targets unvisited)")

    for k, vehicle in enumerate(plan.vehicles):
        found = _kinematics(instance, k, vehicle, spans[k])
        if found is not None:
            return fail(found.kind, found.message, (k,), found.time)

    if abs(plan.makespan - makespan) > 1e-6 * max(1.0, makespan):
        return fail("makespan", f"reported makespan {plan.makespan:.6f} but the last vehicle is home at {makespan:.6f}")

    if tethers:
        if instance.shared_depot:
            raise InstanceError(
                f"instance '{instance.name}' has depots closer than {instance.depot_separation:g} m (a shared "
                "depot): "
                "tethers are meaningless, check with --no-tethers"
            )
        found = first_tether_violation(instance, plan)
        if found is not None:
            return CheckResult(False, makespan, found, tethers)
    return CheckResult(True, makespan, None, tethers)


def _kinematics(instance: Instance, k: int, vehicle: VehiclePlan, spans: list[tuple[int, int]]) -> Violation | None:
    traj = vehicle.trajectory
    depot = instance.depots[k]
    if np.linalg.norm(traj[0, 1:] - depot) > POS_TOL:
        return Violation("start", f"vehicle {k} does not start at its depot", (k,), 0.0)
    if np.linalg.norm(traj[-1, 1:] - depot) > POS_TOL:
        return Violation("end", f"vehicle {k} does not end at its depot", (k,), float(traj[-1, 0]))
    dt = np.diff(traj[:, 0])
    dist = np.linalg.norm(np.diff(traj[:, 1:], axis=0), axis=1)
    too_fast = dist > instance.speed[k] * dt * (1 + 1e-9) + 1e-9 * (1 + dist)
    if np.any(too_fast):
        row = int(np.argmax(too_fast))
        rate = dist[row] / dt[row] if dt[row] > 0 else float("inf")
        return Violation(
            "speed",
            f"vehicle {k} flies at {rate:.6g} m/s (speed {instance.speed[k]:g}) from t={traj[row, 0]:.6f}",
            (k,),
            float(traj[row, 0]),
        )
    pos = 0
    while pos < len(spans):
        # consecutive targets matched to one stay (they lie at one point) share its time
        end = pos
        while end + 1 < len(spans) and spans[end + 1] == spans[pos]:
            end += 1
        first, last = spans[pos]
        stay = traj[last, 0] - traj[first, 0]
        group = list(vehicle.route[pos : end + 1])
        need = float(sum(instance.service_time[t] for t in group))
        if stay < need - 1e-9:
            names = f"target {group[0]}, which needs" if len(group) == 1 else "targets " + ", ".join(map(str, group))
            names += "" if len(group) == 1 else ", which need"
            return Violation(
                "service",
                f"vehicle {k} stays {stay:.6g} s at {names} {need:g} s",
                (k,),
                float(traj[first, 0]),
            )
        pos = end + 1
    return None


def _positions(vehicle: VehiclePlan, times: FloatArray) -> FloatArray:
    traj = vehicle.trajectory
    # rows at one time share one place once kinematics pass; keep the last of each run
    keep = np.append(np.diff(traj[:, 0]) > 0, True)
    t = traj[keep, 0]
    return np.column_stack([np.interp(times, t, traj[keep, c]) for c in (1, 2, 3)])


def first_tether_violation(instance: Instance, plan: Plan, start: float = 0.0) -> Violation | None:
    """The earliest time two tethers meet or come closer than the clearance, or ``None``.

    Assumes the plan's kinematics are valid (see :func:`check_plan`).  Only times
    from ``start`` on are examined (planners that know the plan is clean before
    ``start`` skip re-checking it).
    """
    horizon = plan.end_time()
    scale = instance.scale
    tol = 1e-9 * scale
    best: Violation | None = None
    # whole-mission bounding boxes (from ``start`` on) rule out pairs that never come near
    boxes = mission_boxes(instance, plan, start)
    for i in range(instance.m):
        for j in range(i + 1, instance.m):
            (lo_i, hi_i), (lo_j, hi_j) = boxes[i], boxes[j]
            if np.linalg.norm(np.maximum(0.0, np.maximum(lo_j - hi_i, lo_i - hi_j))) > instance.clearance + tol:
                continue
            found = _pair_violation(instance, plan, i, j, horizon, tol, start)
            if found is not None and (best is None or found.time < best.time):  # type: ignore[operator]
                best = found
    return best


def mission_boxes(instance: Instance, plan: Plan, start: float = 0.0) -> list[tuple[FloatArray, FloatArray]]:
    """Per vehicle, the bounding box of its depot and of every place it is at from ``start`` on.

    Two vehicles whose boxes are farther apart than the clearance cannot meet after
    ``start`` (each tether lies in the box of its depot and its vehicle).
    """
    boxes = []
    for k, vehicle in enumerate(plan.vehicles):
        traj = vehicle.trajectory
        later = traj[:, 0] >= start
        last = max(int(np.argmax(later)) - 1, 0) if later.any() else len(traj) - 1
        pts = np.vstack([traj[last:, 1:], instance.depots[k]])
        boxes.append((pts.min(axis=0), pts.max(axis=0)))
    return boxes


@dataclass(frozen=True)
class PairHit:
    """The first violation of one pair of vehicles and the end of the interval it was found on."""

    violation: Violation
    interval_end: float


def first_pair_violation(
    instance: Instance,
    plan: Plan,
    i: int,
    j: int,
    start: float = 0.0,
    *,
    after: float = -np.inf,
    until: float = np.inf,
) -> PairHit | None:
    """What :func:`first_tether_violation` finds for the pair ``(i, j)`` alone (same arithmetic).

    The time intervals of the pair that end at or after ``start`` are examined in time
    order; the first one with a hit gives the result.  ``after`` and ``until`` skip the
    intervals that begin at or before ``after`` or after ``until`` (a caller that knows
    the first ones are clean, or that needs no hit later than ``until``).  Incremental
    planners cache the answer: while neither trajectory nor the plan's end changes, it
    holds for a later ``start`` as long as that does not exceed ``interval_end``.
    """
    return _pair_hit(instance, plan, i, j, plan.end_time(), 1e-9 * instance.scale, start, after, until)


def _pair_violation(
    instance: Instance, plan: Plan, i: int, j: int, horizon: float, tol: float, start: float = 0.0
) -> Violation | None:
    hit = _pair_hit(instance, plan, i, j, horizon, tol, start)
    return None if hit is None else hit.violation


def _pair_hit(
    instance: Instance,
    plan: Plan,
    i: int,
    j: int,
    horizon: float,
    tol: float,
    start: float = 0.0,
    after: float = -np.inf,
    until: float = np.inf,
) -> PairHit | None:
    vi, vj = plan.vehicles[i], plan.vehicles[j]
    times = np.union1d(vi.trajectory[:, 0], vj.trajectory[:, 0])
    times = np.union1d(times[times <= horizon], [0.0, horizon])
    pi, pj = _positions(vi, times), _positions(vj, times)
    d_i, d_j = instance.depots[i], instance.depots[j]
    clearance = instance.clearance
    min_width = 1e-12 * max(1.0, horizon)
    if len(times) == 1:  # nobody moves at all
        times = np.array([0.0, 0.0])
        pi, pj = np.repeat(pi, 2, axis=0), np.repeat(pj, 2, axis=0)
    # On an interval each tether stays inside the triangle (depot, start, end); where the
    # bounding boxes of the two triangles are farther apart than the clearance, the
    # tethers are too, so only the other intervals need the exact test.
    lo_i = np.minimum(np.minimum(pi[:-1], pi[1:]), d_i)
    hi_i = np.maximum(np.maximum(pi[:-1], pi[1:]), d_i)
    lo_j = np.minimum(np.minimum(pj[:-1], pj[1:]), d_j)
    hi_j = np.maximum(np.maximum(pj[:-1], pj[1:]), d_j)
    gap = np.linalg.norm(np.maximum(0.0, np.maximum(lo_j - hi_i, lo_i - hi_j)), axis=1)
    near = np.flatnonzero(
        (gap <= clearance + tol) & (times[1:] >= start) & (times[:-1] > after) & (times[:-1] <= until)
    )
    for s in near:
        t0, t1 = float(times[s]), float(times[s + 1])
        h = t1 - t0
        a_i, a_j = pi[s], pj[s]
        v_i = (pi[s + 1] - a_i) / h if h > 0 else np.zeros(3)
        v_j = (pj[s + 1] - a_j) / h if h > 0 else np.zeros(3)

        def dist(
            t: float, a_i: FloatArray = a_i, a_j: FloatArray = a_j, v_i: FloatArray = v_i, v_j: FloatArray = v_j
        ) -> float:
            return segment_distance(d_i, a_i + v_i * t, d_j, a_j + v_j * t)

        lipschitz = float(np.linalg.norm(v_i) + np.linalg.norm(v_j))
        hit: tuple[float, float] | None = None
        if clearance > 0:
            hit = _first_below(dist, h, lipschitz, clearance - tol, min_width)
        else:
            roots = coplanarity_times(d_i, a_i, v_i, d_j, a_j, v_j, h)
            if roots is None:  # coplanar throughout: certify instead
                hit = _first_below(dist, h, lipschitz, tol, min_width)
            else:
                for r in roots:
                    dr = dist(r)
                    if dr <= tol:
                        hit = (r, dr)
                        break
        if hit is not None:
            return PairHit(tether_violation(instance, i, j, t0 + hit[0], hit[1]), t1)
    return None


def tether_violation(instance: Instance, i: int, j: int, t: float, distance: float) -> Violation:
    """The violation of tethers ``i`` and ``j`` found at time ``t``, ``distance`` apart."""
    if instance.clearance > 0:
        msg = (
            f"tethers of vehicles {i} and {j} are {distance:.6g} m apart, "
            f"less than the clearance {instance.clearance:g} m, at t={t:.6f}"
        )
        return Violation("clearance", msg, (i, j), t)
    return Violation("crossing", f"tethers of vehicles {i} and {j} cross at t={t:.6f}", (i, j), t)


def _first_below(
    dist: Callable[[float], float], h: float, lipschitz: float, threshold: float, min_width: float
) -> tuple[float, float] | None:
    """Earliest-first bisection for a time in ``[0, h]`` where ``dist`` drops below ``threshold``.

    An interval is discarded once ``dist(mid) - lipschitz * width / 2 >= threshold``
    proves it safe, or once it is narrower than ``min_width``.
    """
    stack = [(0.0, h)]
    found: tuple[float, float] | None = None
    while stack:
        a, b = stack.pop()
        mid = 0.5 * (a + b)
        dm = dist(mid)
        if dm < threshold:
            # everything still on the stack lies later: look only for an earlier time
            found, stack = (mid, dm), [(a, mid)]
            continue
        if dm - lipschitz * (b - a) / 2 >= threshold or b - a <= min_width:
            continue
        stack.append((mid, b))
        stack.append((a, mid))
    return found
