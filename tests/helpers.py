"""What several test files share: running ``rbt`` (in this process or as the real command), a
tournament through the library, the gate bot that stops a tournament where a test wants it, and
how many examples a property test draws in this tier.

The tier: ``python -m pytest -m "not slow"`` is the developer's quick loop, and its property tests
draw a tenth of their examples (the ``dev`` profile); the whole suite, as CI runs it, draws them
all (``ci``). ``RBT_TEST_PROFILE=dev|ci`` chooses either way (``tests/conftest.py``).
"""

from __future__ import annotations

import os
import re
import select
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path
from typing import Any

from hypothesis import settings

from rbt_arena.rules.game import Game

PROFILE_VARIABLE = "RBT_TEST_PROFILE"


def profile() -> str:
    """``dev`` or ``ci`` (set by ``tests/conftest.py`` before any test module is imported)."""
    return os.environ.get(PROFILE_VARIABLE, "ci")


def examples(n: int, **options: Any) -> settings:
    """Hypothesis settings for a property test worth ``n`` examples in CI: a tenth of them (at
    least 3) in the quick tier; no deadline (this machine's speed drifts)."""
    return settings(max_examples=n if profile() == "ci" else max(3, n // 10), deadline=None, **options)


ROOT = Path(__file__).resolve().parents[1]
RBT = [sys.executable, "-m", "tournaments.cli"]
SOURCES = (ROOT / "rbt_arena" / "__init__.py").is_file()
"""Whether the packages' sources are beside the tests (a clone or an sdist); False where the tests run
against an installed wheel from a folder without them (.ci/run's wheel step), where the tests of
the repository itself (its layout, its import graph) skip."""
PAGES = ("README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md") if p.name != "SUMMARY.md"),
         "CONTRIBUTING.md", "CHANGELOG.md")
"""The documentation's pages: the README (the site's home page), the site's pages in docs/ and the
root files it shows, as paths from the repository's root."""


def page(name: str) -> str:
    """The text of one page of :data:`PAGES` (``"README.md"``, ``"docs/tournaments.md"``)."""
    return (ROOT / name).read_text()


MADE_BY_THE_PAGES = {"my_bot.py": ("README.md", "Save this as `my_bot.py`"),
                     "corner_bot.py": ("docs/writing-a-bot.md", "Save this as `corner_bot.py`"),
                     "game.json": ("docs/watching.md", "--json > game.json"),
                     "ppo_blind_2x2.zip": ("docs/rl.md", "--out ppo_blind_2x2.zip")}
"""Files a command of the pages uses that a step of the pages makes: the page and the words that make it."""
BOT_FILES = ("my_bot.py", "corner_bot.py")


def page_bot(name: str) -> str:
    """The code of a bot file the pages make (``my_bot.py``: "Save this as `my_bot.py`:")."""
    where, words = MADE_BY_THE_PAGES[name]
    bot = re.search(re.escape(words) + r":\n\n```python\n(.*?)```", page(where), re.S)
    assert bot is not None, f"{where} has no {name}"
    return bot.group(1)


def rbt_here(*args, cwd, monkeypatch, capsys) -> tuple[int, str, str]:
    """``rbt ARGS`` run in this process (the same code as the command, without its start-up)."""
    from tournaments.cli import main

    monkeypatch.chdir(cwd)
    try:
        code = main(list(args))
    except SystemExit as exc:  # argparse's own errors
        code = int(exc.code or 0)
    out, err = capsys.readouterr()
    return code, out, err


def rbt_quiet(*args: str, cwd: Path, check: bool = True) -> tuple[int, str, str]:
    """``rbt ARGS`` run in this process from ``cwd``, its output captured: for fixtures, which
    cannot take pytest's per-test ``monkeypatch`` and ``capsys`` (see :func:`rbt_here`)."""
    import contextlib
    import io

    from tournaments.cli import main

    out, err, before = io.StringIO(), io.StringIO(), os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as exc:
                code = int(exc.code or 0)
    finally:
        os.chdir(before)
    if check:
        assert code == 0, err.getvalue()
    return code, out.getvalue(), err.getvalue()


