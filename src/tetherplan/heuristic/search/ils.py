"""Min-max improvement of an allocation and its routes (this project's, beyond the paper).

The paper stops after routing each vehicle's tree (Section 3).  This phase takes any
routes, one per vehicle, and lowers the objective ``(makespan, total tour time)``
compared lexicographically, with every tour time counted as in
:meth:`tetherplan.instance.Instance.tour_time` (travel at the vehicle's own speed from and
to its own depot, plus service times).  It is an iterated local search (Lourenco,
Martin & Stuetzle, 2003) whose descent uses the classic inter-route moves of vehicle
routing (e.g. Vidal et al., "Heuristics for multi-attribute vehicle routing problems",
EJOR 231(1), 2013):

* relocate: a target leaves one route for its cheapest position in another;
* swap: two targets of two routes exchange places;
* 2-opt* (tail exchange): routes ``p = P1 P2`` and ``q = Q1 Q2`` become ``P1 Q2`` and
  ``Q1 P2``, or, reversing, ``P1 rev(Q1)`` and ``rev(Q2) P2``.  Each vehicle still starts
  and ends at its own depot, so this is valid with one depot per vehicle;
* after every accepted move, the two routes are re-routed (exact Held-Karp up to 10
  targets, else 2-opt + Or-opt from the current order; see :mod:`tetherplan.heuristic.routing`); at the end
  of a round a longest route is re-routed exactly up to 14 targets, else with a few
  double-bridge kicks.

On tiny instances (:func:`.allocations.listable`: a few thousand allocations at most) the
search starts from the best allocation of them all, each with optimal tours, if it beats the
input; the moves can then only lower its total.

Moves that involve a longest route are tried first; the best of them (lexicographic) is
applied if it improves, otherwise the best move over all other route pairs (which can
only lower the total; pairs whose routes did not change since they last offered no
improving move are skipped, a speed-up that can miss a move but never accepts a worse
one).  A round of the search then kicks the current solution (by default "ruin and
recreate": a cluster of nearby targets is removed and greedily reinserted; seeded),
descends again, re-routes the longest route with a few double-bridge kicks, and keeps
the result if it is better (optionally, simulated-annealing acceptance).  On long routes
(more than 50 targets per vehicle) the pair scans keep only the candidates near a
neighbour (:mod:`tetherplan.heuristic.search.granular`) and the acceptance anneals by
default, and with one depot the search starts from sweep sectors around it (:mod:`.sweep`).
With these, the 60 s search at 199-1001 targets came within 1 % of LKH-3's values on 20 of 20
TSPLIB runs (10 cases, seeds 0 and 1; ``results/mtsp/README.md``).
Alternatively the ``ortools`` engine warm-starts OR-Tools routing from the routes
(:func:`tetherplan.heuristic.ortools.solve_ortools`).  Whatever the engine, the
result is never worse than the input: the input is returned if nothing better was found.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError
from ...instance import Instance
from ..routing import EXACT_LIMIT
from .allocations import LIMIT, listable, ranked_route_sets
from .state import NEIGHBOURS, Search, better, long_routes
from .sweep import sweep_routes, use_sweep

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
ENGINES = ("local", "ortools", "local+ortools")
LONG_ROUTE_ACCEPT = 0.01  # chosen on rat783 and pr439 with m = 7 (0, 0.003, 0.01, 0.03 tried)
PROGRESS_EVERY = 10.0  # seconds between the progress lines of a long search (logged at INFO)
KICKS = ("ruin", "random")
STARTS = ("auto", "input", "sweep")


@dataclass(frozen=True)
class ImproveParams:
    """Budget and knobs of :func:`improve_routes`.

    Parameters
    ----------
    iterations : int
        Rounds of kick + descent after the first descent (``local`` engine); for the
        ``ortools`` engine without a time limit, the OR-Tools solution limit.
    time_limit : float or None
        Wall-clock seconds (CLI use; runs with a time limit are not reproducible).
    seed : int
        Seed of the kicks.
    kick_size : int
        Least number of targets a kick moves; it grows by this much after every
        ``kick_growth`` rounds without a new best (up to a quarter of the targets).
    kick_growth : int
        Rounds without a new best after which the kick grows by ``kick_size``; 0 keeps
        the size fixed.
    kick_limit : int
        Largest kick: when the growing kick would pass it, the search goes back to its best
        routes and kicks at ``kick_size`` again; 0 (the default) sets no limit, and the kick
        stops growing at a quarter of the targets.  ``results/mtsp/README.md`` ("A limit on the
        kicks") has the runs: 24 narrowed the spread on rat783 and pr1002 with m = 10 but was
        worse on pr1002 with m = 7, and no better on average.
    route_kicks : int
        Double-bridge kicks when a longest route above the exact limit is re-routed
        at the end of a round.
    engine : str
        ``local`` (this module's search), ``ortools`` (OR-Tools warm start), or
        ``local+ortools`` (local search on half the budget, then OR-Tools from its result).
    kick : str
        ``ruin`` (remove a cluster of nearby targets and reinsert them greedily) or
        ``random`` (move single random targets to random routes).
    accept : float or None
        Simulated-annealing temperature as a fraction of the best makespan, cooled
        linearly to 0 over the budget; 0 accepts only improvements.  ``None`` (the
        default) is :data:`LONG_ROUTE_ACCEPT` when the routes are long (more than
        :data:`~tetherplan.heuristic.search.state.LONG_ROUTES` targets per vehicle), else 0.
        ``results/mtsp/README.md`` has the runs behind it: at scale annealing is what brings
        the search close to LKH-3; on TSPLIB instances of 51-99 targets it was lower in 6 of
        24 runs (by up to 2.9 %) and higher in 2 (by at most 0.06 %).  It stays off on
        shorter routes so that the published runs at those sizes stay reproducible; pass
        ``accept=0.01`` to anneal there too.
    neighbours : int
        Nearest targets per target in the granular scans of long route pairs
        (:mod:`tetherplan.heuristic.search.granular`; only with more than
        :data:`~tetherplan.heuristic.search.state.LONG_ROUTES` targets per vehicle); 0 scans
        every candidate of every pair.
    allocations : int
        On instances with at most this many allocations (``m ** n``, and
        :func:`.allocations.listable`), the search starts from the best of them all with optimal
        tours when that beats the input; 0 never.
    start : str
        Where the local search starts: ``input`` (the given routes), ``sweep`` (angular sectors
        around a depot that all vehicles share, :func:`.sweep.sweep_routes`), or ``auto`` (the
        default): the sweep with one depot and long routes for the ``local`` engines, else the
        input.  Unless the start is ``sweep``, on instances whose allocations are listed
        (``allocations``) the best listed one is the start if it beats the input.  Whatever the start,
        the input is returned if the search found nothing better.
    """

    iterations: int = 200
    time_limit: float | None = None
    seed: int = 0
    kick_size: int = 3
    kick_growth: int = 25
    kick_limit: int = 0
    route_kicks: int = 20
    engine: str = "local"
    kick: str = "ruin"
    accept: float | None = None
    neighbours: int = NEIGHBOURS
    allocations: int = LIMIT
    start: str = "auto"

    def __post_init__(self) -> None:
        if self.allocations < 0:
            raise TetherplanError(f"allocations must not be negative, got {self.allocations}")
        if self.start not in STARTS:
            raise TetherplanError(f"unknown start '{self.start}' (known: {', '.join(STARTS)})")
        if self.kick not in KICKS:
            raise TetherplanError(f"unknown kick '{self.kick}' (known: {', '.join(KICKS)})")
        if self.accept is not None and not 0.0 <= self.accept < float("inf"):  # NaN fails too
            raise TetherplanError(f"accept must be a finite fraction, not negative, got {self.accept}")
        if self.engine not in ENGINES:
            raise TetherplanError(f"unknown improvement engine '{self.engine}' (known: {', '.join(ENGINES)})")
        if self.neighbours < 0:
            raise TetherplanError(f"neighbours must not be negative, got {self.neighbours}")
        if self.kick_limit != 0 and self.kick_limit < self.kick_size:
            raise TetherplanError(f"kick_limit must be 0 or at least kick_size, got {self.kick_limit}")
        if self.kick_size < 1 or self.kick_growth < 0:
            raise TetherplanError(
                f"kick_size must be positive and kick_growth not negative, got {self.kick_size} and {self.kick_growth}"
            )
        if self.iterations < 0:
            raise TetherplanError(f"iterations must not be negative, got {self.iterations}")
        if self.time_limit is not None and self.time_limit < 0:
            raise TetherplanError(f"the improvement time limit must not be negative, got {self.time_limit}")

    def temperature(self, n: int, m: int) -> float:
        """The annealing temperature ``accept`` for ``n`` targets and ``m`` vehicles (``None`` resolved)."""
        if self.accept is not None:
            return self.accept
        return LONG_ROUTE_ACCEPT if long_routes(n, m) else 0.0


@dataclass(frozen=True)
class ImproveResult:
    """Improved routes and the objective before and after.

    Attributes
    ----------
    routes : tuple of tuple of int
        One route per vehicle.
    makespan, total : float
        Longest and summed tour time of ``routes``.
    initial_makespan, initial_total : float
        The same for the input routes.
    rounds : int
        Kick + descent rounds run by the local engine.
    moves : int
        Improving moves applied (an accepted OR-Tools result counts as one).
    seconds : float
        Wall time.
    start : str
        Where the search started: ``input``, ``listed`` (the best listed allocation) or ``sweep``
        (:attr:`ImproveParams.start`).
    """

    routes: tuple[tuple[int, ...], ...]
    makespan: float
    total: float
    initial_makespan: float
    initial_total: float
    rounds: int
    moves: int
    seconds: float
    start: str = "input"


def _check_routes(instance: Instance, routes: Sequence[Sequence[int]]) -> None:
    if len(routes) != instance.m:
        raise TetherplanError(f"{len(routes)} routes given for {instance.m} vehicles")
    seen = sorted(int(t) for r in routes for t in r)
    if seen != list(range(instance.n)):
        raise TetherplanError("the routes must visit every target exactly once")


def _local(search: Search, params: ImproveParams, deadline: float, rounds: int) -> int:
    """The iterated local search; returns the number of rounds run."""
    rng = np.random.default_rng(params.seed)
    limit = params.kick_limit
    for k in range(search.m):
        search.reroute(k, exact_limit=EXACT_LIMIT)
    search.descend(deadline)
    best_key, best = search.key(), search.snapshot()
    current, current_key = best, best_key
    start = time.perf_counter()
    last_line = start
    stall = 0
    done = 0
    for done in range(1, rounds + 1):
        now = time.perf_counter()
        if now >= deadline:
            done -= 1
            break
        if now - last_line >= PROGRESS_EVERY:  # a 60 s search at n = 1000 would say nothing otherwise
            last_line = now
            log.info("improve: round %d, best makespan %.6g, %.1f s", done, best_key[0], now - start)
        # kicks grow while the search stalls: size * (1 + rounds without a new best // growth)
        steps = stall // params.kick_growth if params.kick_growth else 0
        size = min(max(1, search.n // 4), params.kick_size * (1 + steps))
        if limit and size > limit:
            # large kicks are slow and seldom find a new best: go back to the best, kick small again
            search.restore(best)
            current, current_key = best, best_key
            stall, size = 0, params.kick_size
        if params.kick == "ruin":
            search.ruin_kick(rng, size)
        else:
            search.random_kick(rng, size)
        search.descend(deadline)
        crit = int(np.argmax(search.times))
        search.reroute(crit, kicks=params.route_kicks, seed=params.seed + done, exact_limit=EXACT_LIMIT)
        search.descend(deadline)
        key = search.key()
        if better(key, best_key):
            best_key, best = key, search.snapshot()
            current, current_key = best, key
            stall = 0
            continue
        stall += 1
        # simulated-annealing acceptance on the makespan (Kirkpatrick et al., Science 220, 1983):
        # temperature accept * best makespan, cooled linearly over the budget
        progress = done / rounds if rounds < 10**8 else 0.0
        if np.isfinite(deadline) and deadline > start:
            progress = max(progress, (time.perf_counter() - start) / (deadline - start))
        temp = params.temperature(search.n, search.m) * best_key[0] * max(0.0, 1.0 - progress)
        worse = key[0] - current_key[0]
        if better(key, current_key) or (temp > 0 and rng.random() < np.exp(-max(worse, 0.0) / temp)):
            current, current_key = search.snapshot(), key
        else:
            search.restore(current)
    search.restore(best)
    return done


def improve_routes(
    instance: Instance, routes: Sequence[Sequence[int]], params: ImproveParams | None = None
) -> ImproveResult:
    """Improve ``routes`` (one per vehicle) for the lexicographic (makespan, total time) objective.

    Parameters
    ----------
    instance : Instance
    routes : sequence of sequence of int
        One route per vehicle covering every target exactly once.
    params : ImproveParams, optional
        Budget (``iterations`` and optional ``time_limit``), seed and engine.

    Returns
    -------
    ImproveResult
        The improved routes; never worse than ``routes``.
    """
    params = params or ImproveParams()
    _check_routes(instance, routes)
    start = time.perf_counter()
    deadline = start + params.time_limit if params.time_limit is not None else float("inf")
    search = Search(instance, routes, params.neighbours)
    initial_key = search.key()
    initial = search.snapshot()
    began = "input"
    sweep = use_sweep(instance, params.start) and (params.start == "sweep" or params.engine != "ortools")
    if sweep:  # auto asks for it only on long routes, which are never listed; asked for, it wins
        # petals around the shared depot, as LKH-3's best-known tours are (module sweep); the
        # search from a split TSP tour kept routes crossing each other (pr1002, m = 10)
        sectors = sweep_routes(instance, search.dist)
        search.restore((sectors, np.array([search.tour_time(k, r) for k, r in enumerate(sectors)])))
        began = "sweep"
    elif listable(instance, params.allocations):
        # a few thousand allocations: start from the best of them all (with optimal tours), which the
        # search can then only shorten in total; on gaps-n6-m3-s2 it had missed it by 0.09 %
        best = Search(instance, next(ranked_route_sets(instance))[1], params.neighbours)
        if better(best.key(), search.key()):
            search.restore((best.routes, best.times))
            search.moves += 1  # as an accepted OR-Tools result counts one
            began = "listed"
    rounds = 0
    if params.engine in ("local", "local+ortools"):
        local_deadline = deadline
        if params.engine == "local+ortools" and params.time_limit is not None:
            local_deadline = start + params.time_limit / 2
        rounds = _local(search, params, local_deadline, params.iterations)
    if params.engine in ("ortools", "local+ortools"):
        _ortools(instance, search, params, deadline)
    if not better(search.key(), initial_key):
        search.restore(initial)
    ms, total = search.key()
    log.debug("improve: makespan %.6g -> %.6g in %d moves", initial_key[0], ms, search.moves)
    return ImproveResult(
        routes=tuple(tuple(r) for r in search.routes),
        makespan=ms,
        total=total,
        initial_makespan=initial_key[0],
        initial_total=initial_key[1],
        rounds=rounds,
        moves=search.moves,
        seconds=time.perf_counter() - start,
        start=began,
    )


def _ortools(instance: Instance, search: Search, params: ImproveParams, deadline: float) -> None:
    """Warm-start OR-Tools from the search's routes; keep its routes if they are better."""
    from ..ortools import OrToolsParams, solve_ortools

    if params.time_limit is not None:
        left = deadline - time.perf_counter()
        if left <= 0.01:
            return
        otp = OrToolsParams(time_limit=left)
    else:
        otp = OrToolsParams(time_limit=3600.0, solution_limit=max(1, params.iterations))
    result = solve_ortools(instance, otp, initial_routes=search.routes)
    cand = Search(instance, result.routes, params.neighbours)
    if better(cand.key(), search.key()):
        search.routes, search.times = cand.routes, cand.times
        search.touch(*range(search.m))
        search.moves += 1
