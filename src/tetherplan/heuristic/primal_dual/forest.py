"""The main loop of the primal-dual heuristic (Patil, Park & Bae 2023, Algorithm 3).

Moat growing in m graphs at once, one per vehicle, for fixed weights ``W_k``.
The vehicles are taken in *chain order* (position ``p = 0 .. m-1``): constraint (3)
ties position ``p`` to position ``p + 1``.  The clean reading of the garbled
Algorithm 3 follows Bae & Chung, Sensors 19(11):2461, 2019, Algorithm 2:

* Every vehicle's components start as singletons of ``T ∪ {d_p}``; all are active
  except ``{d_p}`` (Algorithm 2, lines 1-6).
* Edge event (Algorithm 3, lines 2-4): for vehicle ``p`` and an edge ``(i, j)`` between
  two components, ``eps1 = (W_p c_ij - dual_p(i) - dual_p(j)) / (active(C_i) + active(C_j))``.
* Bound event (lines 5-8): for an active component ``R`` of vehicle ``p < m-1``,
  ``cum_p(R) = sum of Y_p over sets inside R`` must not exceed
  ``bound_p(R)``, a lower estimate of ``sum of Y_{p+1}`` over sets inside ``R``
  (constraint (3)).  ``bound_p(R)`` grows at the number of *active* components of
  vehicle ``p+1`` contained in ``R`` (the children); only when that number is 0 can
  the gap close, so ``eps2 = bound_p(R) - cum_p(R)`` over active ``R`` with no active
  child (our reading of the garbled set ``ℜ`` of line 6).
* All active components grow by the least ``eps`` (lines 9-17).  An edge event adds the
  edge and merges (lines 18-25); a merged component holding ``d_p`` becomes inactive,
  and so do its children in vehicle ``p+1`` (lines 26-30; with ``cascade`` those of
  every later vehicle, as the notation table defines ``Children_k``); otherwise it is
  active.
  A bound event deactivates and marks the component (line 34).
* The loop runs while any vehicle has an active component (the two-vehicle text
  tests the first vehicle only, which could leave targets connected to no depot);
  ``stop="covered"`` ends it instead as soon as every target is in some depot's tree,
  as the paper's prose says ("terminates once every target is connected to at least
  one depot").  Either way the duals are feasible at every moment.

``bound_p`` is kept as the paper keeps it: on a merge the two bounds add up (line 24)
and the rate counts the active children.  Components of vehicle ``p+1`` that lie
inside the merged set but in neither part (straddlers) become children, but their
earlier duals are not added, so ``bound_p(R) <= sum_{S ⊆ R} Y_{p+1}(S)`` always: the
duals stay feasible for (3), slightly conservatively.  :mod:`.certificate` checks this.

Implementation: time ``t`` is global; every dual is an affine function of ``t``
between events (``dual(v) = alpha_v + a_v t``), so an event costs only the update of
the vehicles it touches.  Each vehicle keeps the absolute time at which every edge
between two components becomes tight, with a row minimum per vertex, and the time
of its next bound event.  The events run as compiled code over flat arrays
(:mod:`.loop`); this class holds that state and reads the results from it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from . import loop

FloatArray = NDArray[np.float64]
StopRule = Literal["inactive", "covered"]
CHUNK = 4096  # events per compiled call when a run can be cancelled (a few ms at n = 1000)


@dataclass(frozen=True)
class ForestResult:
    """What the main loop leaves behind, in chain positions ``p = 0 .. m-1``.

    Attributes
    ----------
    forests : tuple of tuple of (int, int)
        The edges ``F_p`` added by edge events, in order (node ``n`` is the depot).
    duals : tuple of dict
        ``duals[p][S]`` is ``Y_p(S)`` for every target set ``S`` (a frozenset) with a
        positive dual, in the units of ``W_p c`` (not normalised by ``sum W``).
    components : tuple of tuple of frozenset
        The final components of each vehicle that hold no depot (target sets).
    depot_trees : tuple of frozenset
        The targets in the component of each vehicle's depot (Algorithm 4, line 1).
    marked : tuple of frozenset
        Targets marked by a bound event of each vehicle (line 34).
    weights : tuple of float
        ``W_p`` as used (not normalised).
    events : int
        Edge events plus bound events.
    edge_events, bound_events : int
    time : float
        The final value of the growth parameter.
    """

    forests: tuple[tuple[tuple[int, int], ...], ...]
    duals: tuple[dict[frozenset[int], float], ...]
    components: tuple[tuple[frozenset[int], ...], ...]
    depot_trees: tuple[frozenset[int], ...]
    marked: tuple[frozenset[int], ...]
    weights: tuple[float, ...]
    events: int
    edge_events: int
    bound_events: int
    time: float


def max_events(n: int, m: int) -> int:
    """Most events the main loop can take: ``m n`` merges and ``2 n`` bound events per chained vehicle.

    Each merge removes a component (at most ``n`` per vehicle); each bound event
    deactivates an active component, and a component becomes active only when it is
    created (``n`` singletons plus one per merge), so at most ``2 n`` per vehicle
    ``p < m - 1``.
    """
    return m * n + 2 * n * (m - 1)


class PrimalDualForest:
    """The main loop of Algorithm 3, one event per :meth:`step` (compiled: :mod:`.loop`).

    Parameters
    ----------
    costs : sequence of ndarray, shape (n+1, n+1), or CostStack
        ``cost^p`` of each vehicle in chain order (node ``n`` is that vehicle's depot), or,
        with ``layers``, a :class:`.loop.CostStack` (built once, :func:`.loop.cost_stack`) of
        which position ``p`` uses matrix ``layers[p]``.
    weights : sequence of float
        ``W_p`` in chain order, positive.
    stop : {"inactive", "covered"}, cascade : bool
        See :func:`grow_forests`.
    layers : sequence of int, optional
        The matrix of each chain position (default: position ``p`` uses ``costs[p]``).

    Examples
    --------
    >>> loop = PrimalDualForest(costs, weights)   # doctest: +SKIP
    >>> while loop.step(): pass                   # doctest: +SKIP
    >>> result = loop.result()                    # doctest: +SKIP
    """

    def __init__(
        self,
        costs: Sequence[FloatArray] | loop.CostStack,
        weights: Sequence[float],
        *,
        stop: StopRule = "inactive",
        cascade: bool = False,
        layers: Sequence[int] | None = None,
    ) -> None:
        if stop not in ("inactive", "covered"):
            raise ValueError(f"unknown stop rule {stop!r}")
        self.stop = stop
        self.cascade = cascade
        stack = costs if isinstance(costs, loop.CostStack) else loop.cost_stack(costs)
        count = stack.cost.shape[0]
        chain = list(range(count)) if layers is None else [int(x) for x in layers]
        if len(chain) != len(weights) or len(chain) == 0 or any(not 0 <= x < count for x in chain):
            raise ValueError("one weight per cost matrix is needed")
        if any(w <= 0 or not np.isfinite(w) for w in weights):
            raise ValueError("weights must be positive and finite")
        self.m = len(chain)
        self.N = int(stack.cost.shape[1])
        self.n = self.N - 1
        self.weights = tuple(float(w) for w in weights)
        self.limit = max_events(self.n, self.m)
        self.state = loop.new_state(stack, np.array(chain, dtype=np.int64), np.array(self.weights))

    @property
    def t(self) -> float:
        """The growth parameter (time) now."""
        return float(self.state.clock[0])

    @property
    def edge_events(self) -> int:
        """Edge events processed so far."""
        return int(self.state.counts[loop.EDGE_EVENTS])

    @property
    def bound_events(self) -> int:
        """Bound events processed so far."""
        return int(self.state.counts[loop.BOUND_EVENTS])

    @property
    def events(self) -> int:
        """Events processed so far."""
        return self.edge_events + self.bound_events

    # -- events ----------------------------------------------------------------
    def _advance(self, max_steps: int) -> int:
        done = loop.advance(self.state, max_steps, self.stop == "covered", self.cascade, self.limit)
        if done == loop.OVERFLOW:
            raise RuntimeError(f"primal-dual main loop exceeded its {self.limit} events (a bug)")
        return int(done)

    def step(self) -> bool:
        """Process the next event (Algorithm 3, one pass of the while loop); False when none is left."""
        return self._advance(1) == 1

    def finish(self, cancel: Callable[[], bool] | None = None) -> int | None:
        """Process every remaining event; return how many there were.

        Without ``cancel``, in one compiled call.  With it, in calls of :data:`CHUNK` events,
        asking ``cancel()`` between them; ``None`` when it said yes (the loop is then
        unfinished).  The compiled loop releases the GIL, so other threads run meanwhile.
        """
        if cancel is None:
            return self._advance(self.limit + 1)
        done = 0
        while True:
            if cancel():
                return None
            steps = self._advance(CHUNK)
            done += steps
            if steps < CHUNK:
                return done

    def run(self) -> ForestResult:
        """Run to the end and return the result."""
        self.finish()
        return self.result()

    # -- results ---------------------------------------------------------------
    def _members(self, p: int, c: int) -> list[int]:
        return [int(x) for x in loop.members(self.state, p, c)]

    def _live(self, p: int) -> list[int]:
        """The live slots of vehicle ``p`` but its depot's, in increasing order."""
        s = self.state
        depot = int(s.comp[p, self.n])
        return [int(c) for c in np.flatnonzero(s.alive[p]) if c != depot]

    def duals(self) -> tuple[dict[frozenset[int], float], ...]:
        """``Y_p(S)`` for every set with a positive dual, at the current time."""
        s, t = self.state, self.t
        out: list[dict[frozenset[int], float]] = [{} for _ in range(self.m)]
        order = [loop.list_order(s, p) for p in range(self.m)]
        for h in range(int(s.counts[loop.HISTORY])):  # the sets closed by merges, in order
            p = int(s.hist_p[h])
            flat, place = order[p]
            at = int(place[s.hist_head[h]])
            out[p][frozenset(flat[at : at + int(s.hist_len[h])].tolist())] = float(s.hist_y[h])
        for p in range(self.m):
            for c in np.flatnonzero(s.alive[p]):
                y = float(s.y0[p, c] + s.act[p, c] * t)
                if y > 0 and int(s.comp[p, self.n]) != c:
                    out[p][frozenset(self._members(p, int(c)))] = y
        return tuple(out)

    def dual_total(self, p: int) -> float:
        """``sum_S Y_p(S)`` at the current time (without building the sets)."""
        s = self.state
        live = self._live(p)
        return float(s.hist_total[p] + np.sum(s.y0[p, live] + s.act[p, live] * self.t))

    def depot_trees(self) -> tuple[frozenset[int], ...]:
        """The targets in the component of each vehicle's depot."""
        n = self.n
        return tuple(
            frozenset(x for x in self._members(p, int(self.state.comp[p, n])) if x != n) for p in range(self.m)
        )

    def components(self) -> tuple[tuple[frozenset[int], ...], ...]:
        """The current components of each vehicle that hold no depot."""
        return tuple(tuple(frozenset(self._members(p, c)) for c in self._live(p)) for p in range(self.m))

    def forests(self) -> tuple[tuple[tuple[int, int], ...], ...]:
        """The edges added so far, per vehicle."""
        s = self.state
        return tuple(
            tuple((int(i), int(j)) for i, j in s.forest[p, : int(s.forest_len[p])].tolist()) for p in range(self.m)
        )

    def result(self) -> ForestResult:
        """The forests, duals and depot trees at the current time."""
        n = self.n
        return ForestResult(
            forests=self.forests(),
            duals=self.duals(),
            components=self.components(),
            depot_trees=self.depot_trees(),
            marked=tuple(frozenset(np.flatnonzero(self.state.marked[p, :n]).tolist()) for p in range(self.m)),
            weights=self.weights,
            events=self.events,
            edge_events=self.edge_events,
            bound_events=self.bound_events,
            time=self.t,
        )


def grow_forests(
    costs: Sequence[FloatArray], weights: Sequence[float], *, stop: StopRule = "inactive", cascade: bool = False
) -> ForestResult:
    """Run the main loop (Algorithm 3) for fixed ``W`` on costs in chain order.

    Parameters
    ----------
    costs : sequence of ndarray, shape (n+1, n+1)
        One cost matrix per vehicle, in chain order; node ``n`` is that vehicle's depot.
    weights : sequence of float
        ``W_p`` in the same order.
    stop : {"inactive", "covered"}
        End when no component is active (default), or as soon as every target is in
        some depot's tree (the paper's prose).
    cascade : bool
        When a component joins vehicle ``p``'s depot, deactivate the components inside
        it of every later vehicle ``p+1 .. m-1`` (the notation table's ``Children_k``),
        not only of vehicle ``p+1`` (the two-vehicle source).

    Returns
    -------
    ForestResult
    """
    return PrimalDualForest(costs, weights, stop=stop, cascade=cascade).run()
