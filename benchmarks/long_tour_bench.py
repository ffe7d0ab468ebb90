"""Long tours: the neighbour-list local search against the full O(L^2) scans it replaces there.

For each tour length ``L`` and seed, a random 3-D instance of the paper's distribution
(``routing_bench.random_instance``) is routed by :func:`tetherplan.heuristic.routing.multi_start_search`
twice with the same kicks, restarts and seed: once with the full best-improvement scans
(``long_tour`` above ``L``) and once with the neighbour lists (the default above
``routing.LONG_TOUR``).  Written per run: both tour costs, their ratio and both wall times.

Usage::

    python benchmarks/long_tour_bench.py --lengths 60 80 100 200 333 --seeds 8 --out results/routing_long.csv
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from common import csv_writer  # noqa: E402
from routing_bench import random_instance  # noqa: E402

from tetherplan.heuristic import routing  # noqa: E402
from tetherplan.tours import tour_cost  # noqa: E402


def _timed(cost, nodes, seed, kicks, long_tour):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    order = routing.multi_start_search(cost, 0, nodes, kicks=kicks, seed=seed, long_tour=long_tour)
    return tour_cost(cost, 0, order), time.perf_counter() - t0


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lengths", type=int, nargs="+", default=[60, 80, 100, 200, 333])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--kicks", type=int, default=routing.DEFAULT_KICKS)
    ap.add_argument("--out", type=Path, default=Path("results/routing_long.csv"))
    args = ap.parse_args(argv)
    warm = random_instance(routing.LONG_TOUR + 5, 0)
    _timed(warm, list(range(1, len(warm))), 0, 2, routing.LONG_TOUR)  # compile both kernels first
    _timed(warm, list(range(1, len(warm))), 0, 2, len(warm))
    fields = ["length", "seed", "kicks", "scan_cost", "neighbour_cost", "ratio", "scan_s", "neighbour_s"]
    with csv_writer(args.out, fields, argv) as out:
        for length in args.lengths:
            for seed in range(args.seeds):
                cost = random_instance(length, seed)
                nodes = list(range(1, length + 1))
                scan, scan_s = _timed(cost, nodes, seed, args.kicks, length + 1)
                near, near_s = _timed(cost, nodes, seed, args.kicks, routing.LONG_TOUR)
                out.writerow(
                    {
                        "length": length,
                        "seed": seed,
                        "kicks": args.kicks,
                        "scan_cost": f"{scan:.6f}",
                        "neighbour_cost": f"{near:.6f}",
                        "ratio": f"{near / scan:.6f}",
                        "scan_s": f"{scan_s:.4f}",
                        "neighbour_s": f"{near_s:.4f}",
                    }
                )


if __name__ == "__main__":
    main()
