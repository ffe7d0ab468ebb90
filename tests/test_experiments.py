"""Sweeps: rows and plans, resuming after an interruption or a kill, failure rows, config errors."""

import csv
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from tetherplan import check_plan, read_plan
from tetherplan.errors import TetherplanError
from tetherplan.experiments import (
    RUN_COLUMNS,
    CsvStore,
    expand_instances,
    load_config,
    parse_config,
    run_experiment,
)
from tetherplan.experiments import store as store_module
from tetherplan.experiments.store import lock_folder
from tetherplan.heuristic.sequential import solve_sequential
from tetherplan.methods.registry import METHODS, Method

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"
EIL51 = Path(__file__).resolve().parents[1] / "instances" / "tsplib" / "eil51.tsp"

CHEAP_BOUNDS = "[bounds]\nlp = false\ndual = false\n"


def _config(tmp_path: Path, methods: list[str], seeds: str = "[0, 1]", extra: str = CHEAP_BOUNDS) -> Path:
    blocks = "\n".join(f'[[methods]]\nname = "{m}"\n' for m in methods)
    path = tmp_path / "sweep.toml"
    path.write_text(
        f'name = "t"\noutput = "out"\nseed = 0\n{extra}\n'
        f'[[instances]]\nname = "g"\nn = [5]\nm = [2]\nseeds = {seeds}\n\n{blocks}'
    )
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as fh:
        return list(csv.DictReader(fh))


def _keys(rows):
    return [(r["instance"], r["method"], r["seed"], r["config_seed"]) for r in rows]


def test_sweep_writes_one_row_and_one_checked_plan_per_run(tmp_path):
    cfg = load_config(_config(tmp_path, ["sequential", "proposed"], extra="[bounds]\nlp = true\n"))
    runs = run_experiment(cfg, executor="inline", progress=False)
    rows = _rows(runs)
    assert sorted(_keys(rows)) == sorted(
        (f"g-n5-m2-s{s}", m, str(s), "0") for s in (0, 1) for m in ("sequential", "proposed")
    )
    items = {item.id: item.instance for item in expand_instances(cfg)}
    for row in rows:
        assert row["status"] == "ok" and row["check"] == "ok" and row["error"] == ""
        assert list(row) == RUN_COLUMNS
        plan = read_plan(runs.parent / row["plan"])
        assert check_plan(items[row["instance"]], plan).ok
        assert float(row["makespan"]) == pytest.approx(plan.makespan)
        bounds = [float(row[c]) for c in ("bound_round_trip", "bound_dual", "bound_lp")]
        assert float(row["bound_best"]) == pytest.approx(max(bounds))
        assert float(row["bound_best"]) <= float(row["makespan"]) + 1e-9  # a valid bound never exceeds a plan
        assert float(row["ratio"]) == pytest.approx(float(row["makespan"]) / float(row["bound_best"]))
        assert row["v_numpy"] and row["v_tetherplan"]
    proposed = [r for r in rows if r["method"] == "proposed"]
    assert all(r["pb2"] != "" and r["conflicts"] != "" for r in proposed)
    assert len(_rows(runs.parent / "bounds.csv")) == 2  # bounds once per instance, not per run
    copy = (runs.parent / "config.toml").read_text()  # the config as run, with where it came from
    first, rest = copy.split("\n", 1)
    assert rest == cfg.source.read_text()
    assert (runs.parent / first.removeprefix("# source: ")).resolve() == cfg.source.resolve()
    before = runs.read_bytes()
    run_experiment(cfg, executor="inline", progress=False)  # nothing left to do
    assert runs.read_bytes() == before


def test_generation_is_deterministic(tmp_path):
    cfg = load_config(_config(tmp_path, ["sequential"]))
    a, b = expand_instances(cfg), expand_instances(cfg)
    assert [x.instance.to_dict() for x in a] == [x.instance.to_dict() for x in b]
    assert [x.seed for x in a] == [0, 1]


def test_interrupted_sweep_resumes_without_duplicate_or_lost_rows(tmp_path, monkeypatch):
    cfg = load_config(_config(tmp_path, ["sequential", "ts"], seeds="{start = 0, count = 3}"))
    real_append = CsvStore.append
    written = []

    def append_then_die(self, row):
        real_append(self, row)
        if self.path.name == "runs.csv":
            written.append(row)
            if len(written) == 2:
                raise KeyboardInterrupt  # the sweep is stopped right after its second row

    monkeypatch.setattr(CsvStore, "append", append_then_die)
    with pytest.raises(KeyboardInterrupt):
        run_experiment(cfg, executor="inline", progress=False)
    runs = cfg.output / "runs.csv"
    first = _rows(runs)
    assert len(first) == 2
    monkeypatch.setattr(CsvStore, "append", real_append)
    run_experiment(cfg, executor="inline", progress=False)
    rows = _rows(runs)
    expected = {(f"g-n5-m2-s{s}", m, str(s), "0") for s in range(3) for m in ("sequential", "ts")}
    assert len(rows) == len(expected) and set(_keys(rows)) == expected
    assert rows[:2] == first  # rows already written are kept as they were


