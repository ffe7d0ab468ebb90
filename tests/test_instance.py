import numpy as np
import pytest

from tetherplan import Instance, InstanceError, generate_instance


def test_defaults_and_broadcasting():
    inst = Instance(depots=[[0, 0, 0], [1, 0, 0]], targets=[[0, 0, -1]])
    assert (inst.n, inst.m) == (1, 2)
    assert inst.speed.tolist() == [1.0, 1.0]
    assert inst.service_time.tolist() == [0.0]
    assert inst.clearance == 0.0


def test_immutable():
    inst = Instance(depots=[[0, 0, 0]], targets=[[0, 0, -1]])
    with pytest.raises(ValueError):
        inst.targets[0, 0] = 5.0
    with pytest.raises(AttributeError):
        inst.clearance = 1.0  # type: ignore[misc]


def test_cost_matrix_uses_each_vehicles_speed():
    inst = Instance(depots=[[0, 0, 0], [0, 0, 0]], targets=[[3, 4, 0]], speed=[1.0, 2.0])
    assert inst.cost_matrix(0)[0, 1] == pytest.approx(5.0)
    assert inst.cost_matrix(1)[0, 1] == pytest.approx(2.5)
    assert inst.tour_time(1, [0]) == pytest.approx(5.0)
    assert inst.tour_time(0, []) == 0.0


def test_tour_time_includes_service():
    inst = Instance(depots=[[0, 0, 0]], targets=[[0, 0, -1], [0, 0, -2]], service_time=[1.5, 0.5])
    assert inst.tour_time(0, [0, 1]) == pytest.approx(4 + 2)


def test_shared_depot_detection():
    assert Instance(depots=[[0, 0, 0], [0, 0, 0]], targets=[[1, 1, -1]]).shared_depot
    assert not Instance(depots=[[0, 0, 0], [1, 0, 0]], targets=[[1, 1, -1]]).shared_depot
    assert Instance(depots=[[0, 0, 0], [1, 0, 0]], targets=[[1, 1, -1]], clearance=1.5).shared_depot
    assert not Instance(depots=[[0, 0, 0], [3, 0, 0]], targets=[[1, 1, -1]], clearance=1.5).shared_depot
    assert not Instance(depots=[[0, 0, 0]], targets=[[1, 1, -1]], clearance=5.0).shared_depot
    with pytest.raises(InstanceError, match="tether-free method"):
        Instance(depots=[[0, 0, 0], [0, 0, 0]], targets=[[1, 1, -1]]).require_distinct_depots("proposed")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"depots": [[0, 0]]}, "depots must be a list of"),
        ({"targets": [[np.inf, 0, 0]]}, "non-finite"),
        ({"speed": 0.0}, "speed must be positive"),
        ({"speed": [1.0, 1.0]}, "one per vehicle"),
        ({"service_time": -1.0}, "must not be negative"),
        ({"clearance": float("nan")}, "clearance"),
        ({"targets": []}, "no targets"),
        ({"depots": []}, "no vehicles"),
        ({"name": ""}, "name"),
    ],
)
def test_bad_input(kwargs, message):
    args = {"depots": [[0, 0, 0]], "targets": [[0, 0, -1]], **kwargs}
    with pytest.raises(InstanceError, match=message):
        Instance(**args)


def test_generate_is_deterministic_and_in_the_papers_box():
    a = generate_instance(40, 5, seed=3)
    b = generate_instance(40, 5, seed=3)
    c = generate_instance(40, 5, seed=4)
    assert a.to_dict() == b.to_dict() != c.to_dict()
    assert np.all(a.depots[:, 2] == 0)
    assert np.all((a.targets[:, :2] >= 0) & (a.targets[:, :2] <= 2))
    assert np.all((a.targets[:, 2] >= -3.2) & (a.targets[:, 2] <= 0))
    assert np.all((a.depots[:, :2] >= 0) & (a.depots[:, :2] <= 2))
    assert a.name == "paper-n40-m5-s3"


@pytest.mark.parametrize("n, m, seed", [(1, 1, 0), (7, 3, 1), (120, 5, 2)])
def test_distance_matrix_is_the_one_call_norm_bit_for_bit(n, m, seed):
    # the targets' block is cached and copied; every entry must still be the norm of the same difference
    inst = generate_instance(n, m, seed=seed)
    twin = Instance(depots=inst.depots, targets=np.vstack([inst.targets[:-1], inst.depots[:1]]))  # depot on a target
    for case in (inst, twin):
        for k in range(case.m):
            pts = np.vstack([case.targets, case.depots[k : k + 1]])
            expected = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
            got = case.distance_matrix(k)
            assert np.array_equal(got, expected)
            got[0, 0] = 99.0  # a caller's copy: the cache is not touched
            assert case.distance_matrix(k)[0, 0] == 0.0
