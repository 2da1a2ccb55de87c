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



def _shown_block(text: str, first: str) -> str:
    """The page's code block whose first line starts with ``first``."""
    for kind, block in re.findall(r"^```(\w*)\n(.*?)^```", text, re.S | re.M):
        if kind in ("", "text") and block.startswith(first):
            return block
    raise AssertionError(f"no block starting {first!r}")


def _untimed(text: str) -> str:
    return re.sub(r"\b\d+(\.\d+)? s\b", "T s", text)


SHOWN_OUTPUTS = [  # (page, command, the shown block's first words, whole output or an excerpt of it)
    ("docs/exact.md", "exploit qmix --window 2x2", "qmix (blind) vs its best response", "whole"),
    ("docs/tournaments.md", "sprt qmix maxbelief:ties=sample --window 2x2", "Pairs 64", "whole"),
    ("docs/watching.md", "replay results/default.sqlite --pairing qmix,random --index 3", "ply 5: blind", "excerpt"),
]
"""Outputs the pages show that are cheap to make again (the default tournament's, the million-game
match's and the studies' are compared in their own modules; `rbt value --sighted-first`'s, two
and a half minutes, is not made again)."""


@pytest.mark.slow  # 4 s: a default tournament for the replay, the SPRT's 447 pairs
@pytest.mark.parametrize("name, command, first, part", SHOWN_OUTPUTS)
def test_the_pages_show_the_real_output_of_their_commands(name, command, first, part, tmp_path, monkeypatch,
                                                          capsys):
    from tests.helpers import rbt_here

    assert f"rbt {command}" in page(name)
    if "results/default.sqlite" in command:
        assert rbt_here("tournament", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)[0] == 0
    code, out, _ = rbt_here(*shlex.split(command), cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    shown = _shown_block(page(name), first)
    assert code == 0
    if part == "whole":
        assert _untimed(out) == _untimed(shown)
    else:
        assert shown in out
