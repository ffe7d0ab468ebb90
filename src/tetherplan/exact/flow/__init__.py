"""The flow bound: the min-max multi-depot edge LP with generalised subtour cuts (``models/flow_bound.md``).

A cheap lower bound on the makespan (distinct depots, per-vehicle speeds, service times; tethers
ignored): min-sum/m generalised to unequal vehicles, combined with the round trip.  Its value is a
weak-duality bound recomputed from the LP's duals, so it is valid at any stopping time.
"""

from .result import FlowBound
from .solve import flow_bound

__all__ = ["FlowBound", "flow_bound"]