def rbt(*args, cwd, timeout=300, check=True, env=None):
    proc = subprocess.run([*RBT, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def run_here(tmp_path: Path, name: str, **options):
    """A tournament run in this process through the library API."""
    from tournaments.config import TournamentConfig
    from tournaments.tournament import run_tournament

    options.setdefault("bots", ["qmix", "random", "minimax"])
    options.setdefault("game", Game((2, 2)))
    return run_tournament(TournamentConfig(name=name, db=str(tmp_path / f"{name}.sqlite"), **options))


def tables_of(run) -> dict:
    """The results of a run but for the tournament's name."""
    return {key: value for key, value in run.results.items() if key != "config"}


def count_games(db: Path) -> int:
    return sqlite3.connect(db, timeout=5).execute("SELECT count(*) FROM games").fetchone()[0]


GATE = """
import os, threading
from bots import RandomBot


class Gate(RandomBot):
    \"\"\"``random``, played game by game (it has its own act). With RBT_TEST_GATE set, each process
    says so on that pipe at its RBT_TEST_GATE_AFTER-th move, then waits there for good.\"\"\"

    def act(self, observation, info):
        gate = os.environ.get("RBT_TEST_GATE")
        if gate:
            Gate.moves = getattr(Gate, "moves", 0) + 1
            if Gate.moves == int(os.environ["RBT_TEST_GATE_AFTER"]):
                with open(gate, "w") as pipe:
                    pipe.write(f"{os.getpid()}\\n")
                threading.Event().wait()
        return super().act(observation, info)
"""


def start_gated(tmp_path: Path, after: int, name: str, extra: tuple[str, ...] = (),
                 env: dict[str, str] | None = None) -> tuple[subprocess.Popen, int]:
    """``rbt tournament`` of the gate bot and random (``extra`` flags added, ``env`` variables
    set), stopped (for good) in each worker at its ``after``-th gate move; returns once a worker
    says it has stopped there."""
    (tmp_path / "gate.py").write_text(GATE)
    fifo = tmp_path / f"{name}.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    env = {**os.environ, **(env or {}), "RBT_TEST_GATE": str(fifo), "RBT_TEST_GATE_AFTER": str(after)}
    proc = subprocess.Popen([*RBT, "tournament", "--bots", "gate.py,random", "--games", "400", "--seed", "7",
                             "--jobs", "2", "--db", f"{name}.sqlite", "--out", name, *extra], cwd=tmp_path, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    ready, _, _ = select.select([reader], [], [], 180)  # a worker writes its pid, then waits
    assert ready, "no worker reached the gate"
    os.close(reader)
    return proc, int(proc.pid)


def clean_run(tmp_path: Path) -> str:
    rbt("tournament", "--bots", "gate.py,random", "--games", "400", "--seed", "7", "--jobs", "2",
        "--db", "clean.sqlite", "--out", "clean", cwd=tmp_path)
    return (tmp_path / "clean/results.json").read_text()


def our_module_names() -> list[str]:
    """Every module of the three packages, the packages first (``__main__`` modules left out)."""
    import pkgutil

    import bots
    import rbt_arena
    import tournaments

    packages = (rbt_arena, bots, tournaments)
    return [p.__name__ for p in packages] + [
        info.name for pkg in packages for info in pkgutil.walk_packages(pkg.__path__, f"{pkg.__name__}.")
        if not info.name.endswith("__main__")]


def our_modules() -> list[Any]:
    """Every module of the three packages that imports here: one that is wholly about an extra
    not installed (it raises :class:`rbt_arena.extras.MissingExtra`) is left out."""
    import importlib

    from rbt_arena.extras import MissingExtra

    modules = []
    for name in our_module_names():
        try:
            modules.append(importlib.import_module(name))
        except MissingExtra:
            continue
    return modules


def serving_port(server: Any) -> int:
    """The port of an ``rbt serve`` process (``stderr=PIPE, text=True``), read from its start
    line, once the app has started (uvicorn's ``Application startup complete``)."""
    from tournaments.cli.server import STARTED

    assert server.stderr is not None
    port = None
    for line in server.stderr:
        found = STARTED.search(line)
        port = int(found.group(1)) if found else port
        if "Application startup complete" in line:
            assert port is not None, "rbt serve printed no start line"
            return port
    raise AssertionError(f"rbt serve ended before it started: {server.wait()}")


def skip_without(extra: str) -> None:
    """Skip this test module, in one line that names the extra, if ``extra`` is not installed
    (found without importing it: collection stays quick)."""
    import pytest

    from rbt_arena.extras import install, installed

    if not installed(extra):
        pytest.skip(f"needs the {extra} extra: {install(extra)}", allow_module_level=True)
