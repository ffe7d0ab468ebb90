"""Min-max mTSP benchmark (single shared depot): this project's improvement vs OR-Tools.

For each TSPLIB instance (node 1 = the depot of all ``m`` vehicles, unrounded Euclidean
distances) and each ``m``:

* ``split``: one TSP tour through all targets (``tetherplan.heuristic.routing.route``; above
  300 targets one 2-opt + Or-opt descent from the nearest-neighbour tour, see ``start_tour``),
  cut into ``m`` consecutive pieces by an exact min-max split (dynamic programme), each
  piece flown from and back to the depot;
* ``improve``: :func:`tetherplan.heuristic.search.ils.improve_routes` seeded with ``split``,
  given ``--seconds`` of wall time.  With ``--start auto`` (the search's default) and more than
  50 targets per vehicle the search starts from its sweep sectors instead (the ``start`` column
  says which); ``--start input`` keeps the split, ``--start sweep`` forces the sectors;
* ``ortools``: the cold-start OR-Tools baseline (:func:`ortools_plan`) with the same time.

Every plan is checked with ``check_plan(tethers=False)``; ``round_trip_bound`` (a valid
lower bound, :func:`tetherplan.bounds.round_trip_bound`) gives a certified gap.

Best-known values: ``--reevaluate-tours DIR`` reads the LKH-3 min-max mTSP tours in ``DIR``
(files ``<set>__<instance>.<m>.<value>_<total>.tour``, LKH's depot copies numbered above the
last node), re-evaluates each as a plan of our variant (node 1 the shared depot, unrounded
Euclidean distances, the return included; checked like every other plan) and writes the best
per (instance, m) to ``--best-known``; a benchmark run joins that file and reports
``improve / best_known``.  LKH-3's own values are for TSPLIB-rounded (``MINMAX``) or
scaled-by-1000 (``MINMAX_EXACT``) distances, so the re-evaluated tour, a valid plan of our
variant, is the best-known value here.

Usage::

    python benchmarks/mtsp_bench.py --seconds 10 --out results/mtsp_bench.csv
    python benchmarks/mtsp_bench.py --reevaluate-tours instances/tsplib/lkh3_minmax_tours \
        --best-known results/mtsp/best_known.csv
    python benchmarks/mtsp_bench.py --instances kroA200 lin318 pr439 rat783 pr1002 --vehicles 5 10 \
        --seconds 60 --no-ortools --best-known results/mtsp/best_known.csv --out results/mtsp/scale60.csv
"""

from __future__ import annotations

import argparse
import csv
import itertools
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from common import csv_writer, warm_up

from tetherplan.bounds import round_trip_bound
from tetherplan.check import check_plan
from tetherplan.heuristic.ortools import ortools_plan
from tetherplan.heuristic.routing import local_search, route
from tetherplan.heuristic.search.ils import STARTS, ImproveParams, improve_routes
from tetherplan.heuristic.search.state import NEIGHBOURS
from tetherplan.instance import Instance
from tetherplan.plan import Plan
from tetherplan.tours import nearest_neighbour, two_opt
from tetherplan.tsplib import read_tsplib

TSPLIB = Path(__file__).resolve().parents[1] / "instances" / "tsplib"
LARGE = 300  # targets above which the start tour is one descent instead of route's ILS


def min_max_split(cost: np.ndarray, depot: int, tour: list[int], m: int) -> list[list[int]]:
    """Cut ``tour`` into ``m`` consecutive (possibly empty) pieces minimising the longest closed piece."""
    n = len(tour)
    t = np.array(tour)
    steps = np.concatenate([[0.0], np.cumsum(cost[t[:-1], t[1:]])])  # path length tour[0] .. tour[i]
    # piece tour[i:j] (j > i) costs d->t_i + path(i, j-1) + t_{j-1}->d
    ii, jj = np.meshgrid(np.arange(n), np.arange(1, n + 1), indexing="ij")
    closed = cost[depot, t[ii]] + steps[np.maximum(jj - 1, ii)] - steps[ii] + cost[t[jj - 1], depot]
    piece = np.where(jj > ii, closed, np.inf)
    best = np.full(n + 1, np.inf)
    best[0] = 0.0
    cut = np.zeros((m + 1, n + 1), dtype=int)
    for k in range(1, m + 1):
        new = best.copy()  # an empty piece keeps the value
        cut[k] = np.arange(n + 1)
        for j in range(1, n + 1):
            vals = np.maximum(best[:j], piece[:j, j - 1])
            i = int(np.argmin(vals))
            if vals[i] < new[j]:
                new[j], cut[k, j] = vals[i], i
        best = new
    pieces = []
    j = n
    for k in range(m, 0, -1):
        i = cut[k, j]
        pieces.append([int(v) for v in t[i:j]])
        j = i
    return pieces[::-1]


