"""The ``rbt`` command line: every command's arguments and handler, above the library.

Library errors (:class:`rbt_arena.errors.RBTError`) print one line to stderr and exit with
status 2; Ctrl-C exits 130; a reader that goes away (``rbt ... | head``) ends the command
quietly with status 141.
"""

from __future__ import annotations

import argparse
import os
import sys
import threading
from collections.abc import Sequence

from rbt_arena import __version__
from rbt_arena.errors import RBTError
from tournaments.cli import args as _args
from tournaments.cli import exact, play, recorded, server, studies

ORDER = ("tournament", "match", "evaluate", "exploit", "nashconv", "value", "sprt", "replay", "playback", "play",
         "reproduce", "solve", "samples", "scale", "sensing", "serve", "connect")
COMMANDS: dict[str, _args.Command] = {
    name: group.COMMANDS[name] for name in ORDER for group in (play, exact, recorded, studies, server)
    if name in group.COMMANDS
}
"""Every command, in the order ``rbt --help`` lists them."""


def build_parser() -> argparse.ArgumentParser:
    parser = _args.Parser(prog="rbt", description="Reconnaissance Blind TicTacToe arena.")
    parser.add_argument("--version", action="version", version=f"rbt-arena {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_args.Parser)
    for name, (summary, add, _) in COMMANDS.items():
        add(sub.add_parser(name, help=summary, description=summary))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(_args.join_dash_values(list(sys.argv[1:] if argv is None else argv)))
    handler = COMMANDS[args.command][2]
    if threading.current_thread() is threading.main_thread():
        from bots.play import note_ctrl_c  # here: the bots load with a command, not with --version

        note_ctrl_c()  # a bot's own KeyboardInterrupt forfeits its game; a real Ctrl-C stops the command
    try:
        code = handler(args)
        sys.stdout.flush()  # here, not at exit: a reader that has gone away is seen (141), not an error
        return code
    except RBTError as exc:
        print(f"rbt {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"rbt {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``rbt ... | head``): stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so exit's flush cannot fail
        return 141
