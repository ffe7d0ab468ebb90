"""What every benchmark CSV starts with: the command that made it and the machine it ran on."""

from __future__ import annotations

import csv
import os
import platform
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

# when the benchmark process started (this module is imported first), and the load then: a
# benchmark that writes its CSV at the end still records its start
STARTED = time.strftime("%Y-%m-%d %H:%M:%S")
LOAD_AT_START = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")


def provenance(argv: Sequence[str] | None = None) -> str:
    """Two ``#`` comment lines: the command line and the machine (cores, load, Python, start time).

    ``argv``: the script's arguments when ``main(argv)`` was called directly (default ``sys.argv``).
    The start time and load are those of the process, not of the call.
    """
    command = sys.argv if argv is None else [sys.argv[0], *argv]
    return (
        f"# command: python {' '.join(command)}\n"
        f"# machine: {platform.machine()}, {os.cpu_count()} cores, load {LOAD_AT_START:.1f} at start, "
        f"python {platform.python_version()}, started {STARTED}\n"
    )


class _FlushedWriter(csv.DictWriter):
    """A ``DictWriter`` whose every ``writerow`` reaches the file at once (long runs can be watched)."""

    def __init__(self, fh: TextIO, fields: Sequence[str]) -> None:
        super().__init__(fh, fieldnames=list(fields))
        self._fh = fh

    def writerow(self, rowdict: Mapping[str, Any]) -> Any:
        out = super().writerow(rowdict)
        self._fh.flush()
        return out


@contextmanager
def csv_writer(path: str | Path, fields: Sequence[str], argv: Sequence[str] | None = None) -> Iterator[csv.DictWriter]:
    """A CSV writer on ``path`` (folders created) that has written the provenance lines and the header."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        fh.write(provenance(argv))
        writer = _FlushedWriter(fh, fields)
        writer.writeheader()
        yield writer


def warm_up() -> None:
    """Compile the numba kernels that timed runs use, or load them from numba's cache.

    On a new machine the cache is cold, and compiling takes seconds. A benchmark that skips this
    charges those seconds to its first timed row: a 2 s `relaxed --improve` then returns an
    almost unimproved plan. This runs the search on short and on long tours (more than 50
    targets take the neighbour-list kernels), the tangle resolution, and the set-partitioning
    labeling, each on a small instance.
    """
    from tetherplan import generate_instance, solve
    from tetherplan.exact.setpart import setpart_bound

    solve(generate_instance(30, 3, 0), "relaxed", improve=0.5)
    solve(generate_instance(120, 2, 0), "relaxed", improve=0.5)
    solve(generate_instance(30, 3, 0), "improved")
    setpart_bound(generate_instance(12, 2, 0), time_limit=10.0)
