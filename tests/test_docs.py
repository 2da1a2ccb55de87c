"""Every example in the package docstrings runs and prints what it shows."""

from __future__ import annotations

import doctest
import importlib

import pytest

from tests.helpers import our_modules


def _with_examples() -> list[str]:
    """The modules whose own docstrings hold examples (the ones doctest would run); a module wholly
    about an extra that is not installed is left out."""
    finder = doctest.DocTestFinder()
    return [m.__name__ for m in our_modules() if any(t.examples for t in finder.find(m))]


HEAVY = {
    "rbt_arena.equilibrium.solve": "solves the sequence-form LP of the 3x3 window (4-5 s)",
    "tournaments.studies.value": "brackets the 3x3 window's value, the LP included (4 s)",
    "rbt_arena.equilibrium.cfr": "CFR+ on a window's game tree (2 s)",
    "bots.adapters.observed": "evaluates an observation-driven bot exactly (2 s)",
    "rbt_arena.exact.both_blind": "a both-blind exact walk (1.2 s)",
    "tournaments.studies.samples": "plays the samples study (1 s)",
    "rbt_arena.fully_observable.search": "compiles the search kernels (3 s on a fresh clone)",
    "rbt_arena.fully_observable.engine": "compiles the engine's kernels (1.7 s on a fresh clone)",
    "rbt_arena.fully_observable.retrograde": "compiles the retrograde kernels (1.7 s on a fresh clone)",
}
"""Modules whose examples run in the slow tier only, and why (the rest run in both tiers)."""


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in HEAVY else n
                                  for n in _with_examples()])
def test_docstring_examples(name, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # examples that write files write them here (solved tables: the run's cache)
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0


def test_the_rules_document_runs_as_shown():
    from pathlib import Path

    result = doctest.testfile(str(Path(__file__).resolve().parents[1] / "docs" / "rules.md"), module_relative=False)
    assert result.attempted > 0 and result.failed == 0


def test_the_readme_python_examples_run(tmp_path, monkeypatch, capsys):
    """Every ```python block of the README but the bot file (tests/test_bots.py plays that one)."""
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", readme, re.S) if "class CornerBot" not in b]
    assert len(blocks) >= 3
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        if "pyspiel" in block and importlib.util.find_spec("pyspiel") is None:
            continue  # the openspiel extra is not installed
        exec(compile(block, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip()
