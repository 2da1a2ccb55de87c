"""The arena's commands: ``serve`` (the server, and its accounts) and ``connect`` (a bot on it)."""

from __future__ import annotations

import argparse
import re
import signal
import threading
from typing import Any

from rbt_arena.errors import RBTError
from rbt_arena.extras import require
from tournaments.cli import args as types
from tournaments.cli.args import Command, game_of, game_options
from tournaments.cli.console import stderr, stdout

START = "rbt serve: {game}, store {db}; pages at http://{host}:{port}/, bots connect to ws://{host}:{port}/bot"
"""The line ``rbt serve`` prints once it listens; :data:`STARTED` reads the port back from it."""
STARTED = re.compile(r"bots connect to ws://\S+:(\d+)/bot")


class Refused(RBTError):
    """A server that cannot start, or a bot that cannot play, as asked: one line, exit status 2."""


# --- rbt serve ---------------------------------------------------------------------------


def _add_serve(p: argparse.ArgumentParser) -> None:
    p.add_argument("--db", type=types.nonempty, default="ladder.sqlite",
                   help="the SQLite store (default ladder.sqlite)")
    p.add_argument("--host", type=types.nonempty, default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=types.port, default=8000, help="port (default 8000; 0: any free port)")
    game_options(p)
    p.add_argument("--seed", type=types.whole, default=0, help="game i has seed game_seed(SEED, i) (default 0)")
    p.add_argument("--concurrency", type=types.positive, default=8, help="games at once, at most (default 8)")
    p.add_argument("--move-timeout", type=types.seconds, default=10.0, help="seconds per move (default 10)")
    p.add_argument("--grace", type=types.seconds, default=5.0,
                   help="seconds a disconnected bot has to come back before it forfeits its game (default 5)")
    p.add_argument("--add-bot", metavar="NAME", type=types.nonempty,
                   help="make an account and print its token (shown this once), then exit")
    p.add_argument("--revoke", metavar="NAME", type=types.nonempty, help="revoke an account's token, then exit")


def _serve(args: argparse.Namespace) -> int:
    from tournaments.server import accounts
    from tournaments.storage.store import Store, store_identity

    game = game_of(args)
    if args.add_bot or args.revoke:
        store = Store.open(args.db, store_identity(game, args.seed, args.move_timeout))
        try:
            if args.add_bot:
                token = accounts.add_bot(store.conn, args.add_bot)
                stderr().print(f"bot {args.add_bot!r} added to {args.db}; its token (shown only now):")
                stdout().print(token, soft_wrap=True)
            else:
                accounts.revoke(store.conn, args.revoke)
                stderr().print(f"bot {args.revoke!r}: token revoked")
        finally:
            store.close()
        return 0
    uvicorn = require("uvicorn", "server", "rbt serve")
    from tournaments.server.app import create_app
    from tournaments.server.protocol import MAX_FRAME

    identity = store_identity(game, args.seed, args.move_timeout)
    Store.check(args.db, identity)  # a file that is not this ladder's store is refused untouched
    sock = _listen(args.host, args.port)  # a port in use is refused before the store is made
    try:
        Store.open(args.db, identity).close()  # a store that cannot be made or written: one line, here
        app = create_app(args.db, game, seed=args.seed, move_timeout=args.move_timeout,
                         concurrency=args.concurrency, grace=args.grace)
        host, port = sock.getsockname()[:2]
        host = f"[{host}]" if ":" in host else host
        stderr().print(START.format(game=game.describe(), db=args.db, host=host, port=port), soft_wrap=True)
        try:
            uvicorn.Server(uvicorn.Config(app, ws_max_size=MAX_FRAME, log_level="info")).run(sockets=[sock])
        except KeyboardInterrupt:  # uvicorn raises the Ctrl-C again once it has shut down (as uvicorn.run)
            pass
    finally:
        sock.close()
    return 0


def _listen(host: str, port: int) -> Any:
    """A socket listening on ``host:port`` (uvicorn serves on it), or :class:`Refused`."""
    import socket

    try:
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
    except (OSError, UnicodeError) as exc:
        raise Refused(f"cannot listen on {host}:{port}: {getattr(exc, 'strerror', None) or exc}") from None
    sock = socket.socket(family, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as uvicorn does: not a port in use
        sock.bind((host, port))
        sock.listen(2048)
    except OSError as exc:
        sock.close()
        raise Refused(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    return sock


# --- rbt connect -------------------------------------------------------------------------


def _add_connect(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", type=types.nonempty, help="the bot to play (a built-in spec, a file or a module)")
    p.add_argument("--server", type=types.nonempty, required=True,
                   help="the server, ws://HOST:PORT (or the http://HOST:PORT that rbt serve prints)")
    p.add_argument("--token", type=types.nonempty, required=True, help="the bot's token (rbt serve --add-bot)")
    p.add_argument("--seats", type=types.nonempty,
                   help="seats to play, comma separated: blind, sighted or both (default: every seat the bot plays)")
    p.add_argument("--games", type=types.positive, help="games to play, then exit (default: until Ctrl-C)")
    p.add_argument("--seed", type=types.whole, default=0, help="seeds the bot's own random draws (default 0)")


def _connect(args: argparse.Namespace) -> int:
    from bots.loading import check_spec, is_builtin
    from tournaments.running.match import load_for_seat

    require("websockets", "server", "rbt connect")
    from tournaments.server.client import BadServerURL, ConnectError, play, server_url

    try:
        url = server_url(args.server)
    except BadServerURL as exc:
        raise Refused(str(exc)) from None
    check_spec(args.spec)  # before connecting: an unknown bot or a missing file is refused here
    seats = None if args.seats is None else tuple(s.strip() for s in args.seats.split(","))
    if seats is not None and (any(s not in ("blind", "sighted") for s in seats) or len(set(seats)) < len(seats)):
        raise Refused(f"--seats lists blind, sighted or both, got {args.seats!r}")
    if seats is not None and is_builtin(args.spec):  # a bot of ours loads here at no risk: its seats, now
        for seat in seats:
            load_for_seat(args.spec, seat)
    stop = threading.Event()
    err = stderr()

    def interrupted(*_: Any) -> None:
        if stop.is_set():
            raise KeyboardInterrupt
        err.print("Ctrl-C: finishing the current game (again to quit now)")
        stop.set()

    previous = signal.signal(signal.SIGINT, interrupted)
    try:
        played = play(args.spec, url, args.token, seats, args.games, args.seed, lambda line: err.print(line),
                      stop)
    except ConnectError as exc:
        raise Refused(str(exc)) from None
    finally:
        signal.signal(signal.SIGINT, previous)
    err.print(f"played {played} game{'s' if played != 1 else ''}")
    return 0


COMMANDS: dict[str, Command] = {
    "serve": ("the arena's server: bots connect and play a ladder (--add-bot NAME makes an account)", _add_serve,
              _serve),
    "connect": ("play a local bot on an arena server", _add_connect, _connect),
}
