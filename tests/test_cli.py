import json
import subprocess
import sys
from pathlib import Path

from tetherplan.cli import main

DATA = Path(__file__).parent / "data"


def test_help_does_not_import_heavy_libraries():
    code = (
        "import sys; from tetherplan.cli import build_parser; build_parser(); "
        "print(sorted(m for m in ('pyomo', 'ortools', 'cvxpy', 'matplotlib', 'pandas') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_console_script_help():
    result = subprocess.run([sys.executable, "-m", "tetherplan", "--help"], capture_output=True, text=True)
    assert result.returncode == 0 and "solve" in result.stdout


def test_generate_solve_check_plot(tmp_path, capsys):
    inst = tmp_path / "i.json"
    assert main(["generate", "--targets", "10", "--vehicles", "3", "--seed", "5", "--out", str(inst)]) == 0
    plan = tmp_path / "p.json"
    assert main(["solve", str(inst), "--method", "sequential", "--out", str(plan)]) == 0
    assert json.loads(plan.read_text())["stats"]["check"] == "ok"
    capsys.readouterr()
    assert main(["check", str(inst), str(plan)]) == 0
    assert capsys.readouterr().out.startswith("ok makespan=")
    assert main(["plot", str(inst), str(plan), "--out", str(tmp_path / "f.png"), "--snapshots", "4"]) == 0
    assert (tmp_path / "f.png").stat().st_size > 1000


def test_generate_count_writes_a_folder(tmp_path):
    assert (
        main(
            [
                "generate",
                "--targets",
                "5",
                "--vehicles",
                "2",
                "--seed",
                "10",
                "--count",
                "3",
                "--out",
                str(tmp_path / "set"),
            ]
        )
        == 0
    )
    assert sorted(p.name for p in (tmp_path / "set").iterdir()) == [
        "paper-n5-m2-s10.json",
        "paper-n5-m2-s11.json",
        "paper-n5-m2-s12.json",
    ]


def test_check_reports_a_violation_with_exit_1(tmp_path, capsys):
    import cases
    from tetherplan import write_instance, write_plan

    inst, plan, t = cases.both_moving()
    write_instance(tmp_path / "i.json", inst)
    write_plan(tmp_path / "p.json", plan)
    assert main(["check", str(tmp_path / "i.json"), str(tmp_path / "p.json")]) == 1
    out = capsys.readouterr().out
    assert "vehicles 0 and 1 cross at t=3.449490" in out
    assert main(["check", str(tmp_path / "i.json"), str(tmp_path / "p.json"), "--no-tethers"]) == 0


def test_demo(tmp_path, capsys):
    assert main(["demo", "--out-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "check: ok" in out and "lower bound" in out
    assert {p.name for p in tmp_path.iterdir()} == {"instance.json", "plan.json", "plan.png", "plan.html"}
    assert "plotly" in (tmp_path / "plan.html").read_text()[:2_000_000]


def test_animate_view_and_export_plan(tmp_path, capsys):
    inst, plan = str(DATA / "tiny.json"), str(DATA / "tiny_plan.json")
    gif, page, csv_file = tmp_path / "a.gif", tmp_path / "v.html", tmp_path / "w.csv"
    assert main(["animate", inst, plan, "--out", str(gif), "--fps", "2", "--duration", "2"]) == 0
    assert gif.read_bytes()[:6] in (b"GIF87a", b"GIF89a")
    assert main(["view", inst, plan, "--out", str(page)]) == 0
    assert "<html" in page.read_text()[:1000].lower()
    assert main(["export-plan", inst, plan, "--format", "csv", "--out", str(csv_file)]) == 0
    header = csv_file.read_text().splitlines()[0]
    assert header == "vehicle,t,x,y,z,action,tether_length,payout_rate,target"
    assert main(["animate", inst, plan, "--out", str(tmp_path / "a.avi")]) == 2
    assert capsys.readouterr().err.startswith("tetherplan: error: ")


def test_relaxed_improve_takes_the_search_knobs(tmp_path):
    plan = tmp_path / "p.json"
    args = ["solve", str(DATA / "tiny.json"), "--method", "relaxed", "--improve", "0.2", "--out", str(plan)]
    assert main([*args, "--accept", "0", "--neighbours", "0"]) == 0
    stats = json.loads(plan.read_text())["stats"]
    assert stats["accept"] == 0.0 and stats["neighbours"] == 0 and stats["improve"] == 0.2
    assert stats["check"] == "ok"


def test_relaxed_improve_start_flag(tmp_path, capsys):
    plan = tmp_path / "p.json"
    args = ["solve", str(DATA / "tiny.json"), "--method", "relaxed", "--out", str(plan)]
    assert main([*args, "--improve", "0.2", "--start", "input"]) == 0
    stats = json.loads(plan.read_text())["stats"]
    assert stats["start"] == "input" and stats["improve_start"] in ("input", "listed")
    capsys.readouterr()
    for extra, message in [
        (["--improve", "0.2", "--start", "petals"], "--start must be auto, input or sweep, got petals"),
        (["--improve", "0.2", "--start", "sweep"], "needs every vehicle at one depot"),
        (["--start", "input"], "give --improve SECONDS too"),
    ]:
        assert main([*args, *extra]) != 0
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
