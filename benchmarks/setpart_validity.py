"""Validity of the set-partitioning bound: bound <= exact optimum (brute force) on small instances.

Instances: the paper's box with unequal speeds and service times (``setpart_common.mixed_instance``),
or with ``--twins`` the same with vehicles in pairs sharing a depot and a speed
(``setpart_common.twin_instance``).  Every proven bound's certificate is also re-checked from its
``pi`` alone (``verify_certificate``).

    python benchmarks/setpart_validity.py --sizes 4 6 8 10 --vehicles 2 3 4 --seeds 25 \\
        --out results/setpart/validity.csv
    python benchmarks/setpart_validity.py --twins --sizes 4 6 8 10 --vehicles 2 3 4 --seeds 25 \\
        --out results/setpart/validity_twins.csv
"""

from __future__ import annotations

import argparse
import time

from setpart_common import csv_rows, mixed_instance, solve_brute, twin_instance

from tetherplan.exact.setpart import setpart_bound, verify_certificate

FIELDS = ["n", "m", "seed", "optimum", "bound", "ratio", "violation", "status", "proven", "verified", "runtime_s"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", nargs="+", type=int, default=[4, 6, 8, 10])
    ap.add_argument("--vehicles", nargs="+", type=int, default=[2, 3, 4])
    ap.add_argument("--seeds", type=int, default=25)
    ap.add_argument("--time-limit", type=float, default=20.0)
    ap.add_argument("--twins", action="store_true", help="vehicles in pairs with a shared depot and speed")
    ap.add_argument("--recheck-walks", action="store_true", help="setpart_bound's recheck_walks option")
    ap.add_argument("--subset-rows", action="store_true", help="setpart_bound's subset_rows option")
    ap.add_argument("--out", default="results/setpart/validity.csv")
    args = ap.parse_args()
    violations = total = 0
    make = twin_instance if args.twins else mixed_instance
    suite = (
        ("twins" if args.twins else "mixed")
        + (", recheck_walks" if args.recheck_walks else "")
        + (", subset_rows" if args.subset_rows else "")
    )
    with csv_rows(args.out, FIELDS, f"0..{args.seeds - 1} per (n, m); suite {suite}") as write:
        for n in args.sizes:
            for m in args.vehicles:
                for seed in range(args.seeds):
                    inst = make(n, m, seed)
                    opt = solve_brute(inst).makespan
                    t0 = time.perf_counter()
                    b = setpart_bound(
                        inst, time_limit=args.time_limit, recheck_walks=args.recheck_walks, subset_rows=args.subset_rows
                    )
                    runtime = time.perf_counter() - t0
                    verified = verify_certificate(inst, b.certificate) if b.certificate is not None else ""
                    bad = b.value > opt * (1 + 1e-9) + 1e-9
                    violations += bad
                    total += 1
                    write(
                        {
                            "n": n,
                            "m": m,
                            "seed": seed,
                            "optimum": f"{opt:.9g}",
                            "bound": f"{b.value:.9g}",
                            "ratio": f"{b.value / opt:.6f}",
                            "violation": int(bad),
                            "status": b.status,
                            "proven": int(b.certificate is not None),
                            "verified": verified if verified == "" else int(verified),
                            "runtime_s": f"{runtime:.3f}",
                        }
                    )
    print(f"{total} instances, {violations} violations")


if __name__ == "__main__":
    main()
