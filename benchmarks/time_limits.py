"""Do time-limited methods return on time?  Wall seconds against the limit, per method and instance.

Each run goes through ``tetherplan.methods.registry.solve`` (the checker included), so the wall
time is what a user waits for.  The overshoot is ``wall - limit``.

    python benchmarks/time_limits.py --sizes 20 50 --limits 5 20 --seeds 3 --out results/exact/time_limits.csv

The exact runs race ``relaxed --improve`` beside the engine (``solve --method mdtsp`` does by
default); ``--summary`` prints, per size and limit, the worst overshoot per label and how many
exact runs ended no worse than ``relaxed --improve`` given the same seconds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from common import warm_up  # noqa: E402
from setpart_common import csv_rows, done_rows  # noqa: E402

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
FIELDS = ["label", "n", "m", "seed", "limit", "wall_s", "overshoot_s", "makespan", "status", "lower_bound", "source"]


def summary(path: Path) -> str:
    """Per (n, limit): the worst overshoot of each label, and exact runs no worse than relaxed --improve."""
    rows = done_rows(path)
    groups: dict[tuple[int, float], list[dict[str, str]]] = {}
    for r in rows:
        groups.setdefault((int(r["n"]), float(r["limit"])), []).append(r)
    out = [
        "| n | limit s | worst overshoot s per label | exact runs no worse than relaxed --improve |",
        "|---|---|---|---|",
    ]
    for (n, limit), rs in sorted(groups.items()):
        ref = {r["seed"]: float(r["makespan"]) for r in rs if r["label"] == "relaxed-improve"}
        over: dict[str, float] = {}
        for r in rs:
            over[r["label"]] = max(over.get(r["label"], -1e9), float(r["overshoot_s"]))
        exact = [r for r in rs if r["label"].startswith("mdtsp") and r["seed"] in ref]
        ok = sum(float(r["makespan"]) <= ref[r["seed"]] * (1 + 1e-9) for r in exact)
        worst = ", ".join(f"{k} {v:.2f}" for k, v in over.items())
        out.append(f"| {n} | {limit:g} | {worst} | {ok}/{len(exact)} |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[20, 50])
    ap.add_argument("--vehicles", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=1, help="instances (and method seeds) 0..N-1 per size")
    ap.add_argument("--limits", type=float, nargs="+", default=[5.0, 20.0])
    ap.add_argument("--labels", nargs="+", default=[r[0] for r in RUNS])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--summary", action="store_true", help="only print the summary of --out and exit")
    args = ap.parse_args()
    if args.summary:
        print(summary(args.out))
        return
    warm_up()  # numba compiles outside the timed rows
    with csv_rows(args.out, FIELDS, f"0..{args.seeds - 1} (instance and method); paper generator") as write:
        for n, seed in ((n, seed) for n in args.sizes for seed in range(args.seeds)):
            instance = generate_instance(n, args.vehicles, seed)
            for limit in args.limits:
                for label, method, options in RUNS:
                    if label not in args.labels:
                        continue
                    t0 = time.perf_counter()
                    if "improve" in options:  # relaxed --improve S: the heuristic the exact runs must match
                        plan = solve(instance, method, seed=seed, improve=limit)
                    else:
                        plan = solve(instance, method, seed=seed, time_limit=limit, **options)
                    wall = time.perf_counter() - t0
                    row = {
                        "label": label,
                        "n": n,
                        "m": args.vehicles,
                        "seed": seed,
                        "limit": limit,
                        "wall_s": f"{wall:.2f}",
                        "overshoot_s": f"{wall - limit:.2f}",
                        "makespan": f"{plan.makespan:.6f}",
                        "status": plan.stats.get("status", ""),
                        "lower_bound": plan.stats.get("lower_bound", ""),
                        "source": plan.stats.get("source", ""),  # engine, start or race (mdtsp)
                    }
                    write(row)
                    print(row, flush=True)


if __name__ == "__main__":
    main()
