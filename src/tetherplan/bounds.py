"""Every valid lower bound on the optimal makespan that the project knows, in one place.

Only bounds that hold for every feasible plan are reported, and each comes with
its status; ``best`` is the largest valid one.  All of them ignore tethers, so
they bound the tethered problem and the relaxed one alike:

- ``round_trip``: every target ``t`` is served by some vehicle ``k``, which flies
  from ``d_k`` to ``t`` and back and serves it, so the makespan is at least
  ``max_t min_k (2 cost^k(d_k, t) + service_t)``.
- ``lp``: the LP relaxation whose dual is the paper's (1)-(4), best over vehicle
  orders (:mod:`tetherplan.exact.lp.solve`); enumerates subsets, so only for small n.
- ``dual``: the primal-dual heuristic's own dual solution, normalised by
  ``sum W``; feasible for (1)-(4), hence a bound
  (:mod:`tetherplan.heuristic.primal_dual.certificate`).
- ``mdtsp``: the exact min-max multi-depot TSP: its optimum, or the engine's proven bound after
  the time limit; by default branch-and-price (:mod:`tetherplan.exact.branch_price`), else
  CP-SAT or the MILP (:mod:`tetherplan.exact.mdtsp`).
- ``flow``: the min-max multi-depot edge LP with generalised subtour cuts
  (:mod:`tetherplan.exact.flow`, ``models/flow_bound.md``): min-sum/m generalised to speeds and
  service times, searched over trial makespans together with the round trip; valid at any
  stopping time.  Off by default: 2.5-18 s at m = 3 (n = 50, 100), the whole time limit
  at m = 6, 10 (``results/flow_bound.csv``).
- ``setpart``: the set-partitioning bound (:mod:`tetherplan.exact.setpart`): the largest trial
  makespan ``T`` for which a Farkas certificate proves that no fractional cover of the targets by
  routes of duration ``<= T`` exists (``models/set_partitioning.md``); valid at any stopping time.
"""

from __future__ import annotations

import math
import time
from typing import Any

from .instance import Instance

LP_MAX_TARGETS = 10  # the LP enumerates 2^n subsets: about 6 s at n = 10, 2 min at n = 12


def round_trip_bound(instance: Instance) -> float:
    """``max_t min_k 2 cost^k(d_k, t) + service_t``: a valid lower bound on the makespan
    (:meth:`tetherplan.instance.Instance.round_trip_time`)."""
    return instance.round_trip_time()


def lp_lower_bound(instance: Instance, *, solver: str = "highs", time_limit: float | None = None) -> dict[str, Any]:
    """The LP (1)-(4), best over vehicle orders where affordable."""
    from .exact.lp.solve import lp_bound

    b = lp_bound(instance, solver=solver, time_limit=time_limit)
    return {"value": float(b.value), "status": b.status, "order": list(b.order)}


def dual_lower_bound(instance: Instance) -> dict[str, Any]:
    """The primal-dual heuristic's dual objective (best over its W trials)."""
    from .heuristic.primal_dual.solve import solve_primal_dual

    pd = solve_primal_dual(instance)
    return {"value": float(pd.dual_bound), "status": "feasible dual"}


def mdtsp_lower_bound(
    instance: Instance,
    *,
    solver: str = "bp",
    time_limit: float | None = 60.0,
    lower: float | None = None,
) -> dict[str, Any]:
    """The exact MDTSP's proven bound: the optimum to within 1e-6 (status ``optimal``), or the
    best bound at the time limit (status says why); ``incumbent`` is the best makespan found.

    ``solver``: ``"bp"`` (branch-and-price, from the ``relaxed`` routes and ``lower``), ``"cpsat"``,
    or a Pyomo MILP solver name (``"highs"``).
    """
    from .exact.engines import solve_with
    from .exact.mdtsp.params import MdtspParams

    routes = None
    if solver == "bp":  # the other engines start from their own insertion routes, as before
        from .heuristic.relaxed import relaxed_routes

        routes, _ = relaxed_routes(instance)
    res = solve_with(instance, solver, MdtspParams(time_limit=time_limit), start=routes, lower=lower)
    # the proven bound, not the incumbent: "optimal" means proven within the gap (1e-6)
    out = {"value": float(res.lower_bound), "status": res.status, "incumbent": res.makespan, "gap": res.gap}
    return {**out, "engine": res.engine}


def flow_lower_bound(instance: Instance, *, time_limit: float | None = 60.0) -> dict[str, Any]:
    """The flow bound (:func:`tetherplan.exact.flow.flow_bound`); ``value`` is proven whatever the status."""
    from .exact.flow import flow_bound

    return flow_bound(instance, time_limit=time_limit).to_dict()


