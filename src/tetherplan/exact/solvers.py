"""MILP solvers through Pyomo's ``pyomo.contrib.solver`` interface, shared by the exact models."""

from __future__ import annotations

import time
from typing import Any

from ..errors import TetherplanError


def milp_solver(name: str) -> Any:
    """The Pyomo solver called ``name`` (``highs`` and ``appsi_highs`` both mean HiGHS).

    Raises
    ------
    TetherplanError
        If Pyomo does not know the name or the solver is not installed.
    """
    from pyomo.contrib.solver.common.factory import SolverFactory

    key = "highs" if name.lower() in ("highs", "appsi_highs") else name
    try:
        solver = SolverFactory(key)
    except Exception:  # pyomo raises a bare ValueError/KeyError for unknown names
        solver = None
    if solver is None:
        known = ", ".join(sorted(getattr(SolverFactory, "_cls", {})))
        raise TetherplanError(f"unknown MILP solver '{name}' (pyomo.contrib.solver knows: {known})")
    if not solver.available():
        raise TetherplanError(f"MILP solver '{name}' is not available on this machine")
    return solver


def solve_milp(
    opt: Any,
    model: Any,
    *,
    time_limit: float | None,
    threads: int | None,
    rel_gap: float | None = None,
    options: dict[str, Any] | None = None,
) -> Any:
    """Solve without loading values or raising on a non-optimal end; the caller reads the status.

    A persistent solver (HiGHS) is given the model first, and the time that takes is charged to
    ``time_limit``: at n = 50 loading the MDTSP model into HiGHS takes about 0.6 s, which the
    solver's own limit does not see.
    """
    if time_limit is not None and getattr(opt, "is_persistent", lambda: False)():
        tick = time.perf_counter()
        if getattr(opt, "_model", None) is not model:
            opt.set_instance(model)
        time_limit = max(0.0, time_limit - (time.perf_counter() - tick))
    kwargs: dict[str, Any] = {"solver_options": options} if options is not None else {}
    if rel_gap is not None:
        kwargs["rel_gap"] = rel_gap
    return opt.solve(
        model,
        time_limit=time_limit,
        threads=threads,
        load_solutions=False,
        raise_exception_on_nonoptimal_result=False,
        **kwargs,
    )
