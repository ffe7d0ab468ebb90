"""Set-partitioning bound vs best plan vs published values on the min-max mTSP TSPLIB set.

eil51, berlin52, eil76, rat99 with m = 2, 3, 5, 7 (``read_tsplib``: node 1 the depot shared by
all vehicles, unrounded Euclidean distances, makespan = longest route including the return).
Per case: the set-partitioning bound (``lower_bounds(..., setpart=True)``; value, status,
runtime), the best plan (``solve(instance, 'relaxed', improve=...)``; the setpart search's own
start plan counts too if it is shorter), gap = plan / bound - 1, and the published values of
``results/setpart/tsplib_published.csv`` joined by (instance, m).  ``beats_cplex_lb`` compares
our bound with the published CPLEX lower bound (``tie``: within half a unit of its last printed
digit); it is only meaningful where that value's variant matches ours (column
``cplex_lb_variant_match``).  Rows are written when all cases are done (the published file is
read then); progress goes to stderr.

    python benchmarks/setpart_tsplib.py --time-limit 60 --improve 10 --out results/setpart/tsplib.csv
    python benchmarks/setpart_tsplib.py --instances eil76 --vehicles 3 --flow --time-limit 900 \\
        --out results/setpart/tsplib_eil76_m3_long.csv
"""

from __future__ import annotations

import argparse
import csv
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from setpart_common import csv_rows

from tetherplan import solve
from tetherplan.bounds import lower_bounds
from tetherplan.tsplib import read_tsplib

ROOT = Path(__file__).resolve().parent.parent
INSTANCES = ["eil51", "berlin52", "eil76", "rat99"]
VEHICLES = [2, 3, 5, 7]
FIELDS = [
    "instance",
    "m",
    "n_targets",
    "round_trip",
    "setpart_bound",
    "setpart_status",
    "setpart_proven",
    "setpart_s",
    "setpart_interval_hi",
    "plan_relaxed",
    "setpart_incumbent",
    "best_plan",
    "plan_s",
    "gap",
    "cplex_lb",
    "cplex_ub",
    "best_known",
    "best_known_source",
    "cplex_lb_variant_match",
    "beats_cplex_lb",
    "bound_over_best_known",
    "best_plan_over_best_known",
    "time_limit",
    "improve",
    "git_commit",
]


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=ROOT)
        return out.stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def _published(path: Path) -> dict[tuple[str, int], dict[str, dict[str, str]]]:
    """``{(instance, m): {kind: row}}`` from the published-values CSV (``#`` lines skipped)."""
    found: dict[tuple[str, int], dict[str, dict[str, str]]] = {}
    if not path.exists():
        return found
    with path.open(newline="") as fh:
        rows = csv.DictReader(line for line in fh if not line.startswith("#"))
        for row in rows:
            key = (row["instance"], int(row["m"]))
            kind = row["kind"]
            old = found.setdefault(key, {}).get(kind)
            # several sources of one kind: keep the strongest (largest LB, smallest UB / best-known)
            better = old is None or (
                float(row["value"]) > float(old["value"])
                if kind == "cplex_lb"
                else float(row["value"]) < float(old["value"])
            )
            if better:
                found[key][kind] = row
    return found


def _fmt(x: float | None) -> str:
    return "" if x is None or not math.isfinite(x) else f"{x:.6f}"


def _beats(bound: float, published: str) -> str:
    """``yes`` / ``tie`` / ``no``: ``tie`` when the bound is within half a unit of the value's last printed digit."""
    decimals = len(published.partition(".")[2])
    half = 0.5 * 10.0**-decimals
    value = float(published)
    return "yes" if bound > value + half else ("tie" if bound >= value - half else "no")


def _matches(row: dict[str, str] | None) -> bool:
    """Whether a published row states our variant (its notes begin with ``same variant``)."""
    return row is not None and row.get("variant_notes", "").strip().lower().startswith("same variant")


