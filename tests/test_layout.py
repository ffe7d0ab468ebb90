"""The package's dependency rule (README, "Layout"): imports point one way.

The core imports nothing of the rest; ``heuristic/`` and ``exact/`` use the core and not
each other (they meet through Plan objects); only ``cli`` parses arguments and prints.
Read from the source with ``ast``, so a lazy import inside a function counts too.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "tetherplan"
CORE = {"instance", "plan", "geometry", "check", "tours", "tri_scalar", "errors"}
ABOVE = {"bounds", "experiments", "methods", "cli", "report", "viz", "plotting", "__main__"}
LAYER = {"generate", "io", "tsplib"}  # the generator and the file layer: the core and each other only
FORBIDDEN = {
    "core": set(),  # filled below: everything outside the core
    "layer": {"heuristic", "exact"} | ABOVE,
    "heuristic": {"exact"} | ABOVE,
    "exact": {"heuristic"} | ABOVE,
}


def _module(path: Path) -> list[str]:
    parts = list(path.relative_to(PACKAGE).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imports(path: Path) -> set[str]:
    """The first component below ``tetherplan`` of every module ``path`` imports from the package."""
    here = _module(path)
    package = here if path.name == "__init__.py" else here[:-1]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name.split(".") for alias in node.names]
            targets = [t[1:] for t in targets if t[0] == "tetherplan"]
        elif isinstance(node, ast.ImportFrom):
            mod = node.module.split(".") if node.module else []
            if node.level == 0:
                if not mod or mod[0] != "tetherplan":
                    continue
                base = mod[1:]
            else:
                base = package[: len(package) - (node.level - 1)] + mod
            targets = [base + [alias.name] for alias in node.names]
        else:
            continue
        out.update(t[0] for t in targets if t)
    return out


def _area(path: Path) -> str:
    top = _module(path)[0] if _module(path) else "__init__"
    return "core" if top in CORE else "layer" if top in LAYER else top


SOURCES = sorted(PACKAGE.rglob("*.py"))


def test_the_sources_are_found() -> None:
    assert len(SOURCES) > 100 and (PACKAGE / "check.py") in SOURCES


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_point_one_way(path: Path) -> None:
    area = _area(path)
    if area not in FORBIDDEN:
        return
    banned = FORBIDDEN[area] if area != "core" else {"heuristic", "exact", "generate", "io", "tsplib"} | ABOVE
    wrong = sorted(_imports(path) & banned)
    assert not wrong, f"{path.relative_to(PACKAGE)} ({area}) imports {wrong}"


def test_only_the_cli_parses_arguments_or_prints() -> None:
    offenders = []
    for path in SOURCES:
        if path.name in ("cli.py", "__main__.py"):
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "print":
                offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno} print")
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                names = [a.name for a in node.names] + ([node.module] if isinstance(node, ast.ImportFrom) else [])
                if "argparse" in names:
                    offenders.append(f"{path.relative_to(PACKAGE)}:{node.lineno} argparse")
    assert not offenders, offenders


def test_the_rule_catches_a_violation(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = tmp_path / "tetherplan"
    (pkg / "exact").mkdir(parents=True)
    bad = pkg / "exact" / "bad.py"
    bad.write_text("from ..heuristic.relaxed import relaxed_routes\nimport tetherplan.cli\n", encoding="utf-8")
    monkeypatch.setattr(sys.modules[__name__], "PACKAGE", pkg)
    assert _area(bad) == "exact" and _imports(bad) == {"heuristic", "cli"}