_KILL_SCRIPT = """
import sys, time
from tetherplan import methods
from tetherplan.heuristic.sequential import solve_sequential

def gate(instance, **_):
    if instance.name.endswith("-s2"):
        time.sleep(600)  # this run never finishes: the sweep is killed while it runs
    return solve_sequential(instance)

methods.METHODS["gate"] = methods.Method("gate", gate, True, "test method")  # top level: workers see it too

if __name__ == "__main__":
    from tetherplan.experiments import run_experiment
    run_experiment(sys.argv[1], workers=2, executor="process", progress=False)
"""


def test_killed_sweep_resumes(tmp_path, monkeypatch):
    monkeypatch.setitem(METHODS, "gate", Method("gate", lambda inst, **_: solve_sequential(inst), True, "test"))
    cfg_path = _config(tmp_path, ["gate"], seeds="[0, 1, 2]")
    script = tmp_path / "sweep.py"
    script.write_text(textwrap.dedent(_KILL_SCRIPT))
    runs = tmp_path / "out" / "runs.csv"
    proc = subprocess.Popen(
        [sys.executable, str(script), str(cfg_path)],
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 120  # a guard against a hang, not a timing assertion
        while not (runs.exists() and len(_rows(runs)) >= 2):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "the sweep wrote no rows"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its worker processes, mid-run
        proc.wait()
    first = _rows(runs)
    assert sorted(r["instance"] for r in first) == ["g-n5-m2-s0", "g-n5-m2-s1"]
    run_experiment(load_config(cfg_path), executor="inline", progress=False)
    rows = _rows(runs)
    assert sorted(_keys(rows)) == [(f"g-n5-m2-s{s}", "gate", str(s), "0") for s in range(3)]
    assert rows[:2] == first


def test_a_failing_method_becomes_a_failure_row_and_the_sweep_goes_on(tmp_path, monkeypatch):
    def boom(instance, **_):
        if instance.name.endswith("-s1"):
            raise ZeroDivisionError("boom on\nseed 1")
        return solve_sequential(instance)

    monkeypatch.setitem(METHODS, "boom", Method("boom", boom, True, "fails on seed 1"))
    cfg = load_config(_config(tmp_path, ["boom", "sequential"], seeds="[0, 1, 2]"))
    rows = _rows(run_experiment(cfg, workers=1, executor="inline", progress=False))
    assert len(rows) == 6
    failed = [r for r in rows if r["status"] != "ok"]
    assert [(r["instance"], r["method"]) for r in failed] == [("g-n5-m2-s1", "boom")]
    assert failed[0]["status"] == "failed"
    assert failed[0]["error"] == "ZeroDivisionError: boom on | seed 1" == failed[0]["check"]
    assert failed[0]["makespan"] == "" and failed[0]["plan"] == ""
    assert not (cfg.output / "plans" / "g-n5-m2-s1__boom.json").exists()
    assert all(r["status"] == "ok" for r in rows if r not in failed)


def test_a_plan_that_fails_the_checker_is_a_failure_row(tmp_path, monkeypatch):
    from tetherplan.plan import Plan

    def bad(instance, **_):
        return Plan.from_routes(instance, [list(range(instance.n - 1))] + [[]] * (instance.m - 1), method="bad")

    monkeypatch.setitem(METHODS, "bad", Method("bad", bad, False, "misses a target"))
    rows = _rows(run_experiment(load_config(_config(tmp_path, ["bad"])), executor="inline", progress=False))
    assert {r["status"] for r in rows} == {"failed"}
    prefix = "MethodFailure: method 'bad' returned a plan that fails the checker"
    assert all(r["error"].startswith(prefix) for r in rows)


def test_torn_last_row_is_dropped_on_open(tmp_path):
    path = tmp_path / "s.csv"
    with CsvStore(path, ["k", "v"], ["k"]) as s:
        s.append({"k": "a", "v": 1.5})
    with path.open("a") as fh:
        fh.write("b,2")  # a write cut short by a kill: no newline
    with CsvStore(path, ["k", "v"], ["k"]) as s:
        assert s.keys == {("a",)}
        s.append({"k": "b", "v": 2.0})
    assert path.read_text() == "k,v\na,1.5\nb,2.0\n"
    path.write_text("k,")  # even a torn header
    with CsvStore(path, ["k", "v"], ["k"]) as s:
        assert not s.keys
    assert path.read_text() == "k,v\n"


def test_store_rows_are_single_writes_and_one_line(tmp_path, monkeypatch):
    calls = []
    real = os.write
    monkeypatch.setattr(store_module.os, "write", lambda fd, data: calls.append(data) or real(fd, data))
    with CsvStore(tmp_path / "s.csv", ["k", "msg"], ["k"]) as s:
        s.append({"k": 1, "msg": 'two\nlines, "quoted"'})
        with pytest.raises(ValueError, match="already present"):
            s.append({"k": 1, "msg": "again"})
    assert calls == [b"k,msg\n", b'1,"two | lines, ""quoted"""\n']


def test_other_header_is_refused(tmp_path):
    (tmp_path / "s.csv").write_text("x,y\n")
    with pytest.raises(TetherplanError, match="other columns"):
        CsvStore(tmp_path / "s.csv", ["k", "v"], ["k"]).open()


def test_a_second_sweep_on_the_same_folder_is_refused(tmp_path):
    cfg = load_config(_config(tmp_path, ["sequential"]))
    cfg.output.mkdir()
    with lock_folder(cfg.output), pytest.raises(TetherplanError, match="in use by another sweep"):
        run_experiment(cfg, executor="inline", progress=False)


def test_tsplib_file_set(tmp_path):
    cfg = parse_config(
        {
            "output": "out",
            "instances": [{"files": ["../instances/tsplib/eil51.tsp"], "vehicles": [2, 3]}],
            "methods": [{"name": "relaxed", "label": "relaxed-i1", "options": {"improve": 1.0}}],
        },
        base=Path(__file__).parent,
    )
    assert [(i.id, i.instance.m, i.instance.n) for i in expand_instances(cfg)] == [
        ("eil51-m2", 2, 50),
        ("eil51-m3", 3, 50),
    ]
    assert cfg.methods[0].kwargs() == {"improve": 1.0}


@pytest.mark.parametrize("name", ["smoke", "paper", "gaps", "mtsp", "timing"])
def test_example_configs_parse(name):
    path = ROOT / "instances" / "configs" / f"{name}.toml"
    cfg = load_config(path)
    assert cfg.output.resolve().parent == (ROOT / "results").resolve()
    assert sorted(p.stem for p in path.parent.glob("*.toml")) == ["gaps", "mtsp", "paper", "smoke", "timing"]
    if name != "paper":  # 600 paper instances are cheap to draw, but not needed here
        assert expand_instances(cfg)


BASE = {"output": "o", "instances": [{"n": [5], "m": [2], "seeds": [0]}], "methods": [{"name": "sequential"}]}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"methods": [{"name": "nope"}]}, r"unknown method 'nope' in \[\[methods\]\] #1 \(known: .*sequential"),
        ({"output": None}, "missing key 'output' at the top level"),
        ({"methods": [{"label": "x"}]}, r"missing key 'name' in \[\[methods\]\] #1"),
        ({"instances": [{"n": [5], "m": [2]}]}, r"missing key 'seeds' in \[\[instances\]\] #1"),
        ({"seed": "zero"}, "'seed' must be a int, got str 'zero'"),
        ({"instances": [{"n": [5.5], "m": [2], "seeds": [0]}]}, r"'\[\[instances\]\] #1.n' must be a int"),
        ({"instances": [{"n": [0], "m": [2], "seeds": [0]}]}, "must be at least 1, got 0"),
        ({"time_limit": -1}, "'time_limit' must be positive, got -1"),
        ({"workers": 2}, "unknown key 'workers' in the top level"),
        ({"methods": [{"name": "sequential", "option": {}}]}, r"unknown key 'option' in \[\[methods\]\] #1"),
        ({"methods": [{"name": "sequential"}] * 2}, "method label 'sequential' is used twice"),
        ({"methods": [{"name": "sequential", "label": "a/b"}]}, "label 'a/b' must be letters"),
        ({"methods": [{"name": "relaxed", "options": {"seed": 3}}]}, "must not set 'seed'"),
        (
            {"methods": [{"name": "exact", "options": {"conflct_rule": "swept"}}]},
            r"has 'conflct_rule', which method 'exact' does not take \(it takes: .*conflict_rule, tie_break, race\)",
        ),
        ({"instances": [{"files": ["nothing*.json"]}]}, "'nothing\\*.json' matches no file"),
        ({"instances": [{"files": ["x.json"], "n": [3]}]}, "either 'files' or the generator keys"),
        ({"instances": []}, r"'instances' is empty"),
        ({"bounds": {"lpp": True}}, r"unknown key 'lpp' in \[bounds\]"),
        ({"instances": [{"n": [5], "m": [2], "seeds": {"start": 0}}]}, "missing key 'count'"),
    ],
)
def test_config_errors_name_the_problem(change, message):
    data = {k: v for k, v in {**BASE, **change}.items() if v is not None}
    with pytest.raises(TetherplanError, match=message) as err:
        parse_config(data)
    assert "\n" not in str(err.value)