def run_case(
    name: str,
    m: int,
    time_limit: float,
    improve: float,
    flow: bool = False,
    recheck: bool = False,
    subset_rows: bool = False,
) -> dict[str, Any]:
    inst = read_tsplib(ROOT / "instances" / "tsplib" / f"{name}.tsp", m)
    t0 = time.perf_counter()
    # with flow, the set-partitioning search starts from the flow bound (each gets time_limit)
    found = lower_bounds(
        inst, setpart=True, flow=flow, time_limit=time_limit, recheck_walks=recheck, subset_rows=subset_rows
    )
    sp = found["setpart"]
    t1 = time.perf_counter()
    plan = solve(inst, "relaxed", improve=improve)
    t2 = time.perf_counter()
    incumbent = float(sp.get("incumbent", math.inf))
    best = min(plan.makespan, incumbent)
    return {
        "instance": name,
        "m": m,
        "n_targets": inst.n,
        "round_trip": found["round_trip"],
        "setpart_bound": sp["value"],
        "setpart_status": sp["status"],
        "setpart_proven": sp.get("proven", ""),
        "setpart_s": sp.get("runtime_s", t1 - t0),
        "setpart_interval_hi": sp["interval"][1],
        "plan_relaxed": plan.makespan,
        "setpart_incumbent": incumbent,
        "best_plan": best,
        "plan_s": t2 - t1,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", nargs="+", default=INSTANCES)
    ap.add_argument("--vehicles", nargs="+", type=int, default=VEHICLES)
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds for the setpart bound (default 60)")
    ap.add_argument("--improve", type=float, default=10.0, help="seconds of relaxed local search (default 10)")
    ap.add_argument("--flow", action="store_true", help="start the setpart search from the flow bound")
    ap.add_argument("--recheck-walks", action="store_true", help="the setpart search's recheck_walks option")
    ap.add_argument("--subset-rows", action="store_true", help="the setpart search's subset_rows option")
    ap.add_argument("--published", default="results/setpart/tsplib_published.csv")
    ap.add_argument("--out", default="results/setpart/tsplib.csv")
    args = ap.parse_args()

    commit = _commit()
    # numba compiles the labeling on first use: warm it up on a small case so the first row's runtime is comparable
    lower_bounds(read_tsplib(ROOT / "instances" / "tsplib" / "eil51.tsp", 5), setpart=True, time_limit=5.0)

    # the file (and its provenance header: date, load) is opened now; rows are written when all are done
    with csv_rows(args.out, FIELDS, f"none (deterministic); git commit {commit}") as write:
        done = _cases(args)
        published = _published(ROOT / args.published)
        for row in done:
            write(_joined(row, published, args, commit))


def _cases(args: argparse.Namespace) -> list[dict[str, Any]]:
    done: list[dict[str, Any]] = []
    for name in args.instances:
        for m in args.vehicles:
            row = run_case(name, m, args.time_limit, args.improve, args.flow, args.recheck_walks, args.subset_rows)
            print(
                f"{name} m={m}: bound {row['setpart_bound']:.2f} ({row['setpart_status']}, {row['setpart_s']:.0f} s), "
                f"plan {row['best_plan']:.2f}",
                file=sys.stderr,
                flush=True,
            )
            done.append(row)
    return done


def _joined(row: dict[str, Any], published: dict, args: argparse.Namespace, commit: str) -> dict[str, Any]:
    """One output row: our numbers plus the published values of (instance, m)."""
    pub = published.get((row["instance"], row["m"]), {})
    lb, ub, bk = pub.get("cplex_lb"), pub.get("cplex_ub"), pub.get("best_known")
    bound, best = row["setpart_bound"], row["best_plan"]
    known = min([float(r["value"]) for r in (ub, bk) if r is not None], default=None)
    known_src = ""
    if known is not None:
        known_src = "best_known" if bk is not None and float(bk["value"]) == known else "cplex_ub"
    match = _matches(lb)
    out = {
        **{k: (_fmt(v) if isinstance(v, float) else v) for k, v in row.items()},
        "gap": _fmt(best / bound - 1.0 if bound > 0 else math.inf),
        "cplex_lb": lb["value"] if lb else "",
        "cplex_ub": ub["value"] if ub else "",
        "best_known": _fmt(known),
        "best_known_source": known_src,
        "cplex_lb_variant_match": ("yes" if match else "no") if lb else "",
        "beats_cplex_lb": _beats(bound, lb["value"]) if lb else "",
        "bound_over_best_known": _fmt(bound / known) if known else "",
        "best_plan_over_best_known": _fmt(best / known) if known else "",
        "time_limit": args.time_limit,
        "improve": args.improve,
        "git_commit": commit,
    }
    return out


if __name__ == "__main__":
    main()
