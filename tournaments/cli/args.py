"""Argument types and option groups shared by the commands: each type turns bad text into one
clear line (exit 2)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any, NoReturn

from rbt_arena.errors import InvalidGame
from rbt_arena.rules.game import Game, parse_size

Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]
"""A command: its one-line summary, the function that adds its arguments, its handler (exit status)."""

VALUE_OPTIONS = ("--window", "--board", "--seed")
"""Options whose value may start with '-' (``--window -1x2`` is a bad window, not a flag)."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, status 2, as for every other user error
        self.exit(2, f"{self.prog}: error: {message}\n")

    def parse_args(self, args: Any = None, namespace: Any = None) -> Any:
        # argparse reports a subcommand's unknown flag as the top command's ("rbt: error"); the
        # command whose flag it is not is the one to name ("rbt match: error").
        parsed, extras = self.parse_known_args(args, namespace)
        if extras:
            command = getattr(parsed, "command", None)
            subparsers = [a for a in self._actions if isinstance(a, argparse._SubParsersAction)]
            where = subparsers[0].choices.get(command, self) if subparsers and command else self
            where.error(f"unrecognized arguments: {' '.join(extras)}")
        return parsed


def join_dash_values(argv: list[str]) -> list[str]:
    """``["--window", "-1x2"]`` as ``["--window=-1x2"]``, so that argparse reads the value."""
    out: list[str] = []
    it = iter(argv)
    for arg in it:
        if arg in VALUE_OPTIONS:
            value = next(it, None)
            out.append(arg if value is None else f"{arg}={value}")
        else:
            out.append(arg)
    return out


def size(text: str, what: str = "window") -> tuple[int, int]:
    """A window's ``RxC`` (``board_size``: a board's)."""
    try:
        return parse_size(text, what)
    except InvalidGame as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def board_size(text: str) -> tuple[int, int]:
    return size(text, "board")


def positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of at least 1, got {value}")
    return value


def whole(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None


def port(text: str) -> int:
    """A TCP port, 0 to 65535 (0: any free one)."""
    value = whole(text)
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"a port is 0 to 65535 (0: any free port), got {value}")
    return value


def seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive, finite number of seconds, got {text!r}")
    return value


def gap(text: str) -> float:
    """A certified gap to solve to: a number above 0."""
    value = number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"a gap is a number above 0 (1e-3, say), got {text!r}")
    return value


def number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def nonempty(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    return text


# --- option groups ---------------------------------------------------------------------------


def game_options(p: argparse.ArgumentParser, defaults: bool = True) -> None:
    """``--window``, ``--rotate``, ``--sighted-first``, ``--board``, ``--k``, ``--sensing``,
    ``--both-blind``."""
    p.add_argument("--window", type=size, default=(2, 2) if defaults else None,
                   help="sensing window RxC (default 2x2)")
    p.add_argument("--rotate", action="store_true", default=False if defaults else None,
                   help="also draw the rotated (cols x rows) window placements")
    p.add_argument("--sighted-first", action="store_true", default=False if defaults else None,
                   help="the sighted seat moves first (and plays X)")
    p.add_argument("--board", type=board_size, default=(3, 3) if defaults else None,
                   help="board RxC, 3 to 8 each (default 3x3)")
    p.add_argument("--k", type=whole, default=3 if defaults else None, help="marks in a row that win (default 3)")
    p.add_argument("--sensing", choices=["random", "chosen"], default="random" if defaults else None,
                   help="who places a blind seat's window: drawn at random, or chosen by the seat (default random)")
    p.add_argument("--both-blind", action="store_true", default=False if defaults else None,
                   help="the second seat is blind too, with windows of its own (default: it sees the board)")


def game_of(args: argparse.Namespace) -> Game:
    try:
        return Game.make(args.window, args.rotate, not args.sighted_first, args.board, args.k, args.sensing,
                         args.both_blind)
    except InvalidGame as exc:
        from tournaments.config import ConfigError

        raise ConfigError(str(exc)) from None


def referee_options(p: argparse.ArgumentParser, defaults: bool = True) -> None:
    """``--move-timeout``, ``--load-timeout``, ``--isolate``."""
    p.add_argument("--move-timeout", type=seconds, default=5.0 if defaults else None,
                   help="seconds per move (and reset) before forfeit (default 5)")
    p.add_argument("--load-timeout", type=seconds, default=60.0 if defaults else None,
                   help="seconds an isolated bot may take to start and load (default 60)")
    p.add_argument("--isolate", choices=["all", "external", "none"], default="external" if defaults else None,
                   help="which bots run in processes of their own (default external: all but the built-in bots)")
