"""Imports run one way through the layers.

errors <- problem <- model <- runtime <- solvers <- studies | export_c <- report <- api <- cli.
A module may import its own layer and the layers below it, never above; the
two side-by-side layers (studies, export_c) never import each other.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "sepcasadi"

RANK = {
    "errors": 0,
    "names": 0,
    "version": 0,
    "problem": 1,
    "model": 2,
    "runtime": 3,
    "solvers": 4,
    "studies": 5,
    "export_c": 5,
    "report": 6,
    "api": 7,
    "cli": 8,
    "commands": 7,  # the command table cli dispatches from
    "__main__": 9,
}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "sepcasadi":
        return None
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{a.name}") for a in node.names
                      if node.module == "sepcasadi"]
    return found


def _violations() -> list[str]:
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        mine = _layer(".".join(rel.parts))
        if mine in (None, "__init__"):
            continue  # the package root re-exports the public API lazily
        for line, target in _imports(path):
            theirs = _layer(target)
            if theirs is None or theirs == "__init__" or theirs == mine:
                continue
            if theirs not in RANK or mine not in RANK:
                bad.append(f"{rel}:{line}: unknown layer in {target}")
            elif RANK[theirs] > RANK[mine] or (RANK[theirs] == RANK[mine]):
                bad.append(f"{rel}:{line}: {mine} imports {target} ({theirs} is not below)")
    return bad


def test_every_module_belongs_to_a_layer():
    tops = {p.stem if p.is_file() else p.name for p in PACKAGE.iterdir()
            if (p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists()))}
    assert tops - {"__init__"} <= set(RANK), sorted(tops - set(RANK) - {"__init__"})


def test_imports_run_one_way():
    bad = _violations()
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("source, expected", [
    ("from sepcasadi.report.figures import trace\n", True),
    ("from sepcasadi.errors import ProblemError\n", False),
])
def test_the_check_can_fail(tmp_path, source, expected):
    """A model module importing the report layer is caught; importing errors is not."""
    (tmp_path / "probe.py").write_text(source)
    lines = [t for _, t in _imports(tmp_path / "probe.py")]
    ranks = [RANK[_layer(t)] > RANK["model"] for t in lines if _layer(t) in RANK]
    assert any(ranks) is expected
