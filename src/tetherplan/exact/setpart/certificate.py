"""Farkas/Lagrangian infeasibility certificates for a trial makespan ``T``.

If ``pi >= 0`` and ``UB_k`` bounds the prize ``sum_{i in r} pi_i`` of every elementary route ``r``
of vehicle ``k`` with duration ``<= T``, then for every plan of makespan ``<= T`` (one route per
vehicle, every target covered)::

    sum_i pi_i  <=  sum_k prize(route_k)  <=  sum_k max(0, UB_k).

So ``sum_i pi_i > sum_k max(0, UB_k)`` proves that no plan has makespan ``<= T``.  With subset-row
cuts (:mod:`.cuts`) and charges ``sigma_c >= 0``, a route's prize is ``sum_{i in r} pi_i - sum_c
sigma_c floor(v_c(r) / 2)``, and as the routes of a plan hold at most one second visit per cut,
``sum_i pi_i - sum_c sigma_c <= sum_k max(0, UB_k)``: the proof is ``sum pi - sum sigma > sum_k
max(0, UB_k)``.  The bounds come
from the exact ng-route labeling (:mod:`.labeling`, no per-node cap), run on ``pi`` alone: the
LP solver that proposed ``pi`` is not trusted.  A certificate is accepted only with margin
``> REL_MARGIN * sum pi`` (floating point), and route durations up to ``T (1 + 1e-9) + 1e-9``
count as feasible.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike

from ...instance import Instance
from .completion import valid_ng_sets
from .cuts import MAX_CUTS, RowCuts
from .pricing import DEFAULT_NG_SIZE, Priced, VehiclePricer

REL_MARGIN = 1e-7


@dataclass(frozen=True)
class Certificate:
    """Proof that no plan has makespan ``<= makespan`` (the optimum is larger).

    Attributes
    ----------
    makespan : float
        The trial makespan ``T`` proven infeasible.
    pi : tuple of float
        The prize (Farkas multiplier) of every target, ``>= 0``.
    ub : tuple of float
        Per vehicle, a proven upper bound on the prize of its routes of duration ``<= T``.
    margin : float
        ``sum pi - sum sigma - sum ub`` (positive).
    ng_sets : tuple or None
        Per vehicle, the ng-neighbourhoods the bounds were computed with (grown by the decremental
        state-space relaxation); None: the ``ng_size`` nearest targets.  Any neighbourhoods that
        contain their own target give valid bounds, so a checker may use these.
    cuts, sigma, memories : tuple
        Subset-row cuts (triples of targets, :mod:`.cuts`), their charges ``>= 0`` and their
        memories (empty: every target), under which the bounds ``ub`` were computed; empty
        without cuts.
    """

    makespan: float
    pi: tuple[float, ...]
    ub: tuple[float, ...]
    margin: float
    ng_sets: tuple[tuple[tuple[int, ...], ...], ...] | None = None
    cuts: tuple[tuple[int, int, int], ...] = ()
    sigma: tuple[float, ...] = ()
    memories: tuple[tuple[int, ...], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON-able form."""
        out: dict[str, Any] = {"makespan": self.makespan, "pi": list(self.pi), "ub": list(self.ub)}
        out["margin"] = self.margin
        if self.ng_sets is not None:
            out["ng_sets"] = [[list(s) for s in sets] for sets in self.ng_sets]
        if self.cuts or self.sigma:
            out["cuts"] = [list(c) for c in self.cuts]
            out["sigma"] = list(self.sigma)
        if self.memories:
            out["memories"] = [list(mem) for mem in self.memories]
        return out

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Certificate:
        """The inverse of :meth:`to_dict` (a certificate read back from JSON)."""
        sets = data.get("ng_sets")
        return cls(
            float(data["makespan"]),
            tuple(map(float, data["pi"])),
            tuple(map(float, data["ub"])),
            float(data["margin"]),
            None if sets is None else tuple(tuple(tuple(map(int, s)) for s in vehicle) for vehicle in sets),
            tuple(cast(tuple[int, int, int], tuple(int(i) for i in c)) for c in data.get("cuts", [])),
            tuple(map(float, data.get("sigma", []))),
            tuple(tuple(int(i) for i in mem) for mem in data.get("memories", [])),
        )


