"""Do time-limited methods return on time?  Wall seconds against the limit, per method and instance.

Each run goes through ``tetherplan.methods.registry.solve`` (the checker included), so the wall
time is what a user waits for.  The overshoot is ``wall - limit``.

    python benchmarks/time_limits.py --sizes 20 50 --limits 5 20 --out results/exact/time_limits.csv
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from setpart_common import csv_rows  # noqa: E402

from tetherplan.generate import generate_instance  # noqa: E402
from tetherplan.methods.registry import solve  # noqa: E402

# (label, method, options): the exact engines and the anytime tether-aware method
RUNS = [
    ("mdtsp-bp", "mdtsp", {}),
    ("mdtsp-cpsat", "mdtsp", {"solver": "cpsat"}),
    ("mdtsp-highs", "mdtsp", {"solver": "highs"}),
    ("improved", "improved", {}),
    ("relaxed-improve", "relaxed", {"improve": None}),  # the comparison: --improve S, no time limit
]
FIELDS = ["label", "n", "m", "seed", "limit", "wall_s", "overshoot_s", "makespan", "status", "lower_bound"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[20, 50])
    ap.add_argument("--vehicles", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--limits", type=float, nargs="+", default=[5.0, 20.0])
    ap.add_argument("--labels", nargs="+", default=[r[0] for r in RUNS])
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    with csv_rows(args.out, FIELDS, f"{args.seed}; paper generator") as write:
        for n in args.sizes:
            instance = generate_instance(n, args.vehicles, args.seed)
            for limit in args.limits:
                for label, method, options in RUNS:
                    if label not in args.labels:
                        continue
                    t0 = time.perf_counter()
                    if "improve" in options:  # relaxed --improve S: the heuristic the exact runs must match
                        plan = solve(instance, method, seed=args.seed, improve=limit)
                    else:
                        plan = solve(instance, method, seed=args.seed, time_limit=limit, **options)
                    wall = time.perf_counter() - t0
                    row = {
                        "label": label,
                        "n": n,
                        "m": args.vehicles,
                        "seed": args.seed,
                        "limit": limit,
                        "wall_s": f"{wall:.2f}",
                        "overshoot_s": f"{wall - limit:.2f}",
                        "makespan": f"{plan.makespan:.6f}",
                        "status": plan.stats.get("status", ""),
                        "lower_bound": plan.stats.get("lower_bound", ""),
                    }
                    write(row)
                    print(row, flush=True)


if __name__ == "__main__":
    main()
