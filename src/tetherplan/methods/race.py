"""A heuristic raced beside an exact method, in a second process, for the method's whole time limit.

Why: an exact engine that cannot improve its start within its limit (branch-and-price at n = 50
in 20 s, the MILP at n = 20 in 5 s) would return a plan worse than the heuristic given the same
seconds.  The race runs that heuristic, with the same seed, until the limit, and the exact method
returns whichever plan is shorter with the engine's proven bound.  The heuristic is
``relaxed --improve`` (``kind="relaxed"``: routes, for the MDTSP engines) or the anytime
``improved`` (``kind="improved"``: a tangle-free plan, for the tethered methods).  On the 2-core
machines the project targets, method and heuristic each get a core.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import time
from contextlib import ExitStack
from multiprocessing.connection import Connection
from typing import Any

from ..check import check_plan
from ..heuristic.primal_dual.pool import one_thread
from ..heuristic.relaxed import improve_relaxed, relaxed_routes
from ..instance import Instance
from ..plan import Plan

logger = logging.getLogger(__name__)

MARGIN = 0.05  # seconds the race stops before the deadline, to hand its routes over in time


def _context() -> Any:  # ForkContext or SpawnContext (their stubs share no base with Process)
    # fork starts at once and inherits the compiled numba kernels; spawn would spend the first
    # second or two of the budget importing (and is the fallback where fork does not exist)
    methods = mp.get_all_start_methods()
    return mp.get_context("fork" if "fork" in methods else "spawn")


def _run(conn: Connection, instance: Instance, seed: int, deadline: float, kind: str, routes: Any) -> None:
    try:
        if kind == "relaxed":
            # relaxed --improve from its constructed routes (forked after the construction, so the
            # numba kernels are loaded already): the same search the heuristic runs alone
            seconds = max(0.0, deadline - MARGIN - time.perf_counter())
            conn.send(improve_relaxed(instance, routes, seed=seed, seconds=seconds) if seconds > 0 else routes)
        else:
            from .run import run_improved

            # the anytime search keeps its own clock: it gets what is left (at least a moment)
            conn.send(run_improved(instance, seed=seed, time_limit=max(1e-3, deadline - MARGIN - time.perf_counter())))
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which keeps the engine's plan
        conn.send(repr(exc))
    finally:
        conn.close()


def start_race(
    instance: Instance,
    *,
    seed: int,
    deadline: float,
    kind: str = "relaxed",
    routes: list[list[int]] | None = None,
) -> HeuristicRace | None:
    """A :class:`HeuristicRace`, or ``None`` where this process may not start one (a daemonic
    worker, e.g. of ``multiprocessing.Pool``, may not have children): the exact method then runs alone."""
    if mp.current_process().daemon:
        logger.info("no heuristic race: this process is daemonic and may not start one")
        return None
    return HeuristicRace(instance, seed=seed, deadline=deadline, kind=kind, routes=routes)


class HeuristicRace:
    """A heuristic in a child process, ending at ``deadline`` (module docstring).

    Parameters
    ----------
    instance : Instance
    seed : int
        The heuristic's seed (the exact method's).
    deadline : float
        ``time.perf_counter()`` value by which the result is wanted.
    kind : {"relaxed", "improved"}
        ``relaxed --improve`` (its routes) or ``improved --time-limit`` (its plan).
    routes : list of list of int, optional
        For ``relaxed``: the constructed routes of ``relaxed_routes(instance, seed=seed)`` to improve
        (built here if not given; a caller that has built them passes them, and the child, forked
        after the construction, starts with the compiled kernels loaded).
    """

    def __init__(
        self,
        instance: Instance,
        *,
        seed: int,
        deadline: float,
        kind: str = "relaxed",
        routes: list[list[int]] | None = None,
    ) -> None:
        if kind not in ("relaxed", "improved"):
            raise ValueError(f"unknown race kind {kind!r}")
        if kind == "relaxed" and routes is None:
            routes, _ = relaxed_routes(instance, seed=seed)
        self.deadline = deadline
        ctx = _context()
        self._conn, child = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_run, args=(child, instance, seed, deadline, kind, routes), daemon=True)
        self._proc.start()
        child.close()

    def result(self, *, wait: bool = True) -> Any:
        """The race's routes (``relaxed``) or plan (``improved``), or ``None`` (failed, or not done
        by the deadline, or ``wait=False`` and not done yet).  Ends the child in every case."""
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


class ImprovedRace:
    """The anytime ``improved`` raced beside a tethered exact method until its limit (a context
    manager; nothing runs without a limit).  :meth:`better` picks the shorter checked plan."""

    def __init__(self, instance: Instance, *, seed: int, time_limit: float | None, start: float) -> None:
        self.instance = instance
        self.race = None
        self._scope = ExitStack()
        if time_limit is not None and time_limit > 0:
            self.race = start_race(instance, seed=seed, deadline=start + time_limit, kind="improved")

    def __enter__(self) -> ImprovedRace:
        if self.race is not None:
            self._scope.enter_context(one_thread())  # while the child runs, the method keeps to its own core
        return self

    def __exit__(self, *exc: object) -> None:
        self._scope.close()
        if self.race is not None:
            self.race.stop()

    def better(self, plan: Plan, *, closed: bool) -> tuple[Plan, str]:
        """``plan`` (source ``"method"``), or the race's plan (``"race"``) if it is shorter and passes
        the checker with tethers; ``closed`` (``plan`` is proven optimal) skips the wait."""
        if self.race is None or closed:
            return plan, "method"
        raced = self.race.result()
        if not isinstance(raced, Plan) or raced.makespan >= plan.makespan:
            return plan, "method"
        if not check_plan(self.instance, raced, tethers=True).ok:
            logger.warning("heuristic race returned a plan that fails the checker; ignored")
            return plan, "method"
        return raced, "race"
