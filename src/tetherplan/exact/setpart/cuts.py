"""Subset-row cuts over three targets: separation and the charges they put on routes.

For targets ``S = {a, b, c}`` every plan satisfies ``sum_r floor(v_S(r) / 2) x_r <= 1``, with
``v_S(r)`` the visits of ``r`` to ``S`` (Jepsen, Petersen, Spoorendonk & Pisinger, Oper. Res.
56(2), 2008): each target is on exactly one route, so at most one route holds two of the three.
In the phase-1 master such a row's dual ``-sigma <= 0`` turns into a charge ``sigma`` per second
visit of ``S`` in the pricing (:mod:`.labeling`) and into ``sum sigma`` on the certificate's side
(:mod:`.certificate`).

Limited memory (Pecin, Pessoa, Poggi & Uchoa, Math. Prog. Comp. 9(1), 2017): a cut may carry a
memory ``M`` containing ``S``; a route forgets its odd visit to ``S`` when it visits a target
outside ``M``, so its coefficient counts the pairs of visits to ``S`` with only targets of ``M``
between them.  That is at most ``floor(v_S(r) / 2)``, so the cut stays valid, and a label keeps
an odd parity only while it stays near ``S``, which keeps dominance strong.  The separation
picks for ``M`` the targets between the charged pairs of visits of the support's routes, so the
cut's violation by the current solution is unchanged.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

MAX_CUTS = 62  # a label keeps its parities in one int64 bitmask


@dataclass(frozen=True)
class RowCuts:
    """Cuts (triples of targets) with their charges ``sigma >= 0``, as the labeling reads them."""

    n: int
    triples: tuple[tuple[int, int, int], ...]
    sigma: NDArray[np.float64]
    memories: tuple[tuple[int, ...] | None, ...] = ()  # per cut, its memory (None or absent: all targets)
    vcuts: NDArray[np.int64] = field(init=False, repr=False, compare=False)
    vmem: NDArray[np.int64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.triples) > MAX_CUTS or len(self.sigma) != max(1, len(self.triples)):
            raise ValueError("RowCuts: at most MAX_CUTS cuts, one charge each")
        if self.memories and len(self.memories) != len(self.triples):
            raise ValueError("RowCuts: one memory per cut")
        vcuts = np.zeros(self.n, dtype=np.int64)
        vmem = np.zeros(self.n, dtype=np.int64)  # bit c of vmem[v]: v in the memory of cut c
        for c, triple in enumerate(self.triples):
            bit = np.int64(1) << c
            for i in triple:
                vcuts[i] |= bit
            memory = self.memories[c] if self.memories else None
            if memory is None:
                vmem |= bit
            else:
                vmem[list({*memory, *triple})] |= bit
        object.__setattr__(self, "vcuts", vcuts)
        object.__setattr__(self, "vmem", vmem)

    @classmethod
    def none(cls, n: int) -> RowCuts:
        """No cut (one zero charge: numba wants a non-empty array)."""
        return cls(n, (), np.zeros(1))

    @classmethod
    def of(
        cls,
        n: int,
        triples: Sequence[Sequence[int]],
        sigma: ArrayLike,
        memories: Sequence[Sequence[int] | None] = (),
    ) -> RowCuts:
        """Cuts with charges (negative ones read as 0) and, optionally, memories."""
        if not triples:
            return cls.none(n)
        charge = np.maximum(np.asarray(sigma, dtype=np.float64), 0.0)
        mems = tuple(None if mem is None else tuple(int(i) for i in mem) for mem in memories)
        return cls(n, tuple((int(a), int(b), int(c)) for a, b, c in triples), charge, mems)

    @property
    def charges(self) -> tuple[float, ...]:
        """One charge per cut (empty without cuts; ``sigma`` then holds numba's placeholder 0)."""
        return tuple(float(x) for x in self.sigma[: len(self.triples)])

    def charge(self, route: Sequence[int]) -> float:
        """``sum_c sigma[c] * coefficient(route, cut c)``."""
        if not self.triples:
            return 0.0
        mems = self.memories or (None,) * len(self.triples)
        return float(
            sum(s * coefficient(route, t, mem) for t, s, mem in zip(self.triples, self.sigma, mems, strict=False))
        )


def coefficient(route: Sequence[int], triple: Sequence[int], memory: Sequence[int] | None = None) -> int:
    """The route's coefficient in the cut: pairs of visits to ``triple`` with only targets of
    ``memory`` between them (``memory`` None: ``floor(visits / 2)``)."""
    keep = None if memory is None else {*memory, *triple}
    count, odd = 0, False
    for i in route:
        if i in triple:
            count += odd
            odd = not odd
        elif keep is not None and i not in keep:
            odd = False  # the route forgets its odd visit
    return count


def memory_of(triple: Sequence[int], routes: Sequence[Sequence[int]]) -> tuple[int, ...]:
    """The least memory keeping each route's coefficient: the targets between its charged pairs
    of visits to ``triple`` (the first and second, the third and fourth, ...)."""
    mem = set(triple)
    for route in routes:
        start = None
        for pos, i in enumerate(route):
            if i in triple:
                if start is None:
                    start = pos
                else:
                    mem.update(route[start + 1 : pos])
                    start = None
    return tuple(sorted(mem))


def violated(
    support: Sequence[tuple[Sequence[int], float]],
    n: int,
    have: set[tuple[int, int, int]],
    limit: int,
    eps: float = 1e-3,
) -> list[tuple[int, int, int]]:
    """The ``limit`` most violated triples (left side above ``1 + eps``) of a master solution.

    ``support`` holds the positive columns as (route, value); a route's visits count per visit.
    """
    if limit <= 0 or n < 3 or not support:
        return []
    counts = np.zeros((len(support), n))
    for c, (route, _) in enumerate(support):
        np.add.at(counts[c], np.asarray(route, dtype=np.int64), 1.0)
    x = np.array([value for _, value in support])
    # triples (a, b, c), a < b < c, one first target at a time: memory O(columns n^2), not O(n^3)
    firsts, seconds, thirds, sides = [], [], [], []
    for a in range(n - 2):
        second, third = np.triu_indices(n - a - 1, k=1)
        second, third = second + a + 1, third + a + 1
        hit = counts[:, a, None] + counts[:, second] + counts[:, third]
        lhs = x @ np.floor(hit / 2.0)
        keep = np.flatnonzero(lhs > 1.0 + eps)
        if keep.size:
            firsts.append(np.full(keep.size, a))
            seconds.append(second[keep])
            thirds.append(third[keep])
            sides.append(lhs[keep])
    if not sides:
        return []
    triples = np.column_stack([np.concatenate(firsts), np.concatenate(seconds), np.concatenate(thirds)])
    lhs = np.concatenate(sides)
    order = np.argsort(-lhs, kind="stable")
    out: list[tuple[int, int, int]] = []
    for q in order:
        if lhs[q] <= 1.0 + eps or len(out) >= limit:
            break
        triple = (int(triples[q, 0]), int(triples[q, 1]), int(triples[q, 2]))
        if triple not in have:
            out.append(triple)
    return out
