"""Shared pieces of the set-partitioning bound benchmarks: provenance header, oracles, instances."""

from __future__ import annotations

import csv
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from tetherplan.instance import Instance

try:  # the exact oracles moved to tetherplan.exact.mdtsp; older trees have them one level up
    from tetherplan.exact.mdtsp.brute import solve_brute
    from tetherplan.exact.mdtsp.cpsat import solve_cpsat
except ImportError:  # pragma: no cover - depends on the tree
    from tetherplan.exact.brute import solve_brute  # type: ignore[no-redef]
    from tetherplan.exact.cpsat import solve_cpsat  # type: ignore[no-redef]

__all__ = ["cpsat", "csv_rows", "done_rows", "mixed_instance", "resumable_rows", "solve_brute", "twin_instance"]


def cpsat(instance: Instance, seconds: float) -> Any:
    """CP-SAT with a time limit, through whichever signature this tree has (``params`` or keyword)."""
    try:
        from tetherplan.exact.mdtsp.params import MdtspParams
    except ImportError:  # pragma: no cover - older tree: time_limit keyword
        return solve_cpsat(instance, time_limit=seconds)
    return solve_cpsat(instance, MdtspParams(time_limit=seconds))


def _uname() -> str:
    try:
        return subprocess.run(["uname", "-a"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return platform.platform()


def _loadavg() -> str:
    try:
        return Path("/proc/loadavg").read_text().strip()
    except OSError:
        return " ".join(f"{x:.2f}" for x in os.getloadavg()) if hasattr(os, "getloadavg") else "n/a"


def header(seeds: str) -> str:
    """The ``#`` provenance lines: command, machine, cores, date, load average, seeds."""
    return (
        f"# command: python {' '.join(sys.argv)}\n"
        f"# machine: {_uname()}\n"
        f"# nproc: {os.cpu_count()}; python {platform.python_version()}\n"
        f"# date: {time.strftime('%Y-%m-%d %H:%M:%S %z')}\n"
        f"# loadavg at start: {_loadavg()}\n"
        f"# seeds: {seeds}\n"
    )


@contextmanager
def csv_rows(path: str | Path, fields: Sequence[str], seeds: str) -> Iterator[Callable[[dict[str, Any]], None]]:
    """Yield a function writing one row (flushed) after the provenance and header lines.

    The rows go to ``path`` + ``.part`` (watch it for progress), renamed onto ``path`` when the run
    ends: an interrupted run leaves the previous file as it was."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    part = out.with_name(out.name + ".part")
    with part.open("w", newline="") as fh:
        fh.write(header(seeds))
        writer = csv.DictWriter(fh, fieldnames=list(fields))
        writer.writeheader()
        fh.flush()

        def write(row: dict[str, Any]) -> None:
            writer.writerow(row)
            fh.flush()

        yield write
        fh.write(f"# loadavg at end: {_loadavg()}\n")
    os.replace(part, out)


def done_rows(path: str | Path) -> list[dict[str, str]]:
    """The data rows already in ``path`` (none if it does not exist)."""
    out = Path(path)
    if not out.exists():
        return []
    with out.open(newline="") as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


@contextmanager
def resumable_rows(
    path: str | Path, fields: Sequence[str], seeds: str
) -> Iterator[tuple[Callable[[dict[str, Any]], None], list[dict[str, str]]]]:
    """Like :func:`csv_rows`, but rows already in ``path`` stay: new rows are appended after a
    ``# resumed`` provenance block, so a stopped run loses nothing and resumes.  Yields the writer
    and the rows found."""
    out = Path(path)
    old = done_rows(out)
    if not out.exists() or not old:
        with csv_rows(out, fields, seeds) as write:
            yield write, []
        return
    with out.open("a", newline="") as fh:
        fh.write("".join(f"# resumed {line[2:]}" for line in header(seeds).splitlines(keepends=True)))
        writer = csv.DictWriter(fh, fieldnames=list(fields))

        def write(row: dict[str, Any]) -> None:
            writer.writerow(row)
            fh.flush()

        yield write, old
        fh.write(f"# loadavg at end: {_loadavg()}\n")


def mixed_instance(n: int, m: int, seed: int) -> Instance:
    """The paper's box with unequal speeds (0.5-1.5 m/s) and service times (0-0.5 s), from ``seed``."""
    rng = np.random.default_rng(seed)
    targets = rng.uniform([0.0, 0.0, -3.2], [2.0, 2.0, 0.0], size=(n, 3))
    depots = np.column_stack([rng.uniform(0.0, 2.0, m), rng.uniform(0.0, 2.0, m), np.zeros(m)])
    return Instance(
        depots=depots,
        targets=targets,
        speed=rng.uniform(0.5, 1.5, m),
        service_time=rng.uniform(0.0, 0.5, n),
        name=f"mixed-n{n}-m{m}-s{seed}",
    )


def twin_instance(n: int, m: int, seed: int) -> Instance:
    """:func:`mixed_instance` with the vehicles in pairs of twins: vehicles ``2i`` and ``2i + 1`` share a
    depot and a speed (an odd ``m`` leaves the last one alone), so the twins' shared pricing and
    pooled master are exercised."""
    base = mixed_instance(n, m, seed)
    pair = np.arange(m) // 2 * 2  # each vehicle's pair leader
    return Instance(
        depots=base.depots[pair],
        targets=base.targets,
        speed=base.speed[pair],
        service_time=base.service_time,
        name=f"twins-n{n}-m{m}-s{seed}",
    )
