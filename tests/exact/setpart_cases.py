"""Small instances shared by the set-partitioning tests (fixed seeds).

``mixed`` has unequal speeds and service times; ``long_routes`` yields two-vehicle cases with
7-10 targets, whose routes are long enough for walks and subset-row cuts to matter.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from tetherplan.instance import Instance


def mixed(n: int, m: int, seed: int) -> Instance:
    """Depots and targets uniform in a 3-cube, speeds in [0.5, 2], service times in [0, 1]."""
    rng = np.random.default_rng(seed)
    return Instance(
        rng.uniform(0, 3, (m, 3)),
        rng.uniform(0, 3, (n, 3)),
        speed=rng.uniform(0.5, 2.0, m),
        service_time=rng.uniform(0, 1, n),
    )


def long_routes(count: int, first: int) -> Iterator[Instance]:
    """``count`` two-vehicle cases, the size drawn from seed ``first + k``."""
    for seed in range(count):
        rng = np.random.default_rng(first + seed)
        yield mixed(int(rng.integers(7, 11)), 2, seed)
