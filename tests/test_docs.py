"""Every example in the package docstrings runs and prints what it shows."""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import re

import pytest

from tests.helpers import PAGES, ROOT, our_modules, page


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


def _blocks(text: str) -> list[tuple[str, str | None]]:
    """A page's ```python blocks that are programs, each with the ```text block that shows its
    output if one follows it ("prints"), else None; doctest blocks (``>>>``) and the bot files a
    page has the reader save ("Save this as") are left out: doctest runs the one, the other is
    played by tests/test_bots.py."""
    found = []
    for match in re.finditer(r"(Save this as `[^`]+`:\n\n)?```python\n(.*?)```(\n\nprints:?\n\n```text\n(.*?)```)?",
                             text, re.S):
        if match.group(1) is None and not match.group(2).lstrip().startswith(">>>"):
            found.append((match.group(2), match.group(4)))
    return found


WITH_PROGRAMS = [name for name in PAGES if _blocks(page(name))]
WITH_DOCTESTS = [name for name in PAGES if re.search(r"```python\n>>>", page(name))]


def test_the_pages_have_examples():
    assert {"README.md", "docs/environment.md", "docs/tournaments.md"} <= set(WITH_PROGRAMS)
    assert "docs/rules.md" in WITH_DOCTESTS


@pytest.mark.parametrize("name", WITH_DOCTESTS)
def test_each_page_s_doctests_run_as_shown(name):
    result = doctest.testfile(str(ROOT / name), module_relative=False)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.parametrize("name", WITH_PROGRAMS)
def test_each_page_s_python_examples_run_and_print_what_it_shows(name, tmp_path, monkeypatch, capsys):
    """Each program block of the page, in order, in one folder; where the page shows what a block
    prints, it prints exactly that. A block about an extra that is not installed is skipped."""
    monkeypatch.chdir(tmp_path)
    ran = 0
    for code, shown in _blocks(page(name)):
        if "pyspiel" in code and importlib.util.find_spec("pyspiel") is None:
            continue  # the openspiel extra is not installed
        exec(compile(code, name, "exec"), {})
        printed = capsys.readouterr().out
        assert printed.strip(), f"{name}: an example that prints nothing"
        if shown is not None:
            assert printed == shown, f"{name}: the example prints something else than the page shows"
        ran += 1
    if not ran:
        pytest.skip(f"{name}: every example needs an extra that is not installed")


def test_the_picture_of_a_game_is_the_env_s_own_render():
    """docs/img/game.png is what docs/pictures.py makes from the env's rgb_array render (run it
    again if the render or the game changes)."""
    plt = pytest.importorskip("matplotlib.pyplot")
    spec = importlib.util.spec_from_file_location("pictures", ROOT / "docs" / "pictures.py")
    assert spec is not None and spec.loader is not None
    pictures = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(pictures)
    shown = (plt.imread(ROOT / "docs" / "img" / "game.png")[..., :3] * 255).round().astype("uint8")
    assert (shown == pictures.game_strip()).all(), "run: python docs/pictures.py"
