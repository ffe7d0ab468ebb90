"""Strength of the set-partitioning bound: bound / optimum (CP-SAT) or bound vs the best plan.

Two suites share this script:

- ``--suite mixed`` (n = 12-20, unequal speeds and service times): the optimum from CP-SAT when it
  proves it within ``--cpsat-time``, else the gap to the best plan (CP-SAT's or ``relaxed``'s);
- ``--suite paper`` (``generate_instance(n, m, seed)``, n = 50, 100): best plan =
  ``solve(instance, 'relaxed', improve=...)``, reported as best plan / bound.

    python benchmarks/setpart_strength.py --suite mixed --sizes 12 16 20 --vehicles 2 3 --seeds 1 \\
        --time-limit 60 --cpsat-time 30 --out results/setpart/strength_mixed.csv
    python benchmarks/setpart_strength.py --suite paper --sizes 50 --vehicles 3 6 10 --seeds 2 \\
        --time-limit 60 --out results/setpart/paper_n50.csv

Rows already in ``--out`` are kept and skipped, so a stopped run resumes where it stopped (new
rows are appended after a ``# resumed`` provenance block); ``--first-seed`` picks the seeds.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

from common import warm_up
from setpart_common import cpsat, mixed_instance, resumable_rows

from tetherplan import generate_instance, solve
from tetherplan.exact.setpart import setpart_bound

FIELDS = [
    "suite",
    "n",
    "m",
    "seed",
    "bound",
    "status",
    "interval_hi",
    "optimum",
    "cpsat_lb",
    "best_plan",
    "bound_over_opt",
    "plan_over_bound",
    "columns",
    "pricing_calls",
    "iterations",
    "bound_s",
    "time_limit",
    "flow",
]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", choices=["mixed", "paper"], default="mixed")
    ap.add_argument("--sizes", nargs="+", type=int, default=[12, 16, 20])
    ap.add_argument("--vehicles", nargs="+", type=int, default=[2, 3])
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--cpsat-time", type=float, default=30.0)
    ap.add_argument("--improve", type=float, default=2.0)
    ap.add_argument(
        "--flow", action="store_true", help="start from the flow bound, run for 20 %% of --time-limit (same budget)"
    )
    ap.add_argument(
        "--flow-time", type=float, help="seconds of the flow bound within --time-limit (default: 20 %% of it)"
    )
    ap.add_argument("--first-seed", type=int, default=0, help="seeds run from here (--seeds of them)")
    ap.add_argument("--out", default="results/setpart/strength_mixed.csv")
    args = ap.parse_args()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    warm_up()  # numba compiles outside the timed rows
    # rows already in --out (same suite, n, m, seed) are kept and not rerun: a stopped run resumes
    with resumable_rows(args.out, FIELDS, f"{seeds.start}..{seeds.stop - 1} per (n, m)") as (write, old):
        done = {(r["suite"], r["n"], r["m"], r["seed"]) for r in old}
        for n in args.sizes:
            for m in args.vehicles:
                for seed in seeds:
                    if (args.suite, str(n), str(m), str(seed)) in done:
                        continue
                    inst = mixed_instance(n, m, seed) if args.suite == "mixed" else generate_instance(n, m, seed)
                    plan = solve(inst, "relaxed", improve=args.improve)
                    best, routes = plan.makespan, plan.routes
                    row: dict[str, Any] = {"suite": args.suite, "n": n, "m": m, "seed": seed, "optimum": ""}
                    row["cpsat_lb"] = ""
                    row["flow"] = ""
                    if args.suite == "mixed":
                        cp = cpsat(inst, args.cpsat_time)
                        row["cpsat_lb"] = f"{cp.lower_bound:.9g}"
                        if cp.makespan is not None and cp.makespan < best:
                            best, routes = cp.makespan, cp.routes or routes
                        if cp.status == "optimal" and cp.makespan is not None:
                            row["optimum"] = f"{cp.makespan:.9g}"
                    t0 = time.perf_counter()
                    lower = None
                    if args.flow:
                        from tetherplan.exact.flow import flow_bound

                        flow_s = args.flow_time if args.flow_time is not None else 0.2 * args.time_limit
                        lower = flow_bound(inst, time_limit=flow_s).value
                        row["flow"] = f"{lower:.9g}"
                    left = args.time_limit - (time.perf_counter() - t0)
                    b = setpart_bound(inst, lower=lower, upper=best, routes=routes, time_limit=left)
                    elapsed = time.perf_counter() - t0
                    opt = float(row["optimum"]) if row["optimum"] else None
                    row.update(
                        {
                            "bound": f"{b.value:.9g}",
                            "status": b.status,
                            "interval_hi": f"{b.interval[1]:.9g}",
                            "best_plan": f"{best:.9g}",
                            "bound_over_opt": f"{b.value / opt:.6f}" if opt else "",
                            "plan_over_bound": f"{best / b.value:.6f}",
                            "columns": b.columns,
                            "pricing_calls": b.pricing_calls,
                            "iterations": b.iterations,
                            "bound_s": f"{elapsed:.1f}",
                            "time_limit": args.time_limit,
                        }
                    )
                    write(row)
                    print(row, flush=True)


if __name__ == "__main__":
    main()
