"""Two versions of tetherplan timed on the same runs, interleaved, for machines whose speed drifts.

Run one after the other, two benchmark processes see different machines when its speed drifts
(on the 2-core VM of 2026-12-24 the same run varied by 30 % within minutes). Here one warm
worker process per version (``--before`` is a source tree put first on its path, e.g. a
``git worktree`` under ``build/``; the other is the installed package) takes the runs in turn:
per instance and repetition both versions run back to back, the first alternating, so drift
hits both sides alike. Each run is ``solve(generate_instance(n, m, seed), method, seed=seed)``
(checked, as every ``solve``), after each worker has compiled its kernels (``common.warm_up``
and one run per method). Rows go to ``--out`` with both makespans; the table printed at the end
has the median wall seconds per side and the median of the per-run ratios after / before.

    git worktree add build/before 55ddf14
    python benchmarks/ab_bench.py --before build/before/src --methods relaxed proposed \\
        --sizes 100 1000 --vehicles 10 20 --seeds 3 --reps 2 --out results/scale_session/ab.csv
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from common import csv_writer

HERE = Path(__file__).resolve().parent
WORKER = """
import json, sys, time
import tetherplan
from tetherplan.generate import generate_instance
from tetherplan.methods.registry import solve
sys.path.insert(1, {bench!r})
from common import warm_up
warm_up()
for method in {methods!r}:
    solve(generate_instance(30, 3, seed=1), method, seed=1)
print("ready", tetherplan.__file__, flush=True)
for line in sys.stdin:
    method, n, m, seed = json.loads(line)
    inst = generate_instance(n, m, seed=seed)
    wall, cpu = time.perf_counter(), time.process_time()
    plan = solve(inst, method, seed=seed)
    print(json.dumps([time.perf_counter() - wall, time.process_time() - cpu, plan.makespan]), flush=True)
"""
FIELDS = ["method", "n", "m", "seed", "rep", "first", "before_s", "after_s", "ratio", "before_cpu_s", "after_cpu_s"]
FIELDS += ["before_makespan", "after_makespan", "same_makespan"]


class Worker:
    """A warm process of one version, running one job at a time."""

    def __init__(self, path: str | None, methods: list[str]) -> None:
        code = WORKER.format(bench=str(HERE), methods=methods)
        env = None if path is None else {**os.environ, "PYTHONPATH": str(Path(path).resolve())}
        self.proc = subprocess.Popen(
            [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env
        )
        ready, _, where = self._read().partition(" ")
        if ready != "ready":
            raise SystemExit(f"worker for {path or 'the installed package'} did not start")
        if path is not None and not Path(where).resolve().is_relative_to(Path(path).resolve()):
            raise SystemExit(f"the worker for --before imported tetherplan from {where}, not from {path}")

    def _read(self) -> str:
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        if not line:
            raise SystemExit("a worker stopped (see its error above)")
        return line.strip()

    def run(self, job: list) -> tuple[float, float, float]:
        assert self.proc.stdin is not None
        self.proc.stdin.write(json.dumps(job) + "\n")
        self.proc.stdin.flush()
        wall, cpu, makespan = json.loads(self._read())
        return float(wall), float(cpu), float(makespan)

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="source tree of the old version (its src/ folder)")
    ap.add_argument("--methods", nargs="+", default=["relaxed", "proposed"])
    ap.add_argument("--sizes", type=int, nargs="+", default=[100, 1000])
    ap.add_argument("--vehicles", type=int, nargs="+", default=[10, 20])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    if not (Path(args.before) / "tetherplan").is_dir():
        raise SystemExit(f"--before {args.before}: no tetherplan package in that folder")
    sides = {"before": Worker(args.before, args.methods), "after": Worker(None, args.methods)}
    pairs: dict[tuple, list[tuple[float, float]]] = {}  # (method, n, m): (before, after) seconds per run
    with csv_writer(args.out, FIELDS, argv) as writer:
        turn = 0
        for method in args.methods:
            for n in args.sizes:
                for m in args.vehicles:
                    for seed in range(args.seeds):
                        for rep in range(args.reps):
                            order = ["before", "after"] if turn % 2 == 0 else ["after", "before"]
                            turn += 1
                            got = {side: sides[side].run([method, n, m, seed]) for side in order}
                            (b, bc, bm), (a, ac, am) = got["before"], got["after"]
                            row = dict(method=method, n=n, m=m, seed=seed, rep=rep, first=order[0])
                            row.update(before_s=b, after_s=a, ratio=a / b, before_cpu_s=bc, after_cpu_s=ac)
                            row.update(before_makespan=bm, after_makespan=am, same_makespan=bm == am)
                            writer.writerow(row)
                            pairs.setdefault((method, n, m), []).append((b, a))
                            print(method, n, m, seed, rep, f"{b:.3f}", f"{a:.3f}", f"{a / b:.3f}", flush=True)
    for worker in sides.values():
        worker.close()
    print("| method | n | m | runs | before s (median) | after s (median) | after / before (median) |")
    print("|---|---|---|---|---|---|---|")
    for (method, n, m), runs in pairs.items():
        b, a = statistics.median(r[0] for r in runs), statistics.median(r[1] for r in runs)
        mid = statistics.median(r[1] / r[0] for r in runs)
        print(f"| {method} | {n} | {m} | {len(runs)} | {b:.3f} | {a:.3f} | {mid:.3f} |")


if __name__ == "__main__":
    main()
