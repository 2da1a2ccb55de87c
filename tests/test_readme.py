"""The README's commands, in the order shown: each parses, its bots can sit their seats, the files
it names exist or an earlier step makes them, and no two tournaments share a store."""

from __future__ import annotations

import re
import shlex
from pathlib import Path
from typing import Any

import pytest

from bots.loading import _resolve_spec, bot_file
from tournaments.cli import build_parser
from tournaments.cli.play import tournament_config

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
MADE_BY_THE_README = {"my_bot.py": "Save this as `my_bot.py`", "game.json": "--json > game.json",
                      "ppo_blind_2x2.zip": "--out ppo_blind_2x2.zip"}
"""Files a README command uses that an earlier step of the README makes (and the words that make it)."""


def readme_commands(text: str = README) -> list[str]:
    """Every ``rbt`` command of the README's bash blocks, in order (continuations joined, comments,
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
    """Where the README's commands run: the repository's files and the README's bot file."""
    bot = re.search(r"Save this as `my_bot.py`:\n\n```python\n(.*?)```", README, re.S)
    assert bot is not None
    (tmp_path / "my_bot.py").write_text(bot.group(1))
    (tmp_path / "configs").symlink_to(ROOT / "configs")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_the_readme_shows_the_commands_it_is_about():
    commands = readme_commands()
    assert len(commands) > 30 and commands[0] == "rbt tournament"
    assert "rbt play --seat sighted --vs qmix --window 2x2" in commands


@pytest.mark.parametrize("command", readme_commands())
def test_each_readme_command_parses_and_its_bots_can_sit(command, in_readme_dir):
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
            assert path in MADE_BY_THE_README and MADE_BY_THE_README[path] in README, f"{command}: no {path}"


def test_the_readme_tournaments_in_order_never_meet_a_store_of_another_tournament(in_readme_dir):
    """Each tournament's store either is new or holds the same tournament (what the store checks)."""
    identities: dict[Path, dict] = {}
    tournaments = [c for c in readme_commands() if c.startswith("rbt tournament")]
    assert len(tournaments) >= 5
    for command in tournaments:
        config = tournament_config(build_parser().parse_args(shlex.split(command)[1:]))
        before = identities.setdefault(config.db_path, config.identity())
        assert before == config.identity(), f"{command}: {config.db_path} holds another tournament"

