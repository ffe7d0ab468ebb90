"""Growth of the run time of ``relaxed`` and ``proposed`` with the number of targets (issue 14, part 1).

For every n in ``--sizes``, m in ``--vehicles`` (m < n) and method, runs
``tetherplan.solve(generate_instance(n, m, seed=s), method, seed=s)`` for the seeds
``0 .. --seeds - 1`` of the paper's generator, single-process, and records per
configuration the median wall time of the whole call (the method and its check), the
median process (CPU) time, the median makespan and the process's peak resident memory
after the runs (a high-water mark: an upper bound on the peak of these runs, since the
configurations run in increasing n).  Before the grid, every method runs once on a
small instance so that the numba kernels are compiled (or loaded from their cache) and
compilation is not timed.

It then fits the growth exponent per method and m: least squares of
``log(median wall s)`` against ``log(n)``, and writes it with the ratio the issue asks
about (``proposed`` at the largest n, m against n = 100, m = 10 in the same run), and a
log-log plot.  ``--max-seconds`` skips the larger sizes of a (method, m) once one of its
configurations has a median above it, and ``--budget`` starts no configuration after
that many seconds; the sizes run in increasing order across all series, and the
skipped configurations are listed in the fit file.

    python benchmarks/scale_bench.py --out results/scale.csv
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from common import provenance

from tetherplan import generate_instance, solve
from tetherplan.io import atomic_path, write_text_atomic

FIELDS = [
    "method",
    "n",
    "m",
    "seeds",
    "median_s",
    "min_s",
    "max_s",
    "median_cpu_s",
    "median_makespan",
    "peak_rss_mib",
    "load_1min",
]


def _rss_mib() -> float:
    """The process's peak resident set so far, in MiB (``ru_maxrss`` is in KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_config(method: str, n: int, m: int, seeds: int) -> dict[str, object]:
    """Median wall and CPU time and makespan of ``method`` over ``seeds`` paper instances."""
    walls, cpus, spans = [], [], []
    for seed in range(seeds):
        inst = generate_instance(n, m, seed=seed)
        w0, c0 = time.perf_counter(), time.process_time()
        plan = solve(inst, method, seed=seed)  # checked by the registry
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        spans.append(plan.makespan)
    return {
        "method": method,
        "n": n,
        "m": m,
        "seeds": f"0-{seeds - 1}",
        "median_s": round(statistics.median(walls), 4),
        "min_s": round(min(walls), 4),
        "max_s": round(max(walls), 4),
        "median_cpu_s": round(statistics.median(cpus), 4),
        "median_makespan": round(statistics.median(spans), 6),
        "peak_rss_mib": round(_rss_mib(), 1),
        "load_1min": round(os.getloadavg()[0], 2),
    }


def _csv(head: str, fields: list[str], rows: list[dict[str, object]]) -> str:
    lines = [head.rstrip("\n"), ",".join(fields)]
    lines += [",".join(str(r.get(f, "")) for f in fields) for r in rows]
    return "\n".join(lines) + "\n"


def _exponent(points: list[tuple[int, float]]) -> tuple[float, float, float]:
    """Least squares of ``log t = a log n + b``: ``(a, b, R^2)``."""
    x = np.log([n for n, _ in points])
    y = np.log([max(t, 1e-6) for _, t in points])
    a, b = np.polyfit(x, y, 1)
    resid = y - (a * x + b)
    r2 = 1.0 - float(resid @ resid) / float(((y - y.mean()) @ (y - y.mean())) or 1.0)
    return float(a), float(b), r2


def fit(rows: list[dict[str, object]]) -> list[dict[str, object]]:
    """Per (method, m): the growth exponent of the median wall time (and of the CPU time) in n."""
    out = []
    for method, m in sorted({(str(r["method"]), int(r["m"])) for r in rows}):  # type: ignore[call-overload]
        mine = sorted((r for r in rows if r["method"] == method and r["m"] == m), key=lambda r: int(r["n"]))  # type: ignore[call-overload]
        if len(mine) < 2:
            continue
        a, b, r2 = _exponent([(int(r["n"]), float(r["median_s"])) for r in mine])  # type: ignore[call-overload, arg-type]
        a_cpu, _, r2_cpu = _exponent([(int(r["n"]), float(r["median_cpu_s"])) for r in mine])  # type: ignore[call-overload, arg-type]
        out.append(
            {
                "method": method,
                "m": m,
                "sizes": " ".join(str(r["n"]) for r in mine),
                "exponent": round(a, 3),
                "intercept": round(b, 3),
                "r2": round(r2, 4),
                "exponent_cpu": round(a_cpu, 3),
                "r2_cpu": round(r2_cpu, 4),
            }
        )
    return out


