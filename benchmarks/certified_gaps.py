"""The certified bracket of each small instance and how far PB2 is from the truth.

Reads the runs of ``tetherplan experiment instances/configs/gaps.toml``.  Per instance the
lower end is the best valid bound (the MDTSP optimum, proven by the MILP) and the upper
end the best tangle-free makespan of any method (every plan passed the checker); the true
optimum of the tethered problem lies in between.  Per run: PB2 (the paper's ratio to its
own relaxed routes) beside the ratios to both ends.

    python benchmarks/certified_gaps.py results/gaps/runs.csv --out results/gaps/certified.csv

Beyond n = 8 (``--sizes``), where the time-indexed MILP of the whole instance is out of reach, the
bracket of :func:`tetherplan.exact.tethered.bracket.tethered_bracket` instead: MDTSP route sets in
order of makespan (Held-Karp over subsets), each tried for a tangle-free plan (full speed, the
heuristics' time scheduling passed in as schedulers, the restricted MILP), from the ``improved``
plan as the incumbent (``models/tethered_bracket.md``).  One row per instance:

    python benchmarks/certified_gaps.py --sizes 10 12 16 --vehicles 2 3 --seeds 10 \
        --out results/gaps/certified_large.csv

The same sweep at n = 4, 6, 8 (``--sizes 4 6 8 --seeds 5 --out results/gaps/certified_bracket_small.csv``)
against the bracket above (``--compare results/gaps/certified_bracket_small.csv results/gaps/certified.csv``,
``results/gaps/bracket_vs_certified.csv``): both must overlap on every instance.

Seeds 0-4 are the instances of the n <= 8 sweep's generator at these sizes; 5-9 add more.
``bracket_s`` is the bracket's own time (the heuristic's is ``heuristic_s``), ``load`` the 1-minute
load average after the row (the machine is shared), ``tries`` the first tries (route set's MDTSP
makespan, how it was tried, the plan's makespan or ``-``).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import pandas as pd
from common import csv_writer, provenance, warm_up

from tetherplan.generate import generate_instance
from tetherplan.instance import Instance
from tetherplan.plan import Plan
from tetherplan.report import to_markdown

BRACKET_FIELDS = [
    "instance",
    "n",
    "m",
    "seed",
    "heuristic",
    "heuristic_s",
    "mdtsp_optimum",
    "lower",
    "upper",
    "gap",
    "status",
    "upper_by",
    "route_sets_tried",
    "bracket_s",
    "time_limit",
    "load",
    "tries",
]

MAX_LOGGED = 12  # tries written per row


def time_scheduling(instance: Instance, routes: list[list[int]]) -> Plan:
    """The heuristics' time scheduling (Alg. 7) of ``routes`` with its waits shortened: same routes."""
    from tetherplan.heuristic.coordination.refine import shorten_waits
    from tetherplan.heuristic.coordination.resolve import coordinate

    return shorten_waits(instance, coordinate(instance, routes, "ts").schedule).to_plan("ts")


def hybrid_refined(instance: Instance, routes: list[list[int]]) -> Plan:
    """The ``improved`` pipeline from ``routes``: the hybrid (Alg. 5) and the refinement (routes may change)."""
    from tetherplan.heuristic.coordination.refine import RefineParams, refine
    from tetherplan.heuristic.coordination.resolve import coordinate

    schedule, _ = refine(instance, coordinate(instance, routes, "proposed").schedule, RefineParams())
    return schedule.to_plan("improved")


def _tries(log: list[dict]) -> str:
    """The first tries of a bracket, ``route-set makespan:how=plan makespan`` joined by ``;``."""
    parts = [f"{e['makespan']:.4f}:{e['how']}=" + ("-" if e["plan"] is None else f"{e['plan']:.4f}") for e in log]
    more = len(parts) - MAX_LOGGED
    return ";".join(parts[:MAX_LOGGED]) + (f";+{more} more" if more > 0 else "")


