"""``scripts/`` by kind: every script sits in one of the kind folders, has a docstring and a
``main``, and is listed in ``scripts/README.md``; no document names a script that is not there."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"
KINDS = ("bench", "studies", "checks", "regen", "train")
ALL = sorted(SCRIPTS.glob("*/*.py"))


def test_scripts_sit_in_the_kind_folders() -> None:
    assert sorted(p.name for p in SCRIPTS.glob("*.py")) == ["common.py"]
    assert sorted({p.parent.name for p in ALL}) == sorted(KINDS)


@pytest.mark.parametrize("path", ALL, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_each_script_has_a_docstring_a_main_and_a_row_in_the_index(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    assert ast.get_docstring(tree), "no docstring"
    assert any(isinstance(n, ast.FunctionDef) and n.name in ("main", "main_") for n in tree.body), "no main"
    assert f"]({path.parent.name}/{path.name})" in (SCRIPTS / "README.md").read_text(encoding="utf-8")


def test_every_script_a_tracked_file_names_exists() -> None:
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    missing = set()
    for name in files.stdout.split():
        path = ROOT / name
        if path.suffix not in (".py", ".md", ".toml") or not path.is_file():
            continue
        for found in re.findall(r"scripts/[\w/]+\.py", path.read_text(encoding="utf-8", errors="replace")):
            if not (ROOT / found).is_file():
                missing.add(f"{name}: {found}")
    assert sorted(missing) == []
