"""Relaxed routes (primal-dual, optionally improved) against OR-Tools at equal wall time.

For each paper-size instance: ``relaxed`` alone (its runtime recorded), ``relaxed`` with
``--improve T`` and ``ortools`` with ``--time-limit T`` (T + relaxed time, so both get the
same wall time; OR-Tools' limit covers its whole call, model building included, and its time
to the first solution and number of solutions are recorded).  OR-Tools runs in its tuned
configuration (:mod:`tetherplan.heuristic.ortools`, ``results/ortools_tuning.csv``).
Tethers are ignored; every plan passes ``check --no-tethers``.

    python benchmarks/relaxed_vs_ortools.py --seeds 20 --improve 2 --out results/relaxed_vs_ortools.csv
"""

from __future__ import annotations

import argparse

from common import csv_writer, warm_up

from tetherplan import generate_instance, solve
from tetherplan.bounds import round_trip_bound

FIELDS = [
    "n",
    "m",
    "seed",
    "relaxed",
    "relaxed_s",
    "improved",
    "improved_s",
    "ortools",
    "ortools_s",
    "ortools_first_s",
    "ortools_solutions",
    "dual_bound",
    "round_trip",
]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", nargs="+", type=int, default=[50, 100])
    ap.add_argument("--vehicles", nargs="+", type=int, default=[3, 6, 10])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--improve", type=float, default=2.0)
    ap.add_argument("--out", default="results/relaxed_vs_ortools.csv")
    args = ap.parse_args()
    warm_up()  # numba compiles outside the timed rows
    with csv_writer(args.out, FIELDS) as writer:
        for n in args.sizes:
            for m in args.vehicles:
                for seed in range(args.seeds):
                    inst = generate_instance(n, m, seed)
                    rel = solve(inst, "relaxed", seed=seed)
                    imp = solve(inst, "relaxed", seed=seed, improve=args.improve)
                    ort = solve(inst, "ortools", seed=seed, time_limit=imp.stats["runtime_s"])
                    writer.writerow(
                        {
                            "n": n,
                            "m": m,
                            "seed": seed,
                            "relaxed": rel.makespan,
                            "relaxed_s": rel.stats["runtime_s"],
                            "improved": imp.makespan,
                            "improved_s": imp.stats["runtime_s"],
                            "ortools": ort.makespan,
                            "ortools_s": ort.stats["runtime_s"],
                            "ortools_first_s": ort.stats["ortools_first_solution_s"],
                            "ortools_solutions": ort.stats["ortools_solutions"],
                            "dual_bound": rel.stats["dual_bound"],
                            "round_trip": round_trip_bound(inst),
                        }
                    )
                    print(n, m, seed, *(round(p.makespan, 3) for p in (rel, imp, ort)), flush=True)


if __name__ == "__main__":
    main()
