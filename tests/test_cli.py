"""The command line as a new user meets it: help for every argument, errors that name the command
and the setting, and a store for each tournament's settings, refused before any work."""

from __future__ import annotations

import argparse
import sqlite3

import pytest

from tests.helpers import rbt_here
from tournaments.cli import build_parser


def _subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def test_every_argument_of_every_command_has_help():
    missing = [f"rbt {name} {action.dest}" for name, sub in _subcommands().items() for action in sub._actions
               if not action.help and not isinstance(action, argparse._HelpAction)]
    assert not missing


def test_a_flag_a_command_does_not_take_is_its_error(tmp_path, monkeypatch, capsys):
    code, _, err = rbt_here("match", "random", "random", "--jobs", "2", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 2 and err == "rbt match: error: unrecognized arguments: --jobs 2\n"


@pytest.mark.slow  # 1.1 s: three tournaments
def test_each_setting_has_its_own_default_store(tmp_path, monkeypatch, capsys):
    def here(*args):
        return rbt_here("tournament", "--bots", "random", "--games", "2", "--jobs", "1", *args, cwd=tmp_path,
                        monkeypatch=monkeypatch, capsys=capsys)

    assert here()[0] == 0
    code, _, err = here("--board", "4x4", "--k", "3")
    assert code == 0, err
    assert "store results/board4x4.sqlite" in err
    assert here("--both-blind", "--sensing", "chosen", "--seed", "3")[0] == 0
    stores = sorted(p.name for p in (tmp_path / "results").glob("*.sqlite"))
    assert stores == ["board4x4.sqlite", "chosen-both-blind-seed3.sqlite", "default.sqlite"]
    assert (tmp_path / "results/board4x4/results.json").exists()


@pytest.mark.parametrize("first, second, detail", [
    ((), ("--both-blind",), "both_blind: store has false, asked true"),
    (("--both-blind",), (), "both_blind: store has true, asked false"),
    (("--sensing", "chosen"), (), "sensing: store has chosen, asked random"),
])
def test_a_store_of_other_settings_says_what_differs_in_the_users_words(tmp_path, monkeypatch, capsys, first,
                                                                          second, detail):
    def here(*args):
        return rbt_here("tournament", "--bots", "random", "--games", "2", "--jobs", "1", "--db", "t.sqlite",
                        *args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)

    assert here(*first)[0] == 0
    code, _, err = here(*second)
    assert code == 2 and f"holds a different tournament ({detail})" in err, err


def test_a_wrong_store_is_refused_before_any_bot_is_loaded(tmp_path, monkeypatch, capsys):
    (tmp_path / "slow_bot.py").write_text(
        "import pathlib\npathlib.Path('loaded').touch()\nfrom bots.builtin.simple import RandomBot as SlowBot\n")
    assert rbt_here("tournament", "--bots", "random", "--games", "2", "--jobs", "1", "--db", "t.sqlite",
                    cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)[0] == 0
    code, _, err = rbt_here("tournament", "--bots", "random,slow_bot.py", "--seed", "9", "--db", "t.sqlite",
                            cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "seed: store has 0, asked 9" in err
    assert not (tmp_path / "loaded").exists()
    assert sqlite3.connect(tmp_path / "t.sqlite").execute("SELECT count(*) FROM games").fetchone()[0] == 2
