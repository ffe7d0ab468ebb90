"""One entry point for the min-max MDTSP engines: branch-and-price, CP-SAT or a Pyomo MILP."""

from __future__ import annotations

from ..instance import Instance
from .mdtsp.params import MdtspParams
from .mdtsp.result import MdtspResult


def solve_with(
    instance: Instance,
    solver: str,
    params: MdtspParams,
    *,
    start: list[list[int]] | None = None,
    lower: float | None = None,
) -> MdtspResult:
    """Solve the MDTSP with engine ``solver`` (``"bp"``, ``"cpsat"`` or a Pyomo MILP solver name).

    ``start`` is a known plan's routes: branch-and-price's first incumbent, CP-SAT's hint, the
    MILP's incumbent.  ``lower`` (a valid bound) is used by branch-and-price only.  ``params.solver``
    is ignored: ``solver`` names the MILP's solver.
    """
    from dataclasses import replace

    if solver == "bp":
        from .branch_price import solve_branch_price

        return solve_branch_price(instance, params, incumbent=start, lower=lower)
    if solver == "cpsat":
        from .mdtsp.cpsat import solve_cpsat

        return solve_cpsat(instance, params, hint=start)
    from .mdtsp.milp import solve_mdtsp

    return solve_mdtsp(instance, replace(params, solver=solver), incumbent=start)
