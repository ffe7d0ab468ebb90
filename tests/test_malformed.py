"""One data file per malformed input: a one-line message naming the problem and exit code 2."""

import json
from pathlib import Path

import pytest

from tetherplan.cli import main

DATA = Path(__file__).parent / "data"
EIL51 = Path(__file__).resolve().parents[1] / "instances" / "tsplib" / "eil51.tsp"
CASES = json.loads((DATA / "malformed" / "cases.json").read_text())


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_input_gives_one_line_and_exit_2(name, capsys, tmp_path):
    case = CASES[name]
    bad = str(DATA / "malformed" / f"{name}.json")
    if "solve" in case:  # refused by the method, before it runs (e.g. depots 1e-10 m apart hung `proposed`)
        args = ["solve", bad, "--method", case["solve"], "--out", str(tmp_path / "p.json")]
    elif case["kind"] == "instance":
        args = ["check", bad, str(DATA / "tiny_plan.json")]
    else:
        args = ["check", str(DATA / "tiny.json"), bad]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("tetherplan: error: ")
    assert case["message"] in err


def test_every_malformed_file_is_listed():
    files = {p.stem for p in (DATA / "malformed").glob("*.json")} - {"cases"}
    assert files == set(CASES)


def test_the_good_pair_passes(capsys):
    assert main(["check", str(DATA / "tiny.json"), str(DATA / "tiny_plan.json")]) == 0
    assert capsys.readouterr().out.startswith("ok makespan=2.0")


@pytest.mark.parametrize(
    "args, message",
    [
        (["check", "missing.json", "missing_plan.json"], "does not exist"),
        (["check", str(EIL51), str(DATA / "tiny_plan.json")], "give the number of vehicles"),
        (
            ["check", str(DATA / "tiny.json"), str(DATA / "tiny_plan.json"), "--vehicles", "2"],
            "TSPLIB (.tsp) files only",
        ),
        (
            ["solve", str(EIL51), "--vehicles", "3", "--method", "sequential", "--out", "x.json"],
            "shared depot",
        ),
        (["solve", str(DATA / "tiny.json"), "--method", "nope", "--out", "x.json"], "invalid choice"),
        (["generate", "--targets", "0", "--vehicles", "2", "--seed", "1", "--out", "x.json"], "at least one target"),
        (["plot", str(DATA / "tiny.json"), str(DATA / "tiny_plan.json"), "--out", "x.gif"], "must end in one of"),
        (
            ["solve", str(DATA / "tiny.json"), "--method", "mdtsp", "--solver", "nosuch", "--out", "x.json"],
            "unknown MILP solver 'nosuch'",
        ),
        (
            ["solve", str(DATA / "tiny.json"), "--method", "exact", "--time-step", "0", "--out", "x.json"],
            "--time-step must be positive",
        ),
    ],
)
def test_bad_arguments_give_one_line_and_exit_2(args, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(args))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "x.json").exists()


def test_unsupported_tsplib_type(tmp_path, capsys):
    bad = tmp_path / "geo.tsp"
    bad.write_text("NAME: geo\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: GEO\nNODE_COORD_SECTION\n1 1 1\n2 2 2\nEOF\n")
    assert main(["check", str(bad), str(DATA / "tiny_plan.json"), "--vehicles", "2"]) == 2
    assert "'GEO' is not supported" in capsys.readouterr().err


def test_a_bad_thread_count_gives_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TETHERPLAN_THREADS", "many")
    assert main(["solve", str(DATA / "tiny.json"), "--method", "relaxed", "--out", "x.json"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "TETHERPLAN_THREADS must be a positive integer" in err
    assert not (tmp_path / "x.json").exists()


def test_search_knobs_need_relaxed_improve_and_sane_values(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    inst = str(DATA / "tiny.json")
    cases = [
        (["--method", "relaxed", "--accept", "0.01"], "give --improve SECONDS too"),
        (["--method", "relaxed", "--improve", "0.1", "--accept", "-1"], "--accept must be a non-negative"),
        (["--method", "relaxed", "--improve", "0.1", "--accept", "inf"], "--accept must be a non-negative finite"),
        (["--method", "relaxed", "--improve", "0.1", "--neighbours", "-3"], "--neighbours must be a non-negative"),
        (["--method", "proposed", "--neighbours", "5"], "has no option 'neighbours'"),
    ]
    for extra, message in cases:
        assert main(["solve", inst, *extra, "--out", "x.json"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
        assert not (tmp_path / "x.json").exists()