def start_tour(cost: np.ndarray, depot: int, seed: int) -> list[int]:
    """The TSP tour through all targets: ``route`` (ILS) up to ``LARGE`` targets, above it one descent.

    Above ``LARGE`` the ILS of ``route`` takes minutes; 2-opt then 2-opt + Or-opt from the
    nearest-neighbour tour takes seconds, and the min-max search does the rest.
    """
    nodes = [i for i in range(len(cost)) if i != depot]
    if len(nodes) <= LARGE:
        return route(cost, depot, nodes, seed=seed)
    return local_search(cost, depot, two_opt(cost, depot, nearest_neighbour(cost, depot, nodes)))


def check(instance: Instance, routes: Sequence[Sequence[int]], method: str) -> Plan:
    plan = Plan.from_routes(instance, [list(r) for r in routes], method=method)
    result = check_plan(instance, plan, tethers=False)
    if not result.ok:
        raise SystemExit(f"{method} plan fails the checker: {result.violation}")
    return plan


def lkh_routes(path: Path, n_nodes: int) -> list[list[int]]:
    """Routes (target indices) of an LKH-3 mTSP tour: node 1 and the copies above ``n_nodes`` are the depot."""
    lines = path.read_text().split("TOUR_SECTION")[1].split()
    routes: list[list[int]] = [[]]
    for tok in lines:
        node = int(tok)
        if node == -1:
            break
        if node == 1 or node > n_nodes:
            routes.append([])
        else:
            routes[-1].append(node - 2)  # node 2 is target 0
    routes[0] = routes.pop() + routes[0]  # the tour is a cycle: its tail joins its head
    return [r for r in routes if r]


