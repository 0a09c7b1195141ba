"""The tests mirror the package: every module of ``skillpaper`` that defines a function or a
class has its own test module, ``tests/test_<module>.py`` (or the name :data:`MIRROR` gives
it), so that a change to a module has one obvious place for its tests.

A module with neither (an ``__init__`` that only re-exports, a ``__main__`` that only calls,
a table of constants) needs no test module of its own and is not checked. The modules whose
tests still live in files organised by concern are listed in :data:`NOT_YET_MIRRORED`, each
with where they are tested today: a list that may only shrink. The test fails when a new
module with logic has no mirror, when a listed module gets its mirror (remove it from the
list) or when a listed module is gone."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "skillpaper"
TESTS = ROOT / "tests"

#: Test modules not named ``test_<stem>.py``: two modules share a stem.
MIRROR = {
    "skillpaper.runs.protocol": "test_run_protocol.py",  # engine.protocol: test_protocol.py
}

#: Modules with logic but no mirror yet, and where their tests are today.
NOT_YET_MIRRORED: dict[str, str] = {}


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def has_logic(path: Path) -> bool:
    """Whether the module defines a function or a class at its top level."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    kinds = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
    return any(isinstance(node, kinds) for node in tree.body)


def mirror_of(name: str) -> str:
    return MIRROR.get(name, f"test_{name.rsplit('.', 1)[-1]}.py")


def modules_with_logic() -> dict[str, Path]:
    paths = sorted(PACKAGE.rglob("*.py"))
    return {module_name(p): p for p in paths if has_logic(p)}


def test_every_module_with_logic_has_its_test_module():
    missing = [
        f"{name} (tests/{mirror_of(name)})"
        for name in modules_with_logic()
        if name not in NOT_YET_MIRRORED and not (TESTS / mirror_of(name)).exists()
    ]
    assert not missing, "modules without a test module: " + ", ".join(missing)


def test_the_list_of_modules_not_yet_mirrored_only_shrinks():
    logic = modules_with_logic()
    gone = [name for name in NOT_YET_MIRRORED if name not in logic]
    assert not gone, f"listed but no longer modules with logic (remove them): {gone}"
    mirrored = [name for name in NOT_YET_MIRRORED if (TESTS / mirror_of(name)).exists()]
    assert not mirrored, f"listed but now mirrored (remove them from the list): {mirrored}"


def test_each_mirror_imports_its_module():
    """A mirror tests its module: it imports it (a stem that matches by chance does not
    count)."""
    wrong = []
    for name in modules_with_logic():
        path = TESTS / mirror_of(name)
        if name in NOT_YET_MIRRORED or not path.exists():
            continue
        parent, _, stem = name.rpartition(".")
        imported = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                imported.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module:
                imported.add(node.module)
                imported.update(f"{node.module}.{a.name}" for a in node.names)
        if name not in imported:
            wrong.append(f"tests/{path.name} does not import {name}")
    assert not wrong, "; ".join(wrong)


def test_the_check_sees_a_module_without_a_mirror(tmp_path):
    """The rule itself: a module with a function has logic, a table of constants has none."""
    logic = tmp_path / "logic.py"
    logic.write_text('"""A module."""\n\nX = 1\n\n\ndef f():\n    return X\n')
    data = tmp_path / "data.py"
    data.write_text('"""Constants."""\n\nX = {"a": 1}\n')
    assert has_logic(logic) and not has_logic(data)
    assert mirror_of("skillpaper.analysis.stats") == "test_stats.py"
    assert mirror_of("skillpaper.runs.protocol") == "test_run_protocol.py"