def test_config_file_errors(tmp_path):
    with pytest.raises(TetherplanError, match="does not exist"):
        load_config(tmp_path / "none.toml")
    (tmp_path / "bad.toml").write_text("output = \n")
    with pytest.raises(TetherplanError, match="bad.toml: not valid TOML"):
        load_config(tmp_path / "bad.toml")
    (tmp_path / "tsp.toml").write_text(
        f'output = "o"\n[[instances]]\nfiles = ["{EIL51}"]\n[[methods]]\nname = "relaxed"\n'
    )
    with pytest.raises(TetherplanError, match="'eil51.tsp' is a TSPLIB file: give 'vehicles'"):
        load_config(tmp_path / "tsp.toml")


def test_duplicate_instance_names_are_refused(tmp_path):
    data = {**BASE, "instances": [{"n": [5], "m": [2], "seeds": [0]}, {"n": [5], "m": [2], "seeds": [0, 1]}]}
    with pytest.raises(TetherplanError, match="instance 'paper-n5-m2-s0' appears twice"):
        expand_instances(parse_config(data))


def test_bad_executor_arguments(tmp_path):
    cfg = load_config(_config(tmp_path, ["sequential"]))
    with pytest.raises(TetherplanError, match="unknown executor 'thread'"):
        run_experiment(cfg, executor="thread")
    with pytest.raises(TetherplanError, match="--workers must be at least 1"):
        run_experiment(cfg, workers=0)
    with pytest.raises(TetherplanError, match="needs --scheduler"):
        run_experiment(cfg, executor="dask")


