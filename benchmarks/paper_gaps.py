"""Certified gaps of the paper's experiment with the set-partitioning bound.

Joins the set-partitioning bounds of paper instances (``benchmarks/setpart_strength.py --suite
paper``, which also records the tether-free plan ``relaxed --improve``) with the tangle-free runs of
``results/paper/runs.csv`` (``proposed``, ``improved``), per instance, and summarises per size:
makespan / bound for the tether-free and the tangle-free plans, next to the ratio against the best
bound the sweep had recorded (round trip or dual), so the table shows how much of the gap was the
bound and how much is the tethers.

    python benchmarks/paper_gaps.py results/setpart/paper_n50.csv results/setpart/paper_n100_3seeds.csv \\
        --runs results/paper/runs.csv --out results/setpart/paper_gaps.csv

``--bounds-out FILE`` also writes every instance's bound as ``instance,bound_setpart`` (all rows of
the bound files, runs or not), the form ``tetherplan report RUNS.csv --bounds FILE`` merges into
its gap tables.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd
from common import csv_writer

from tetherplan.report import to_markdown

METHODS = ("proposed", "improved")


def _read(path: str | Path) -> pd.DataFrame:
    return pd.read_csv(path, comment="#")


def named(bounds: pd.DataFrame) -> pd.DataFrame:
    """``bounds`` with the instance name of each row (``paper-n{n}-m{m}-s{seed}``)."""
    return bounds.assign(
        instance=[f"paper-n{n}-m{m}-s{s}" for n, m, s in zip(bounds.n, bounds.m, bounds.seed, strict=True)]
    )


def join(bounds: pd.DataFrame, runs: pd.DataFrame) -> pd.DataFrame:
    """One row per instance that has a set-partitioning bound (rows of :func:`named`) and runs of every method."""
    ok = runs[(runs["status"] == "ok") & runs["method"].isin(METHODS)]
    plans = ok.pivot_table(index="instance", columns="method", values="makespan", aggfunc="last")
    old = ok.groupby("instance")["bound_best"].max().rename("old_bound")
    out = bounds.set_index("instance").join(plans, how="inner").join(old, how="inner").reset_index()
    out["tether_free"] = out["best_plan"]  # relaxed --improve, tethers ignored
    for column in ("tether_free", *METHODS):
        out[f"{column}_over_bound"] = out[column] / out["bound"]
    out["improved_over_old_bound"] = out["improved"] / out["old_bound"]
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bounds", nargs="+", help="CSV files of setpart_strength.py --suite paper")
    parser.add_argument("--runs", default="results/paper/runs.csv")
    parser.add_argument("--out", required=True)
    parser.add_argument("--bounds-out", help="also write instance,bound_setpart for tetherplan report --bounds")
    args = parser.parse_args(argv)
    bounds = named(pd.concat([_read(p) for p in args.bounds], ignore_index=True))
    table = join(bounds, _read(args.runs))
    if args.bounds_out:
        with csv_writer(args.bounds_out, ["instance", "bound_setpart"], argv) as writer:
            for name, value in zip(bounds["instance"], bounds["bound"], strict=True):
                writer.writerow({"instance": name, "bound_setpart": value})
    fields = ["instance", "n", "m", "seed", "bound", "status", "bound_s", "old_bound", "tether_free", *METHODS]
    fields += [f"{c}_over_bound" for c in ("tether_free", *METHODS)] + ["improved_over_old_bound"]
    with csv_writer(args.out, fields, argv) as writer:
        for row in table[fields].to_dict("records"):
            writer.writerow(row)
    summary = table.groupby(["n", "m"]).agg(
        instances=("instance", "size"),
        bound_s_median=("bound_s", "median"),
        tether_free=("tether_free_over_bound", "mean"),
        proposed=("proposed_over_bound", "mean"),
        improved=("improved_over_bound", "mean"),
        improved_old=("improved_over_old_bound", "mean"),
    )
    print(to_markdown(summary.round(3).reset_index()))


if __name__ == "__main__":
    main()
