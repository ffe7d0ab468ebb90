"""The ``tetherplan`` command line: the only module that parses arguments and prints.

Exit codes: 0 success; 1 a plan is infeasible (``check``) or a method failed;
2 bad input (unreadable or malformed file, bad argument), always as one line.
Heavy libraries are imported inside the commands that need them, so
``tetherplan --help`` starts fast.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import os
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any, NoReturn

from .exact.tethered.grid import CONFLICT_RULES  # loads no Pyomo (a test checks it)

EXIT_OK, EXIT_INFEASIBLE, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"tetherplan: error: {message}\n")
        sys.exit(EXIT_BAD_INPUT)


def _print_json(data: Any) -> None:
    from .io import strict_json

    print(json.dumps(strict_json(data), allow_nan=False))


@contextlib.contextmanager
def _solver_output(verbose: bool) -> Iterator[None]:
    """Keep standard output for the command's own results.

    Solvers written in C (HiGHS, CP-SAT) print on file descriptor 1 whatever Python's
    ``sys.stdout`` is, which would corrupt ``--json`` output.  While a command runs, descriptor
    1 points at stderr (``--verbose``) or at the null device, and ``sys.stdout``, when it wrote to
    descriptor 1, writes to a duplicate of the real standard output instead.
    """
    try:
        on_fd1 = sys.stdout.fileno() == 1
    except (AttributeError, OSError, ValueError):  # captured or replaced (tests, notebooks)
        on_fd1 = False
    sys.stdout.flush()
    saved = os.dup(1)
    sink = os.dup(2) if verbose else os.open(os.devnull, os.O_WRONLY)
    os.dup2(sink, 1)
    os.close(sink)
    previous = sys.stdout
    if on_fd1:
        sys.stdout = os.fdopen(os.dup(saved), "w", encoding=previous.encoding, errors=previous.errors)
    try:
        yield
    finally:
        if on_fd1:
            sys.stdout.flush()
            sys.stdout.close()
            sys.stdout = previous
        os.dup2(saved, 1)
        os.close(saved)


def _load(args: argparse.Namespace) -> Any:
    from .io import read_instance

    return read_instance(args.instance, args.vehicles)


def _cmd_generate(args: argparse.Namespace) -> int:
    from .generate import generate_instance
    from .io import write_instance

    if args.count is not None and args.count < 1:
        raise _bad(f"--count must be at least 1, got {args.count}")
    seeds = [args.seed] if args.count is None else list(range(args.seed, args.seed + args.count))
    for seed in seeds:
        inst = generate_instance(
            args.targets,
            args.vehicles,
            seed,
            speed=args.speed,
            service_time=args.service_time,
            clearance=args.clearance,
        )
        out = Path(args.out) / f"{inst.name}.json" if args.count is not None else Path(args.out)
        write_instance(out, inst)
        print(f"wrote {out}")
    return EXIT_OK


def _cmd_check(args: argparse.Namespace) -> int:
    from .check import check_plan
    from .io import read_plan

    instance = _load(args)
    result = check_plan(instance, read_plan(args.plan), tethers=not args.no_tethers)
    if args.json:
        v = result.violation
        violation = (
            None if v is None else {"kind": v.kind, "message": v.message, "vehicles": list(v.vehicles), "time": v.time}
        )
        _print_json({"ok": result.ok, "makespan": result.makespan, "tethers": result.tethers, "violation": violation})
    else:
        print(result if result.ok else f"violation: {result.violation}")
    return EXIT_OK if result.ok else EXIT_INFEASIBLE


def _improve_option(flag: str, field: str, value: object, what: str) -> None:
    """Refuse ``value`` for ``flag`` by the rule of :class:`ImproveParams` ``field``, in a message naming the flag."""
    from .errors import TetherplanError
    from .heuristic.search.ils import ImproveParams

    try:
        ImproveParams(**{field: value})  # type: ignore[arg-type]
    except TetherplanError:
        raise _bad(f"{flag} must be {what}, got {value}") from None


def _cmd_solve(args: argparse.Namespace) -> int:
    from .io import write_plan
    from .methods.registry import solve

    instance = _load(args)
    options = {"improve": args.improve} if args.improve is not None else {}
    if args.improve is not None and args.improve < 0:
        raise _bad(f"--improve must be a non-negative number of seconds, got {args.improve}")
    if args.accept is not None:
        _improve_option("--accept", "accept", args.accept, "a non-negative finite fraction of the makespan")
        options["accept"] = args.accept
    if args.neighbours is not None:
        _improve_option("--neighbours", "neighbours", args.neighbours, "a non-negative count")
        options["neighbours"] = args.neighbours
    if args.start is not None:
        _improve_option("--start", "start", args.start, "auto, input or sweep")
        options["start"] = args.start
    if args.solver is not None:
        options["solver"] = args.solver
    if args.time_step is not None:
        if not args.time_step > 0:
            raise _bad(f"--time-step must be positive, got {args.time_step}")
        options["time_step"] = args.time_step
    if args.conflict_rule is not None:
        options["conflict_rule"] = args.conflict_rule
    if args.no_race:
        options["race"] = False
    plan = solve(instance, args.method, seed=args.seed, time_limit=args.time_limit, **options)
    write_plan(args.out, plan)
    if args.json:
        _print_json({"method": args.method, "makespan": plan.makespan, "out": str(args.out), "stats": plan.stats})
        return EXIT_OK
    print(f"{args.method}: makespan={plan.makespan:.6f} runtime={plan.stats['runtime_s']:.3f}s check=ok -> {args.out}")
    st = plan.stats
    if "bracket" in st:  # the exact method: what is certified
        low, high = st["bracket"]
        print(
            f"  model {st['status']} (delta {st['time_step']:g}, {st['conflict_rule']} rule, model makespan "
            f"{st['model_makespan']:.4f}); optimum in [{low:.6f}, {high:.6f}], gap {100 * st['bracket_gap']:.2f}%"
        )
    return EXIT_OK


def _cmd_plot(args: argparse.Namespace) -> int:
    from .io import read_plan
    from .plotting import plot_plan

    instance = _load(args)
    plan = read_plan(args.plan)
    from .check import validate_plan

    validate_plan(instance, plan)
    print(f"wrote {plot_plan(instance, plan, args.out, time=args.time, snapshots=args.snapshots)}")
    return EXIT_OK


def _cmd_animate(args: argparse.Namespace) -> int:
    from .io import read_plan
    from .viz import animate_plan

    instance = _load(args)
    out = animate_plan(instance, read_plan(args.plan), args.out, fps=args.fps, duration=args.duration)
    print(f"wrote {out}")
    return EXIT_OK


def _cmd_view(args: argparse.Namespace) -> int:
    from .io import read_plan
    from .viz import view_html

    instance = _load(args)
    print(f"wrote {view_html(instance, read_plan(args.plan), args.out, bound=args.bound)}")
    return EXIT_OK


def _cmd_export_plan(args: argparse.Namespace) -> int:
    from .io import read_plan
    from .viz import plan_waypoints, write_waypoints

    instance = _load(args)
    rows = plan_waypoints(instance, read_plan(args.plan))
    print(f"wrote {write_waypoints(rows, args.out, format=args.format)} ({len(rows)} waypoints)")
    return EXIT_OK


def _cmd_demo(args: argparse.Namespace) -> int:
    from .bounds import lower_bounds
    from .check import check_plan
    from .generate import generate_instance
    from .io import write_instance, write_plan
    from .methods.registry import BEST_METHOD, solve
    from .plotting import plot_plan
    from .viz import view_html

    instance = generate_instance(args.targets, args.vehicles, args.seed)
    plan = solve(instance, BEST_METHOD, seed=args.seed)
    result = check_plan(instance, plan)
    # the tether-aware methods already computed the valid bounds they know on the way
    bound = plan.stats.get("lower_bound") or lower_bounds(instance)["best"]
    out = Path(args.out_dir)
    write_instance(out / "instance.json", instance)
    write_plan(out / "plan.json", plan)
    figure = plot_plan(instance, plan, out / "plan.png", snapshots=6)
    page = view_html(instance, plan, out / "plan.html", bound=bound)
    print(
        f"tetherplan demo: {instance.name} ({instance.n} targets, {instance.m} vehicles, "
        f"paper's 2 x 2 x 3.2 m box, seed {args.seed})"
    )
    print(f"method {plan.method}: makespan {plan.makespan:.3f} s in {plan.stats['runtime_s']:.3f} s; check: {result}")
    st = plan.stats
    if "t_lb" in st:
        print(
            f"relaxed routes (tethers ignored) {st['t_lb']:.3f} s; {st['conflicts']} tangles resolved with "
            f"{st['waits_inserted']} waits and {st['targets_moved']} moved targets; PB2 = {st['pb2']:.3f}"
        )
    print(f"best valid lower bound {bound:.3f} s; makespan / bound = {plan.makespan / bound:.3f}")
    for k, vehicle in enumerate(plan.vehicles):
        print(f"  vehicle {k}: {len(vehicle.route):3d} targets, home at {vehicle.end_time:8.3f} s")
    print(f"wrote {out / 'instance.json'}, {out / 'plan.json'}, {figure}, {page}")
    return EXIT_OK if result.ok else EXIT_INFEASIBLE


def _cmd_bound(args: argparse.Namespace) -> int:
    from .bounds import lower_bounds

    if args.label_cap is not None and args.label_cap < 1:
        raise _bad(f"--label-cap must be positive, got {args.label_cap}")
    instance = _load(args)
    found = lower_bounds(
        instance,
        lp=None if not args.no_lp else False,
        mdtsp=not args.no_mdtsp,
        flow=args.flow,
        setpart=not args.no_setpart,
        time_limit=args.time_limit,
        solver=args.solver,
        mdtsp_solver=args.mdtsp_solver,
        progress=args.verbose,
        recheck_walks=args.recheck_walks,
        subset_rows=args.subset_rows,
        dssr=args.dssr,
        label_cap=args.label_cap,
    )
    if args.json:
        _print_json(found)
        return EXIT_OK
    for key, entry in found.items():
        if isinstance(entry, dict):
            print(f"{key:10s} {entry['value']:.6f}  ({entry['status']})")
        else:
            print(f"{key:10s} {entry:.6f}")
    return EXIT_OK


def _cmd_export_model(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.suffix.lower() not in (".lp", ".mps"):
        raise _bad(f"model file '{out}' must end in .lp or .mps")
    instance = _load(args)
    if args.model == "lp":
        from .exact.lp.solve import export_lp_model

        export_lp_model(instance, out)
    elif args.model == "mdtsp":
        from .exact.mdtsp.milp import export_mdtsp

        export_mdtsp(instance, out)
    else:
        from .exact.tethered.params import TetheredParams
        from .exact.tethered.solve import export_tethered
        from .methods.warm import warm_plan

        instance.require_distinct_depots("exact")
        if args.horizon is not None and not args.horizon > 0:
            raise _bad(f"--horizon must be positive, got {args.horizon}")
        params = TetheredParams(time_step=args.time_step, horizon=args.horizon, rule=args.conflict_rule)
        export_tethered(instance, out, params, warm=warm_plan(instance))
    print(f"wrote {out}")
    return EXIT_OK


def _cmd_experiment(args: argparse.Namespace) -> int:
    from .experiments import run_experiment
    from .report import load_runs

    runs = run_experiment(
        args.config,
        workers=args.workers,
        executor=args.executor,
        scheduler=args.scheduler,
        progress=not args.no_progress,
    )
    rows = load_runs([runs])
    failed = int((rows["status"] != "ok").sum())
    print(f"{len(rows)} runs in {runs} ({failed} failed); plans in {runs.parent / 'plans'}")
    return EXIT_OK


def _cmd_report(args: argparse.Namespace) -> int:
    from .report import format_report, report

    out = Path(args.out) if args.out else Path(args.runs[0]).parent / "report"
    tables = report(args.runs, out, bounds=args.bounds or ())
    print(format_report(tables), end="")
    figures = "pb.png, gap.png" if "gap" in tables else "pb.png"
    print(f"\nwrote {out}/report.md, a CSV and a Markdown file per table, {figures}")
    return EXIT_OK


def _bad(message: str) -> Exception:
    from .errors import TetherplanError

    return TetherplanError(message)


def _add_instance(p: argparse.ArgumentParser) -> None:
    p.add_argument("instance", help="instance file: JSON, or TSPLIB .tsp with --vehicles")
    p.add_argument(
        "--vehicles", type=int, metavar="M", help="number of vehicles for a TSPLIB file (shared depot at node 1)"
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``tetherplan`` command."""
    from . import __version__

    parser = _Parser(
        prog="tetherplan", description="Entanglement-free mission planning for tethered underwater vehicles."
    )
    parser.add_argument("--version", action="version", version=f"tetherplan {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("demo", help="generate a paper-style instance, solve, check, summarise and plot it")
    p.add_argument("--out-dir", default="tetherplan-demo", help="folder for instance, plan and figure")
    p.add_argument("--targets", type=int, default=30)
    p.add_argument("--vehicles", type=int, default=3)
    p.add_argument("--seed", type=int, default=12)
    p.set_defaults(func=_cmd_demo)

    p = sub.add_parser("generate", help="draw instances from the paper's distribution")
    p.add_argument("--targets", type=int, required=True, metavar="N")
    p.add_argument("--vehicles", type=int, required=True, metavar="M")
    p.add_argument("--seed", type=int, required=True, metavar="S", help="seed (the first of --count seeds)")
    p.add_argument("--count", type=int, metavar="C", help="write C instances (seeds S..S+C-1) into the folder --out")
    p.add_argument("--out", required=True, help="output file (a folder with --count)")
    p.add_argument("--speed", type=float, default=1.0)
    p.add_argument("--service-time", type=float, default=0.0)
    p.add_argument("--clearance", type=float, default=0.0)
    p.set_defaults(func=_cmd_generate)

    p = sub.add_parser("check", help="verify a plan in continuous time (exit 0 ok, 1 violation, 2 bad input)")
    _add_instance(p)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--no-tethers", action="store_true", help="skip the tether checks (relaxed plans)")
    p.add_argument("--json", action="store_true", help="one JSON object: ok, makespan, tethers, violation")
    p.set_defaults(func=_cmd_check)

    from .methods.registry import METHODS

    p = sub.add_parser("solve", help="plan a mission with a method; the plan is checked before it is written")
    _add_instance(p)
    p.add_argument(
        "--method",
        required=True,
        choices=sorted(METHODS),
        help="; ".join(f"{m.name}: {m.description}" for m in METHODS.values()),
    )
    p.add_argument("--out", required=True, help="plan JSON file to write")
    p.add_argument("--json", action="store_true", help="one JSON object: method, makespan, out, stats")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--time-limit", type=float, metavar="S", help="time limit of ortools, mdtsp, exact and (anytime) improved"
    )
    p.add_argument("--improve", type=float, metavar="SECONDS", help="improve the relaxed routes by local search first")
    p.add_argument(
        "--accept",
        type=float,
        metavar="T",
        help="relaxed --improve: annealing temperature as a fraction of the makespan (0: only improvements; "
        "default: 0.01 above 50 targets per vehicle, else 0)",
    )
    p.add_argument(
        "--neighbours",
        type=int,
        metavar="K",
        help="relaxed --improve: nearest targets kept by the granular scans of long routes (0: full scans; default 20)",
    )
    p.add_argument(
        "--start",
        metavar="WHERE",
        help="relaxed --improve: where the search starts: input (the primal-dual routes), sweep (sectors around a "
        "depot all vehicles share) or auto (the sweep with one depot and over 50 targets per vehicle; default)",
    )
    p.add_argument("--time-step", type=float, metavar="D", help="time step of --method exact (s, default 0.25)")
    p.add_argument(
        "--solver",
        metavar="NAME",
        help="engine of --method mdtsp: bp (branch-and-price, default), cpsat, or a Pyomo MILP solver (highs)",
    )
    p.add_argument(
        "--conflict-rule",
        choices=CONFLICT_RULES,
        help="non-crossing rule of --method exact: region (whole legs, default) or swept (per slot, sharper)",
    )
    p.add_argument(
        "--no-race",
        action="store_true",
        help="mdtsp, exact, bracket with --time-limit: no heuristic (relaxed --improve, or improved) "
        "beside them in a second process",
    )
    p.set_defaults(func=_cmd_solve)

    p = sub.add_parser("bound", help="every valid lower bound on the optimal makespan, and the best")
    _add_instance(p)
    p.add_argument(
        "--time-limit", type=float, default=60.0, metavar="S", help="time limit of each: MDTSP, LP, flow, setpart"
    )
    p.add_argument(
        "--json", action="store_true", help="one JSON object with round_trip, lp, dual, mdtsp, setpart, best"
    )
    p.add_argument("--no-lp", action="store_true", help="skip the LP (1)-(4) (computed by default when n <= 10)")
    p.add_argument("--no-mdtsp", action="store_true", help="skip the MDTSP MILP")
    p.add_argument("--no-setpart", action="store_true", help="skip the set-partitioning bound (column generation)")
    p.add_argument(
        "--flow", action="store_true", help="also the flow bound (edge LP with cuts; setpart starts from it)"
    )
    p.add_argument(
        "--subset-rows", action="store_true", help="setpart: subset-row cuts where the master turns feasible"
    )
    p.add_argument(
        "--recheck-walks", action="store_true", help="setpart: drop the walks once where the master turns feasible"
    )
    p.add_argument(
        "--dssr", action="store_true", help="setpart: elementary master, ng-sets grown by the walks' cycles (DSSR)"
    )
    p.add_argument(
        "--label-cap", type=int, metavar="N", help="setpart: labels per exact pricing call (default 20 000 000)"
    )
    p.add_argument("--solver", default="highs", metavar="NAME", help="Pyomo LP solver (default highs)")
    p.add_argument(
        "--mdtsp-solver",
        default="bp",
        metavar="NAME",
        help="MDTSP engine: bp (branch-and-price, default), cpsat, or a Pyomo MILP solver (highs)",
    )
    p.set_defaults(func=_cmd_bound)

    p = sub.add_parser("export-model", help="write a formulation for an instance as .lp or .mps")
    _add_instance(p)
    p.add_argument(
        "--model",
        required=True,
        choices=["lp", "mdtsp", "tethered"],
        help="lp: the dual (1)-(4); mdtsp: the MDTSP MILP; tethered: the time-indexed MILP",
    )
    p.add_argument("--time-step", type=float, default=0.25, metavar="D", help="time step of --model tethered (s)")
    p.add_argument(
        "--conflict-rule", choices=CONFLICT_RULES, default="region", help="non-crossing rule of --model tethered"
    )
    p.add_argument(
        "--horizon",
        type=float,
        metavar="S",
        help="latest return time of --model tethered (s; default: from the improved heuristic's plan)",
    )
    p.add_argument("--out", required=True, help="model file (.lp or .mps)")
    p.set_defaults(func=_cmd_export_model)

    p = sub.add_parser("plot", help="3-D figure of a plan with tethers at a time or as snapshots")
    _add_instance(p)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--out", required=True, help="figure file (.png, .pdf or .svg)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--time", type=float, metavar="T", help="draw tethers at time T (default: half the makespan)")
    group.add_argument("--snapshots", type=int, metavar="K", help="a grid of K snapshots over the mission")
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("experiment", help="run a sweep from a TOML config (resumable: rows are appended to runs.csv)")
    p.add_argument("config", help="experiment config (TOML), e.g. instances/configs/smoke.toml")
    p.add_argument("--workers", type=int, metavar="N", help="parallel runs (default: the number of cores)")
    p.add_argument(
        "--executor",
        choices=["process", "dask"],
        default="process",
        help="local worker processes, or a Dask cluster (pip install 'tetherplan[dask]')",
    )
    p.add_argument("--scheduler", metavar="ADDR", help="Dask scheduler address, e.g. tcp://scheduler-host:8786")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("animate", help="GIF or MP4 movie of a plan: vehicles, tethers, waits, the first tether contact")
    _add_instance(p)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--out", required=True, help="movie file: .gif or .mp4 (the suffix chooses the format)")
    p.add_argument("--fps", type=int, default=20, metavar="F", help="frames per second, 1 to 100 (default 20)")
    p.add_argument(
        "--duration", type=float, metavar="S", help="movie length in seconds (default: the mission's, within 2 to 20 s)"
    )
    p.set_defaults(func=_cmd_animate)

    p = sub.add_parser("view", help="one self-contained HTML page: 3-D scene, time slider, hover, summary")
    _add_instance(p)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--out", required=True, help="HTML file to write (works offline: plotly.js is embedded)")
    p.add_argument(
        "--bound", type=float, metavar="B", help="lower bound to show (default: the plan's stats['lower_bound'])"
    )
    p.set_defaults(func=_cmd_view)

    p = sub.add_parser("export-plan", help="timestamped waypoints per vehicle (action, tether length, payout rate)")
    _add_instance(p)
    p.add_argument("plan", help="plan JSON file")
    p.add_argument("--format", choices=["csv", "json"], default="csv", help="file format (default csv)")
    p.add_argument("--out", required=True, help="waypoint file to write")
    p.set_defaults(func=_cmd_export_plan)

    p = sub.add_parser("report", help="Table 1, PB1/PB2 and certified-gap tables and figures from runs.csv files")
    p.add_argument("runs", nargs="+", metavar="RUNS.csv", help="runs.csv files written by `tetherplan experiment`")
    p.add_argument(
        "--out",
        metavar="DIR",
        help="folder for the CSV, Markdown and PNG files (default: report/ beside the first RUNS.csv)",
    )
    p.add_argument(
        "--bounds",
        nargs="+",
        metavar="BOUNDS.csv",
        help="more lower bounds (CSV with instance and bound_* columns) for the gap table",
    )
    p.set_defaults(func=_cmd_report)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )
    from .errors import TetherplanError
    from .methods.registry import MethodFailure

    try:
        with _solver_output(args.verbose):
            return int(args.func(args))
    except TetherplanError as exc:
        sys.stderr.write(f"tetherplan: error: {exc}\n")
        return EXIT_BAD_INPUT
    except MethodFailure as exc:
        sys.stderr.write(f"tetherplan: error: {exc}\n")
        return EXIT_INFEASIBLE
    except OSError as exc:
        sys.stderr.write(f"tetherplan: error: {exc.filename or ''}: {exc.strerror}\n")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("tetherplan: interrupted\n")
        return 130


def run() -> NoReturn:
    """Console-script entry point."""
    sys.exit(main())
