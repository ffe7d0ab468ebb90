"""The problem instance: depots, targets, speeds, service times and clearance.

An :class:`Instance` is immutable: its arrays are read-only copies, and the
constructor checks shapes, finiteness and signs so that every later layer can
trust them.  Travel times are Euclidean distance divided by the vehicle's speed
(paper, Section 2: symmetric, metric costs ``cost^k_ij``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InstanceError

FloatArray = NDArray[np.float64]

# Limits of a sane instance (README, "Instance format").  Coordinates beyond MAX_COORDINATE
# (10,000 km) make squared distances lose every digit the checker's 1e-9 tolerance needs, and
# 1e308 overflows them outright; speeds and service times are kept where travel times stay finite.
MAX_COORDINATE = 1e7  # metres
SPEED_RANGE = (1e-6, 1e6)  # m/s
MAX_SERVICE_TIME = 1e9  # s
# Distinct depots closer than this fraction of the instance's scale count as one shared depot:
# tethers anchored millimetres apart are not a planning problem, and the checker's certified
# bisection needs time inversely proportional to their distance (1e-10 m took minutes).
DEPOT_SEPARATION = 1e-3


def _points(value: ArrayLike, what: str) -> FloatArray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InstanceError(f"{what} must be a list of [x, y, z] numbers") from None
    if arr.size == 0:
        return np.zeros((0, 3))
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise InstanceError(f"{what} must be a list of [x, y, z] points, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InstanceError(f"{what} contain a non-finite coordinate (NaN or infinity)")
    if np.abs(arr).max() > MAX_COORDINATE:
        raise InstanceError(
            f"{what} contain the coordinate {np.abs(arr).max():g}, beyond the supported range "
            f"|x| <= {MAX_COORDINATE:g} m"
        )
    return arr


def _per_item(value: ArrayLike, count: int, what: str, owner: str, *, positive: bool) -> FloatArray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InstanceError(f"{what} must be a number or a list of numbers") from None
    if arr.ndim == 0:
        arr = np.full(count, float(arr))
    if arr.shape != (count,):
        raise InstanceError(f"{what} must be one number or one per {owner} ({count}), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InstanceError(f"{what} must be finite")
    if positive and np.any(arr <= 0):
        raise InstanceError(f"{what} must be positive, got {arr.min():g}")
    if not positive and np.any(arr < 0):
        raise InstanceError(f"{what} must not be negative, got {arr.min():g}")
    return arr


def _frozen(arr: FloatArray) -> FloatArray:
    arr = np.array(arr, dtype=float, copy=True)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False, init=False)
class Instance:
    """A tethered multi-vehicle routing instance.

    Parameters
    ----------
    depots : array_like, shape (m, 3)
        Depot of each vehicle (metres).  Vehicle ``k`` starts and ends at ``depots[k]``.
    targets : array_like, shape (n, 3)
        Target positions (metres).
    speed : float or array_like, shape (m,)
        Speed of each vehicle (m/s), positive.
    service_time : float or array_like, shape (n,)
        Time each target must be served (s), non-negative.
    clearance : float
        Least allowed distance between two tethers (m), non-negative.
    name : str
        Name recorded in plans and results.

    Notes
    -----
    Node indices used by :meth:`cost_matrix`: ``0 .. n-1`` are the targets,
    ``n`` is the vehicle's depot.
    """

    # The fields hold the checked, read-only arrays; the constructor takes anything
    # array-like (a scalar speed or service time is broadcast), hence the explicit
    # ``__init__`` instead of the generated one.
    depots: FloatArray
    targets: FloatArray
    speed: FloatArray
    service_time: FloatArray
    clearance: float
    name: str

    def __init__(
        self,
        depots: ArrayLike,
        targets: ArrayLike,
        speed: ArrayLike = 1.0,
        service_time: ArrayLike = 0.0,
        clearance: float = 0.0,
        name: str = "instance",
    ) -> None:
        points = _points(depots, "depots")
        goals = _points(targets, "targets")
        if len(points) == 0:
            raise InstanceError("the instance has no vehicles (depots is empty)")
        if len(goals) == 0:
            raise InstanceError("the instance has no targets")
        speeds = _per_item(speed, len(points), "speed", "vehicle", positive=True)
        service = _per_item(service_time, len(goals), "service_time", "target", positive=False)
        low, high = SPEED_RANGE
        if speeds.min() < low or speeds.max() > high:
            raise InstanceError(f"speed must lie in [{low:g}, {high:g}] m/s, got {speeds.min():g}..{speeds.max():g}")
        if service.max() > MAX_SERVICE_TIME:
            raise InstanceError(f"service_time must be at most {MAX_SERVICE_TIME:g} s, got {service.max():g}")
        try:
            gap = float(clearance)
        except (TypeError, ValueError):
            raise InstanceError("clearance must be a number") from None
        if not np.isfinite(gap) or gap < 0:
            raise InstanceError(f"clearance must be a finite non-negative number, got {gap}")
        if not isinstance(name, str) or not name:
            raise InstanceError("name must be a non-empty string")
        for attr, value in (("depots", points), ("targets", goals), ("speed", speeds), ("service_time", service)):
            object.__setattr__(self, attr, _frozen(value))
        object.__setattr__(self, "clearance", gap)
        object.__setattr__(self, "name", name)

    @property
    def n(self) -> int:
        """Number of targets."""
        return len(self.targets)

    @property
    def m(self) -> int:
        """Number of vehicles (one per depot)."""
        return len(self.depots)

    @property
    def scale(self) -> float:
        """The instance's length scale: ``max(1, largest absolute coordinate)`` (m)."""
        return max(1.0, float(np.abs(self.depots).max()), float(np.abs(self.targets).max()))

    @property
    def depot_separation(self) -> float:
        """Least distance between two depots for tethers to make sense: the clearance, at least
        ``DEPOT_SEPARATION`` times the scale (m)."""
        return max(self.clearance, DEPOT_SEPARATION * self.scale)

    @property
    def shared_depot(self) -> bool:
        """True when two depots are closer than :attr:`depot_separation`, so tethers are meaningless
        (a shared depot, as in mTSP benchmarks)."""
        diff = self.depots[:, None, :] - self.depots[None, :, :]
        dist = np.linalg.norm(diff, axis=2)
        np.fill_diagonal(dist, np.inf)  # a depot is not shared with itself
        return bool(np.any(dist < self.depot_separation))

    def require_distinct_depots(self, method: str) -> None:
        """Raise :class:`InstanceError` if tether-aware ``method`` cannot run on this instance."""
        if self.shared_depot:
            raise InstanceError(
                f"method '{method}' plans tethers, but instance '{self.name}' has depots closer than "
                f"{self.depot_separation:g} m (the clearance, at least {DEPOT_SEPARATION:g} x the scale: "
                f"a shared depot, as in mTSP benchmarks); use a tether-free method"
            )

    def distance_matrix(self, k: int) -> FloatArray:
        """Euclidean distances over the targets and vehicle ``k``'s depot (depot = index n).

        The targets' block is computed once per instance and copied (the resolution loop builds
        every vehicle's matrix: 1 s for m = 20 at n = 1000 when each was computed afresh); every
        entry is the same ``norm`` of the same difference as when the whole matrix was one call.
        """
        n = self.n
        block = self.__dict__.get("_target_distances")
        if block is None:
            block = _frozen(np.linalg.norm(self.targets[:, None, :] - self.targets[None, :, :], axis=2))
            object.__setattr__(self, "_target_distances", block)
        pts = np.vstack([self.targets, self.depots[k : k + 1]])
        out = np.empty((n + 1, n + 1))
        out[:n, :n] = block
        out[n, :] = np.linalg.norm(pts[n][None, :] - pts, axis=1)
        out[:, n] = np.linalg.norm(pts - pts[n][None, :], axis=1)
        return out

    def cost_matrix(self, k: int) -> FloatArray:
        """Travel times ``cost^k`` over the targets and vehicle ``k``'s depot (depot = index n)."""
        return self.distance_matrix(k) / self.speed[k]

    def tour_time(self, k: int, route: list[int] | tuple[int, ...]) -> float:
        """Time for vehicle ``k`` to serve ``route`` from its depot and return, without waiting."""
        if len(route) == 0:
            return 0.0
        pts = np.vstack([self.depots[k], self.targets[list(route)], self.depots[k]])
        travel = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()) / float(self.speed[k])
        return travel + float(self.service_time[list(route)].sum())

    def round_trip_time(self) -> float:
        """``max_t min_k (2 cost^k(d_k, t) + s_t)``: a valid lower bound on every plan's makespan.

        Every target ``t`` is served by some vehicle ``k``, which flies from its depot to ``t``,
        serves it and flies back.
        """
        dist = np.linalg.norm(self.targets[None, :, :] - self.depots[:, None, :], axis=2)
        trips = 2.0 * dist / self.speed[:, None] + self.service_time[None, :]
        return float(trips.min(axis=0).max())

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (see the README's instance format)."""
        speed: Any = float(self.speed[0]) if np.all(self.speed == self.speed[0]) else self.speed.tolist()
        service = self.service_time
        svc: Any = float(service[0]) if np.all(service == service[0]) else service.tolist()
        return {
            "name": self.name,
            "depots": self.depots.tolist(),
            "targets": self.targets.tolist(),
            "speed": speed,
            "service_time": svc,
            "clearance": self.clearance,
        }

    @classmethod
    def from_dict(cls, data: Any) -> Instance:
        """Build an instance from its JSON form; only ``depots`` and ``targets`` are required."""
        if not isinstance(data, dict):
            raise InstanceError("an instance must be a JSON object")
        missing = [key for key in ("depots", "targets") if key not in data]
        if missing:
            raise InstanceError(f"the instance lacks the key '{missing[0]}'")
        known = {"name", "depots", "targets", "speed", "service_time", "clearance"}
        unknown = sorted(set(data) - known)
        if unknown:
            raise InstanceError(f"unknown instance key '{unknown[0]}'")
        return cls(
            depots=data["depots"],
            targets=data["targets"],
            speed=data.get("speed", 1.0),
            service_time=data.get("service_time", 0.0),
            clearance=data.get("clearance", 0.0),
            name=data.get("name", "instance"),
        )

    def __repr__(self) -> str:
        return f"Instance(name={self.name!r}, n={self.n}, m={self.m}, clearance={self.clearance:g})"
