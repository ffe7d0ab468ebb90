"""The flow bound on the paper's instances: its value against the round trip and the set-partitioning bound.

The set-partitioning values are read from committed result files (``--setpart``: CSVs of
``benchmarks/setpart_strength.py --suite paper``, columns ``n, m, seed, bound, best_plan``), not
recomputed; instances are ``generate_instance(n, m, seed)``.  One process, one instance at a time::

    python benchmarks/flow_bound.py --sizes 50 --vehicles 3 6 10 --seeds 3 --time-limit 60 \\
        --setpart results/setpart/paper_n50.csv results/setpart/paper_n100_3seeds.csv \\
        --out results/flow_bound.csv
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

from tetherplan import generate_instance
from tetherplan.exact.flow import flow_bound

FIELDS = [
    "n",
    "m",
    "seed",
    "round_trip",
    "flow",
    "status",
    "limit",
    "trials",
    "cuts",
    "rounds",
    "flow_s",
    "time_limit",
    "setpart",
    "best_plan",
    "flow_over_round_trip",
    "flow_over_setpart",
]


def _machine() -> str:
    """``uname -m``, the CPU model (``lscpu``), the core count and the load average now."""
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        model = next((ln.split(":", 1)[1].strip() for ln in lscpu.splitlines() if ln.startswith("Model name")), "n/a")
    except OSError:
        model = "n/a"
    load = Path("/proc/loadavg").read_text().strip() if Path("/proc/loadavg").exists() else "n/a"
    return f"{platform.machine()}, {model}, nproc {os.cpu_count()}, python {platform.python_version()}, loadavg {load}"


def _setpart(paths: list[str]) -> dict[tuple[int, int, int], dict[str, str]]:
    """The rows of the set-partitioning result files by ``(n, m, seed)``."""
    out: dict[tuple[int, int, int], dict[str, str]] = {}
    for path in paths:
        lines = [ln for ln in Path(path).read_text().splitlines() if not ln.startswith("#")]
        for row in csv.DictReader(lines):
            out[(int(row["n"]), int(row["m"]), int(row["seed"]))] = row
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[50])
    ap.add_argument("--vehicles", type=int, nargs="+", default=[3, 6, 10])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--setpart", nargs="*", default=[])
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    reference = _setpart(args.setpart)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("w", newline="") as fh:
        fh.write(f"# command: python {' '.join(sys.argv)}\n")
        fh.write(f"# date: {time.strftime('%Y-%m-%d %H:%M:%S %z')}; machine at start: {_machine()}\n")
        writer = csv.DictWriter(fh, fieldnames=FIELDS)
        writer.writeheader()
        for n in args.sizes:
            for m in args.vehicles:
                for seed in range(args.seeds):
                    b = flow_bound(generate_instance(n, m, seed), time_limit=args.time_limit)
                    ref = reference.get((n, m, seed), {})
                    sp = float(ref["bound"]) if ref.get("bound") else None
                    writer.writerow(
                        {
                            "n": n,
                            "m": m,
                            "seed": seed,
                            "round_trip": f"{b.round_trip:.6f}",
                            "flow": f"{b.value:.6f}",
                            "status": b.status,
                            "limit": f"{b.limit:.6f}",
                            "trials": b.trials,
                            "cuts": b.cuts,
                            "rounds": b.rounds,
                            "flow_s": f"{b.runtime_s:.1f}",
                            "time_limit": args.time_limit,
                            "setpart": "" if sp is None else f"{sp:.6f}",
                            "best_plan": ref.get("best_plan", ""),
                            "flow_over_round_trip": f"{b.value / b.round_trip:.4f}",
                            "flow_over_setpart": "" if sp is None else f"{b.value / sp:.4f}",
                        }
                    )
                    fh.flush()
                    print(f"n={n} m={m} seed={seed}: flow {b.value:.4f} ({b.status}, {b.runtime_s:.1f} s)", flush=True)
        fh.write(f"# machine at end: {_machine()}\n")


if __name__ == "__main__":
    main()
