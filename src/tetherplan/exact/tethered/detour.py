"""Full-speed flights of one assignment with other visiting orders and detours (upper bounds only).

Waits cannot resolve every tangle of a route set: when a leg's cable plane contains the upper
part of another vehicle's tether for nearly all of that vehicle's tour, the leg can be flown
only while the other vehicle is almost home.  A vehicle with slack can instead fly the leg
through a *via point*, a corner that moves its tether's sweep out of the other's way
(``models/tethered_bracket.md``, "Detours").  :func:`detour_plan` searches, for one route set,
the visiting orders of each vehicle whose tour still fits in the route set's makespan (either
way round), and then one via point on the leg that meets the first tangle, within what the
vehicle's slack allows.  The plans stay within the route set's makespan, so a plan found settles
it; every plan is checked with tethers.  A deterministic budget of checks bounds the work.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ...check import check_plan
from ...instance import Instance
from ...plan import Plan, VehiclePlan
from .routesets import RouteSet

FloatArray = NDArray[np.float64]
MAX_PERMUTED = 7  # targets of a vehicle whose orders are all enumerated (7! = 5040)
ORDERS = 16  # orders kept per vehicle, shortest first
RHO = (1.0, 0.85, 0.7, 0.5)  # via points: fractions of the ellipsoid allowed by the slack
PHI = 9  # angles along the leg
PSI = 24  # directions around it
SAMPLES = 8  # instants of the other vehicle's tether that rank the via points
PER_LEG = 60  # via points checked per tangled leg, best ranked first
LIMIT_TOL = 1e-12  # relative: round-off of a flight's end time against the limit


@dataclass(frozen=True)
class Flight:
    """One vehicle's stops in order at full speed ``speed``, holding ``hold[s]`` at stop ``s`` (its service)."""

    points: tuple[tuple[float, float, float], ...]
    hold: tuple[float, ...]
    speed: float

    def with_via(self, leg: int, via: FloatArray) -> Flight:
        """The flight through ``via`` between stops ``leg`` and ``leg + 1``."""
        pts = (*self.points[: leg + 1], (float(via[0]), float(via[1]), float(via[2])), *self.points[leg + 1 :])
        return Flight(pts, (*self.hold[: leg + 1], 0.0, *self.hold[leg + 1 :]), self.speed)

    @cached_property
    def rows(self) -> FloatArray:
        """Trajectory rows ``[t, x, y, z]``."""
        pts = np.asarray(self.points, dtype=float)
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1) / self.speed
        rows, t = [[0.0, *pts[0]]], 0.0
        for s in range(1, len(pts)):
            t += float(steps[s - 1])
            rows.append([t, *pts[s]])
            if self.hold[s] > 0:
                t += self.hold[s]
                rows.append([t, *pts[s]])
        return np.array(rows, dtype=float)

    @property
    def end(self) -> float:
        return float(self.rows[-1, 0])

    def leg_window(self, t: float) -> tuple[int, float, float]:
        """The leg flown at time ``t`` (its first stop) and when it is flown; leg -1 while holding."""
        row, rows = 0, self.rows
        for s in range(1, len(self.points)):
            depart, arrive = float(rows[row, 0]), float(rows[row + 1, 0])
            if depart <= t <= arrive:
                return s - 1, depart, arrive
            row += 2 if self.hold[s] > 0 else 1  # the arrival row, and the end of the hold
        return -1, 0.0, 0.0


def route_flight(instance: Instance, k: int, route: Sequence[int]) -> Flight:
    """Vehicle ``k`` from its depot through ``route`` and back, straight legs."""
    depot = tuple(float(c) for c in instance.depots[k])
    stops = [depot, *(tuple(float(c) for c in instance.targets[i]) for i in route), depot]
    hold = (0.0, *(float(instance.service_time[i]) for i in route), 0.0)
    return Flight(tuple(stops), hold, float(instance.speed[k]))  # type: ignore[arg-type]


def orders_within(instance: Instance, k: int, route: Sequence[int], limit: float) -> list[tuple[int, ...]]:
    """Visiting orders of ``route``'s targets whose tour time is at most ``limit``, shortest first.

    Every order is enumerated up to :data:`MAX_PERMUTED` targets (a route and its reverse both
    count); beyond, only the route and its reverse.  At most :data:`ORDERS` are kept.
    """
    route = tuple(int(i) for i in route)
    pool = itertools.permutations(route) if len(route) <= MAX_PERMUTED else iter((route, route[::-1]))
    timed = sorted((instance.tour_time(k, list(o)), o) for o in pool)
    return [o for tau, o in timed if tau <= limit][:ORDERS]