def bracket_sweep(args: argparse.Namespace) -> None:
    """One bracket per generated instance (names as ``tetherplan experiment`` gives them)."""
    from tetherplan.exact.tethered.bracket import tethered_bracket
    from tetherplan.methods.registry import solve

    with csv_writer(args.out, BRACKET_FIELDS) as out:
        for n in args.sizes:
            limit = args.time_limit if args.time_limit is not None else (60.0 if n <= 12 else 300.0)
            for m in args.vehicles:
                for seed in range(args.seeds):
                    name = f"gaps-n{n}-m{m}-s{seed}"
                    inst = generate_instance(n, m, seed, name=name)
                    start = time.perf_counter()
                    heur = solve(inst, "improved", seed=0)
                    heur_s = time.perf_counter() - start
                    res = tethered_bracket(
                        inst,
                        incumbent=heur,
                        time_limit=limit,
                        schedulers=(time_scheduling, hybrid_refined),
                        time_step=args.time_step,
                    )
                    log = res.extra["log"]
                    first = log[0]["makespan"] if log else res.lower
                    found = [e for e in log if e["plan"] is not None and e["plan"] <= res.upper]
                    row = {
                        "instance": name,
                        "n": n,
                        "m": m,
                        "seed": seed,
                        "heuristic": heur.makespan,
                        "heuristic_s": heur_s,
                        "mdtsp_optimum": min(first, res.lower),
                        "lower": res.lower,
                        "upper": res.upper,
                        "gap": res.gap,
                        "status": res.status,
                        "upper_by": found[-1]["how"] if found and res.upper < heur.makespan else "heuristic",
                        "route_sets_tried": res.tried,
                        "bracket_s": res.runtime,
                        "time_limit": limit,
                        "load": os.getloadavg()[0],
                        "tries": _tries(log),
                    }
                    out.writerow(row)
                    print(", ".join(f"{k}={v:.4f}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()))
    table = pd.read_csv(args.out, comment="#")
    summary = (
        table.groupby(["n", "m"])
        .agg(
            instances=("gap", "size"),
            closed=("status", lambda s: int((s == "optimal").sum())),
            gap_mean=("gap", "mean"),
            gap_max=("gap", "max"),
            bracket_s_max=("bracket_s", "max"),
        )
        .reset_index()
    )
    print(to_markdown(summary.round(4)))


def compare(bracket_csv: str, certified_csv: str, out: str) -> None:
    """Per instance, the route-set bracket beside the n <= 8 bracket (MDTSP MILP bound, best method's plan).

    Both contain the tethered optimum, so they must overlap (``consistent``); ``closed`` uses the
    bracket's own status, ``closed_before`` a relative width of at most 1e-5 (its lower end is the
    MDTSP MILP's bound, proven to a relative gap of 1e-6).
    """
    new = pd.read_csv(bracket_csv, comment="#").set_index("instance")
    old = pd.read_csv(certified_csv, comment="#").drop_duplicates("instance").set_index("instance")
    old = old[["lower", "upper"]].rename(columns={"lower": "lower_before", "upper": "upper_before"})
    both = new[["n", "m", "seed", "lower", "upper", "status"]].join(old, how="inner")
    both["closed"] = both.status == "optimal"
    both["closed_before"] = both.upper_before <= both.lower_before * (1 + 1e-5)
    tol = 1 + 1e-9
    both["consistent"] = (both.lower <= both.upper_before * tol) & (both.lower_before <= both.upper * tol)
    Path(out).write_text(provenance() + both.reset_index().to_csv(index=False))
    summary = (
        both.groupby(["n", "m"])
        .agg(
            instances=("closed", "size"),
            closed=("closed", "sum"),
            closed_before=("closed_before", "sum"),
            consistent=("consistent", "sum"),
        )
        .reset_index()
    )
    print(to_markdown(summary))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="?", help="runs.csv of the gaps experiment (the n <= 8 table)")
    ap.add_argument("--out", default=None)
    ap.add_argument("--sizes", type=int, nargs="+", help="bracket sweep: target counts")
    ap.add_argument("--vehicles", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--time-limit", type=float, default=None, help="seconds per bracket (default 60, 300 for n > 12)")
    ap.add_argument("--time-step", type=float, default=0.25)
    ap.add_argument("--compare", nargs=2, metavar=("BRACKET_CSV", "CERTIFIED_CSV"), help="compare two brackets")
    args = ap.parse_args()
    if args.compare:
        compare(args.compare[0], args.compare[1], args.out or "results/gaps/bracket_vs_certified.csv")
        return
    warm_up()  # numba compiles outside the timed rows
    if args.sizes:
        args.out = args.out or "results/gaps/certified_large.csv"
        bracket_sweep(args)
        return
    if args.runs is None:
        ap.error("give runs.csv, or --sizes for the bracket sweep")
    args.out = args.out or "results/gaps/certified.csv"
    runs = pd.read_csv(args.runs, comment="#")
    runs = runs[runs.status == "ok"].copy()
    upper = runs.groupby("instance").makespan.min().rename("upper")
    runs = runs.join(upper, on="instance")
    runs["lower"] = runs.bound_best
    runs["bracket"] = runs.upper / runs.lower
    runs["to_lower"] = runs.makespan / runs.lower
    runs["to_upper"] = runs.makespan / runs.upper
    cols = [
        "instance",
        "n",
        "m",
        "seed",
        "method",
        "makespan",
        "runtime_s",
        "pb2",
        "lower",
        "upper",
        "bracket",
        "to_lower",
        "to_upper",
    ]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(provenance() + runs[cols].to_csv(index=False))
    table = (
        runs.groupby(["method"])
        .agg(
            runs=("makespan", "size"),
            runtime_s=("runtime_s", "median"),
            pb2=("pb2", "mean"),
            to_lower=("to_lower", "mean"),
            to_lower_max=("to_lower", "max"),
            to_upper=("to_upper", "mean"),
            to_upper_max=("to_upper", "max"),
        )
        .reset_index()
    )
    print(to_markdown(table.round(3)))
    brackets = runs.drop_duplicates("instance").groupby(["n", "m"]).bracket.agg(["mean", "max"]).reset_index()
    print()
    print(to_markdown(brackets.round(3)))


if __name__ == "__main__":
    main()
