"""The search over the trial makespan ``T``: column generation at each ``T``, certificates, bracketing.

At a trial ``T`` the restricted master (:mod:`.master`) is solved and priced: first by the
heuristic labeling (dominance ignoring the ng-memories), then, when that finds nothing, by the exact one
with thresholds ``-mu_k + phase1 / (2m)``.  If the exact bounds satisfy
``sum pi - sum UB_k > REL_MARGIN sum pi`` the trial is proven infeasible (:mod:`.certificate`);
if the master's phase-1 objective reaches 0 the covering LP is feasible and ``T`` cannot be
proven.  The interval ``[lo, hi]`` shrinks either way; the next ``T`` is a safeguarded secant on
the phase-1 objective (a Newton-like step), else the midpoint.  Only proven ``T`` ever become
the bound, so stopping at any time is valid.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError
from ...instance import Instance
from .certificate import Certificate, certificate_margin, required_margin
from .cuts import MAX_CUTS, RowCuts, memory_of, violated
from .master import Master, MasterSolution
from .pricing import DEFAULT_NG_SIZE, EXACT_LABEL_CAP, Priced, VehiclePricer, feasible_limit, twin_of
from .result import SetPartBound, Trial
from .start import heuristic_plan, round_trip, seed_routes

logger = logging.getLogger(__name__)

FEASIBLE_EPS = 1e-7  # phase-1 objective below this: the covering LP counts as feasible at T
HEURISTIC_ROUTES = 10  # routes per vehicle and call of the heuristic pricing
HEURISTIC_LABELS = 300_000  # labels per heuristic call (its routes are real; it proves nothing)
MIN_LABEL_CAP = 10_000  # the least label cap of an exact call near the deadline
PROGRESS_EVERY = 30.0  # seconds between the progress lines of one long trial (exact pricing rounds)
CUTS_PER_ROUND = 8  # subset-row cuts added per separation (MAX_CUTS in all); 16 made pricing heavier


class ColumnSearch:
    """State shared by the trials: pricers, master, counters, deadline."""

    def __init__(
        self,
        instance: Instance,
        ng_size: int,
        deadline: float,
        log: Callable[..., None],
        dssr: bool = False,
        pooled: bool = False,
        recheck_walks: bool = False,
        cuts: bool = False,
        label_cap: int | None = None,
    ) -> None:
        self.instance = instance
        self.use_dssr = dssr
        self.recheck_walks = recheck_walks
        self.use_cuts = cuts
        self.rows = RowCuts.none(instance.n)  # the master's subset-row cuts and their last charges
        self.label_cap = EXACT_LABEL_CAP if label_cap is None else label_cap  # labels per exact call
        # interchangeable vehicles (same depot and speed: the same travel times) share one pricer,
        # so one call prices them all (and DSSR grows their ng-sets together)
        self.twin = twin_of(instance)
        shared = {k: VehiclePricer(instance, k, ng_size) for k in sorted(set(self.twin))}
        self.pricers = [shared[self.twin[k]] for k in range(instance.m)]
        # pooled: twins share their columns and one vehicle row (no assignment rules then, so not
        # for branch-and-price, whose nodes treat twins apart)
        self.master = Master(instance.n, instance.m, self.twin if pooled else None)
        self.deadline = deadline
        self.log = log
        self.iterations = 0
        self.last: MasterSolution | None = None  # the last master solution of the last trial
        self.label_rate: float | None = None  # labels per second of the exact pricing, slowest seen
        self.cut_short = False  # an exact call stopped at a label cap lowered for the deadline
        self.round_calls = instance.m  # pricing calls of the current round (one per group of twins)
        for k in range(instance.m):
            for i in range(instance.n):
                self.add(k, (i,))

    def add(self, k: int, route: tuple[int, ...], duration: float | None = None) -> bool:
        """Add a column (duration recomputed when not given)."""
        if duration is None:
            duration = self.pricers[k].duration(route)
        return self.master.add(k, route, duration)

    def seed(self, routes: list[list[int]]) -> None:
        """First columns from a plan's routes (:func:`.start.seed_routes`), each also given to the
        route's vehicle's twins (a route of one is a route of the other, of the same duration)."""
        for k, route in seed_routes(routes, self.instance.m):
            for e in range(self.instance.m):
                if self.twin[e] == self.twin[k]:
                    self.add(e, route)

    def add_priced(self, k: int, res: Priced, mu_k: float, *, walks: bool = False) -> int:
        """Add the routes of ``res`` that improve on ``-mu_k``; return how many.

        Without DSSR every route is added as found, a target counted once per visit (the relaxed
        master).  With DSSR only the elementary routes are, as a revisiting walk would cover no
        better than its elementary shortcut (also in ``res``, no longer) under capped coverage;
        with ``walks`` the revisiting walks are added instead, per visit, for when the ng-sets
        can grow no further.
        """
        added = 0
        walks = walks or not self.use_dssr  # without DSSR: the ng-relaxed master, every walk as found
        for route, dur, prize in zip(res.routes, res.durations, res.prizes, strict=True):
            if self.use_dssr and (len(set(route)) != len(route)) != walks:
                continue
            if prize > -mu_k + 1e-9 and dur <= self.master.limit and self.master.add(k, route, dur, per_visit=walks):
                added += 1
        return added

    def dssr(self, priced: Sequence[Priced]) -> int:
        """Grow the ng-neighbourhoods along the cycles of the priced walks; return the additions."""
        grown = 0
        seen: set[int] = set()
        for k, res in enumerate(priced):
            if id(res) in seen:
                continue  # a twin priced with the same call
            seen.add(id(res))
            for route in res.routes:
                if len(set(route)) != len(route):
                    grown += self.pricers[k].forbid_cycles(route)
        return grown

    def exact_price(self, k: int, prize: NDArray[np.float64], t: float, theta: float) -> Priced:
        """Exact pricing of vehicle ``k`` (its ``ub`` bounds every route's prize), with a label cap
        that the time left can afford at the label rate measured so far: a capped call still
        returns a valid, weaker bound (:mod:`.labeling`), and the deadline is kept."""
        cap = self.label_cap
        left = self.deadline - time.perf_counter()
        if self.label_rate is not None and np.isfinite(left):
            cap = int(min(self.label_cap, max(MIN_LABEL_CAP, self.label_rate * left / self.round_calls)))
        t0 = time.perf_counter()
        res = self.pricers[k].price(np.maximum(prize, 0.0), t, theta, label_cap=cap, cuts=self.rows)
        spent = time.perf_counter() - t0
        self.cut_short |= cap < self.label_cap and not res.complete
        if res.labels > 10_000 and spent > 0:
            rate = res.labels / spent
            self.label_rate = rate if self.label_rate is None else min(self.label_rate, rate)
        return res

    @property
    def pricing_calls(self) -> int:
        return sum(p.calls for p in {id(p): p for p in self.pricers}.values())

    def price_all(
        self, prizes: Sequence[NDArray[np.float64]], thresholds: Sequence[float], call: Callable[..., Priced]
    ) -> list[Priced]:
        """``call(k, prize, theta)`` for every vehicle, once per group of twins with the same prizes.

        A twin's pricing problem is its representative's (same travel times and prizes), so one
        call at the group's least threshold answers for all: its routes are the best routes above
        that threshold (up to the call's ``max_routes``), each member keeps those above its own
        (:meth:`add_priced`), and its ``ub`` (at least that threshold, bounding every route's
        prize) is a valid bound for each member.
        """
        groups: list[list[int]] = []
        for k in range(len(prizes)):
            for group in groups:
                e = group[0]
                if self.twin[e] == self.twin[k] and np.array_equal(prizes[e], prizes[k]):
                    group.append(k)
                    break
            else:
                groups.append([k])
        self.round_calls = len(groups)  # the exact calls' label caps share the time left
        out: dict[int, Priced] = {}
        for group in groups:
            res = call(group[0], prizes[group[0]], min(thresholds[e] for e in group))
            out.update((e, res) for e in group)
        return [out[k] for k in range(len(prizes))]

    def trial(self, t: float, allow: NDArray[np.bool_] | None = None) -> tuple[Trial, Certificate | None]:
        """Column generation at ``T = t`` until a proof, LP feasibility, the label cap or the deadline.

        ``allow[k, i]`` (a branch-and-price node's rules) says whether vehicle ``k`` may serve
        target ``i``: its pricing sees prize 0 at the others (the labeling never visits a target
        without prize), so its bound covers exactly its allowed routes and a proof is one for the
        node.  The certificate returned is the root's kind only when ``allow`` is None.
        """
        m = self.instance.m
        self.master.restrict(feasible_limit(t), allow)
        phase1 = float("nan")
        count = 0
        rechecked = False
        began = last_line = time.perf_counter()
        while True:
            if time.perf_counter() > self.deadline:
                return Trial(t, "time_limit", phase1, count), None
            sol = self.master.solve()
            self.last = sol
            count += 1
            self.iterations += 1
            phase1 = sol.objective
            if phase1 <= FEASIBLE_EPS:
                # feasible: cut the point off by subset-row cuts while some are violated (they hold
                # for every plan at every T, so they stay for the later trials)
                room = MAX_CUTS - len(self.master.cuts)
                if self.use_cuts and room > 0:
                    support = [(route, x) for _, route, x in sol.support]
                    found = violated(support, self.instance.n, set(self.master.cuts), min(room, CUTS_PER_ROUND))
                    for triple in found:  # limited memory: what the support's charged pairs pass through
                        self.master.add_cut(triple, memory_of(triple, [route for route, _ in support]))
                    if found:
                        continue
                # feasible with walks in the support: once per trial, drop the walks and let the
                # pricing at this T bring back those it still finds (Master.drop_walks)
                walks = any(len(set(route)) != len(route) for _, route, _ in sol.support)
                if self.recheck_walks and walks and not rechecked:
                    rechecked = True
                    self.master.drop_walks()
                    continue
                return Trial(t, "feasible", phase1, count), None
            pi = np.clip(sol.pi, 0.0, 1.0)
            mu = np.minimum(sol.mu, 0.0)
            self.rows = RowCuts.of(self.instance.n, self.master.cuts, sol.sigma, self.master.cut_memory)
            prizes = [pi if allow is None else np.where(allow[k], pi, 0.0) for k in range(m)]
            added = 0
            heuristic = self.price_all(
                prizes,
                [-mu[k] + 1e-7 for k in range(m)],
                lambda k, prize, theta: self.pricers[k].price(
                    prize, t, theta, loose=True, max_routes=HEURISTIC_ROUTES, label_cap=HEURISTIC_LABELS, cuts=self.rows
                ),
            )
            for k, res in enumerate(heuristic):
                added += self.add_priced(k, res, mu[k])
            if added:
                continue
            if time.perf_counter() > self.deadline:
                return Trial(t, "time_limit", phase1, count), None
            thresholds = [-mu[k] + phase1 / (2 * m) for k in range(m)]
            priced = self.price_all(prizes, thresholds, lambda k, prize, theta: self.exact_price(k, prize, t, theta))
            ubs = [res.ub for res in priced]
            charges = self.rows.charges
            margin = certificate_margin(pi, ubs, charges)
            if time.perf_counter() - last_line >= PROGRESS_EVERY:  # a trial can run for half an hour
                last_line = time.perf_counter()
                self.log(
                    "setpart %s: T=%.6g running, round %d phase1=%.3g columns=%d cuts=%d margin=%.3g %.0fs",
                    self.instance.name, t, count, phase1, len(self.master), len(self.master.cuts), margin,
                    last_line - began,
                )  # fmt: skip
            if margin > required_margin(pi):
                if allow is not None:  # a node's proof: its bounds hold for the node's routes only
                    return Trial(t, "infeasible", phase1, count), None
                sets = tuple(p.neighbourhoods() for p in self.pricers)
                every = tuple(range(self.instance.n))  # a cut without a memory remembers every target
                memories = tuple(every if mem is None else mem for mem in self.rows.memories)
                cert = Certificate(
                    t, tuple(float(x) for x in pi), tuple(ubs), margin, sets, self.rows.triples, charges, memories
                )
                return Trial(t, "infeasible", phase1, count), cert
            for k, res in enumerate(priced):
                added += self.add_priced(k, res, mu[k])
            if added or (self.use_dssr and self.dssr(priced)):
                continue
            for k, res in enumerate(priced):
                added += self.add_priced(k, res, mu[k], walks=True)
            if not added:
                # no proof, no column: a label cap stopped the pricing, or (every call complete)
                # the master is infeasible by less than the certificate's rounding margin
                capped = not all(res.complete for res in priced)
                return Trial(t, "unproven" if capped else "stalled", phase1, count), None


def _next_trial(lo: float, hi: float, points: Sequence[tuple[float, float]], n: int, bisect: bool) -> float:
    """Next ``T`` in ``(lo, hi)``: a secant on the phase-1 objective of proven trials, safeguarded.

    ``points`` are the proven trials ``(T, phase1)``.  Through two of them the secant's root stays
    below the LP's threshold when the phase-1 value is convex in ``T``; with one, the guess assumes
    the covered work grows linearly in ``T``.  ``bisect`` (set after a guess overshot) forces the
    midpoint, so the interval at least halves every other step.
    """
    width = hi - lo
    mid = lo + 0.5 * width
    guess = float("nan")
    pos = sorted(p for p in points if p[1] > FEASIBLE_EPS)
    if len(pos) >= 2:
        (t1, f1), (t2, f2) = pos[-2], pos[-1]
        if f1 > f2:
            guess = t2 + f2 * (t2 - t1) / (f1 - f2)
    elif len(pos) == 1:
        t1, f1 = pos[0]
        guess = min(mid, t1 * n / max(n - f1, 1e-9))
    if bisect or not np.isfinite(guess):
        return mid
    return float(min(max(guess, lo + 0.02 * width), hi - 0.02 * width))


def lp_search(
    search: ColumnSearch, lo: float, hi: float, *, tol: float, start: float
) -> tuple[float, float, Certificate | None, str, list[Trial]]:
    """The search over ``T`` in ``[lo, hi]`` (``hi`` a feasible makespan): trials until the interval is
    below ``tol``, ``lo`` reaches ``hi`` or the deadline.  Returns ``lo`` (proven, or the start),
    the lowest ``T`` where the covering LP was found feasible (or the start's ``hi``), the last
    certificate, the status and the trials.

    An ``unproven`` trial (a label cap stopped the exact pricing) also ends the search above it,
    but it says nothing about the LP: when such a trial closes the interval, the status is
    ``"time_limit"`` if some exact call's cap had been lowered to keep the deadline, else
    ``"label_cap"``, never ``"converged"``.  A ``stalled`` trial (complete pricing, infeasible by
    less than the proof margin) counts as LP-feasible.
    """
    instance, log, deadline = search.instance, search.log, search.deadline
    upper_start = hi
    feasible_at = hi  # the lowest T with the covering LP feasible (or the known plan's makespan)
    trials: list[Trial] = []
    cert: Certificate | None = None
    points: list[tuple[float, float]] = []
    status = "time_limit"
    bisect = False
    while True:
        if lo >= upper_start * (1.0 - tol):
            status = "optimal"
            break
        if hi - lo <= tol * hi:
            status = "converged" if hi >= feasible_at else "time_limit" if search.cut_short else "label_cap"
            break
        if time.perf_counter() > deadline:
            break
        t = _next_trial(lo, hi, points, instance.n, bisect)
        trial, proof = search.trial(t)
        trials.append(trial)
        log(
            "setpart %s: T=%.6g %s phase1=%.3g iters=%d columns=%d [%.6g, %.6g] %.1fs",
            instance.name,
            t,
            trial.outcome,
            trial.phase1,
            trial.iterations,
            len(search.master),
            lo,
            hi,
            time.perf_counter() - start,
        )
        if trial.outcome == "time_limit":
            break
        bisect = proof is None and not bisect
        if proof is not None:
            lo, cert = t, proof
            points.append((t, trial.phase1))
        else:
            hi = t
            if trial.outcome in ("feasible", "stalled"):
                feasible_at = t
    return lo, feasible_at, cert, status, trials


def setpart_bound(
    instance: Instance,
    *,
    lower: float | None = None,
    upper: float | None = None,
    routes: Sequence[Sequence[int]] | None = None,
    time_limit: float | None = 60.0,
    tol: float = 1e-4,
    ng_size: int = DEFAULT_NG_SIZE,
    dssr: bool = False,
    seed: int = 0,
    progress: bool = False,
    recheck_walks: bool = False,
    subset_rows: bool = False,
    label_cap: int | None = None,
) -> SetPartBound:
    """Lower bound on the optimal makespan (tethers ignored) by column generation over ``T``.

    Parameters
    ----------
    instance : Instance
        The instance.
    lower : float, optional
        A valid lower bound to start from (default and floor: the round-trip bound).
    upper : float, optional
        A known feasible makespan (default: the ``relaxed`` method's plan, whose routes also seed
        the columns).
    routes : sequence of sequence of int, optional
        A plan's routes (``routes[k]`` of vehicle ``k``) to seed the columns.
    time_limit : float or None
        Seconds; on expiry the best ``T`` proven so far is returned (status ``"time_limit"``).
    tol : float
        Relative width of the search interval at which the search stops.
    ng_size : int
        ng-neighbourhood size of the labeling.
    dssr : bool
        Elementary master (a target covered once per column) with decremental state-space
        relaxation: when pricing finds only revisiting walks, their cycles grow the ng-sets and the
        vehicle is priced again; walks enter the master (per visit) only when the sets cannot grow.
        Off by default: on the paper instances it slowed pricing more than it tightened the LP.
    seed : int
        Unused (the method is deterministic); kept for a uniform solver signature.
    progress : bool
        Log every trial at INFO level (otherwise DEBUG).
    recheck_walks : bool
        When a trial's master becomes feasible with ng-walks in its support, drop the walks once
        and continue column generation at that ``T`` (walks return only when priced again there).
        Walks found at other trials can make the master feasible where the pricing could still
        prove ``T``; off by default (not yet measured on the paper suites).
    subset_rows : bool
        Where a trial's master turns feasible, add the subset-row cuts over three targets that its
        solution violates (:mod:`.cuts`, up to ``MAX_CUTS``) and go on; the pricing then charges
        their duals (the certificate records cuts and charges).  Off by default.
    label_cap : int, optional
        Labels per exact pricing call (default ``EXACT_LABEL_CAP``; a call is also capped by the
        time left).  A capped call gives a valid, weaker pricing bound, so a trial it leaves
        open is never reported as proven.

    Returns
    -------
    SetPartBound
        The bound, its certificate and the search's statistics.
    """
    del seed  # deterministic
    if label_cap is not None and label_cap < 1:
        raise TetherplanError(f"setpart_bound: label_cap must be positive, got {label_cap}")
    start = time.perf_counter()
    log = logger.info if progress else logger.debug
    deadline = start + (time_limit if time_limit is not None else float("inf"))
    cheap = round_trip(instance)
    lo = cheap if lower is None else max(float(lower), cheap)
    if upper is None:
        upper, plan_routes = heuristic_plan(instance)
        routes = routes if routes is not None else plan_routes
    hi = float(upper)
    if not np.isfinite(hi) or hi < lo - 1e-9 * max(1.0, abs(lo)):
        raise TetherplanError(f"setpart_bound: upper {hi} is below the lower bound {lo} (or not finite)")
    lower_start, upper_start = lo, hi
    search = ColumnSearch(
        instance,
        ng_size,
        deadline,
        log,
        dssr,
        pooled=True,
        recheck_walks=recheck_walks,
        cuts=subset_rows,
        label_cap=label_cap,
    )
    search.seed([list(r) for r in routes or []])
    lo, hi, cert, status, trials = lp_search(search, lo, hi, tol=tol, start=start)
    return SetPartBound(
        value=lo,
        status=status,
        interval=(lo, hi),
        lower_start=lower_start,
        upper_start=upper_start,
        columns=len(search.master),
        pricing_calls=search.pricing_calls,
        iterations=search.iterations,
        runtime_s=time.perf_counter() - start,
        certificate=cert,
        trials=tuple(trials),
    )