def setpart_lower_bound(
    instance: Instance,
    *,
    lower: float | None = None,
    time_limit: float | None = 60.0,
    progress: bool = False,
    recheck_walks: bool = False,
    subset_rows: bool = False,
    dssr: bool = False,
    label_cap: int | None = None,
) -> dict[str, Any]:
    """The set-partitioning bound, started from ``lower`` and from the ``relaxed`` plan (its
    makespan the top of the search, its routes the first columns); ``value`` is always proven.
    ``recheck_walks``, ``subset_rows``, ``dssr``, ``label_cap``: see
    :func:`tetherplan.exact.setpart.setpart_bound`."""
    from .exact.setpart import setpart_bound
    from .heuristic.relaxed import relaxed_routes

    start = time.perf_counter()
    improve = None if time_limit is None else min(5.0, 0.05 * time_limit)  # a small share of the budget
    routes, _ = relaxed_routes(instance, improve=improve or None)
    upper = max(instance.tour_time(k, r) for k, r in enumerate(routes))
    remaining = None if time_limit is None else max(0.0, time_limit - (time.perf_counter() - start))
    res = setpart_bound(
        instance,
        lower=lower,
        upper=upper,
        routes=routes,
        time_limit=remaining,
        progress=progress,
        recheck_walks=recheck_walks,
        subset_rows=subset_rows,
        dssr=dssr,
        label_cap=label_cap,
    )
    return {**res.to_dict(), "incumbent": upper}


def lower_bounds(
    instance: Instance,
    *,
    lp: bool | None = None,
    dual: bool = True,
    mdtsp: bool = False,
    flow: bool = False,
    setpart: bool = False,
    time_limit: float | None = 60.0,
    solver: str = "highs",
    mdtsp_solver: str = "bp",
    progress: bool = False,
    recheck_walks: bool = False,
    subset_rows: bool = False,
    dssr: bool = False,
    label_cap: int | None = None,
) -> dict[str, Any]:
    """Compute the valid lower bounds asked for, plus ``best``.

    Parameters
    ----------
    lp : bool, optional
        Compute the LP bound; default: when ``n <= 10``.
    dual, mdtsp, flow, setpart : bool
        Compute the primal-dual dual bound, the MDTSP MILP bound, the flow bound and the
        set-partitioning bound (which starts from the best of the others but ``mdtsp``).
    time_limit : float, optional
        Time limit of the MDTSP solve, of the LP, of the flow bound and of the set-partitioning
        search (each).
    solver : str
        The LP's solver.
    mdtsp_solver : str
        The MDTSP engine (:func:`mdtsp_lower_bound`): branch-and-price by default, started from
        the best of the other bounds.
    progress : bool
        Log the set-partitioning search's trials at INFO level (``tetherplan -v bound``).
    recheck_walks, subset_rows, dssr : bool
        The set-partitioning search's options of these names (:func:`tetherplan.exact.setpart.setpart_bound`).
    label_cap : int, optional
        Its labels per exact pricing call (same function).

    Returns
    -------
    dict
        ``round_trip`` a number; ``lp``, ``dual``, ``mdtsp``, ``flow``, ``setpart`` objects ``{"value", "status", ...}``
        where computed; ``best`` the largest valid value.
    """
    found: dict[str, Any] = {"round_trip": round_trip_bound(instance)}
    if lp is None:
        lp = instance.n <= LP_MAX_TARGETS
    if lp:
        found["lp"] = lp_lower_bound(instance, solver=solver, time_limit=time_limit)
    if dual:
        found["dual"] = dual_lower_bound(instance)
    if flow:
        found["flow"] = flow_lower_bound(instance, time_limit=time_limit)
    if setpart:
        cheap = _best(found, ("lp", "dual", "flow"))
        found["setpart"] = setpart_lower_bound(
            instance,
            lower=cheap,
            time_limit=time_limit,
            progress=progress,
            recheck_walks=recheck_walks,
            subset_rows=subset_rows,
            dssr=dssr,
            label_cap=label_cap,
        )
    if mdtsp:
        start = _best(found, BOUNDS)
        found["mdtsp"] = mdtsp_lower_bound(instance, solver=mdtsp_solver, time_limit=time_limit, lower=start)
    found["best"] = _best(found, BOUNDS)
    return found


BOUNDS = ("lp", "dual", "mdtsp", "flow", "setpart")  # the bounds besides round_trip, each {"value", "status", ...}


def _best(found: dict[str, Any], keys: tuple[str, ...]) -> float:
    """The largest of the round-trip bound and the usable bounds among ``keys``."""
    return max([found["round_trip"]] + [found[k]["value"] for k in keys if _usable(found, k)])


def _usable(found: dict[str, Any], key: str) -> bool:
    """Whether ``found[key]`` is there, finite and valid for its status."""
    entry = found.get(key)
    return entry is not None and math.isfinite(entry["value"]) and _valid(key, entry["status"])


def _valid(key: str, status: str) -> bool:
    """A bound counts only if its solver finished in a state that makes it valid."""
    if key == "lp":
        return status == "optimal"  # a time-limited LP gives no bound
    if key == "mdtsp":
        return status != "error"  # the best bound of a stopped MILP is valid too
    return True
