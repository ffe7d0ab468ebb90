"""What the parity-wise dominance saves in the pricing under subset-row charges.

One trial of the set-partitioning search with subset-row cuts (``ColumnSearch.trial`` at
``--makespan``, as ``setpart_support.py --cuts`` runs it) records every exact pricing call made
under charges (some cut with ``sigma > 0``), up to ``--calls`` of them.  Each recorded call is then
priced again twice on the same input, with the parity-wise test of ``labeling.py`` off and on
(``VehiclePricer.parity``): labels created, whether the call completed, its bound and its seconds.
Both bounds are valid; where both calls complete they are equal (checked here).

    python benchmarks/setpart_parity.py --tsplib berlin52 --vehicles 2 --makespan 4049.06 \\
        --time-limit 300 --calls 12 --out results/setpart/parity_berlin52_m2.csv
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from statistics import median
from typing import Any

from common import csv_writer

from tetherplan.exact.setpart.pricing import VehiclePricer
from tetherplan.exact.setpart.search import ColumnSearch
from tetherplan.exact.setpart.start import heuristic_plan
from tetherplan.tsplib import read_tsplib

ROOT = Path(__file__).resolve().parent.parent
FIELDS = ["call", "vehicle", "cuts", "labels_off", "labels_on", "complete_off", "complete_on"]
FIELDS += ["ub_off", "ub_on", "seconds_off", "seconds_on"]


def record(limit: int) -> list[tuple[VehiclePricer, tuple, dict[str, Any]]]:
    """Wrap ``VehiclePricer.price`` so that its exact charged calls are kept (at most ``limit``)."""
    calls: list[tuple[VehiclePricer, tuple, dict[str, Any]]] = []
    original = VehiclePricer.price

    def price(self: VehiclePricer, *args: Any, **kwargs: Any) -> Any:
        cuts = kwargs.get("cuts")
        exact = kwargs.get("per_node_cap", 0) == 0 and not kwargs.get("loose", False)
        if exact and cuts is not None and bool((cuts.sigma > 0).any()) and len(calls) < limit:
            calls.append((self, args, dict(kwargs)))
        return original(self, *args, **kwargs)

    VehiclePricer.price = price  # type: ignore[method-assign]
    return calls


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tsplib", required=True, help="instance name in instances/tsplib")
    ap.add_argument("--vehicles", type=int, required=True)
    ap.add_argument("--makespan", type=float, required=True, help="the trial T")
    ap.add_argument("--time-limit", type=float, default=300.0, help="seconds of the recorded trial")
    ap.add_argument("--calls", type=int, default=12, help="charged exact calls recorded and replayed")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    if args.calls < 1 or not args.time_limit > 0:
        raise SystemExit("--calls must be positive and --time-limit above 0")
    inst = read_tsplib(ROOT / "instances" / "tsplib" / f"{args.tsplib}.tsp", args.vehicles)
    calls = record(args.calls)
    search = ColumnSearch(
        inst, 10, time.perf_counter() + args.time_limit, lambda *a: None, False, pooled=True, cuts=True
    )
    search.seed([list(r) for r in heuristic_plan(inst)[1]])
    trial, _ = search.trial(args.makespan)
    print(f"T = {args.makespan}: {trial.outcome}, phase 1 {trial.phase1:.3g}; {len(calls)} charged exact calls kept")
    rows = []
    for index, (pricer, call_args, kwargs) in enumerate(calls):
        row: dict[str, Any] = {"call": index, "vehicle": pricer.k, "cuts": len(kwargs["cuts"].triples)}
        for parity, tag in ((False, "off"), (True, "on")):
            pricer.parity = parity
            started = time.perf_counter()
            res = pricer.price(*call_args, **kwargs)
            row.update({f"labels_{tag}": res.labels, f"complete_{tag}": res.complete, f"ub_{tag}": res.ub})
            row[f"seconds_{tag}"] = time.perf_counter() - started
        pricer.parity = True
        if row["complete_off"] and row["complete_on"] and abs(row["ub_off"] - row["ub_on"]) > 1e-9:
            raise SystemExit(f"call {index}: two complete exact calls disagree ({row['ub_off']} vs {row['ub_on']})")
        rows.append(row)
        print(row, flush=True)
    with csv_writer(args.out, FIELDS) as writer:
        writer.writerows(rows)
    if rows:
        ratio = median(r["labels_on"] / max(1, r["labels_off"]) for r in rows)
        speed = median(r["seconds_on"] / max(1e-9, r["seconds_off"]) for r in rows)
        print(f"median labels on / off {ratio:.3f}, seconds on / off {speed:.3f} over {len(rows)} calls")


if __name__ == "__main__":
    main()
