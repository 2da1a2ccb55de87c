"""The ``rbt`` command line (SPEC §7). User errors print one line to stderr and exit 2."""

from __future__ import annotations

import argparse
import os
import sys
from typing import Sequence


from rbt_arena.errors import UserError


def _window(text: str) -> tuple[int, int]:
    from rbt_arena.rules import parse_window

    try:
        return parse_window(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number of at least 1, got {value}")
    return value


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {value}")
    return value


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, status 2, as for every other user error
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="rbt", description="Reconnaissance Blind TicTacToe arena.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    t = sub.add_parser("tournament", help="round-robin tournament of bots (resumable)")
    t.add_argument("config", nargs="?", help="TOML config file (flags override it)")
    t.add_argument("--bots", help="comma-separated bot specs, e.g. qmix,maxbelief,random,minimax")
    t.add_argument("--games", type=_positive, help="games per ordered pairing (default 100)")
    t.add_argument("--window", type=_window, help="sensing window RxC (default 2x2)")
    t.add_argument("--rotate", action="store_true", default=None, help="also draw rotated windows")
    t.add_argument("--seed", type=int, help="tournament seed (default 0)")
    t.add_argument("--jobs", type=_positive, help="worker processes (default: CPU count)")
    t.add_argument("--db", help="SQLite store (default results/<name>.sqlite)")
    t.add_argument("--out", help="directory for results.json, CSVs, report.md and plots")
    t.add_argument("--move-timeout", type=_seconds, help="seconds per move before forfeit (default 5)")
    t.add_argument("--name", help="tournament name (default: the config's, or 'default')")

    m = sub.add_parser("match", help="play one pairing and print a summary")
    m.add_argument("blind", help="bot spec for the blind seat")
    m.add_argument("sighted", help="bot spec for the sighted seat")
    m.add_argument("--games", type=_positive, default=100)
    m.add_argument("--window", type=_window, default=(2, 2))
    m.add_argument("--rotate", action="store_true")
    m.add_argument("--seed", type=int, default=0)

    e = sub.add_parser("evaluate", help="exact evaluation of a blind bot against a sighted bot")
    e.add_argument("blind")
    e.add_argument("sighted")
    e.add_argument("--window", type=_window, default=(2, 2))
    e.add_argument("--rotate", action="store_true")
    e.add_argument("--json", action="store_true", help="print the result as JSON")

    r = sub.add_parser("reproduce", help="reproduce the paper's table and figures")
    r.add_argument("--episodes", type=_positive, default=1000)
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--out", default="results/reproduce")
    r.add_argument("--rotate", action="store_true")
    r.add_argument("--jobs", type=_positive, help="worker processes (default: CPU count)")
    r.add_argument("--no-optimal", action="store_true",
                   help="leave out the optimal bot's rows (the paper's policies only; skips the solves)")

    v = sub.add_parser("solve", help="solve the belief-MDP: the optimal blind value")
    v.add_argument("--window", type=_window, default=(2, 2))
    v.add_argument("--rotate", action="store_true")
    v.add_argument("--opponent-model", default="uniform", help="uniform, minimax or epsilon:<e>")
    v.add_argument("--no-cache", action="store_true", help="solve afresh; neither read nor write the cache")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from bots import BotLoadError

    try:
        if args.command == "match":
            from tournaments.match import run_match

            return run_match(args)
        if args.command == "tournament":
            from tournaments.cli import run_tournament

            return run_tournament(args)
        if args.command == "evaluate":
            from rbt_arena.evaluation import run_evaluate

            return run_evaluate(args)
        if args.command == "solve":
            from bots.optimal import run_solve

            return run_solve(args)
        if args.command == "reproduce":
            from tournaments.reproduce import run_reproduce

            return run_reproduce(args)
    except (UserError, BotLoadError) as exc:
        print(f"rbt {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"rbt {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``rbt ... | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so exit's flush cannot fail
        return 141
    return 0


if __name__ == "__main__":
    sys.exit(main())