def plot(rows: list[dict[str, object]], path: Path) -> None:
    """Log-log plot of the median wall time against n, one line per (method, m)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for method, m in sorted({(str(r["method"]), int(r["m"])) for r in rows}):  # type: ignore[call-overload]
        sel = sorted((int(r["n"]), float(r["median_s"])) for r in rows if r["method"] == method and r["m"] == m)  # type: ignore[call-overload, arg-type]
        style = "-" if method == "proposed" else "--"
        ax.loglog([n for n, _ in sel], [t for _, t in sel], style, marker="o", label=f"{method}, m={m}")
    ax.set_xlabel("targets n")
    ax.set_ylabel("median wall time of solve() [s]")
    ax.set_title("Run time against n (paper instances, median of seeds)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 100, 200, 400, 700, 1000])
    ap.add_argument("--vehicles", type=int, nargs="+", default=[3, 10, 20])
    ap.add_argument("--methods", nargs="+", default=["relaxed", "proposed"])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--max-seconds", type=float, default=120.0, help="skip larger n once a median exceeds this")
    ap.add_argument("--budget", type=float, default=None, help="start no configuration after this many seconds")
    ap.add_argument("--out", type=Path, default=Path("results/scale.csv"))
    ap.add_argument("--fit-out", type=Path, default=Path("results/scale_fit.csv"))
    ap.add_argument("--plot", type=Path, default=Path("results/scale.png"))
    args = ap.parse_args(argv)
    head = provenance(argv)
    head += f"# cpu: {_cpu_model()}; single process; times are medians over the seeds\n"
    for method in args.methods:  # compile / load the numba kernels outside the timings
        solve(generate_instance(20, 3, seed=0), method, seed=0)
    rows: list[dict[str, object]] = []
    skipped: list[str] = []
    slow: set[tuple[str, int]] = set()  # (method, m) whose median passed --max-seconds
    began = time.perf_counter()
    for n in sorted(args.sizes):  # all series at one n before the next n: a cut-off run keeps the small sizes
        for method in args.methods:
            for m in args.vehicles:
                if m >= n:
                    continue
                over = args.budget is not None and time.perf_counter() - began > args.budget
                if (method, m) in slow or over:
                    skipped.append(f"{method} n={n} m={m}" + (" (budget)" if over else ""))
                    continue
                row = run_config(method, n, m, args.seeds)
                rows.append(row)
                print(",".join(str(row[f]) for f in FIELDS), flush=True)
                write_text_atomic(args.out, _csv(head, FIELDS, rows))
                if float(row["median_s"]) > args.max_seconds:  # type: ignore[arg-type]
                    slow.add((method, m))
    fits = fit(rows)
    note = head + (
        f"# skipped (a smaller n of the series took over {args.max_seconds:g} s, or the budget was spent): "
        f"{'; '.join(skipped)}\n"
        if skipped
        else ""
    )
    note += _ratio_line(rows)
    fit_fields = ["method", "m", "sizes", "exponent", "intercept", "r2", "exponent_cpu", "r2_cpu"]
    write_text_atomic(args.fit_out, _csv(note, fit_fields, fits))
    plot(rows, args.plot)
    for f in fits:
        print(f)
    return 0


def _ratio_line(rows: list[dict[str, object]]) -> str:
    """``proposed`` at its largest n and m against n = 100, m = 10 (the issue's 25x goal)."""
    prop = {(int(r["n"]), int(r["m"])): float(r["median_s"]) for r in rows if r["method"] == "proposed"}  # type: ignore[call-overload, arg-type]
    if (100, 10) not in prop or not prop:
        return ""
    big = max(prop)
    return f"# proposed n={big[0]} m={big[1]}: {prop[big]:.3f} s = {prop[big] / prop[(100, 10)]:.1f} x n=100 m=10\n"


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "cpu model unknown"


if __name__ == "__main__":
    sys.exit(main())
