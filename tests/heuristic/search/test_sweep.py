"""The sweep start of the min-max search (heuristic/search/sweep.py)."""

from __future__ import annotations

import numpy as np
import pytest

from tetherplan import check_plan
from tetherplan.errors import TetherplanError
from tetherplan.heuristic.search.ils import ImproveParams, improve_routes
from tetherplan.heuristic.search.sweep import (
    _sectors,
    angular_order,
    bisect_limit,
    one_depot,
    sweep_routes,
    use_sweep,
)
from tetherplan.instance import Instance
from tetherplan.plan import Plan


def _one_depot(n: int, m: int, seed: int, *, speeds: bool = False) -> Instance:
    rng = np.random.default_rng(seed)
    targets = np.column_stack([rng.uniform(0, 100, (n, 2)), np.zeros(n)])
    speed = rng.uniform(0.5, 2.0, m) if speeds else 1.0
    return Instance(np.tile([10.0, 50.0, 0.0], (m, 1)), targets, speed=speed, service_time=rng.uniform(0, 3, n))


def test_angular_order_starts_after_the_widest_empty_angle() -> None:
    # targets at 10, 80, 100 and 170 degrees around the depot: the widest gap is 170 -> 370
    deg = np.radians([100.0, 170.0, 10.0, 80.0])
    targets = np.column_stack([np.cos(deg), np.sin(deg), np.zeros(4)])
    inst = Instance([[0.0, 0.0, 0.0]], targets)
    assert angular_order(inst).tolist() == [2, 3, 0, 1]


@pytest.mark.parametrize(("n", "m", "seed", "speeds"), [(30, 3, 0, False), (60, 4, 1, True), (5, 5, 2, False)])
def test_sectors_cover_every_target_once_as_runs_of_the_angular_order(n: int, m: int, seed: int, speeds: bool) -> None:
    inst = _one_depot(n, m, seed, speeds=speeds)
    routes = sweep_routes(inst)
    assert len(routes) == m and sorted(t for r in routes for t in r) == list(range(n))
    owner = {t: k for k, r in enumerate(routes) for t in r}
    runs = [owner[int(t)] for t in angular_order(inst)]
    assert runs == sorted(runs)  # vehicle 0's sector first, then vehicle 1's, ...


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_sectors_fit_at_the_bisected_limit_and_not_just_below_it(seed: int) -> None:
    inst = _one_depot(40, 4, seed, speeds=True)
    lo, hi = bisect_limit(inst)
    assert 0 < hi - lo <= 1e-12 * hi
    pts = np.vstack([inst.targets, inst.depots])
    dist = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    args = (dist, inst.speed.astype(float), inst.service_time.astype(float), angular_order(inst), inst.m)
    out = np.zeros((inst.m, inst.n + 1), dtype=np.int64)
    assert _sectors(*args, lo, out) > lo
    assert _sectors(*args, hi, out) <= hi
    routes = sweep_routes(inst)
    assert max(inst.tour_time(k, r) for k, r in enumerate(routes)) == pytest.approx(hi, rel=1e-12)
    assert routes == [[int(v) for v in out[k, 1 : out[k, 0] + 1]] for k in range(inst.m)]


def test_when_the_sweep_is_used() -> None:
    shared = _one_depot(200, 3, 0)  # 67 targets per vehicle: long routes
    short = _one_depot(30, 3, 0)
    apart = Instance([[0.0, 0.0, 0.0], [50.0, 0.0, 0.0]], shared.targets)
    assert one_depot(shared) and not one_depot(apart)
    assert use_sweep(shared, "auto") and not use_sweep(short, "auto") and use_sweep(short, "sweep")
    assert not use_sweep(shared, "input") and not use_sweep(apart, "auto")
    with pytest.raises(TetherplanError, match="one depot"):
        use_sweep(apart, "sweep")
    with pytest.raises(TetherplanError, match="unknown start 'petals'"):
        ImproveParams(start="petals")


@pytest.mark.parametrize("start", ["sweep", "input"])
def test_the_search_from_the_sweep_is_checked_and_deterministic(start: str) -> None:
    inst = _one_depot(40, 3, 3)
    given = [list(range(0, 40, 3)), list(range(1, 40, 3)), list(range(2, 40, 3))]
    res = improve_routes(inst, given, ImproveParams(iterations=5, seed=0, start=start))
    assert res.start == start
    assert res.makespan <= max(inst.tour_time(k, r) for k, r in enumerate(given))
    plan = Plan.from_routes(inst, [list(r) for r in res.routes], method="relaxed")
    assert check_plan(inst, plan, tethers=False).ok
    again = improve_routes(inst, given, ImproveParams(iterations=5, seed=0, start=start))
    assert again.routes == res.routes  # fixed rounds: deterministic


def test_a_better_input_than_the_sweep_comes_back_unchanged() -> None:
    inst = _one_depot(40, 3, 3)
    given = [list(range(0, 40, 3)), list(range(1, 40, 3)), list(range(2, 40, 3))]
    good = improve_routes(inst, given, ImproveParams(iterations=30, seed=0, start="input")).routes
    sectors = sweep_routes(inst)
    assert max(inst.tour_time(k, r) for k, r in enumerate(sectors)) > max(
        inst.tour_time(k, list(r)) for k, r in enumerate(good)
    )
    res = improve_routes(inst, good, ImproveParams(iterations=0, time_limit=0.0, start="sweep"))
    assert res.start == "sweep" and res.routes == good


def test_an_explicit_sweep_wins_over_the_listing_of_a_tiny_instance() -> None:
    inst = _one_depot(6, 2, 4)
    routes = [[0, 1, 2], [3, 4, 5]]
    assert improve_routes(inst, routes, ImproveParams(iterations=2)).start in ("listed", "input")
    assert improve_routes(inst, routes, ImproveParams(iterations=2, start="sweep")).start == "sweep"


@pytest.mark.parametrize("case", ["one vehicle", "at the depot", "one angle"])
def test_degenerate_layouts_still_cover_every_target_once(case: str) -> None:
    inst = _one_depot(12, 3, 5)
    if case == "one vehicle":
        inst = Instance(inst.depots[:1], inst.targets, service_time=inst.service_time)
    elif case == "at the depot":
        inst = Instance(inst.depots, np.tile(inst.depots[0], (12, 1)))
    else:
        along = np.column_stack([10.0 + np.arange(1.0, 13.0), np.full(12, 50.0), np.zeros(12)])
        inst = Instance(inst.depots, along)
    routes = sweep_routes(inst)
    assert len(routes) == inst.m and sorted(t for r in routes for t in r) == list(range(12))
    lo, hi = bisect_limit(inst)
    assert lo <= hi and max(inst.tour_time(k, r) for k, r in enumerate(routes)) == pytest.approx(hi, abs=1e-9)


def test_a_sweep_start_on_separate_depots_is_refused() -> None:
    inst = _one_depot(10, 2, 0)
    apart = Instance([[0.0, 0.0, 0.0], [50.0, 0.0, 0.0]], inst.targets)
    with pytest.raises(TetherplanError, match="one depot"):
        improve_routes(apart, [list(range(5)), list(range(5, 10))], ImproveParams(iterations=1, start="sweep"))
