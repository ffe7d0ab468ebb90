"""W trials run ahead on threads, recorded in the order the sequential search asks for them.

The W rule (:mod:`.solve`) is sequential: the weights of a trial depend on whether the one
before improved the makespan.  Yet the weights it tries after a trial that does *not*
improve are known before that trial ends (the same best trial, the step times ``shrink``),
and most rule trials do not improve (the search ends on ``patience`` of them).  So while
the main thread runs a trial, a worker runs that next one beside it; if the trial improves,
the worker's run is cancelled (its compiled loop, which releases the GIL, is asked between
chunks of events: :meth:`.forest.PrimalDualForest.finish`).  Independent trials (the first
two of the rule, a grid's) simply run side by side.

A run is a function of its weights alone, and the caller records only the runs the
sequential search would make, in its order, so the result does not depend on the number
of workers (``tests/heuristic/primal_dual/test_pool.py``).
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from types import TracebackType
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from ...errors import TetherplanError

THREADS_ENV = "TETHERPLAN_THREADS"
R = TypeVar("R")
Weights = NDArray[np.float64]
RunFn = Callable[[Weights, Callable[[], bool] | None], "R | None"]


def default_workers() -> int:
    """Threads for the trials: the environment's ``TETHERPLAN_THREADS`` if set, else two (the main
    thread and one ahead) when two cores are free to us.

    A child process of ``multiprocessing`` (a sweep's worker, a race) gets one: its siblings
    already share the cores.
    """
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
    """Runs ``run(weights, cancel)`` for weights started ahead, and inline for the rest.

    ``workers = 1`` runs everything inline, in the caller's order, as without a pool.
    """

    def __init__(self, run: RunFn[R], workers: int) -> None:
        if workers < 1:
            raise ValueError("workers must be at least 1")
        self._run = run
        self._pool = ThreadPoolExecutor(max_workers=workers - 1) if workers > 1 else None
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
        """The run of ``weights``: the one started ahead, else run here and now."""
        started = self._ahead.pop(weights.tobytes(), None)
        if started is not None:
            future, _ = started
            if not future.cancel():  # running or done on the worker: wait for it
                result = future.result()
                if result is None:  # only drop() cancels, and it forgets the run
                    raise RuntimeError("a trial taken from the pool had been cancelled")
                return result
        result = self._run(weights, None)
        if result is None:
            raise RuntimeError("a trial without a cancel callback returned None")
        return result

    def drop(self) -> None:
        """Cancel every run started ahead and not taken (the search went another way)."""
        for future, stop in self._ahead.values():
            stop.set()
            future.cancel()
        self._ahead.clear()
