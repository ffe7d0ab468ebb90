"""The result of the set-partitioning bound search."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .certificate import Certificate


@dataclass(frozen=True)
class Trial:
    """One trial makespan of the search.

    Attributes
    ----------
    makespan : float
        The trial ``T``.
    outcome : str
        ``"infeasible"`` (proven), ``"feasible"`` (the covering LP is feasible: nothing to prove),
        ``"unproven"`` (the exact pricing hit its label cap), ``"stalled"`` (no proof and no new
        column although every exact call was complete: the master is infeasible by less than the
        certificate's rounding margin) or ``"time_limit"``.
    phase1 : float
        Last phase-1 objective of the restricted master (uncovered targets, fractional).
    iterations : int
        Master solves at this ``T``.
    """

    makespan: float
    outcome: str
    phase1: float
    iterations: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form."""
        return {
            "makespan": self.makespan,
            "outcome": self.outcome,
            "phase1": self.phase1,
            "iterations": self.iterations,
        }


@dataclass(frozen=True)
class SetPartBound:
    """A lower bound on the optimal makespan from the set-partitioning (covering) LP.

    Attributes
    ----------
    value : float
        The bound: the largest ``T`` proven infeasible, or the starting lower bound if none was.
    status : str
        ``"optimal"`` (meets ``upper`` within ``tol``), ``"converged"`` (the search interval is
        below ``tol``: the LP bound is reached), ``"time_limit"`` (the deadline, or the interval
        closed on a trial whose pricing hit a label cap lowered to keep the deadline), or
        ``"label_cap"`` (the interval closed below ``interval[1]`` on a trial whose exact pricing
        hit its full label cap).
    interval : tuple of float
        The final search interval ``[lo, hi]``: ``lo == value``; at ``hi`` the covering LP was
        feasible (or ``hi`` is the known feasible makespan), so this method cannot prove more.
    lower_start, upper_start : float
        The starting bound and the known feasible makespan.
    columns : int
        Route columns generated.
    pricing_calls : int
        Calls of the labeling (heuristic and exact).
    iterations : int
        Master LP solves.
    runtime_s : float
        Wall-clock time.
    certificate : Certificate or None
        The proof of ``value`` (None when ``value`` is the starting bound).
    trials : tuple of Trial
        Every trial makespan in order.
    """

    value: float
    status: str
    interval: tuple[float, float]
    lower_start: float
    upper_start: float
    columns: int
    pricing_calls: int
    iterations: int
    runtime_s: float
    certificate: Certificate | None = None
    trials: tuple[Trial, ...] = field(default_factory=tuple)

    @property
    def gap(self) -> float:
        """``upper_start / value - 1``: how far the bound is from the known plan."""
        return self.upper_start / self.value - 1.0 if self.value > 0 else float("inf")

    def to_dict(self, *, certificate: bool = False) -> dict[str, Any]:
        """JSON-able form (the certificate's vectors only when ``certificate``)."""
        out: dict[str, Any] = {
            "value": self.value,
            "status": self.status,
            "interval": list(self.interval),
            "lower_start": self.lower_start,
            "upper_start": self.upper_start,
            "gap": self.gap,
            "columns": self.columns,
            "pricing_calls": self.pricing_calls,
            "iterations": self.iterations,
            "runtime_s": self.runtime_s,
            "proven": self.certificate is not None,
            "trials": [t.to_dict() for t in self.trials],
        }
        if certificate and self.certificate is not None:
            out["certificate"] = self.certificate.to_dict()
        return out
