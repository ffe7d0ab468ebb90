"""One entry point for every planning method: run it, time it, check its plan.

Every plan returned by :func:`solve` has passed :func:`tetherplan.check.check_plan`
(with tethers for tether-aware methods); a plan that fails raises
:class:`MethodFailure` instead of being reported.
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

from ..check import check_plan
from ..errors import TetherplanError
from ..instance import Instance
from ..plan import Plan
from . import exact, run


class MethodFailure(RuntimeError):
    """A method returned a plan that fails the checker (a bug, never bad input)."""


@dataclass(frozen=True)
class Method:
    """A planning method: ``run(instance, seed=..., time_limit=...)`` returns a plan."""

    name: str
    run: Callable[..., Plan]
    tethers: bool
    description: str


def method_options(method: str) -> list[str] | None:
    """The keyword options ``method`` takes besides ``seed`` and ``time_limit``.

    ``None`` for a method whose callable takes ``**options`` (its options are not known).
    """
    run = METHODS[method].run
    fixed = run.keywords if isinstance(run, partial) else {}
    params = inspect.signature(run.func if isinstance(run, partial) else run).parameters
    if any(p.kind == inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return None
    skip = {"instance", "seed", "time_limit", *fixed}
    kinds = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return [p.name for p in params.values() if p.kind in kinds and p.name not in skip]


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method(
            "sequential",
            run.run_sequential,
            True,
            "one vehicle out at a time (the paper's T_UB); tangle-free by construction",
        ),
        Method(
            "relaxed",
            run.run_relaxed,
            False,
            "primal-dual allocation (Alg. 1-4) with near-optimal tours; tethers ignored",
        ),
        Method(
            "ortools",
            run.run_ortools,
            False,
            "OR-Tools routing minimising the longest route (guided local search); tethers ignored",
        ),
        Method(
            "mdtsp",
            exact.run_mdtsp,
            False,
            "exact min-max multi-depot TSP by branch-and-price (--solver bp, default), CP-SAT (cpsat) or a MILP "
            "(highs or any Pyomo solver); starts from relaxed --improve, which with --time-limit also runs beside "
            "the engine in a second process (--no-race: off); best plan and bound at the time limit",
        ),
        Method("mdtsp-cpsat", exact.run_mdtsp_cpsat, False, "the same problem with CP-SAT (mdtsp --solver cpsat)"),
        Method(
            "proposed",
            partial(run.run_coordinated, mode="proposed"),
            True,
            "the paper's hybrid (Alg. 5): relaxed routes, each tangle resolved by waiting or moving a target",
        ),
        Method("ts", partial(run.run_coordinated, mode="ts"), True, "relaxed routes, time scheduling only (Alg. 7)"),
        Method(
            "rm",
            partial(run.run_coordinated, mode="rm"),
            True,
            "relaxed routes, route modification (Alg. 6), time scheduling where moving cannot resolve",
        ),
        Method(
            "exact",
            exact.run_exact,
            True,
            "time-indexed MILP with non-crossing tether constraints (HiGHS), re-timed in continuous time; "
            "optimal for the discretised conservative model (--time-step, --time-limit)",
        ),
        Method(
            "bracket",
            exact.run_bracket,
            True,
            "tethered optimum bracketed by MDTSP route sets in order of makespan, each flown, scheduled, "
            "or given to the restricted time-indexed MILP (n <= 18; --time-limit, default 60 s)",
        ),
        Method(
            "improved",
            run.run_improved,
            True,
            "proposed, then shorter waits and relocations that keep the plan tangle-free (beyond the paper); "
            "with --time-limit S an anytime search: tether-free search, resolution, checked tether-aware search",
        ),
    )
}

BEST_METHOD = "improved"  # the best tether-aware method so far; what `tetherplan demo` runs


def solve(instance: Instance, method: str, *, seed: int = 0, time_limit: float | None = None, **options: Any) -> Plan:
    """Run ``method`` on ``instance`` and return its checked plan.

    ``options`` go to the method (e.g. ``improve=SECONDS`` for the relaxed stage).
    ``stats`` records ``runtime_s``, ``seed``, ``time_limit``, the options and ``check``.
    """
    if method not in METHODS:
        raise TetherplanError(f"unknown method '{method}' (known: {', '.join(sorted(METHODS))})")
    spec = METHODS[method]
    known = method_options(method)
    unknown = [] if known is None else sorted(set(options) - set(known))
    if known is not None and unknown:
        raise TetherplanError(
            f"method '{method}' has no option '{unknown[0]}' (its options: {', '.join(known) or 'none'})"
        )
    if spec.tethers:
        instance.require_distinct_depots(method)
    start = time.perf_counter()
    plan = spec.run(instance, seed=seed, time_limit=time_limit, **options)
    runtime = time.perf_counter() - start
    result = check_plan(instance, plan, tethers=spec.tethers)
    if not result.ok:
        raise MethodFailure(f"method '{method}' returned a plan that fails the checker: {result.violation}")
    return plan.with_stats(
        runtime_s=runtime, seed=seed, time_limit=time_limit, check="ok", tethers=spec.tethers, **options
    )
