"""State and moves of the min-max local search of :mod:`tetherplan.heuristic.search.ils`.

:class:`Search` holds the routes, their tour times and the move evaluators (relocate,
swap, 2-opt*, re-routing, kicks); :func:`better` is the lexicographic comparison of
``(makespan, total tour time)`` that every accepted move must pass.  The scans over all
candidates of a move, and the reinsertion of a ruin-and-recreate kick, are the compiled
kernels of :mod:`tetherplan.heuristic.search.move_kernels`; which moves are tried and
which are accepted is decided here.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from ...instance import Instance
from ...tours import cheapest_position, held_karp
from ..routing import LONG_TOUR, iterated_local_search, local_search
from ..routing_neighbours import neighbour_lists
from .best_move import best_pair_move
from .granular import granular_pair_scan
from .move_kernels import best_insertion, others_max, pair_scan, relocate_scan, swap_scan, two_opt_star_scan

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
TOL = 1e-9  # least improvement (relative to the makespan) that counts
REROUTE_EXACT = 10  # after each move, Held-Karp (about 2 ms) up to this many targets, else 2-opt + Or-opt
# Routes are long when there are more than LONG_ROUTES targets per vehicle; then a pair of
# routes with more than GRANULAR candidate pairs of targets (r * s, about 50 x 50) is scanned
# granularly (:mod:`.granular`, the NEIGHBOURS nearest targets of each target).  Other pairs,
# and every pair of shorter routes (all of them at the paper's sizes), get the full scans.
LONG_ROUTES = 50
GRANULAR = 2500
NEIGHBOURS = 20
ROUTE_NEAR = 20  # global neighbours per target from which a long tour's 10 are read when they suffice


Key = tuple[float, float]
_NO_NEAR = np.zeros((0, 0), dtype=np.int64)  # what the compiled pair loop gets when no pair is granular
_NO_PLACE = np.zeros(0, dtype=np.int64)


def node_distances(instance: Instance) -> FloatArray:
    """Euclidean distances over the targets (``0 .. n-1``) then the depots (``n + k``), C-contiguous."""
    pts = np.vstack([instance.targets, instance.depots])
    return np.ascontiguousarray(np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2))


def long_routes(n: int, m: int) -> bool:
    """Whether ``n`` targets on ``m`` vehicles make long routes (more than LONG_ROUTES per vehicle):
    the granular scans and, by default, annealing (:class:`.ils.ImproveParams`) apply."""
    return n > LONG_ROUTES * m


def better(a: Key, b: Key) -> bool:
    """Whether objective ``a`` is lexicographically better than ``b`` (never by upward makespan drift)."""
    tol = TOL * max(1.0, abs(b[0]))
    return a[0] < b[0] - tol or (a[0] <= b[0] and a[1] < b[1] - tol)


class Search:
    """Mutable state of the local search: routes, tour times and the move evaluators."""

    def __init__(self, instance: Instance, routes: Sequence[Sequence[int]], neighbours: int = NEIGHBOURS) -> None:
        n, m = instance.n, instance.m
        self.n, self.m = n, m
        self.dist = node_distances(instance)
        self.dist_t = np.ascontiguousarray(self.dist.T)  # for the move scans: columns read as rows
        self.speed = np.array(instance.speed, dtype=np.float64)  # a writable copy: one numba specialisation
        self.serv = np.ascontiguousarray(np.concatenate([instance.service_time, np.zeros(m)]), dtype=np.float64)
        self.routes = [[int(t) for t in r] for r in routes]
        self.times = np.array([self.tour_time(k, r) for k, r in enumerate(self.routes)])
        self.moves = 0
        self.version = [0] * m  # bumped whenever a route changes
        self.stale: dict[tuple[int, int], tuple[int, int]] = {}  # pair -> versions with no improving move
        self.neighbours = neighbours if long_routes(n, m) else 0  # 0: always the full scans
        self._lists: dict[int, IntArray] = {}  # k -> the targets' k nearest targets, built on first use

    # --- objective -----------------------------------------------------------------
    def tour_time(self, k: int, route: list[int]) -> float:
        if not route:
            return 0.0
        seq = np.array([self.n + k, *route, self.n + k])
        return float(self.dist[seq[:-1], seq[1:]].sum()) / self.speed[k] + float(self.serv[route].sum())

    def key(self) -> Key:
        return float(self.times.max()), float(self.times.sum())

    def snapshot(self) -> tuple[list[list[int]], FloatArray]:
        return [list(r) for r in self.routes], self.times.copy()

    def restore(self, snap: tuple[list[list[int]], FloatArray]) -> None:
        for k in range(self.m):
            if self.routes[k] != snap[0][k]:
                self.version[k] += 1
        self.routes = [list(r) for r in snap[0]]
        self.times = snap[1].copy()

    def touch(self, *vehicles: int) -> None:
        for k in vehicles:
            self.version[k] += 1

    def _seq(self, k: int) -> IntArray:
        """Route ``k`` closed at its depot: ``[depot, *route, depot]``."""
        depot = self.n + k
        return np.array([depot, *self.routes[k], depot], dtype=np.int64)

    def _frame(self, p: int, q: int) -> tuple[float, float]:
        """Sum of the tour times other than those of ``p`` and ``q``, and the longest of them (0 if none)."""
        # numpy's (pairwise) sum, then the two subtractions in this order, as the scans have always done
        base = float(float(self.times.sum()) - self.times[p] - self.times[q])
        return base, others_max(self.times, p, q)

    # --- moves ---------------------------------------------------------------------
    # Each evaluator returns (key, apply) for the best candidate of its kind, or None; the
    # scans over all candidates are the compiled kernels of move_kernels, which return the
    # key and the candidate's flat index, decoded here.
    def _relocate_move(self, p: int, q: int, idx: int) -> Callable[[], None]:
        i, e = divmod(idx, len(self.routes[q]) + 1)

        def apply() -> None:
            target = self.routes[p].pop(i)
            self.routes[q].insert(e, target)

        return apply

    def _swap_move(self, p: int, q: int, idx: int) -> Callable[[], None]:
        i, j = divmod(idx, len(self.routes[q]))

        def apply() -> None:
            self.routes[p][i], self.routes[q][j] = self.routes[q][j], self.routes[p][i]

        return apply

    def _tail_move(self, p: int, q: int, idx: int) -> Callable[[], None]:
        r, s = len(self.routes[p]), len(self.routes[q])
        variant, rest = divmod(idx, (r + 1) * (s + 1))
        i, j = divmod(rest, s + 1)

        def apply() -> None:
            P, Q = self.routes[p], self.routes[q]
            if variant == 0:
                self.routes[p], self.routes[q] = P[:i] + Q[j:], Q[:j] + P[i:]
            else:
                self.routes[p], self.routes[q] = P[:i] + Q[:j][::-1], Q[j:][::-1] + P[i:]

        return apply

    def relocate(self, p: int, q: int) -> tuple[Key, Callable[[], None]] | None:
        """Best move of one target of ``p`` to any position of ``q``."""
        if not self.routes[p]:
            return None
        base, others = self._frame(p, q)
        ms, tot, idx = relocate_scan(
            self.dist, self.dist_t, self.serv, self._seq(p), self._seq(q),
            float(self.times[p]), float(self.times[q]), float(self.speed[p]), float(self.speed[q]), base, others,
        )  # fmt: skip
        return (ms, tot), self._relocate_move(p, q, idx)

    def swap(self, p: int, q: int) -> tuple[Key, Callable[[], None]] | None:
        """Best exchange of a target of ``p`` with a target of ``q``."""
        if not self.routes[p] or not self.routes[q]:
            return None
        base, others = self._frame(p, q)
        ms, tot, idx = swap_scan(
            self.dist, self.dist_t, self.serv, self._seq(p), self._seq(q),
            float(self.times[p]), float(self.times[q]), float(self.speed[p]), float(self.speed[q]), base, others,
        )  # fmt: skip
        return (ms, tot), self._swap_move(p, q, idx)

    def two_opt_star(self, p: int, q: int) -> tuple[Key, Callable[[], None]] | None:
        """Best tail exchange ``P1 Q2 | Q1 P2`` or ``P1 rev(Q1) | rev(Q2) P2`` over all cuts."""
        if not self.routes[p] and not self.routes[q]:
            return None
        base, others = self._frame(p, q)
        ms, tot, idx = two_opt_star_scan(
            self.dist, self.dist_t, self.serv, self._seq(p), self._seq(q),
            float(self.speed[p]), float(self.speed[q]), base, others,
        )  # fmt: skip
        return (ms, tot), self._tail_move(p, q, idx)

    def _places(self, seqs: list[IntArray]) -> tuple[IntArray, IntArray]:
        """Route and index in it of every target."""
        where = np.full(self.n, -1, dtype=np.int64)  # -1: on no route (the kernels then skip it)
        pos = np.full(self.n, -1, dtype=np.int64)
        for k, seq in enumerate(seqs):
            where[seq[1:-1]] = k
            pos[seq[1:-1]] = np.arange(len(seq) - 2)
        return where, pos

    def _pair_scan(
        self, p: int, q: int, seqs: list[IntArray], total: float, places: list[tuple[IntArray, IntArray]]
    ) -> tuple[tuple[float, float, int], ...]:
        """The compiled scans of pair ``(p, q)``: ``(makespan, total, index)`` per kind, index -1 for none.

        ``places`` caches :meth:`_places` of ``seqs`` (empty until a granular scan needs it).
        """
        sp, sq = seqs[p], seqs[q]
        if self.neighbours <= 0 or (len(sp) - 2) * (len(sq) - 2) <= GRANULAR:
            return pair_scan(self.dist, self.dist_t, self.serv, self.times, self.speed, sp, sq, p, q, total)
        if not places:
            places.append(self._places(seqs))
        where, pos = places[0]
        near = self._target_lists(self.neighbours)
        return granular_pair_scan(
            self.dist, self.dist_t, self.serv, self.times, self.speed, near, where, pos, sp, sq, p, q, total
        )

    def _move(self, kind: int, p: int, q: int, idx: int) -> Callable[[], None]:
        """The move of ``kind`` (an index into :meth:`pair_moves`) with flat candidate index ``idx``."""
        if kind < 2:
            return self._relocate_move(p, q, idx) if kind == 0 else self._relocate_move(q, p, idx)
        return self._swap_move(p, q, idx) if kind == 2 else self._tail_move(p, q, idx)

    def pair_moves(self, p: int, q: int) -> list[tuple[Key, Callable[[], None]] | None]:
        """``[relocate(p, q), relocate(q, p), swap(p, q), two_opt_star(p, q)]`` in one compiled call."""
        seqs = [self._seq(k) for k in range(self.m)]
        found = self._pair_scan(p, q, seqs, float(self.times.sum()), [])
        return [
            None if idx < 0 else ((ms, tot), self._move(kind, p, q, idx)) for kind, (ms, tot, idx) in enumerate(found)
        ]

    def _target_lists(self, k: int) -> IntArray:
        """The ``k`` nearest targets of every target, computed once per ``k`` (the granular scans and the
        re-routing of long tours ask for the same 20 by default)."""
        if k not in self._lists:
            self._lists[k] = neighbour_lists(np.ascontiguousarray(self.dist[: self.n, : self.n]), k)
        return self._lists[k]

    # --- routing -------------------------------------------------------------------
    def _route_near(self, route: list[int]) -> IntArray | None:
        """Neighbour lists of all targets, from which a long tour's own are read (the same lists, faster)."""
        return None if len(route) <= LONG_TOUR else self._target_lists(ROUTE_NEAR)

    def reroute(self, k: int, kicks: int = 0, seed: int = 0, exact_limit: int = REROUTE_EXACT) -> None:
        """Re-route vehicle ``k`` (exact up to ``exact_limit``, else local search or ILS); keep if shorter."""
        route = self.routes[k]
        depot = self.n + k
        if len(route) < 3:
            return
        if len(route) <= exact_limit:
            new = held_karp(self.dist, depot, route)[0]
        elif kicks > 0:
            new = iterated_local_search(
                self.dist, depot, route, kicks=kicks, seed=seed, initial=route, near=self._route_near(route)
            )
        else:
            new = local_search(self.dist, depot, route, near=self._route_near(route))
        new_time = self.tour_time(k, new)
        if new_time < self.times[k] - TOL * max(1.0, self.times[k]):
            self.routes[k] = new
            self.times[k] = new_time
            self.touch(k)

    def commit(self, apply: Callable[[], None], p: int, q: int) -> None:
        apply()
        self.touch(p, q)
        for k in (p, q):
            self.times[k] = self.tour_time(k, self.routes[k])
            self.reroute(k)
        self.moves += 1

    def _best_move(
        self, pairs: list[tuple[int, int]], *, use_cache: bool = False
    ) -> tuple[Key, Callable[[], None], int, int] | None:
        """Best move over ``pairs``; with ``use_cache``, pairs unchanged since they last had none are skipped.

        Skipping is a speed-up only: it can miss a move, never accept a worse one.  The scans
        and comparisons run in one compiled call (:func:`.best_move.best_pair_move`).
        """
        if use_cache:
            pairs = [(p, q) for p, q in pairs if self.stale.get((p, q)) != (self.version[p], self.version[q])]
        if not pairs:
            return None
        current = self.key()
        # the routes do not change during the scan: close them and sum the tour times once
        seqs = [self._seq(k) for k in range(self.m)]
        starts = np.zeros(self.m + 1, dtype=np.int64)
        np.cumsum([len(seq) for seq in seqs], out=starts[1:])
        ps = np.array([p for p, _ in pairs], dtype=np.int64)
        qs = np.array([q for _, q in pairs], dtype=np.int64)
        granular = self.neighbours > 0 and any(len(self.routes[p]) * len(self.routes[q]) > GRANULAR for p, q in pairs)
        near, where, pos = _NO_NEAR, _NO_PLACE, _NO_PLACE
        if granular:
            near, (where, pos) = self._target_lists(self.neighbours), self._places(seqs)
        ms, tot, kind, idx, t, improving = best_pair_move(
            self.dist, self.dist_t, self.serv, self.times, self.speed, np.concatenate(seqs), starts, ps, qs,
            float(self.times.sum()), current[0], current[1], TOL, granular, GRANULAR, near, where, pos,
        )  # fmt: skip
        for (p, q), found in zip(pairs, improving.tolist(), strict=True):
            if not found:
                self.stale[(p, q)] = (self.version[p], self.version[q])
        if t < 0:
            return None
        p, q = pairs[t]
        return (ms, tot), self._move(kind, p, q, idx), p, q

    def descend(self, deadline: float) -> None:
        """Apply improving moves until none is left (or the deadline passes)."""
        while time.perf_counter() < deadline:
            current = self.key()
            crit = int(np.argmax(self.times))
            near = [(min(crit, q), max(crit, q)) for q in range(self.m) if q != crit]
            best = self._best_move(near)
            if best is None or not better(best[0], current):
                far = [(p, q) for p in range(self.m) for q in range(p + 1, self.m) if crit not in (p, q)]
                best = self._best_move(far, use_cache=True)
            if best is None or not better(best[0], current):
                return
            self.commit(best[1], best[2], best[3])

    def random_kick(self, rng: np.random.Generator, size: int) -> None:
        """Move ``size`` random targets (the first from a longest route) to random other routes."""
        if self.m < 2:
            return
        for step in range(size):
            nonempty = [k for k in range(self.m) if self.routes[k]]
            p = int(np.argmax(self.times)) if step == 0 else int(rng.choice(nonempty))
            q = int(rng.choice([k for k in range(self.m) if k != p]))
            target = self.routes[p].pop(int(rng.integers(len(self.routes[p]))))
            self.routes[q].insert(cheapest_position(self.dist, self.n + q, self.routes[q], target)[0], target)
            for k in (p, q):
                self.times[k] = self.tour_time(k, self.routes[k])
            self.touch(p, q)

    def ruin_kick(self, rng: np.random.Generator, size: int) -> None:
        """Ruin and recreate: remove a random target and its nearest neighbours, reinsert them greedily.

        Between ``size`` and ``2 * size`` targets closest to a random one (half the time a
        target of a longest route) leave their routes; in random order each goes back where
        it makes the (makespan, insertion time) pair smallest, as in the "ruin and
        recreate" principle (Schrimpf et al., J. Comput. Phys. 159(2), 2000).
        """
        if self.m < 2 or self.n < 2:
            return
        crit = int(np.argmax(self.times))
        if rng.random() < 0.5 and self.routes[crit]:
            seed_target = int(rng.choice(self.routes[crit]))
        else:
            seed_target = int(rng.integers(self.n))
        count = min(self.n, int(rng.integers(size, 2 * size + 1)))
        removed = [int(t) for t in np.argsort(self.dist[seed_target, : self.n], kind="stable")[:count]]
        gone = set(removed)
        for k in range(self.m):
            if any(t in gone for t in self.routes[k]):
                self.routes[k] = [t for t in self.routes[k] if t not in gone]
                self.times[k] = self.tour_time(k, self.routes[k])
                self.touch(k)
        seqs = [self._seq(k) for k in range(self.m)]
        for target in rng.permutation(removed):
            target = int(target)
            starts = np.cumsum([0, *(len(seq) for seq in seqs)])
            q, e = best_insertion(
                self.dist, self.dist_t, self.serv, self.times, self.speed, np.concatenate(seqs), starts, target
            )
            self.routes[q].insert(e, target)
            seqs[q] = self._seq(q)
            self.times[q] = self.tour_time(q, self.routes[q])
            self.touch(q)
