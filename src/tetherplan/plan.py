"""Plans: one route and one piecewise-linear trajectory per vehicle.

A trajectory is an array of rows ``[t, x, y, z]``: it starts at the vehicle's
depot at ``t = 0``, times never decrease, the vehicle moves in a straight line at
constant velocity between consecutive rows, and waiting is two rows at the same
place.  After its last row a vehicle stays where it is (home).  Whether a plan
fits its instance and is tangle-free is decided by :mod:`tetherplan.check`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import PlanError
from .instance import Instance

FloatArray = NDArray[np.float64]
PLAN_FORMAT = "tetherplan.plan/1"


@dataclass(frozen=True, eq=False)
class VehiclePlan:
    """The route and trajectory of one vehicle.

    Parameters
    ----------
    route : sequence of int
        Target indices in visiting order.
    trajectory : array_like, shape (K, 4)
        Rows ``[t, x, y, z]``; ``t[0] == 0`` and ``t`` non-decreasing.
    """

    route: tuple[int, ...]
    trajectory: FloatArray

    def __post_init__(self) -> None:
        try:
            route = tuple(int(i) for i in self.route)
        except (TypeError, ValueError):
            raise PlanError("a route must be a list of target indices") from None
        if any(isinstance(i, float) and not float(i).is_integer() for i in self.route):
            raise PlanError("a route must hold integer target indices")
        try:
            traj = np.array(self.trajectory, dtype=float)
        except (TypeError, ValueError):
            raise PlanError("a trajectory must be a list of [t, x, y, z] rows") from None
        if traj.ndim != 2 or traj.shape[1] != 4 or len(traj) == 0:
            raise PlanError(f"a trajectory must be a non-empty list of [t, x, y, z] rows, got shape {traj.shape}")
        if not np.all(np.isfinite(traj)):
            raise PlanError("a trajectory holds a non-finite value (NaN or infinity)")
        if traj[0, 0] != 0.0:
            raise PlanError(f"a trajectory must start at t = 0, not t = {traj[0, 0]:g}")
        steps = np.diff(traj[:, 0])
        if np.any(steps < 0):
            row = int(np.argmax(steps < 0)) + 1
            raise PlanError(f"time goes backwards in a trajectory at row {row} (t = {traj[row, 0]:g})")
        traj.setflags(write=False)
        object.__setattr__(self, "route", route)
        object.__setattr__(self, "trajectory", traj)

    @property
    def end_time(self) -> float:
        """Time of the last row (the return home)."""
        return float(self.trajectory[-1, 0])

    def position(self, t: float) -> FloatArray:
        """Position at time ``t`` (held at the ends outside the trajectory's span)."""
        traj = self.trajectory
        times = traj[:, 0]
        if t <= times[0]:
            return traj[0, 1:].copy()
        if t >= times[-1]:
            return traj[-1, 1:].copy()
        # the last row with time <= t, so that a zero-length (instant) row is skipped
        i = int(np.searchsorted(times, t, side="right")) - 1
        t0, t1 = times[i], times[i + 1]
        w = (t - t0) / (t1 - t0)
        return traj[i, 1:] + w * (traj[i + 1, 1:] - traj[i, 1:])

    def to_dict(self) -> dict[str, Any]:
        return {"route": list(self.route), "trajectory": self.trajectory.tolist()}


@dataclass(frozen=True, eq=False)
class Plan:
    """A plan for every vehicle of an instance.

    Parameters
    ----------
    vehicles : sequence of VehiclePlan
        One per depot, in the instance's order.
    instance_name : str
        Name of the instance the plan is for (the JSON key ``"instance"``).
    method : str
        Name of the method that made it.
    makespan : float, optional
        Reported makespan; computed from the trajectories when omitted.
    stats : dict
        Method statistics (JSON-serialisable), e.g. ``runtime_s``.
    """

    vehicles: tuple[VehiclePlan, ...]
    instance_name: str = "instance"
    method: str = "unknown"
    makespan: float = float("nan")
    stats: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        vehicles = tuple(self.vehicles)
        if not vehicles:
            raise PlanError("a plan must have at least one vehicle")
        object.__setattr__(self, "vehicles", vehicles)
        try:
            makespan = float(self.makespan)
        except (TypeError, ValueError):
            raise PlanError("makespan must be a number") from None
        if np.isnan(makespan):
            makespan = max(v.end_time for v in vehicles)
        if not np.isfinite(makespan):
            raise PlanError("makespan must be finite")
        object.__setattr__(self, "makespan", makespan)
        object.__setattr__(self, "stats", dict(self.stats))

    @property
    def routes(self) -> list[list[int]]:
        """The route of every vehicle."""
        return [list(v.route) for v in self.vehicles]

    def end_time(self) -> float:
        """Largest end time of the trajectories (what the makespan must equal)."""
        return max(v.end_time for v in self.vehicles)

    def with_stats(self, **stats: Any) -> Plan:
        """A copy with ``stats`` updated."""
        return Plan(self.vehicles, self.instance_name, self.method, self.makespan, {**self.stats, **stats})

    def summary(self) -> str:
        """A few lines: method, makespan and each vehicle's targets and end time."""
        lines = [f"plan for {self.instance_name} by {self.method}: makespan {self.makespan:.4f} s"]
        for k, v in enumerate(self.vehicles):
            lines.append(f"  vehicle {k}: {len(v.route)} targets, home at {v.end_time:.4f} s")
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (see the README's plan format)."""
        return {
            "format": PLAN_FORMAT,
            "instance": self.instance_name,
            "method": self.method,
            "makespan": self.makespan,
            "vehicles": [v.to_dict() for v in self.vehicles],
            "stats": self.stats,
        }

    @classmethod
    def from_dict(cls, data: Any) -> Plan:
        """Build a plan from its JSON form."""
        if not isinstance(data, dict):
            raise PlanError("a plan must be a JSON object")
        if data.get("format") != PLAN_FORMAT:
            raise PlanError(f"not a plan: 'format' must be '{PLAN_FORMAT}'")
        vehicles = data.get("vehicles")
        if not isinstance(vehicles, list) or not all(isinstance(v, dict) for v in vehicles):
            raise PlanError("a plan's 'vehicles' must be a list of objects")
        for v in vehicles:
            if "route" not in v or "trajectory" not in v:
                raise PlanError("every vehicle of a plan needs a 'route' and a 'trajectory'")
            if not isinstance(v["route"], list):
                raise PlanError("a route must be a list of target indices")
        stats = data.get("stats", {})
        if not isinstance(stats, dict):
            raise PlanError("a plan's 'stats' must be an object")
        return cls(
            vehicles=tuple(VehiclePlan(tuple(v["route"]), v["trajectory"]) for v in vehicles),
            instance_name=str(data.get("instance", "instance")),
            method=str(data.get("method", "unknown")),
            makespan=data.get("makespan", float("nan")),
            stats=stats,
        )

    @classmethod
    def from_routes(
        cls,
        instance: Instance,
        routes: Sequence[Sequence[int]],
        waits: Sequence[Sequence[float]] | None = None,
        *,
        method: str = "unknown",
        stats: dict[str, Any] | None = None,
    ) -> Plan:
        """Build the trajectories of routes flown at full speed with optional waits.

        Parameters
        ----------
        instance : Instance
        routes : sequence of sequence of int
            One route per vehicle.
        waits : sequence of sequence of float, optional
            ``waits[k][i]`` is how long vehicle ``k`` waits before its leg ``i``: index 0
            at the depot before departure, index ``i`` at its ``i``-th target after
            service.  Length ``len(routes[k]) + 1`` (the last entry is unused).
        """
        if len(routes) != instance.m:
            raise PlanError(f"{len(routes)} routes given for {instance.m} vehicles")
        vehicles = []
        for k, route in enumerate(routes):
            route = [int(i) for i in route]
            w = list(waits[k]) if waits is not None else [0.0] * (len(route) + 1)
            if len(w) < len(route):
                raise PlanError(f"vehicle {k} has {len(route)} targets but {len(w)} waits")
            vehicles.append(VehiclePlan(tuple(route), route_trajectory(instance, k, route, w)))
        return cls(tuple(vehicles), instance.name, method, stats=stats or {})


def route_trajectory(instance: Instance, k: int, route: list[int], waits: list[float]) -> FloatArray:
    """Rows ``[t, x, y, z]`` of vehicle ``k`` flying ``route`` at full speed, waiting ``waits[i]``
    before leg ``i`` (what :meth:`Plan.from_routes` builds, for callers that cache trajectories)."""
    depot = instance.depots[k]
    rows: list[ArrayLike] = [[0.0, *depot]]
    if not route:
        return np.array(rows, dtype=float)
    t = 0.0
    here = depot
    stops = [*route, None]
    for i, nxt in enumerate(stops):
        hold = (float(instance.service_time[route[i - 1]]) if i > 0 else 0.0) + max(
            0.0, float(waits[i]) if i < len(waits) else 0.0
        )
        if hold > 0:
            t += hold
            rows.append([t, *here])
        goal = depot if nxt is None else instance.targets[nxt]
        t += float(np.linalg.norm(goal - here)) / float(instance.speed[k])
        rows.append([t, *goal])
        here = goal
    return np.array(rows, dtype=float)
