"""The result of the flow bound."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class FlowBound:
    """A lower bound on the optimal makespan from the min-max multi-depot edge LP with cuts.

    Attributes
    ----------
    value : float
        The bound: the best ``min(r_{j+1}, b(r_j))`` over the trial makespans ``r_j`` (at least the round trip).
    round_trip : float
        The round-trip bound ``max_t min_k (2 cost^k(d_k, t) + s_t)``, the lowest trial makespan.
    status : str
        ``"converged"`` (the search over the trial makespans is over), ``"time_limit"``, or
        ``"lp_<HiGHS status>"`` if an LP solve failed (the value is still proven).
    limit : float
        The LP's bound at the round trip, where it is largest: no trial can prove more (``inf`` when
        the search started without restrictions or that solve did not finish; at least ``value``).
    trials : int
        Trial makespans tried (the unrestricted LP counts as one).
    cuts : int
        Cuts added.
    rounds : int
        LP solves.
    runtime_s : float
        Wall-clock time.
    """

    value: float
    round_trip: float
    status: str
    limit: float
    trials: int
    cuts: int
    rounds: int
    runtime_s: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form."""
        return {
            "value": self.value,
            "status": self.status,
            "round_trip": self.round_trip,
            "limit": self.limit,
            "trials": self.trials,
            "cuts": self.cuts,
            "rounds": self.rounds,
            "runtime_s": self.runtime_s,
        }
