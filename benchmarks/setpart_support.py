"""What the set-partitioning LP uses where it is feasible: walks and violated subset-row cuts.

At a trial makespan ``T`` where the relaxed master becomes feasible (no proof possible there),
this prints its support: how many of the positive columns revisit a target (ng-walks, allowed
by the pricing's ng-route relaxation) and how much weight they carry, and how many subset-row
inequalities over three targets, ``sum_r floor(|r & {a, b, c}| / 2) x_r <= 1`` (valid for every
plan: each target is on exactly one route), the support violates, counting a target once per
column.  Both measure why the LP bound stays below the optimum at long routes: walks say the
pricing needs more elementarity (DSSR, larger ng-sets), violated cuts say subset-row cuts
would cut the point off.  The master starts from the MDTSP insertion routes (deterministic).

Where the trial instead proves ``T`` infeasible, ``T`` is a lower bound on the optimum: with
``--certificate PATH`` the certificate is written as JSON, and it is re-checked from its prize
vector alone (``verify_certificate``), here and by ``--verify PATH`` later.

    python benchmarks/setpart_support.py --tsplib eil51 --vehicles 2 --makespan 221
    python benchmarks/setpart_support.py --tsplib rat99 --vehicles 2 --makespan 621 \\
        --certificate results/setpart/rat99_m2_621.json
    python benchmarks/setpart_support.py --tsplib rat99 --vehicles 2 --verify results/setpart/rat99_m2_621.json
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np

from tetherplan.exact.setpart import verify_certificate
from tetherplan.exact.setpart.certificate import Certificate
from tetherplan.exact.setpart.search import ColumnSearch
from tetherplan.exact.setpart.start import heuristic_plan
from tetherplan.io import write_json
from tetherplan.tsplib import read_tsplib

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tsplib", required=True, help="instance name in instances/tsplib")
    ap.add_argument("--vehicles", type=int, required=True)
    ap.add_argument("--makespan", type=float, help="the trial T")
    ap.add_argument("--time-limit", type=float, default=600.0)
    ap.add_argument("--dssr", action="store_true", help="the elementary master with growing ng-sets")
    ap.add_argument("--recheck-walks", action="store_true", help="drop the support's walks once (recheck_walks)")
    ap.add_argument("--cuts", action="store_true", help="subset-row cuts where the master turns feasible")
    ap.add_argument("--label-cap", type=int, help="labels per exact pricing call (default: the package's)")
    ap.add_argument("--certificate", type=Path, help="write the proof here when T is proven infeasible")
    ap.add_argument("--verify", type=Path, help="only re-check a certificate written by --certificate")
    ap.add_argument("--no-parity", action="store_true", help="with --verify: without the parity-wise dominance")
    ap.add_argument("-v", "--verbose", action="store_true", help="progress lines of the trial on stderr")
    args = ap.parse_args()
    inst = read_tsplib(ROOT / "instances" / "tsplib" / f"{args.tsplib}.tsp", args.vehicles)
    if args.verify is not None:
        cert = Certificate.from_dict(json.loads(args.verify.read_text()))
        started = time.perf_counter()
        ok = verify_certificate(inst, cert, parity=not args.no_parity)
        rule = "without" if args.no_parity else "with"
        print(f"certificate for T = {cert.makespan}: {'valid' if ok else 'NOT valid'}", end=" ")
        print(f"({rule} the parity-wise dominance, {time.perf_counter() - started:.1f} s)")
        return
    if args.makespan is None:
        ap.error("--makespan is required (unless --verify)")
    _, routes = heuristic_plan(inst)
    search = ColumnSearch(
        inst,
        10,
        time.perf_counter() + args.time_limit,
        (lambda fmt, *a: print(fmt % a, file=sys.stderr, flush=True)) if args.verbose else (lambda *a: None),
        args.dssr,
        pooled=True,
        recheck_walks=args.recheck_walks,
        cuts=args.cuts,
        label_cap=args.label_cap,
    )
    search.seed([list(r) for r in routes])
    started = time.perf_counter()
    trial, cert = search.trial(args.makespan)
    print(f"T = {args.makespan}: {trial.outcome}, phase 1 {trial.phase1:.3g}, {time.perf_counter() - started:.1f} s")
    if cert is not None:
        print(f"proven: the optimum is above {cert.makespan}; re-check: {verify_certificate(inst, cert)}")
        if args.certificate is not None:
            write_json(args.certificate, {"instance": args.tsplib, "m": args.vehicles, **cert.to_dict()})
    if trial.outcome != "feasible" or search.last is None:
        return
    support = search.last.support
    x = np.array([value for _, _, value in support])
    walk = np.array([len(set(route)) != len(route) for _, route, _ in support])
    print(f"support: {len(support)} columns, weight {x.sum():.3f}", end="; ")
    print(f"revisiting walks: {walk.sum()}, weight {x[walk].sum():.3f}")
    a = np.zeros((len(support), inst.n))
    for c, (_, route, _) in enumerate(support):
        a[c, list(set(route))] = 1.0
    violated, worst = 0, (0.0, ())
    for triple in itertools.combinations(range(inst.n), 3):
        lhs = float(np.floor(a[:, list(triple)].sum(axis=1) / 2) @ x)
        if lhs > 1 + 1e-6:
            violated += 1
            worst = max(worst, (lhs, triple))
    print(f"violated 3-subset-row cuts: {violated}; most violated: {worst[0]:.3f} at targets {worst[1]}")


if __name__ == "__main__":
    main()
