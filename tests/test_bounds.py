"""Every reported bound is a valid bound: at most the optimum (brute force) of the relaxed problem."""

import json

import pytest

from tetherplan import generate_instance
from tetherplan.bounds import lower_bounds, round_trip_bound
from tetherplan.cli import main
from tetherplan.exact.mdtsp.brute import solve_brute


@pytest.mark.parametrize("n, m, seed", [(5, 2, 0), (6, 2, 1), (6, 3, 2), (7, 2, 3)])
def test_bounds_are_below_the_optimum_and_mdtsp_meets_it(n, m, seed):
    inst = generate_instance(n, m, seed, service_time=0.2)
    opt = solve_brute(inst).makespan
    found = lower_bounds(inst, lp=True, dual=True, mdtsp=True, time_limit=60)
    assert found["round_trip"] <= opt + 1e-9
    assert found["lp"]["status"] == "optimal" and found["lp"]["value"] <= opt + 1e-6
    assert found["dual"]["value"] <= opt + 1e-9
    # the LP over its best order dominates any feasible dual of (1)-(4)
    assert found["dual"]["value"] <= found["lp"]["value"] + 1e-6
    assert found["mdtsp"]["status"] == "optimal"  # also a regression test: LP then MILP in one process
    assert found["mdtsp"]["value"] == pytest.approx(opt, rel=1e-5)
    assert found["best"] == max(
        found["round_trip"], found["lp"]["value"], found["dual"]["value"], found["mdtsp"]["value"]
    )


def test_round_trip_by_hand():
    from tetherplan import Instance

    inst = Instance(
        depots=[[0, 0, 0], [10, 0, 0]], targets=[[0, 0, -3], [10, 0, -1]], speed=[1.0, 2.0], service_time=[1.0, 0.0]
    )
    # target 0: vehicle 0 needs 2*3 + 1 = 7, vehicle 1 2*sqrt(109)/2 + 1; target 1: vehicle 1 needs 1
    assert round_trip_bound(inst) == pytest.approx(7.0)


def test_bound_command_json(tmp_path, capsys):
    path = tmp_path / "i.json"
    assert main(["generate", "--targets", "5", "--vehicles", "2", "--seed", "1", "--out", str(path)]) == 0
    capsys.readouterr()
    assert main(["bound", str(path), "--json", "--time-limit", "30"]) == 0
    found = json.loads(capsys.readouterr().out)
    assert set(found) == {"round_trip", "lp", "dual", "mdtsp", "setpart", "best"}
    assert found["mdtsp"]["status"] == "optimal"
    assert found["best"] >= found["round_trip"]
    # the set-partitioning bound: proven, at most the MDTSP optimum, and counted in best
    optimum = found["mdtsp"]["incumbent"]
    assert found["setpart"]["value"] <= optimum * (1 + 1e-6)
    values = [found["round_trip"]] + [found[k]["value"] for k in ("lp", "dual", "mdtsp", "setpart")]
    assert found["best"] == max(values)
    assert set(found["setpart"]) >= {"value", "status", "interval", "columns", "pricing_calls"}


def test_export_model_writes_files(tmp_path, capsys):
    path = tmp_path / "i.json"
    main(["generate", "--targets", "4", "--vehicles", "2", "--seed", "1", "--out", str(path)])
    for model, name in (("lp", "a.lp"), ("mdtsp", "b.mps")):
        assert main(["export-model", str(path), "--model", model, "--out", str(tmp_path / name)]) == 0
        assert (tmp_path / name).stat().st_size > 100
    assert main(["export-model", str(path), "--model", "lp", "--out", str(tmp_path / "c.txt")]) == 2


@pytest.mark.parametrize("n, m, seed", [(6, 2, 4), (7, 3, 5)])
def test_flow_bound_is_counted_and_starts_setpart(n, m, seed):
    inst = generate_instance(n, m, seed, service_time=0.2)
    opt = solve_brute(inst).makespan
    found = lower_bounds(inst, dual=False, flow=True, setpart=True, time_limit=30)
    flow = found["flow"]
    assert flow["status"] == "converged"
    assert found["round_trip"] <= flow["value"] <= opt * (1 + 1e-7)
    assert found["setpart"]["lower_start"] >= flow["value"]  # the set-partitioning search starts from it
    assert found["best"] == max(found["round_trip"], flow["value"], found["setpart"]["value"])
    assert "flow" not in lower_bounds(inst, dual=False)  # off by default: seconds at n = 50


def test_bound_command_flow_flag(tmp_path, capsys):
    path = tmp_path / "i.json"
    assert main(["generate", "--targets", "5", "--vehicles", "2", "--seed", "2", "--out", str(path)]) == 0
    capsys.readouterr()
    assert main(["bound", str(path), "--json", "--no-mdtsp", "--no-setpart", "--flow"]) == 0
    found = json.loads(capsys.readouterr().out)
    assert set(found["flow"]) >= {"value", "status", "cuts", "rounds", "runtime_s"}
    assert found["best"] >= found["flow"]["value"] >= found["round_trip"]


def test_bound_command_setpart_options(tmp_path, capsys):
    from tetherplan.io import read_instance

    path = tmp_path / "i.json"
    assert main(["generate", "--targets", "8", "--vehicles", "2", "--seed", "4", "--out", str(path)]) == 0
    capsys.readouterr()
    opt = solve_brute(read_instance(path)).makespan
    base = ["bound", str(path), "--json", "--no-mdtsp", "--no-lp"]
    for extra in (["--subset-rows", "--recheck-walks"], ["--dssr", "--label-cap", "5000"]):
        assert main(base + extra) == 0
        found = json.loads(capsys.readouterr().out)
        assert found["setpart"]["value"] <= opt * (1 + 1e-9)
        assert found["best"] >= found["setpart"]["value"]
    assert main([*base, "--label-cap", "0"]) != 0
    err = capsys.readouterr().err.strip()
    assert "--label-cap must be positive" in err and len(err.splitlines()) == 1
