"""Branch-and-price on TSPLIB min-max instances (node 1 the shared depot), from ``relaxed --improve``.

    python benchmarks/bp_tsplib.py --cases eil51:3 eil51:5 --time-limit 600 --improve 10 --out results/exact/tsplib.csv

Each row: the start's makespan, the final plan and proven bound, status, gap, seconds, nodes.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import warm_up  # noqa: E402
from setpart_common import csv_rows  # noqa: E402

from tetherplan.check import check_plan  # noqa: E402
from tetherplan.exact.branch_price import solve_branch_price  # noqa: E402
from tetherplan.exact.mdtsp.params import MdtspParams  # noqa: E402
from tetherplan.heuristic.relaxed import relaxed_routes  # noqa: E402
from tetherplan.plan import Plan  # noqa: E402
from tetherplan.tsplib import read_tsplib  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FIELDS = ["instance", "m", "start", "makespan", "bound", "lp_bound", "status", "gap", "seconds", "time_limit"]
FIELDS += ["nodes", "trees", "columns", "improve_s"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", nargs="+", default=["eil51:3", "eil51:5"], help="NAME:M, files in instances/tsplib")
    ap.add_argument("--time-limit", type=float, default=600.0)
    ap.add_argument("--improve", type=float, default=10.0)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    warm_up()  # numba compiles outside the timed rows
    with csv_rows(args.out, FIELDS, "none (deterministic search; the start is time-limited)") as write:
        for case in args.cases:
            name, m = case.split(":")
            instance = read_tsplib(ROOT / "instances" / "tsplib" / f"{name}.tsp", vehicles=int(m))
            routes, _ = relaxed_routes(instance, improve=args.improve or None)
            start = max(instance.tour_time(k, r) for k, r in enumerate(routes))
            t0 = time.perf_counter()
            res = solve_branch_price(instance, MdtspParams(time_limit=args.time_limit), incumbent=routes)
            seconds = time.perf_counter() - t0
            assert res.routes is not None
            assert check_plan(instance, Plan.from_routes(instance, res.routes, method="bp"), tethers=False).ok
            row = {
                "instance": name,
                "m": m,
                "start": f"{start:.6f}",
                "makespan": f"{res.makespan:.6f}",
                "bound": f"{res.lower_bound:.6f}",
                "lp_bound": f"{res.extra['lp_bound']:.6f}",
                "status": res.status,
                "gap": f"{res.gap:.6f}",
                "seconds": f"{seconds:.1f}",
                "time_limit": args.time_limit,
                "nodes": res.extra["nodes"],
                "trees": res.extra["trees"],
                "columns": res.extra["columns"],
                "improve_s": args.improve,
            }
            write(row)
            print(row, flush=True)


if __name__ == "__main__":
    main()
