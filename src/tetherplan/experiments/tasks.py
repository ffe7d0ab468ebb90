"""What a worker runs: one (instance, method) run, or the lower bounds of one instance.

Both functions are top-level and take and return picklable values, so a
process pool or a Dask cluster can run them; neither touches the file system
(a Dask worker may sit on another machine).  Each returns the finished CSV row:
an exception in the method becomes a ``failed`` row with its one-line message.
"""

from __future__ import annotations

import json
import math
import platform
import socket
import time
from dataclasses import dataclass
from datetime import UTC, datetime
from functools import lru_cache
from importlib import metadata
from typing import Any

from ..instance import Instance
from .store import one_line

PACKAGES = ("tetherplan", "numpy", "ortools", "highspy", "pyomo")
# columns bound_<name>; any other bound goes to the `bounds` column only
BOUND_NAMES = ("round_trip", "dual", "lp", "mdtsp", "flow", "setpart")

_ID_COLUMNS = ["set", "instance", "n", "m", "seed"]
_ENV_COLUMNS = ["finished_at", "host", "python", *(f"v_{p}" for p in PACKAGES)]
BOUND_VALUE_COLUMNS = [*(f"bound_{b}" for b in BOUND_NAMES), "bound_best"]

RUN_COLUMNS = [
    *_ID_COLUMNS,
    "method",
    "method_name",
    "options",
    "time_limit",
    "config_seed",
    "status",
    "error",
    "check",
    "runtime_s",
    "resolution_s",
    "makespan",
    *BOUND_VALUE_COLUMNS,
    "bound_method",
    "ratio",
    "pb1",
    "pb2",
    "t_lb",
    "t_ub",
    "conflicts",
    "waits",
    "moves",
    "total_wait_s",
    "fallback",
    "solver_status",
    "plan",
    *_ENV_COLUMNS,
]
RUN_KEY = ("instance", "method", "seed", "config_seed")

BOUNDS_COLUMNS = [
    *_ID_COLUMNS,
    "status",
    "error",
    "bounds_s",
    *BOUND_VALUE_COLUMNS,
    "bounds",
    "bound_options",
    *_ENV_COLUMNS,
]
BOUNDS_KEY = ("instance",)

# stats key of the plan -> column of runs.csv (the paper's PB1/PB2, eq. 8-9, and the resolution counters)
_STAT_COLUMNS = {
    "resolution_s": "resolution_s",
    "status": "solver_status",  # of the time-limited solvers (mdtsp, exact): optimal, time_limit, ...
    "lower_bound": "bound_method",
    "pb1": "pb1",
    "pb2": "pb2",
    "t_lb": "t_lb",
    "t_ub": "t_ub",
    "conflicts": "conflicts",
    "waits_inserted": "waits",
    "targets_moved": "moves",
    "total_wait_s": "total_wait_s",
    "fallback": "fallback",
}


@dataclass(frozen=True)
class InstanceItem:
    """One instance of the sweep with where it came from.

    Attributes
    ----------
    set : str
        Name of its instance set.
    id : str
        Unique name in the sweep (file names, ``instance`` column).
    seed : int, optional
        Generator seed (``None`` for instances read from files).
    instance : Instance
        The instance itself.
    """

    set: str
    id: str
    seed: int | None
    instance: Instance

    def columns(self) -> dict[str, Any]:
        """The identifying columns of its rows."""
        return {"set": self.set, "instance": self.id, "n": self.instance.n, "m": self.instance.m, "seed": self.seed}


@dataclass(frozen=True)
class RunTask:
    """One run: ``solve(item.instance, method, seed=config_seed, time_limit=..., **options)``."""

    item: InstanceItem
    method: str
    label: str
    options: tuple[tuple[str, Any], ...]
    time_limit: float | None
    config_seed: int
    bounds: tuple[tuple[str, float | None], ...]  # the bound_* columns of the instance


@dataclass(frozen=True)
class BoundsTask:
    """The lower bounds of one instance: ``lower_bounds(item.instance, **options)``."""

    item: InstanceItem
    options: tuple[tuple[str, Any], ...]


@dataclass(frozen=True)
class RunOutcome:
    """A finished run: its row, and its plan as a dict (``None`` when it failed)."""

    row: dict[str, Any]
    plan: dict[str, Any] | None


@lru_cache(maxsize=1)
def environment() -> dict[str, str]:
    """Host, Python and the versions of the packages that shape the numbers."""
    env = {"host": socket.gethostname(), "python": platform.python_version()}
    for pkg in PACKAGES:
        try:
            env[f"v_{pkg}"] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            env[f"v_{pkg}"] = ""
    return env


def _stamp() -> dict[str, str]:
    return {"finished_at": datetime.now(UTC).isoformat(timespec="seconds"), **environment()}


def _error(exc: BaseException) -> str:
    return one_line(f"{type(exc).__name__}: {exc}")


def _value(entry: Any) -> float | None:
    """A bound's value: bounds are numbers or ``{"value": ..., "status": ...}`` objects."""
    value = entry.get("value") if isinstance(entry, dict) else entry
    return float(value) if isinstance(value, int | float) and math.isfinite(value) else None


def bound_columns(found: dict[str, Any]) -> dict[str, float | None]:
    """The ``bound_*`` columns of a :func:`tetherplan.bounds.lower_bounds` result."""
    return {f"bound_{b}": _value(found.get(b)) for b in (*BOUND_NAMES, "best")}


def compute_bounds(task: BoundsTask) -> dict[str, Any]:
    """The bounds.csv row of one instance (``failed`` with the message if a bound raises)."""
    from ..bounds import lower_bounds

    row: dict[str, Any] = {**task.item.columns(), "bound_options": json.dumps(dict(task.options), sort_keys=True)}
    start = time.perf_counter()
    try:
        found = lower_bounds(task.item.instance, **dict(task.options))
    except Exception as exc:  # a bound that fails must not stop the sweep; its runs get the cheap bound
        from ..bounds import round_trip_bound

        found = {"round_trip": round_trip_bound(task.item.instance)}
        found["best"] = found["round_trip"]
        row.update(status="failed", error=_error(exc))
    else:
        row.update(status="ok", error="")
    row.update(bounds_s=time.perf_counter() - start, bounds=json.dumps(found, sort_keys=True, default=str))
    row.update(bound_columns(found))
    return {**row, **_stamp()}


def execute_run(task: RunTask) -> RunOutcome:
    """Run one method on one instance; never raises for a failing method (a ``failed`` row instead)."""
    from ..methods.registry import solve

    options = dict(task.options)
    row: dict[str, Any] = {
        **task.item.columns(),
        "method": task.label,
        "method_name": task.method,
        "options": json.dumps(options, sort_keys=True),
        "time_limit": task.time_limit,
        "config_seed": task.config_seed,
        **dict(task.bounds),
    }
    start = time.perf_counter()
    try:
        plan = solve(task.item.instance, task.method, seed=task.config_seed, time_limit=task.time_limit, **options)
    except Exception as exc:  # a failing method is a row, and the sweep goes on
        message = _error(exc)
        row.update(status="failed", error=message, check=message, runtime_s=time.perf_counter() - start)
        return RunOutcome({**row, **_stamp()}, None)
    stats = plan.stats
    row.update(status="ok", error="", check=stats.get("check", "ok"), runtime_s=stats.get("runtime_s"))
    row["makespan"] = plan.makespan
    best = row.get("bound_best")
    row["ratio"] = plan.makespan / best if best else None
    for stat, column in _STAT_COLUMNS.items():
        if stat in stats:
            row[column] = stats[stat]
    return RunOutcome({**row, **_stamp()}, plan.to_dict())
