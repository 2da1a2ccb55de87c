"""The packages import downward only (rbt_arena, then bots, then tournaments, the command line on
top), and no file of the repository points outside it."""

from __future__ import annotations

import ast
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LAYER = {"rbt_arena": 0, "bots": 1, "tournaments": 2}


def _imports(path: Path) -> set[str]:
    """Every module a file imports, at the top or inside functions."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
    return found


@pytest.mark.parametrize("package", sorted(LAYER))
def test_each_package_imports_only_the_layers_below_it(package):
    for path in sorted((ROOT / package).rglob("*.py")):
        for module in _imports(path):
            top = module.split(".")[0]
            if top in LAYER:
                assert LAYER[top] <= LAYER[package], f"{path.relative_to(ROOT)} imports {module}"
            if module.startswith("tournaments.cli"):
                assert "cli" in path.relative_to(ROOT).parts, f"{path.relative_to(ROOT)} imports the command line"


def _tracked_text_files() -> list[Path]:
    names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / n for n in names if Path(n).suffix in {".py", ".md", ".toml", ".txt", ""} and (ROOT / n).is_file()]


def test_no_file_points_outside_the_repository():
    outside = re.compile(r"\.\./shared|SPEC\.md|SPEC §|\bSPEC\b")
    offenders = [str(p.relative_to(ROOT)) for p in _tracked_text_files()
                 if outside.search(p.read_text(errors="replace")) and p.name != "test_layers.py"]
    assert offenders == []


def test_every_relative_link_in_the_docs_exists():
    for doc in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in re.findall(r"\]\(([^)#:]+)\)", doc.read_text()):
            assert (doc.parent / target).exists(), f"{doc.name} links to a missing {target}"
