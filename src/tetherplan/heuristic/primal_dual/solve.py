"""The primal-dual allocation heuristic with W trials (Patil, Park & Bae 2023, Algorithm 1).

One trial, for fixed weights ``W_k``: put the vehicles in chain order, run the main
loop (Algorithm 3, :mod:`.forest`), prune (Algorithm 4, :mod:`.prune`), give
empty vehicles a target, route each target set with ``route`` and take the makespan
``max_k tour_time(k, route_k)``.  Tethers are ignored.

**The two readings of Algorithm 1.**  Line 1 sets ``W_k = 1/k`` while the text and
line 5 demand ``W_1 cost^1 <= ... <= W_m cost^m``; with equal speeds these disagree.
Both readings start from ``W_k = 1/k`` (vehicle index ``k`` as in the instance) and
differ in the direction of the chain of constraint (3):

* ``"monotone"`` (default): the chain runs in increasing ``W_k / speed_k`` (so that
  ``W_k cost^k`` is non-decreasing along it, as the text and line 5 require); with
  ``W_k = 1/k`` the vehicles are chained ``m, m-1, ..., 1``: line 1 indexes them the
  opposite way.  We chose it because the condition is stated twice and is the
  structural assumption of the primal-dual method the paper builds on, while
  ``1/k`` is one line with no stated reason.
* ``"printed"``: the chain runs ``1, ..., m`` with ``W_k = 1/k`` as printed, i.e. in
  decreasing ``W_k / speed_k``: the monotone condition is read as misprinted.

Either way the chain order is re-derived from ``W`` at every trial, so any positive
``W`` satisfies the reading's condition after relabelling: the rule below can move
``W`` freely.

**This project's W rule (not published; Algorithm 1, line 5).**  Trial 1 is the
printed ``W_k = 1/k``; trial 2 (``neutral``) puts every vehicle at equal effective
cost, ``W_k`` proportional to ``speed_k`` (the main loop is scale-free, so this is the
one neutral point).  Then multiplicative balancing with backtracking, from the best
trial so far:

    W_k <- W_k * clip(tau_k / mean(tau), 1/max_factor, max_factor) ** step,   then sum W = 1

where ``tau_k`` is vehicle ``k``'s tour time in the best trial.  A vehicle with a long
tour gets a larger ``W_k``, which slows its growth and raises its workload in the
pruning, so it gets fewer targets (the known direction).  A trial that does not
improve the makespan halves ``step`` (``shrink``) and the next trial restarts from the
best ``W``; the search stops after ``patience`` trials in a row without improvement
(``patience = 1`` is the paper's "until there is no improvement") or ``max_trials``.
The parameters are in :class:`PrimalDualParams`.  The trial the rule would try next if
the running one does not improve runs beside it on a second thread (:mod:`.pool`); the
trials recorded, and so the result, are those of the sequential search.  :func:`grid_primal_dual` is the
plain alternative: a grid of ``W`` (sampled with a seed when the product is large).

**The dual certificate.**  Every trial's duals, normalised by ``sum W``, are feasible
for (1)-(4), so ``2 sum_S Y_1(S) / sum W`` is a valid lower bound on the optimal
makespan (see :mod:`.certificate` for the argument and the explicit checks); the result
keeps the largest over the trials.  It is weak for many vehicles but beat the
round-trip bound on every instance with m = 3 in the benchmark.

**What decides the allocation (measured, ``benchmarks/primal_dual_bench.py``, 20
instances per size of the paper's distribution).**  Under the default reading nearly
every target ends in several depots' trees, so the pruning's W-weighted balancing
(Algorithm 4, lines 8-11) hands out most targets and ``W`` acts mainly through it.
The readings that make the main loop decisive are far worse: ``"printed"`` lets the
last vehicle of the chain take almost everything (makespan 1.7-2.8 times the
default's), as do ``stop="covered"`` and ``cascade=True`` (1.5-3.2 times on 4 seeds).
The W rule beats a 12-point grid by 2-10% in mean makespan and a 36-point grid by
0.1-8%, with about 6-8 trials; the paper's stop rule (``patience=1``, no neutral
trial) is 1-4% worse with about 4 trials.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError
from ...instance import Instance
from ...tours import simple_tour
from .certificate import DualSolution, dual_objective
from .costs import vehicle_costs
from .forest import PrimalDualForest
from .loop import cost_stack
from .params import PrimalDualParams, PrimalDualResult, Reading, RouteFn, Trial
from .pool import TrialPool, default_workers
from .prune import fill_empty, prune

log = logging.getLogger(__name__)
Run = tuple[Trial, PrimalDualForest]  # a finished trial and its main loop (for the certificate)

Floats = Sequence[float] | NDArray[np.float64]  # per-vehicle numbers: a list or an instance's array


def initial_weights(m: int) -> tuple[float, ...]:
    """Algorithm 1, line 1: ``W_k = 1/k`` (``k = 1 .. m``), normalised to sum 1."""
    w = 1.0 / np.arange(1, m + 1)
    return tuple(float(x) for x in w / w.sum())


def chain_order(weights: Floats, speeds: Floats, reading: Reading) -> tuple[int, ...]:
    """The vehicles in the order of constraint (3) for ``reading`` (ties by index).

    ``"monotone"``: increasing ``W_k / speed_k`` (``W_k cost^k`` non-decreasing along the
    chain); ``"printed"``: decreasing.
    """
    eff = [float(w) / float(s) for w, s in zip(weights, speeds, strict=True)]
    sign = 1.0 if reading == "monotone" else -1.0
    return tuple(sorted(range(len(eff)), key=lambda k: (sign * eff[k], k)))


class _Evaluator:
    """Runs trials on one instance, caching cost matrices and routes."""

    def __init__(self, instance: Instance, params: PrimalDualParams, route: RouteFn) -> None:
        self.instance = instance
        self.params = params
        self.route = route
        # one (m, N, N) stack that every trial's main loop reads through its chain order, without copies
        stack, self.travel = vehicle_costs(instance, service_in_costs=params.service_in_costs)
        self.cost_stack = cost_stack(stack)
        self.costs = stack  # by vehicle index: (m, N, N)
        self.routes: dict[tuple[int, tuple[int, ...]], tuple[int, ...]] = {}
        self.history: list[Trial] = []
        self.cert: tuple[Trial, PrimalDualForest] | None = None

    def _route(self, k: int, nodes: tuple[int, ...]) -> tuple[int, ...]:
        key = (k, nodes)
        if key not in self.routes:
            if not nodes:
                self.routes[key] = ()
            else:
                order = self.route(self.travel[k], self.instance.n, list(nodes))
                if sorted(order) != sorted(nodes):
                    raise RuntimeError(f"route callable returned {order} for nodes {list(nodes)}")
                self.routes[key] = tuple(int(x) for x in order)
        return self.routes[key]

    def run(self, weights: Floats, cancel: Callable[[], bool] | None = None) -> Run | None:
        """One trial for ``weights``, not yet recorded; ``None`` if ``cancel()`` said yes on the way.

        Thread-safe: it reads the shared cost stack and fills the route cache (a route is a
        function of its vehicle and target set, so two threads computing one agree).
        """
        inst, prm = self.instance, self.params
        w = np.asarray(weights, dtype=float)
        w = w / w.sum()
        order = chain_order(w, inst.speed, prm.reading)
        chain_w = [w[k] for k in order]
        loop = PrimalDualForest(self.cost_stack, chain_w, layers=order, stop=prm.stop, cascade=prm.cascade)  # Alg. 2
        if loop.finish(cancel) is None:  # Algorithm 3
            return None
        pos = {k: p for p, k in enumerate(order)}
        trees = loop.depot_trees()
        alloc = prune(
            self.costs,
            [trees[pos[k]] for k in range(inst.m)],
            rule=prm.pruning,
            weights=w if prm.weighted_pruning else None,
        )  # Algorithm 4, lines 1-14
        alloc = fill_empty(self.costs, alloc)  # lines 15-17
        routes = tuple(self._route(k, alloc.sets[k]) for k in range(inst.m))  # line 18
        times = tuple(inst.tour_time(k, list(r)) for k, r in enumerate(routes))
        result = Trial(
            weights=tuple(float(x) for x in w),
            order=order,
            routes=routes,
            tour_times=times,
            makespan=max(times),
            dual_bound=2.0 * loop.dual_total(0),  # objective (1); sum W = 1 here
            events=loop.events,
            shared=alloc.shared,
        )
        return result, loop

    def record(self, run: Run) -> Trial:
        """Append a finished trial to the history (and keep its forest if its dual bound is the best)."""
        result, loop = run
        if self.cert is None or result.dual_bound > self.cert[0].dual_bound:
            self.cert = (result, loop)
        self.history.append(result)
        return result

    def trial(self, weights: Sequence[float]) -> Trial:
        """Run and record one trial."""
        run = self.run(weights)
        assert run is not None  # nothing can cancel it
        return self.record(run)

    def certificate(self) -> DualSolution:
        """The duals of the trial with the largest dual objective, indexed by vehicle."""
        assert self.cert is not None
        trial, loop = self.cert
        pos = {k: p for p, k in enumerate(trial.order)}
        by_vehicle = [pos[k] for k in range(self.instance.m)]
        duals, forests, comps = loop.duals(), loop.forests(), loop.components()
        return DualSolution(
            order=trial.order,
            weights=trial.weights,
            duals=tuple(duals[p] for p in by_vehicle),
            forests=tuple(forests[p] for p in by_vehicle),
            components=tuple(comps[p] for p in by_vehicle),
        )

    def result(self, search: str, polish: RouteFn | None = None, workers: int = 1) -> PrimalDualResult:
        """The best trial, its routes polished (one vehicle per call, on ``workers`` threads), and the certificate.

        With threads, the certificate is built on this one while the tours are polished: the
        polish's local searches release the GIL.
        """
        best = min(self.history, key=lambda tr: tr.makespan)  # Algorithm 1, line 7 (first of ties)
        routes = list(best.routes)
        dual = None
        if polish is not None:
            todo = [k for k, r in enumerate(routes) if len(r) >= 3]

            def polished(k: int) -> list[int]:  # a function of its vehicle alone: any thread, same tour
                return [int(x) for x in polish(self.travel[k], self.instance.n, list(routes[k]))]

            if workers > 1 and len(todo) > 1:
                with ThreadPoolExecutor(max_workers=workers) as pool:
                    pending = pool.map(polished, todo)  # submitted at once
                    dual = self.certificate()
                    cands = list(pending)
            else:
                cands = [polished(k) for k in todo]
            for k, cand in zip(todo, cands, strict=True):
                r = routes[k]
                if sorted(cand) != sorted(r):
                    raise RuntimeError(f"polish returned {cand} for nodes {sorted(r)}")
                if self.instance.tour_time(k, cand) < self.instance.tour_time(k, list(r)):
                    routes[k] = tuple(cand)
        makespan = max(self.instance.tour_time(k, list(r)) for k, r in enumerate(routes))
        if dual is None:
            dual = self.certificate()
        return PrimalDualResult(
            routes=tuple(routes),
            makespan=makespan,
            weights=best.weights,
            order=best.order,
            trials=len(self.history),
            events=sum(tr.events for tr in self.history),
            dual_bound=dual_objective(dual),
            dual=dual,
            history=tuple(self.history),
            search=search,
            params=self.params,
        )


def _key(weights: NDArray[np.float64]) -> tuple[float, ...]:
    """Weights the rule counts as already tried (normalised, to 12 decimals)."""
    return tuple(np.round(weights, 12))


def next_weights(
    best: Trial, step: float, fails: int, tried: set[tuple[float, ...]], done: int, prm: PrimalDualParams
) -> tuple[NDArray[np.float64] | None, float, int]:
    """The W rule's next weights from ``best`` (module docstring), with its ``step`` and ``fails`` then.

    Weights already ``tried`` count as a trial without improvement (the step shrinks);
    ``None`` once ``done`` trials reach ``max_trials`` or ``fails`` reach ``patience``.
    """
    while done < prm.max_trials and fails < prm.patience:
        tau = np.array(best.tour_times)
        mean = float(tau.mean())
        if mean <= 0:
            break
        factor = np.clip(tau / mean, 1.0 / prm.max_factor, prm.max_factor) ** step
        w = np.array(best.weights) * factor
        w = w / w.sum()
        if _key(w) not in tried:
            return w, step, fails
        fails += 1  # no move left at this step
        step *= prm.shrink
    return None, step, fails


def solve_primal_dual(
    instance: Instance,
    params: PrimalDualParams | None = None,
    *,
    route: RouteFn = simple_tour,
    weights: Sequence[float] | None = None,
    polish: RouteFn | None = None,
    workers: int | None = None,
) -> PrimalDualResult:
    """Algorithm 1 with this project's W rule (module docstring).

    Parameters
    ----------
    instance : Instance
    params : PrimalDualParams, optional
    route : callable
        ``route(cost_matrix, start_index, nodes) -> ordered list`` of ``nodes``; called
        with vehicle ``k``'s travel-time matrix and its depot index ``n``.
    weights : sequence of float, optional
        Starting ``W`` (default: ``1/k``, line 1).
    polish : callable, optional
        A stronger router with the same interface, applied once to the best trial's
        target sets; a vehicle keeps the shorter of the two tours.
    workers : int, optional
        Threads for the trials (default :func:`.pool.default_workers`): with two, the trial
        the rule asks for next if the running one does not improve runs beside it
        (:mod:`.pool`), and ``polish`` routes the vehicles on as many threads.  So ``route``
        and ``polish`` must be thread-safe, functions of their arguments alone (also because
        a trial run ahead may be thrown away).  The result is the same for any number.

    Returns
    -------
    PrimalDualResult
    """
    prm = params or PrimalDualParams()
    ev = _Evaluator(instance, prm, route)
    w0 = initial_weights(instance.m) if weights is None else tuple(float(x) for x in weights)
    if len(w0) != instance.m or any(not (x > 0 and np.isfinite(x)) for x in w0):
        raise TetherplanError(f"need {instance.m} positive finite weights")
    first = np.asarray(w0, dtype=float)
    tried = {_key(first / first.sum())}  # the trial normalises its weights
    neutral = None
    if prm.neutral and prm.max_trials > 1:  # equal effective costs W_k cost^k = distance
        neutral = np.asarray(instance.speed, dtype=float)
        neutral = neutral / neutral.sum()
        if _key(neutral) in tried:
            neutral = None
    threads = default_workers() if workers is None else workers
    with TrialPool(ev.run, threads) as pool:
        if neutral is not None:
            pool.start(neutral)  # independent of the first: side by side
        best = ev.record(pool.take(first))
        if neutral is not None:
            tried.add(_key(neutral))
            trial = ev.record(pool.take(neutral))
            if trial.makespan < best.makespan * (1 - 1e-12):
                best = trial
        step, fails = prm.step, 0
        while True:
            w, step, fails = next_weights(best, step, fails, tried, len(ev.history), prm)
            if w is None:
                break
            tried.add(_key(w))
            # what the rule tries next should this trial not improve: run it alongside
            ahead = next_weights(best, step * prm.shrink, fails + 1, tried, len(ev.history) + 1, prm)[0]
            if ahead is not None:
                pool.start(ahead)
            trial = ev.record(pool.take(w))
            log.debug("W trial %d: makespan %.6g (best %.6g)", len(ev.history), trial.makespan, best.makespan)
            if trial.makespan < best.makespan * (1 - 1e-12):
                best, fails = trial, 0
                pool.drop()
            else:
                fails += 1
                step *= prm.shrink
    return ev.result("rule", polish, threads)


def grid_weights(
    m: int, speeds: Floats, levels: Sequence[float], max_points: int, seed: int
) -> list[tuple[float, ...]]:
    """Points ``W_k = speed_k * level`` of the product grid (first vehicle fixed at 1: ``W`` is scale-free).

    All ``len(levels) ** (m - 1)`` points when that is at most ``max_points``; otherwise
    the all-ones point and ``max_points - 1`` distinct points drawn with ``seed``.
    """
    lv = np.asarray(levels, dtype=float)
    if len(lv) == 0 or np.any(lv <= 0):
        raise TetherplanError("grid levels must be positive")
    sp = np.asarray(speeds, dtype=float)
    total = len(lv) ** (m - 1)
    codes: list[tuple[int, ...]]
    if total <= max_points:
        shape = (len(lv),) * (m - 1)
        codes = [tuple(int(x) for x in np.unravel_index(i, shape)) if m > 1 else () for i in range(total)]
    else:
        rng = np.random.default_rng(seed)
        one = int(np.argmin(np.abs(lv - 1.0)))
        codes = [(one,) * (m - 1)]
        seen = {codes[0]}
        while len(codes) < max_points:
            c = tuple(int(x) for x in rng.integers(0, len(lv), size=m - 1))
            if c not in seen:
                seen.add(c)
                codes.append(c)
    points = []
    for c in codes:
        g = np.concatenate([[1.0], lv[list(c)]]) if m > 1 else np.ones(1)
        w = sp * g
        points.append(tuple(float(x) for x in w / w.sum()))
    return points


def grid_primal_dual(
    instance: Instance,
    params: PrimalDualParams | None = None,
    *,
    route: RouteFn = simple_tour,
    levels: Sequence[float] = (0.5, 0.71, 1.0, 1.41, 2.0),
    max_points: int = 12,
    seed: int = 0,
    polish: RouteFn | None = None,
    workers: int | None = None,
) -> PrimalDualResult:
    """The plain alternative to the W rule: try every point of :func:`grid_weights`, keep the best.

    ``levels`` multiply ``speed_k`` (level 1 everywhere = equal effective costs);
    ``polish`` and ``workers`` as in :func:`solve_primal_dual` (the points are independent, so
    ``workers`` of them run at once; they are recorded in the grid's order).
    """
    prm = params or PrimalDualParams()
    ev = _Evaluator(instance, prm, route)
    points = [np.asarray(w, dtype=float) for w in grid_weights(instance.m, instance.speed, levels, max_points, seed)]
    threads = default_workers() if workers is None else workers
    with TrialPool(ev.run, threads) as pool:
        for w in points:
            pool.start(w)
        for w in points:
            ev.record(pool.take(w))
    return ev.result("grid", polish, threads)
