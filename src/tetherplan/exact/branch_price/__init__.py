"""Branch-and-price for the min-max multi-depot TSP on the set-partitioning model of
:mod:`tetherplan.exact.setpart` (see ``models/branch_and_price.md``)."""

from .solve import solve_branch_price
from .tree import Decision, decide

__all__ = ["Decision", "decide", "solve_branch_price"]