def via_points(a: FloatArray, b: FloatArray, extra: float) -> list[FloatArray]:
    """Points ``x`` with ``|a - x| + |x - b| <= |a - b| + extra``, below the surface, widest first.

    They lie on the ellipsoid of revolution with foci ``a`` and ``b`` (and shrunk copies of it):
    any of them as a corner between ``a`` and ``b`` lengthens the leg by at most ``extra``.
    """
    axis = b - a
    c = float(np.linalg.norm(axis)) / 2
    if c == 0 or extra <= 0:
        return []
    u = axis / (2 * c)
    e1 = np.cross(u, [0.0, 0.0, 1.0]) if abs(u[2]) < 0.9 else np.cross(u, [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(u, e1)
    big = c + extra / 2
    small = float(np.sqrt(big**2 - c**2))
    mid = (a + b) / 2
    out = []
    for rho in RHO:
        for phi in np.linspace(0, np.pi, PHI + 2)[1:-1]:
            for psi in np.linspace(0, 2 * np.pi, PSI, endpoint=False):
                off = np.cos(phi) * big * u + np.sin(phi) * small * (np.cos(psi) * e1 + np.sin(psi) * e2)
                x = mid + rho * off
                if x[2] <= 0:
                    out.append(x)
    return out


def detour_plan(instance: Instance, rs: RouteSet, limit: float, max_checks: int) -> Plan | None:
    """A checked plan of ``rs``'s assignment with makespan at most ``limit``, or ``None``.

    Orders: every vehicle in turn flies each of its orders within ``limit`` while the others fly
    their route of ``rs``, in every orientation.  A flight that tangles gets one via point on the
    leg either vehicle of the first tangle flies then, within that vehicle's slack.  At most
    ``max_checks`` plans are checked.
    """
    m = instance.m
    orders = [orders_within(instance, k, rs.routes[k], limit) for k in range(m)]
    base = [(tuple(r), tuple(r)[::-1]) if len(r) > 1 else (tuple(r),) for r in rs.routes]
    checks = 0
    for v in range(m):
        for order in orders[v]:
            others = [base[k] if k != v else (order,) for k in range(m)]
            for routes in itertools.product(*others):
                flights = [route_flight(instance, k, r) for k, r in enumerate(routes)]
                found, checks = _repair(instance, routes, flights, limit, max_checks, checks)
                if found is not None or checks >= max_checks:
                    return found
    return None


def _plan(instance: Instance, routes: Sequence[Sequence[int]], flights: Sequence[Flight]) -> Plan:
    vehicles = tuple(VehiclePlan(tuple(r), f.rows) for r, f in zip(routes, flights, strict=True))
    return Plan(vehicles, instance.name, "bracket-detour")


def _repair(
    instance: Instance,
    routes: Sequence[Sequence[int]],
    flights: list[Flight],
    limit: float,
    max_checks: int,
    checks: int,
) -> tuple[Plan | None, int]:
    """The flights checked as they are, then with one via point at their first tangle."""
    plan = _plan(instance, routes, flights)
    result = check_plan(instance, plan, tethers=True)
    checks += 1
    if result.ok:
        return plan, checks
    bad = result.violation
    if bad is None or bad.time is None or len(bad.vehicles) != 2:
        return None, checks
    for k in bad.vehicles:
        leg, depart, arrive = flights[k].leg_window(float(bad.time))
        if leg < 0:
            continue
        other = bad.vehicles[1] if bad.vehicles[0] == k else bad.vehicles[0]
        extra = (limit - flights[k].end) * flights[k].speed
        a, b = (np.asarray(flights[k].points[s], dtype=float) for s in (leg, leg + 1))
        ends = _tethers(flights[other].rows, (depart, arrive))
        for via in _ranked(instance.depots[k], a, b, via_points(a, b, extra), ends, instance.depots[other])[:PER_LEG]:
            if checks >= max_checks:
                return None, checks
            trial = list(flights)
            trial[k] = flights[k].with_via(leg, via)
            if trial[k].end > limit * (1 + LIMIT_TOL):
                continue
            candidate = _plan(instance, routes, trial)
            checks += 1
            if check_plan(instance, candidate, tethers=True).ok:
                return candidate, checks
    return None, checks


def _tethers(rows: FloatArray, window: tuple[float, float]) -> FloatArray:
    """A vehicle's positions (its tether's lower end) at :data:`SAMPLES` instants of ``window``."""
    times = np.linspace(window[0], window[1], SAMPLES)
    return np.stack([np.interp(times, rows[:, 0], rows[:, c]) for c in (1, 2, 3)], axis=1)


def _ranked(
    depot: FloatArray, a: FloatArray, b: FloatArray, vias: list[FloatArray], ends: FloatArray, top: FloatArray
) -> list[FloatArray]:
    """The ``vias`` for which no sampled tether ``[top, end]`` pierces the cable planes of
    ``a -> x -> b`` (of the vehicle at ``depot``), farthest from them first.  A heuristic
    choice only: every plan is checked."""
    if not vias:
        return []
    x = np.asarray(vias)
    pierced = np.zeros(len(x), dtype=np.int64)
    for p, q in ((a, None), (None, b)):
        v0 = np.broadcast_to(depot, x.shape)
        v1 = x if p is None else np.broadcast_to(p, x.shape)
        v2 = x if q is None else np.broadcast_to(q, x.shape)
        for end in ends:
            pierced += _pierces(top, end, v0, v1, v2)
    gap = np.min([_point_segment(x, top, end) for end in ends], axis=0)
    order = np.lexsort((-gap, pierced))
    return [vias[i] for i in order if pierced[i] == 0]


def _pierces(p0: FloatArray, p1: FloatArray, v0: FloatArray, v1: FloatArray, v2: FloatArray) -> NDArray[np.bool_]:
    """Whether the segment ``p0 p1`` passes through each triangle ``(v0, v1, v2)`` (Moeller-Trumbore)."""
    d = p1 - p0
    e1, e2 = v1 - v0, v2 - v0
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = p0 - v0
    u = inv * np.einsum("ij,ij->i", s, h)
    qv = np.cross(s, e1)
    w = inv * (qv @ d)
    t = inv * np.einsum("ij,ij->i", e2, qv)
    return ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (t >= 0) & (t <= 1)


def _point_segment(x: FloatArray, p: FloatArray, q: FloatArray) -> FloatArray:
    """Distances of the points ``x`` to the segment ``p q``."""
    d = q - p
    t = np.clip(((x - p) @ d) / max(float(d @ d), 1e-300), 0.0, 1.0)
    return np.linalg.norm(x - (p + t[:, None] * d), axis=1)