def reevaluate(folder: Path, out: Path) -> None:
    """Best re-evaluated LKH-3 tour per (instance, m) of ``folder``, written to ``out``."""
    best: dict[tuple[str, int], dict] = {}
    for path in sorted(folder.glob("*.tour")):
        kind, _, rest = path.name.partition("__")
        name, m, value = rest.split(".")[:3]
        inst = read_tsplib(TSPLIB / f"{name}.tsp", int(m))
        routes = lkh_routes(path, inst.n + 1)
        routes += [[] for _ in range(inst.m - len(routes))]
        plan = check(inst, routes, "lkh3")
        key = (name, int(m))
        if key not in best or plan.makespan < best[key]["best_known"]:
            best[key] = {
                "instance": name,
                "m": int(m),
                "best_known": plan.makespan,
                "lkh3_value": value.split("_")[0],
                "lkh3_distances": "TSPLIB-rounded" if kind == "MINMAX" else "scaled by 1000",
                "tour_file": f"{folder.name}/{path.name}",
            }
    with csv_writer(out, list(next(iter(best.values())))) as writer:
        writer.writerows(best.values())
    for row in best.values():
        print(row, flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", nargs="+", default=["eil51", "berlin52", "eil76", "rat99"])
    ap.add_argument("--vehicles", type=int, nargs="+", default=[3, 5, 7])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--seed", type=int, nargs="+", default=[0], help="seeds of the search (one row each)")
    ap.add_argument(
        "--accept", type=float, nargs="+", default=[None], help="annealing temperatures to run (default: the search's)"
    )
    ap.add_argument(
        "--neighbours", type=int, nargs="+", default=[NEIGHBOURS], help="granular neighbours to run (0: full scans)"
    )
    ap.add_argument("--kick-size", type=int, default=ImproveParams.kick_size, help="ImproveParams.kick_size")
    ap.add_argument("--kick-growth", type=int, default=ImproveParams.kick_growth, help="ImproveParams.kick_growth")
    ap.add_argument("--kick-limit", type=int, default=ImproveParams.kick_limit, help="ImproveParams.kick_limit")
    ap.add_argument("--engine", default="local")
    ap.add_argument("--start", default="auto", choices=STARTS, help="ImproveParams.start (auto: the sweep at scale)")
    ap.add_argument("--no-ortools", action="store_true")
    ap.add_argument("--out", type=Path, default=Path("results/mtsp_bench.csv"))
    ap.add_argument("--reevaluate-tours", type=Path, help="folder of LKH-3 tours: write --best-known and stop")
    ap.add_argument("--best-known", type=Path, help="CSV of best-known values (written by --reevaluate-tours)")
    args = ap.parse_args()
    if args.reevaluate_tours is not None:
        reevaluate(args.reevaluate_tours, args.best_known or Path("results/mtsp/best_known.csv"))
        return
    warm_up()  # numba compiles outside the timed rows
    known: dict[tuple[str, int], float] = {}
    if args.best_known is not None:
        with args.best_known.open() as fh:
            for rec in csv.DictReader(line for line in fh if not line.startswith("#")):
                known[(rec["instance"], int(rec["m"]))] = float(rec["best_known"])
    rows = []
    for name in args.instances:
        for m in args.vehicles:
            combos = itertools.product(args.seed, args.accept, args.neighbours)
            for index, (seed, accept, neighbours) in enumerate(combos):
                params = ImproveParams(
                    iterations=10**9,
                    time_limit=args.seconds,
                    seed=seed,
                    engine=args.engine,
                    accept=accept,
                    neighbours=neighbours,
                    kick_size=args.kick_size,
                    kick_growth=args.kick_growth,
                    kick_limit=args.kick_limit,
                    start=args.start,
                )
                # OR-Tools does not depend on the search's knobs: run once per (instance, m)
                rows.append(run(args, name, m, seed, params, known, ortools=not args.no_ortools and index == 0))
                print(rows[-1], flush=True)
    with csv_writer(args.out, list(rows[0])) as writer:
        writer.writerows(rows)


def run(
    args: argparse.Namespace, name: str, m: int, seed: int, params: ImproveParams, known: dict, *, ortools: bool
) -> dict:
    """One row: the split start and its improvement (and, with ``ortools``, the OR-Tools baseline)."""
    inst = read_tsplib(TSPLIB / f"{name}.tsp", m)
    n = inst.n
    cost = inst.cost_matrix(0)
    start = time.perf_counter()
    split = min_max_split(cost, n, start_tour(cost, n, seed), m)
    split_s = time.perf_counter() - start
    p_split = check(inst, split, "split")
    res = improve_routes(inst, split, params)
    p_imp = check(inst, res.routes, "improve")
    row = {
        "instance": name,
        "m": m,
        "seed": seed,
        "accept": params.temperature(n, m),  # the default resolved
        "neighbours": params.neighbours,
        "kick_size": params.kick_size,
        "kick_growth": params.kick_growth,
        "kick_limit": params.kick_limit,
        "start": "split" if res.start == "input" else res.start,  # where the search started
        "round_trip_bound": round_trip_bound(inst),
        "split": p_split.makespan,
        "split_s": split_s,
        "improve": p_imp.makespan,
        "improve_s": split_s + res.seconds,
        "improve_rounds": res.rounds,
        "best_known": known.get((name, m), ""),
        "improve_over_best_known": p_imp.makespan / known[(name, m)] if (name, m) in known else "",
    }
    if ortools:
        start = time.perf_counter()
        p_or = ortools_plan(inst, time_limit=args.seconds)
        row["ortools"] = p_or.makespan
        row["ortools_s"] = time.perf_counter() - start
        check(inst, p_or.routes, "ortools")
    return row


if __name__ == "__main__":
    main()
