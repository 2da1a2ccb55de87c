"""The documentation's commands (README and every page of the site), in the order each page shows
them: each parses, its bots can sit their seats, the files it names exist or a step of the pages
makes them, and no two tournaments share a store."""

from __future__ import annotations

import re
import shlex
from pathlib import Path
from typing import Any

import pytest

from bots.loading import _resolve_spec, bot_file
from tests.helpers import BOT_FILES, MADE_BY_THE_PAGES, PAGES, ROOT, page, page_bot
from tournaments.cli import build_parser
from tournaments.cli.play import tournament_config


def readme_commands(text: str) -> list[str]:
    """Every ``rbt`` command of a page's bash blocks, in order (continuations joined, comments,
    redirections and the shell's ``$(...)``, ``&`` and ``;`` taken apart)."""
    out = []
    for block in re.findall(r"```bash\n(.*?)```", text, re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = re.sub(r"\$\((.*?)\)", r"; \1 ;", line.split("  #")[0].split(" # ")[0])
            for part in re.split(r"&&|;|&(?!\d)|\|", line):
                part = re.sub(r"\s\d?>>?\s*\S+", "", part).strip()
                part = re.sub(r"^[A-Z]+=", "", part).strip()
                if part.startswith("rbt "):
                    out.append(part)
    return out


def seats_of(spec: str) -> tuple[str, ...]:
    """The seats of a spec's bot class, without making the bot (``ppo:model=...`` needs no torch)."""
    cls: Any = _resolve_spec(spec)[0]
    return tuple(cls.seats)


@pytest.fixture
def in_readme_dir(tmp_path, monkeypatch):
    """Where the pages' commands run: the repository's files and the pages' bot files."""
    for name in BOT_FILES:
        (tmp_path / name).write_text(page_bot(name))
    (tmp_path / "configs").symlink_to(ROOT / "configs")
    monkeypatch.chdir(tmp_path)
    return tmp_path


ALL_COMMANDS = [(name, command) for name in PAGES for command in readme_commands(page(name))]


def test_the_readme_is_a_landing_page():
    """At most 250 lines: what RBT is, a picture, the two commands, an example each, the pages."""
    readme = page("README.md")
    assert len(readme.splitlines()) <= 250
    assert "![" in readme and "```python" in readme and "docs/getting-started.md" in readme


def test_the_pages_show_the_commands_they_are_about():
    assert readme_commands(page("README.md"))[0] == "rbt tournament"
    assert "rbt play --seat sighted --vs qmix --window 2x2" in readme_commands(page("docs/watching.md"))
    assert len(ALL_COMMANDS) > 40
    assert len({name for name, _ in ALL_COMMANDS}) >= 10


@pytest.mark.parametrize("name, command", ALL_COMMANDS)
def test_each_command_of_the_pages_parses_and_its_bots_can_sit(name, command, in_readme_dir):
    args = build_parser().parse_args(shlex.split(command)[1:])  # argparse exits 2 on a bad flag
    name = args.command
    if name in ("match", "evaluate"):
        blind_seat = "blind"
        second = "blind" if getattr(args, "both_blind", False) else "sighted"
        assert blind_seat in seats_of(args.blind), command
        assert second in seats_of(args.sighted), command
    elif name == "play":
        other = "sighted" if args.seat == "blind" else "blind"
        assert other in seats_of(args.vs), f"{command}: {args.vs} cannot sit {other}"
    elif name == "tournament":
        config = tournament_config(args)
        assert all(seats_of(spec) for spec in config.bots), command
    for word in shlex.split(command):
        path = bot_file(word) if word.endswith(".py") or ".py:" in word else None
        path = path or (word if re.fullmatch(r"[\w./-]+\.(json|toml|zip)", word) else None)
        if path and not (ROOT / path).exists() and not Path(path).exists():
            assert path in MADE_BY_THE_PAGES, f"{name}: {command}: no {path}"
            where, words = MADE_BY_THE_PAGES[path]
            assert words in page(where), f"{name}: {command}: {where} no longer makes {path}"


def test_the_pages_tournaments_in_order_never_meet_a_store_of_another_tournament(in_readme_dir):
    """Each tournament's store either is new or holds the same tournament (what the store checks)."""
    identities: dict[Path, dict] = {}
    tournaments = [c for _, c in ALL_COMMANDS if c.startswith("rbt tournament")]
    assert len(tournaments) >= 5
    for command in tournaments:
        config = tournament_config(build_parser().parse_args(shlex.split(command)[1:]))
        before = identities.setdefault(config.db_path, config.identity())
        assert before == config.identity(), f"{command}: {config.db_path} holds another tournament"