def required_margin(pi: ArrayLike) -> float:
    """Least margin ``sum pi - sum UB`` accepted as a proof for ``pi``."""
    total = math.fsum(np.asarray(pi, dtype=float).tolist())
    return REL_MARGIN * total + 1e-12


def vehicle_bounds(
    pricers: Sequence[VehiclePricer],
    pi: ArrayLike,
    t: float,
    thresholds: Sequence[float],
    cuts: RowCuts | None = None,
) -> list[Priced]:
    """Exact pricing of every vehicle for ``pi`` at ``T``, pruned against ``thresholds``.

    Each result's ``ub`` is at least its threshold and bounds every route's prize; its routes
    (prize above the threshold) are columns the master lacked.
    """
    prize = np.maximum(np.asarray(pi, dtype=float), 0.0)
    return [p.price(prize, t, float(th), cuts=cuts) for p, th in zip(pricers, thresholds, strict=True)]


def certificate_margin(pi: ArrayLike, ubs: Sequence[float], sigma: Sequence[float] = ()) -> float:
    """``sum pi - sum sigma - sum max(0, UB_k)`` in exactly rounded summation."""
    pos = np.maximum(np.asarray(pi, dtype=float), 0.0).tolist()
    return math.fsum([*pos, *(-float(x) for x in sigma)]) - math.fsum(max(0.0, float(u)) for u in ubs)


def verify_certificate(
    instance: Instance, cert: Certificate, *, ng_size: int = DEFAULT_NG_SIZE, parity: bool = True
) -> bool:
    """Re-check ``cert`` from its ``pi`` and ``T`` alone: True when it proves ``T`` infeasible.

    ``parity=False`` prices without the parity-wise dominance (:class:`.pricing.VehiclePricer`), a
    re-check that does not rest on that rule (only weaker: it can fail where the default passes).

    The bounds use the certificate's ``ng_sets`` when it has them (checked to be neighbourhoods
    led by their own targets), else the ``ng_size`` nearest.  The claimed ``ub`` serve only as
    pruning thresholds: every vehicle's exact labeling must find
    no route above its claim (the recomputed bound replaces a claim that is too small), and the
    recomputed margin must exceed :func:`required_margin`.
    """
    pi = np.asarray(cert.pi, dtype=float)
    if pi.shape != (instance.n,) or not np.all(np.isfinite(pi)) or np.any(pi < 0):
        return False
    if len(cert.ub) != instance.m or not math.isfinite(cert.makespan):
        return False
    sigma = np.asarray(cert.sigma, dtype=float)
    if len(cert.cuts) != len(sigma) or len(cert.cuts) > MAX_CUTS or not np.all(np.isfinite(sigma)) or np.any(sigma < 0):
        return False
    if any(len(set(c)) != 3 or not all(0 <= i < instance.n for i in c) for c in cert.cuts):
        return False
    if cert.memories and (
        len(cert.memories) != len(cert.cuts) or any(not all(0 <= i < instance.n for i in mem) for mem in cert.memories)
    ):
        return False
    cuts = RowCuts.of(instance.n, cert.cuts, cert.sigma, cert.memories)
    if cert.ng_sets is None:
        pricers = [VehiclePricer(instance, k, ng_size) for k in range(instance.m)]
    else:
        if len(cert.ng_sets) != instance.m or not all(valid_ng_sets(s, instance.n) for s in cert.ng_sets):
            return False
        pricers = [VehiclePricer(instance, k, ng_sets=cert.ng_sets[k]) for k in range(instance.m)]
    for pricer in pricers:
        pricer.parity = parity
    priced = vehicle_bounds(pricers, pi, cert.makespan, cert.ub, cuts)
    ubs = [max(float(c), res.ub) for c, res in zip(cert.ub, priced, strict=True)]
    return certificate_margin(pi, ubs, cert.sigma) > required_margin(pi)
