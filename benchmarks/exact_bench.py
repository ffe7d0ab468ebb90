"""Exact min-max MDTSP engines on the same instances: branch-and-price, CP-SAT, the HiGHS MILP.

Every engine gets the same start, the ``relaxed`` routes (primal-dual, no local search: the same
on every machine), as incumbent or hint.  Each row is one engine on one instance: status,
makespan, proven bound, gap, seconds.  Plans are checked (``check_plan``, tethers ignored).

    python benchmarks/exact_bench.py --sizes 12 20 30 --vehicles 3 --seeds 5 \\
        --bp-time 600 --peer-time 60 --out results/exact/mdtsp_engines.csv

Rows already in ``--out`` (same instance and engine) are kept and not rerun, so a stopped run resumes;
``--summary`` prints the medians of ``--out`` as a markdown table.
"""

from __future__ import annotations

import argparse
import csv
import logging
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import warm_up  # noqa: E402
from setpart_common import csv_rows, mixed_instance  # noqa: E402

from tetherplan.check import check_plan  # noqa: E402
from tetherplan.exact.branch_price import solve_branch_price  # noqa: E402
from tetherplan.exact.mdtsp.cpsat import solve_cpsat  # noqa: E402
from tetherplan.exact.mdtsp.milp import solve_mdtsp  # noqa: E402
from tetherplan.exact.mdtsp.params import MdtspParams  # noqa: E402
from tetherplan.exact.mdtsp.result import MdtspResult  # noqa: E402
from tetherplan.generate import generate_instance  # noqa: E402
from tetherplan.heuristic.relaxed import relaxed_routes  # noqa: E402
from tetherplan.instance import Instance  # noqa: E402
from tetherplan.plan import Plan  # noqa: E402

FIELDS = ["n", "m", "seed", "engine", "status", "makespan", "bound", "gap", "seconds", "time_limit", "nodes", "start"]
FIELDS += ["start_improve_s"]


def run_engine(engine: str, instance: Instance, routes: list[list[int]], seconds: float, threads: int) -> MdtspResult:
    """One engine with ``seconds`` and the start ``routes``."""
    if engine == "bp":
        return solve_branch_price(instance, MdtspParams(time_limit=seconds), incumbent=routes)
    if engine == "cpsat":
        return solve_cpsat(instance, MdtspParams(time_limit=seconds, threads=threads), hint=routes)
    return solve_mdtsp(instance, MdtspParams(time_limit=seconds), incumbent=routes)


def _done(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    with path.open() as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def summary(path: Path) -> str:
    """A markdown table per (n, m, engine): runs, proven optimal, median seconds, median and worst gap."""
    import statistics

    rows = _done(path)
    groups: dict[tuple[int, int, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((int(r["n"]), int(r["m"]), r["engine"]), []).append(r)
    out = ["| n | m | engine | runs | proven | median s | median gap % | worst gap % |", "|---" * 8 + "|"]
    for (n, m, engine), rs in sorted(groups.items()):
        secs = [float(r["seconds"]) for r in rs]
        gaps = [100 * float(r["gap"]) for r in rs]
        proven = sum(r["status"] == "optimal" for r in rs)
        out.append(
            f"| {n} | {m} | {engine} | {len(rs)} | {proven} | {statistics.median(secs):.1f} | "
            f"{statistics.median(gaps):.2f} | {max(gaps):.2f} |"
        )
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suite", choices=["paper", "mixed"], default="paper", help="mixed: unequal speeds, service")
    ap.add_argument("--sizes", type=int, nargs="+", default=[12, 20, 30])
    ap.add_argument("--vehicles", type=int, nargs="+", default=[3])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--engines", nargs="+", default=["bp", "cpsat", "milp"], choices=["bp", "cpsat", "milp"])
    ap.add_argument("--bp-time", type=float, default=600.0)
    ap.add_argument("--peer-time", type=float, default=60.0, help="time limit of CP-SAT and the MILP")
    ap.add_argument("--cpsat-threads", type=int, default=2, help="CP-SAT workers (the machine's cores)")
    ap.add_argument(
        "--improve", type=float, default=0.0, help="seconds of relaxed --improve for the common start (0: none)"
    )
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--summary", action="store_true", help="only print the table of --out and exit")
    args = ap.parse_args()
    if args.summary:
        print(summary(args.out))
        return
    logging.basicConfig(level=logging.WARNING)
    warm_up()  # numba compiles outside the timed rows
    old = _done(args.out)
    keys = {(r["n"], r["m"], r["seed"], r["engine"]) for r in old}
    with csv_rows(args.out, FIELDS, f"0..{args.seeds - 1} per (n, m); suite {args.suite}") as write:
        for row in old:
            write(row)
        for n in args.sizes:
            for m in args.vehicles:
                for seed in range(args.seeds):
                    build = mixed_instance if args.suite == "mixed" else generate_instance
                    instance = build(n, m, seed)
                    routes, _ = relaxed_routes(instance, seed=seed, improve=args.improve or None)
                    start = max(instance.tour_time(k, r) for k, r in enumerate(routes))
                    for engine in args.engines:
                        if (str(n), str(m), str(seed), engine) in keys:
                            continue
                        limit = args.bp_time if engine == "bp" else args.peer_time
                        t0 = time.perf_counter()
                        res = run_engine(engine, instance, routes, limit, args.cpsat_threads)
                        seconds = time.perf_counter() - t0
                        assert res.routes is not None
                        plan = Plan.from_routes(instance, res.routes, method=engine)
                        assert check_plan(instance, plan, tethers=False).ok
                        write(
                            {
                                "n": n,
                                "m": m,
                                "seed": seed,
                                "engine": engine,
                                "status": res.status,
                                "makespan": f"{res.makespan:.9g}",
                                "bound": f"{res.lower_bound:.9g}",
                                "gap": f"{res.gap:.6f}",
                                "seconds": f"{seconds:.2f}",
                                "time_limit": limit,
                                "nodes": res.extra.get("nodes", ""),
                                "start": f"{start:.9g}",
                                "start_improve_s": args.improve,
                            }
                        )
                        print(n, m, seed, engine, res.status, f"{res.makespan:.6f}", f"{seconds:.1f}s", flush=True)


if __name__ == "__main__":
    main()
