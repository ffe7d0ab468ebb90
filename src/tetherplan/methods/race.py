"""``relaxed --improve`` raced beside an exact engine, in a second process, for the engine's whole time limit.

Why: an exact engine that cannot improve its start within its limit (branch-and-price at n = 50
in 20 s, the MILP at n = 20 in 5 s) would return a plan worse than the heuristic given the same
seconds.  The race runs that heuristic, with the same seed, until the limit, and the exact method
returns whichever plan is shorter with the engine's proven bound.  On the 2-core machines the
project targets, engine and heuristic each get a core.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import time
from multiprocessing.connection import Connection
from typing import Any

from ..heuristic.relaxed import relaxed_routes
from ..instance import Instance

logger = logging.getLogger(__name__)

MARGIN = 0.05  # seconds the race stops before the deadline, to hand its routes over in time


def _context() -> Any:  # ForkContext or SpawnContext (their stubs share no base with Process)
    # fork starts at once and inherits the compiled numba kernels; spawn would spend the first
    # second or two of the budget importing (and is the fallback where fork does not exist)
    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else "spawn")


def _run(conn: Connection, instance: Instance, seed: int, deadline: float) -> None:
    try:
        # the construction (and, in a fresh process, loading the numba kernels) is charged to the budget
        routes, _ = relaxed_routes(instance, seed=seed, improve=float("inf"), deadline=deadline - MARGIN)
        conn.send(routes)
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which keeps the engine's plan
        conn.send(repr(exc))
    finally:
        conn.close()


def start_race(instance: Instance, *, seed: int, deadline: float) -> HeuristicRace | None:
    """A :class:`HeuristicRace`, or ``None`` where this process may not start one (a daemonic
    worker, e.g. of ``multiprocessing.Pool``, may not have children): the exact method then runs alone."""
    if mp.current_process().daemon:
        logger.info("no heuristic race: this process is daemonic and may not start one")
        return None
    return HeuristicRace(instance, seed=seed, deadline=deadline)


class HeuristicRace:
    """``relaxed_routes(instance, seed=seed, improve=...)`` in a child process, ending at ``deadline``.

    Parameters
    ----------
    instance : Instance
    seed : int
        The heuristic's seed (the exact method's).
    deadline : float
        ``time.perf_counter()`` value by which the routes are wanted.
    """

    def __init__(self, instance: Instance, *, seed: int, deadline: float) -> None:
        self.deadline = deadline
        ctx = _context()
        self._conn, child = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_run, args=(child, instance, seed, deadline), daemon=True)
        self._proc.start()
        child.close()

    def routes(self, *, wait: bool = True) -> list[list[int]] | None:
        """The race's routes, or ``None`` (failed, or not done by the deadline, or ``wait=False``
        and not done yet).  Ends the child in every case."""
        try:
            timeout = max(0.0, self.deadline + 1.0 - time.perf_counter()) if wait else 0.0
            got = self._conn.recv() if self._conn.poll(timeout) else None
        except (EOFError, OSError):
            got = None
        finally:
            self.stop()
        if isinstance(got, str):
            logger.warning("heuristic race failed: %s", got)
            return None
        return got

    def stop(self) -> None:
        """End the child (if it still runs) and close the pipe."""
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join(timeout=1.0)
        self._conn.close()
