"""Imports point down the layers of docs/architecture.md, never up.

Every ``import`` in the package is read with :mod:`ast` (function-local ones included; imports
under ``if TYPE_CHECKING:`` are annotations only, never run, and are not counted). A module may
import its own folder, the layers below it and the utilities. The known exceptions are listed
below with their reason; the test fails on any other violation, and on a listed exception that no
longer happens (so the list only shrinks).
"""

from __future__ import annotations

import ast
from pathlib import Path

import coachbot

ROOT = Path(coachbot.__file__).parent

#: Leaf utilities: they import nothing of coachbot (``__init__`` holds only the version).
LEAVES = {"__init__", "errors", "limits", "tables", "progress", "wordnet_setup"}
PURE = {"mind", "explain", "parsec", "search"}
#: What each part of the package may import besides itself (docs/architecture.md, "Layers").
ALLOWED: dict[str, set[str]] = {
    "planning": set(),
    **{name: {"planning", *PURE, *LEAVES} for name in PURE},
    "sim": {"planning", *PURE, *LEAVES, "paths"},
}
ALLOWED["paths"] = {"errors"}
ALLOWED["registry"] = {"errors", "paths"}  # the registry: string entry points, nothing imported until used
ALLOWED["pool"] = set(LEAVES) | {"paths"}  # ships the client's domain files to cluster workers
ALLOWED["dialogue"] = ALLOWED["sim"] | {"sim", "registry"}
ALLOWED["session"] = ALLOWED["dialogue"] | {"dialogue", "pool"}  # the engine
ALLOWED["scenarios"] = ALLOWED["session"] | {"session"}  # the families, on the engine
ALLOWED["evaluate"] = ALLOWED["scenarios"] | {"scenarios"}
ALLOWED["bench"] = ALLOWED["evaluate"] | {"evaluate"}
ALLOWED["tui"] = ALLOWED["bench"] | {"bench"}
# The thesis's figures: drawn from bench, study and eval results; the studies are found through their
# registry (studies.py: string entry points, imports nothing), so a study that moves needs no change here.
ALLOWED["figures"] = ALLOWED["bench"] | {"bench", "studies"}
for leaf in LEAVES:
    ALLOWED[leaf] = set()
ALLOWED["errors"] = {"limits"}  # the input-size limits its readers check (limits imports nothing)
#: The front ends and the studies registry sit on everything.
TOP = {"cli", "__main__", "doctor", "studies"}

#: (importing module, imported module): why it is allowed for now.
KNOWN = {
    ("coachbot/paths.py", "coachbot.registry"):
        "data_problems() (coachbot doctor) checks every registered scenario's domain folder; function-local",
}


def _part(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    return rel.parts[0]


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in node.body:
                lines.update(range(child.lineno, (child.end_lineno or child.lineno) + 1))
    return lines


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_lines(tree)
    package = ".".join(("coachbot", *path.relative_to(ROOT).with_suffix("").parts[:-1]))
    found = []
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                found.append((node.lineno, ".".join(base + ([node.module] if node.module else []))))
            elif node.module:
                found.append((node.lineno, node.module))
    return [(line, m) for line, m in found if m == "coachbot" or m.startswith("coachbot.")]


def _violations() -> tuple[list[str], set[tuple[str, str]]]:
    bad, seen = [], set()
    for path in sorted(ROOT.rglob("*.py")):
        if "_data" in path.parts:
            continue
        part = _part(path)
        if part in TOP:
            continue
        assert part in ALLOWED, f"{path}: a part of the package docs/architecture.md does not place"
        rel = f"coachbot/{path.relative_to(ROOT).as_posix()}"
        for line, module in _imports(path):
            target = module.split(".")[1] if "." in module else "__init__"
            if target == part or target in ALLOWED[part]:
                continue
            if (rel, module) in KNOWN:
                seen.add((rel, module))
                continue
            bad.append(f"{rel}:{line}: {part} imports {module} ({target} is not below {part})")
    return bad, seen


def test_imports_point_down_the_layers():
    bad, seen = _violations()
    assert bad == [], "imports against the layers of docs/architecture.md:\n" + "\n".join(bad)
    gone = set(KNOWN) - seen
    assert not gone, f"known exceptions that no longer happen (remove them from KNOWN): {sorted(gone)}"


def test_planning_imports_nothing_of_coachbot():
    for path in sorted((ROOT / "planning").rglob("*.py")):
        assert [m for _, m in _imports(path) if not m.startswith("coachbot.planning")] == [], path


def test_the_checker_sees_function_local_and_relative_imports(tmp_path, monkeypatch):
    fake = tmp_path / "coachbot"
    (fake / "planning").mkdir(parents=True)
    (fake / "planning" / "x.py").write_text("def f():\n    from coachbot.session import events\n"
                                            "from ..tui import app\n")
    monkeypatch.setattr(__import__(__name__), "ROOT", fake)
    assert sorted(m for _, m in _imports(fake / "planning" / "x.py")) == ["coachbot.session", "coachbot.tui"]


def test_scenario_families_do_not_import_each_other():
    """A family (``scenarios/<family>/``) is a unit: it imports its own folder and the modules all
    families share (``scenarios/*.py``), never another family."""
    families = {p.name for p in (ROOT / "scenarios").iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert {"evacuation", "reward_tasks", "rare_games", "search_games", "tabletop"} <= families
    bad = []
    for family in sorted(families):
        for path in sorted((ROOT / "scenarios" / family).rglob("*.py")):
            for line, module in _imports(path):
                parts = module.split(".")
                if parts[:2] == ["coachbot", "scenarios"] and len(parts) > 2 and parts[2] in families - {family}:
                    bad.append(f"{path.relative_to(ROOT)}:{line}: {family} imports {module}")
    assert bad == []


def test_the_engine_names_no_scenario():
    """``session/`` is the engine only: no module there imports a scenario family."""
    bad = [f"{path.relative_to(ROOT)}:{line}: {module}"
           for path in sorted((ROOT / "session").rglob("*.py"))
           for line, module in _imports(path) if module.startswith("coachbot.scenarios")]
    assert bad == []
