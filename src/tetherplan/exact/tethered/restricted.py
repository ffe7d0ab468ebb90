"""Tangle-free schedules of one route set: flown at full speed, or the time-indexed MILP restricted to it.

Both give *upper* bounds only (``models/tethered_bracket.md``): :func:`full_speed_plan` tries the
route set with no waits (every orientation of every route), which, when it passes the checker,
is a tangle-free plan whose makespan is the route set's MDTSP makespan, the least possible;
:func:`restricted_plan` solves the time-indexed MILP of ``models/tethered.md`` with each vehicle's
arcs restricted to its own targets (``fixed=False``: any order; ``True``: its route, either way
round), under the region or the swept rule, re-times the schedule and checks the plan.  The MILP
is discretised and conservative, so "no plan" proves nothing about the route set.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...check import check_plan
from ...geometry import triangle_distance
from ...instance import Instance
from ...plan import Plan
from ..solvers import milp_solver, solve_milp
from .finish import final_plan, set_start
from .grid import TimeGrid, make_grid, step_count
from .model import build_model
from .prepare import check_rule, clash, min_steps
from .regions import CONFLICT_TOL, ConflictTable, leg_region, region_triangles, segment_region
from .result import SoundnessError
from .schedule import decode, schedule_steps, sequential_grid_schedule, variable_values
from .swept import swept_table

LIGHT_PRESOLVE = 2  # HiGHS presolve_mode, as in exact/tethered/solve.py
MIN_SOLVE_S = 0.1  # seconds HiGHS gets at least, however long the building took


@dataclass(frozen=True)
class RestrictedGrid(TimeGrid):
    """A time grid whose vehicles may use only the arcs in ``allowed[k]`` (model nodes, see :mod:`.grid`)."""

    allowed: tuple[frozenset[tuple[int, int]], ...] = ()

    def arcs(self, k: int) -> list[tuple[int, int]]:
        """The travel arcs of vehicle ``k`` that the restriction keeps."""
        return [arc for arc in super().arcs(k) if arc in self.allowed[k]]

    def starts(self, k: int, a: int, b: int) -> range:
        """Steps at which the arc ``a -> b`` can start: none if the restriction drops it."""
        return super().starts(k, a, b) if (a, b) in self.allowed[k] else range(0)


def allowed_arcs(n: int, route: Sequence[int], *, fixed: bool) -> frozenset[tuple[int, int]]:
    """Model arcs of one vehicle: among its targets (``fixed=False``) or along its route either way."""
    o, h = n, n + 1
    if not route:
        return frozenset()
    if fixed:
        chains = ([o, *route, h], [o, *reversed(route), h])
        return frozenset(arc for c in chains for arc in zip(c[:-1], c[1:], strict=True))
    own = set(route)
    arcs = {(o, i) for i in own} | {(i, h) for i in own}
    return frozenset(arcs | {(i, j) for i in own for j in own if i != j})


def own_regions(n: int, route: Sequence[int]) -> list[int]:
    """Regions a vehicle restricted to the targets of ``route`` can occupy: rest point, segments, triangles."""
    own = sorted(set(route))
    return [0, *(segment_region(i) for i in own), *(leg_region(n, i, j) for i in own for j in own if i < j)]


def restricted_table(instance: Instance, routes: Sequence[Sequence[int]]) -> ConflictTable:
    """The conflict table of :func:`~tetherplan.exact.tethered.regions.conflict_table` on the regions
    each vehicle can occupy under the restriction to its own targets; every other entry is
    "no conflict" (distance ``inf``), harmless since the restricted model never occupies those regions.
    """
    n, m = instance.n, instance.m
    threshold = instance.clearance + CONFLICT_TOL * instance.scale
    tris = [region_triangles(instance, k) for k in range(m)]
    used = [own_regions(n, r) for r in routes]
    size = tris[0].shape[0]
    pairs, dists = {}, {}
    for k in range(m):
        for j in range(k + 1, m):
            dist = np.full((size, size), np.inf)
            for r in used[k]:
                for q in used[j]:
                    a, b = tris[k][r], tris[j][q]
                    if np.all(a.min(axis=0) - b.max(axis=0) <= threshold) and np.all(
                        b.min(axis=0) - a.max(axis=0) <= threshold
                    ):
                        dist[r, q] = triangle_distance(a, b)
            pairs[(k, j)] = dist <= threshold
            dists[(k, j)] = dist
    return ConflictTable(pairs, dists, threshold)


def full_speed_plan(instance: Instance, routes: Sequence[Sequence[int]]) -> Plan | None:
    """The route set flown with no waits in the first orientation that is tangle-free, else ``None``.

    Reversing a route keeps its tour time but not its tethers' sweep, so all ``2^m'`` orientations
    (``m'`` routes of two or more targets) are tried; the makespan is the route set's MDTSP makespan.
    """
    choices = [(list(r), list(reversed(r))) if len(r) > 1 else (list(r),) for r in routes]
    for oriented in itertools.product(*choices):
        plan = Plan.from_routes(instance, [list(r) for r in oriented], method="bracket")
        if check_plan(instance, plan, tethers=True).ok:
            return plan
    return None


def restricted_plan(
    instance: Instance,
    table: ConflictTable,
    routes: Sequence[Sequence[int]],
    *,
    time_step: float,
    horizon: float,
    lower: float,
    time_limit: float | None,
    fixed: bool = False,
    rule: str = "region",
    seed: int = 0,
) -> tuple[Plan | None, dict[str, Any]]:
    """The re-timed, checked plan of the MILP restricted to ``routes`` (or ``None``) and statistics.

    ``time_limit`` (s) covers building the model and solving it (not the re-timing and the check).
    The model's horizon is ``horizon`` (s) plus one step per leg of the longest route, so that
    every route fits on the grid on its own (each leg is rounded up by less than a step); ``lower``
    is a valid lower bound on the makespan of every plan of these routes (their MDTSP makespan):
    the cut ``Z >= ceil(lower / delta)``
    (``models/tethered.md``, "Cutting with a valid lower bound").

    Raises
    ------
    SoundnessError
        If the solver's schedule breaks the conflict rule or its plan fails the checker.
    """
    began = time.perf_counter()
    n = instance.n
    # one rounded-up step per leg more than the horizon: every route fits on its own (see the module doc)
    slack = max(len(r) + 1 for r in routes)
    base = make_grid(instance, time_step, step_count(horizon, time_step) + slack)
    allowed = tuple(allowed_arcs(n, r, fixed=fixed) for r in routes)
    grid = RestrictedGrid(base.delta, base.horizon, base.duration, allowed)
    check_rule(rule)
    swept = swept_table(instance, grid, table) if rule == "swept" else None  # pieces of the allowed arcs only
    model = build_model(instance, grid, table, min_steps=min_steps(lower, time_step), swept=swept)
    opt = milp_solver("highs")
    options: dict[str, Any] = {"random_seed": int(seed), "mip_abs_gap": 1 - 1e-6, "presolve_mode": LIGHT_PRESOLVE}
    start = sequential_grid_schedule(grid, routes)
    info: dict[str, Any] = {"horizon_steps": grid.horizon, "binaries": len(model.x), "warm": "none"}
    if schedule_steps(grid, start) <= grid.horizon and clash(grid, table, swept, start) is None:
        info["warm"] = "sequential" if set_start(opt, model, variable_values(model, start)) else "rejected"
    if time_limit is not None:  # the limit covers the building too
        time_limit = max(MIN_SOLVE_S, time_limit - (time.perf_counter() - began))
    res = solve_milp(opt, model, time_limit=time_limit, threads=None, rel_gap=1e-6, options=options)
    info["termination"] = res.termination_condition.name
    if res.incumbent_objective is None:
        return None, info
    res.solution_loader.load_vars()
    sched = decode(model)
    found = clash(grid, table, swept, sched)
    if found is not None:
        raise SoundnessError(f"the restricted MILP's schedule occupies conflicting regions {found}")
    info["model_makespan"] = time_step * schedule_steps(grid, sched)
    plan, info["grid_plan_makespan"] = final_plan(instance, grid, table, swept, sched, True, {})
    return plan, info