def test_dask_executor_on_a_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    cfg = load_config(_config(tmp_path, ["sequential", "proposed"]))
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2, dashboard_address=None) as cl:
        runs = run_experiment(cfg, executor="dask", scheduler=cl.scheduler_address, progress=False)
    rows = _rows(runs)
    assert sorted(_keys(rows)) == sorted(
        (f"g-n5-m2-s{s}", m, str(s), "0") for s in (0, 1) for m in ("sequential", "proposed")
    )
    assert {r["status"] for r in rows} == {"ok"}


def test_a_sweep_in_another_process_locks_the_folder(tmp_path):
    cfg = load_config(_config(tmp_path, ["sequential"]))
    cfg.output.mkdir()
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time\nfrom tetherplan.experiments.store import lock_folder\n"
            "with lock_folder(sys.argv[1]):\n    print('locked', flush=True)\n    time.sleep(600)\n",
            str(cfg.output),
        ],
        stdout=subprocess.PIPE,
    )
    try:
        assert holder.stdout.readline() == b"locked\n"
        with pytest.raises(TetherplanError, match="in use by another sweep"):
            run_experiment(cfg, executor="inline", progress=False)
    finally:
        holder.kill()
        holder.wait()
    run_experiment(cfg, executor="inline", progress=False)  # free again once the holder is gone
    assert len(_rows(cfg.output / "runs.csv")) == 2


_CRASH_SCRIPT = """
import os, sys
from tetherplan import methods
from tetherplan.heuristic.sequential import solve_sequential

def die(instance, **_):
    if instance.name.endswith("-s1"):
        os._exit(3)  # the worker process dies (as on a segfault or the OOM killer)
    return solve_sequential(instance)

methods.METHODS["die"] = methods.Method("die", die, True, "test method")

if __name__ == "__main__":
    from tetherplan.experiments import run_experiment
    run_experiment(sys.argv[1], workers=2, executor="process", progress=False)
"""


def test_a_dying_worker_gives_a_failure_row_for_its_run_only(tmp_path, monkeypatch):
    monkeypatch.setitem(METHODS, "die", Method("die", lambda inst, **_: solve_sequential(inst), True, "test"))
    cfg_path = _config(tmp_path, ["die", "sequential"], seeds="{start = 0, count = 4}")
    script = tmp_path / "crash.py"
    script.write_text(textwrap.dedent(_CRASH_SCRIPT))
    done = subprocess.run([sys.executable, str(script), str(cfg_path)], capture_output=True, timeout=300)
    assert done.returncode == 0, done.stderr.decode()
    rows = _rows(tmp_path / "out" / "runs.csv")
    assert sorted(_keys(rows)) == sorted(
        (f"g-n5-m2-s{s}", m, str(s), "0") for s in range(4) for m in ("die", "sequential")
    )
    failed = [(r["instance"], r["method"]) for r in rows if r["status"] != "ok"]
    assert failed == [("g-n5-m2-s1", "die")]
    assert "worker process died" in next(r["error"] for r in rows if r["status"] != "ok")
