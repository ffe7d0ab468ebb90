"""W trials run ahead on threads, recorded in the order the sequential search asks for them.

The W rule (:mod:`.solve`) is sequential: the weights of a trial depend on whether the one
before improved the makespan.  Yet the weights it tries after a trial that does *not*
improve are known before that trial ends (the same best trial, the step times ``shrink``),
and most rule trials do not improve (the search ends on ``patience`` of them).  So while
one worker runs a trial, another runs that next one beside it; if the trial improves, the
run ahead is cancelled (its compiled loop, which releases the GIL, is asked between chunks
of events: :meth:`.forest.PrimalDualForest.finish`).  The first two trials of the rule, and
the points of a grid, are independent and simply run side by side.  The caller's thread only
hands out runs and waits.

A run is a function of its weights alone (so ``route`` must be too), and the caller records
only the runs the sequential search would make, in its order, so the result does not depend
on the number of workers (``tests/heuristic/primal_dual/test_pool.py``).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import contextmanager
from contextvars import ContextVar
from types import TracebackType
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError

THREADS_ENV = "TETHERPLAN_THREADS"
_ONE: ContextVar[bool] = ContextVar("one_thread", default=False)
R = TypeVar("R")
Weights = NDArray[np.float64]
RunFn = Callable[[Weights, Callable[[], bool] | None], "R | None"]


@contextmanager
def one_thread() -> Iterator[None]:
    """Inside it, :func:`default_workers` is 1 on this thread (a race's child has the other core)."""
    token = _ONE.set(True)
    try:
        yield
    finally:
        _ONE.reset(token)


def default_workers() -> int:
    """Threads for the trials: the environment's ``TETHERPLAN_THREADS`` if set, else two (one
    running, one ahead) when the process may run on at least two cores (the load is not looked at).

    Inside :func:`one_thread` it is one whatever the environment says; without the variable, so
    is it in a child process of ``multiprocessing`` (a sweep's worker, a race): the other core is
    taken.
    """
    if _ONE.get():
        return 1
    text = os.environ.get(THREADS_ENV, "").strip()
    if text:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise TetherplanError(f"{THREADS_ENV} must be a positive integer, not {text!r}")
        return value
    if multiprocessing.parent_process() is not None:
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        cores = os.cpu_count() or 1
    return 2 if cores >= 2 else 1


class TrialPool(Generic[R]):
    """Runs ``run(weights, cancel)`` on ``workers`` threads, ahead when asked.

    ``workers = 1`` runs everything inline, in the caller's order, as without a pool.
    """

    def __init__(self, run: RunFn[R], workers: int) -> None:
        if workers < 1:
            raise ValueError("workers must be at least 1")
        self._run = run
        self._pool = ThreadPoolExecutor(max_workers=workers) if workers > 1 else None
        self._ahead: dict[bytes, tuple[Future[R | None], threading.Event]] = {}

    def __enter__(self) -> TrialPool[R]:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        self.drop()
        if self._pool is not None:
            self._pool.shutdown(wait=True)

    def start(self, weights: Weights) -> None:
        """Run ``weights`` ahead on a worker (nothing without workers, or if already started)."""
        key = weights.tobytes()
        if self._pool is None or key in self._ahead:
            return
        stop = threading.Event()
        self._ahead[key] = (self._pool.submit(self._run, weights, stop.is_set), stop)

    def take(self, weights: Weights) -> R:
        """The run of ``weights``: the one started ahead, else one started now; waits for it."""
        if self._pool is None:
            result = self._run(weights, None)
        else:
            self.start(weights)
            future, stop = self._ahead.pop(weights.tobytes())
            try:
                result = future.result()
            except BaseException:  # an interrupt while waiting: do not leave the run going
                stop.set()
                raise
        if result is None:  # only drop() cancels, and it forgets the run
            raise RuntimeError("a trial taken from the pool had been cancelled")
        return result

    def drop(self) -> None:
        """Cancel every run started ahead and not taken (the search went another way)."""
        for future, stop in self._ahead.values():
            stop.set()
            future.cancel()
        self._ahead.clear()
