"""One entry point for the min-max MDTSP engines: branch-and-price, CP-SAT or a Pyomo MILP."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from ..instance import Instance
from .mdtsp.params import MdtspParams
from .mdtsp.result import MdtspResult

Engine = Callable[[Instance, MdtspParams, "list[list[int]] | None", "float | None"], MdtspResult]


def engine(solver: str) -> Engine:
    """The engine called ``solver`` (``"bp"``, ``"cpsat"`` or a Pyomo MILP solver name), imported.

    Importing Pyomo or OR-Tools takes about a second; a caller with a time limit gets the engine
    first and starts its clock after, so that second is not lost from the engine's limit.
    """
    if solver == "bp":
        from .branch_price import solve_branch_price

        return lambda inst, params, start, lower: solve_branch_price(inst, params, incumbent=start, lower=lower)
    if solver == "cpsat":
        from .mdtsp.cpsat import solve_cpsat

        return lambda inst, params, start, lower: solve_cpsat(inst, params, hint=start)
    from .mdtsp.milp import solve_mdtsp

    return lambda inst, params, start, lower: solve_mdtsp(inst, replace(params, solver=solver), incumbent=start)


def solve_with(
    instance: Instance,
    solver: str,
    params: MdtspParams,
    *,
    start: list[list[int]] | None = None,
    lower: float | None = None,
) -> MdtspResult:
    """Solve the MDTSP with engine ``solver`` (see :func:`engine`).

    ``start`` is a known plan's routes: branch-and-price's first incumbent, CP-SAT's hint, the
    MILP's incumbent.  ``lower`` (a valid bound) is used by branch-and-price only.  ``params.solver``
    is ignored: ``solver`` names the MILP's solver.
    """
    return engine(solver)(instance, params, start, lower)
