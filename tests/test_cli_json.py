"""``--json`` output is exactly one JSON document on stdout, run as a user runs it (issue 11, part 2).

HiGHS prints from C on file descriptor 1 (``Hessian has dimension ... so is ignored`` from the
LP), so only a real subprocess shows whether the output parses; in-process tests would not see it.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data"
TINY, TINY_PLAN = DATA / "tiny.json", DATA / "tiny_plan.json"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tetherplan", *args], capture_output=True, text=True, timeout=300)


def strict_json(text: str):
    """Parse ``text`` as strict JSON: one document, no NaN or Infinity."""

    def refuse(token: str):
        raise AssertionError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


def test_bound_json_parses_although_highs_prints():
    run = cli("bound", str(TINY), "--json", "--time-limit", "20")  # the LP runs (n <= 10): HiGHS chatters
    assert run.returncode == 0, run.stderr
    found = strict_json(run.stdout)
    assert {"round_trip", "lp", "dual", "mdtsp", "best"} <= set(found)
    assert math.isclose(
        found["best"], max(found["round_trip"], found["lp"]["value"], found["dual"]["value"]), rel_tol=0.01
    )


def test_verbose_sends_solver_chatter_to_stderr_not_stdout():
    run = cli("--verbose", "bound", str(TINY), "--json", "--no-mdtsp")
    assert run.returncode == 0, run.stderr
    strict_json(run.stdout)
    assert "Hessian" in run.stderr  # the chatter is kept, where it does no harm


def test_check_json(tmp_path):
    run = cli("check", str(TINY), str(TINY_PLAN), "--json")
    assert run.returncode == 0, run.stderr
    assert strict_json(run.stdout) == {"ok": True, "makespan": 2.0, "tethers": True, "violation": None}


def test_check_json_reports_the_violation_with_exit_1(tmp_path):
    plan = json.loads(TINY_PLAN.read_text())
    plan["makespan"] += 1.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(plan))
    run = cli("check", str(TINY), str(bad), "--json")
    assert run.returncode == 1
    found = strict_json(run.stdout)
    assert found["ok"] is False and found["violation"]["kind"] == "makespan"


@pytest.mark.parametrize("method", ["exact", "mdtsp", "proposed"])
def test_solve_json(tmp_path, method):
    out = tmp_path / "p.json"
    run = cli("solve", str(TINY), "--method", method, "--out", str(out), "--json", "--time-limit", "20")
    assert run.returncode == 0, run.stderr
    found = strict_json(run.stdout)
    written = strict_json(out.read_text())
    assert found["method"] == method and found["out"] == str(out)
    assert found["makespan"] == written["makespan"] and found["stats"]["check"] == "ok"


def test_a_bad_input_with_json_still_gives_the_one_line_error(tmp_path):
    run = cli("bound", str(tmp_path / "missing.json"), "--json")
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.startswith("tetherplan: error: ") and run.stderr.count("\n") == 1


def test_verbose_anytime_logs_its_progress_on_stderr_and_json_stays_clean(tmp_path):
    run = cli(
        "-v",
        "solve",
        str(TINY),
        "--method",
        "improved",
        "--time-limit",
        "0.5",
        "--out",
        str(tmp_path / "p.json"),
        "--json",
    )
    assert run.returncode == 0, run.stderr
    found = strict_json(run.stdout)
    assert "anytime: tether-free routes" in run.stderr
    assert f"anytime: {found['makespan']:.6g} after " in run.stderr  # the last line is the plan returned
