"""``rbt connect``: a local bot playing on an arena server.

The client speaks :mod:`tournaments.server.protocol` over a WebSocket (the ``websockets``
library's blocking client). It turns each ``turn`` frame into the observation the env gives that
seat (:mod:`rbt_arena.envs.observation`: a blind seat's from its own history of windows and
moves, the sighted seat's from the game's moves), asks the bot (``sense``, ``act``), and sends
its answer. The bot is made as tournaments make it (:class:`~tournaments.running.players.Players`:
a bot given by file runs in a process of its own, its moves timed by the server's move timeout).
A bot that fails (raises, or its process dies or runs out of time) resigns that game at once
and plays the next, a crashed process started again, as in tournaments. A dropped connection is opened again with
backoff (1, 2, 4 ... up to 30 s); the server keeps a bot's game for its grace period. After
``games`` games (or on Ctrl-C, once the current game is over) the client leaves the queue and
returns.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Callable
from typing import Any

from rbt_arena.envs.observation import blind_observation, sighted_observation
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import Rng, bot_key
from tournaments.running.players import Players, Referee
from tournaments.server.protocol import MAX_FRAME

BACKOFF = (1.0, 2.0, 4.0, 8.0, 16.0, 30.0)
OPEN_TIMEOUT = 10.0
"""Seconds to wait for a server to answer a new connection before trying again."""


SCHEMES = {"ws": "ws", "wss": "wss", "http": "ws", "https": "wss"}
"""The URL schemes ``--server`` takes: the page's ``http(s)://`` is the same server's ``ws(s)://``."""


class ConnectError(RuntimeError):
    """The server refused the bot (a bad token, say): no retry helps."""


class BadServerURL(ValueError):
    """A ``--server`` that is not a server's URL; the message says what it must look like."""


def server_url(text: str) -> str:
    """The WebSocket URL of a server given as ``ws(s)://HOST:PORT`` or as the ``http(s)://``
    address ``rbt serve`` prints (its pages' address), without a trailing ``/``.

        >>> server_url("http://127.0.0.1:8000/"), server_url("wss://arena.example.org")
        ('ws://127.0.0.1:8000', 'wss://arena.example.org')
    """
    from urllib.parse import urlsplit

    try:
        parts = urlsplit(text.strip())
        port = parts.port  # reading it checks it: a port that is not a number 0-65535 raises here
    except ValueError as exc:
        raise BadServerURL(f"--server must look like ws://HOST:PORT, got {text!r} ({exc})") from None
    if parts.scheme.lower() not in SCHEMES or not parts.hostname:
        raise BadServerURL(f"--server must look like ws://HOST:PORT (or http://HOST:PORT, wss://, https://), "
                           f"got {text!r}")
    if parts.query or parts.fragment:
        raise BadServerURL(f"--server is the server's address, without ?query or #fragment, got {text!r}")
    host = f"[{parts.hostname}]" if ":" in parts.hostname else parts.hostname
    return f"{SCHEMES[parts.scheme.lower()]}://{host}{'' if port is None else f':{port}'}{parts.path.rstrip('/')}"


class _Table:
    """The client's side of one game: the bot, its seat, what it has seen and done."""

    def __init__(self, seat: Seat, game: Game) -> None:
        self.bot: Any | None = None  # seated by sit; None again once it has failed in this game
        self.seat, self.game = seat, game
        self.history: list[Any] = []  # a blind seat's (obs_0, a_0, ...)

    def sit(self, bot: Any, seed: int, name: str) -> None:
        """Reset ``bot`` for this game and seat it."""
        bot.reset(self.seat, Rng(bot_key(seed, self.seat.value, name)), self.game)
        self.bot = bot

    def answer(self, turn: dict[str, Any]) -> dict[str, Any]:
        """The frame that answers a ``turn``."""
        game, seat, bot = self.game, self.seat, self.bot
        assert bot is not None
        if not game.is_blind(seat):
            cell = bot.act(sighted_observation(turn["moves"], game), {})
            return {"op": "move", "game": turn["game"], "ply": turn["ply"], "cell": int(cell)}
        if turn["act"] == "sense":
            obs = blind_observation(tuple(self.history), game, seat=seat, phase="sense")
            placement = bot.sense(obs, {"window": [], "phase": "sense"})
            return {"op": "sense", "game": turn["game"], "ply": turn["ply"], "placement": int(placement)}
        self.history.append((tuple(turn["window"]), turn["shows"]))
        info = {"window": list(turn["window"]), **({"phase": "move"} if game.chosen else {})}
        cell = int(bot.act(blind_observation(tuple(self.history), game, seat=seat), info))
        self.history.append(cell)
        return {"op": "move", "game": turn["game"], "ply": turn["ply"], "cell": cell}


def play(spec: str, url: str, token: str, seats: tuple[str, ...] | None = None, games: int | None = None,
         seed: int = 0, say: Callable[[str], None] = print, stop: threading.Event | None = None) -> int:
    """Play ``spec`` on the server at ``url`` (``ws://host:port``) in ``seats`` (default: every
    seat it plays) until ``games`` games are over, or until ``stop`` is set and the game in
    progress is over; the number of games played."""
    from websockets.sync.client import connect

    url = server_url(url)
    players = Players(Referee())
    played = started = attempt = 0
    stop = stop or threading.Event()
    tables: list[_Table | None] = [None]  # the game in progress, kept across a reconnect
    try:
        while (games is None or played < games) and not stop.is_set():
            connected = False
            try:
                with connect(url + "/bot", max_size=MAX_FRAME, open_timeout=OPEN_TIMEOUT) as ws:
                    connected = True
                    played, started = _session(ws, spec, token, seats, games, seed, say, stop, players, played,
                                               started, url, tables)
                    attempt = 0
            except ConnectError:
                raise
            except Exception as exc:
                if not _is_dropped(exc):
                    raise
                wait = BACKOFF[min(attempt, len(BACKOFF) - 1)]
                attempt += 1
                what = "connection lost" if connected else f"cannot reach {url}"
                say(f"{what} ({_why(exc)}); trying again in {wait:g} s (attempt {attempt})")
                if stop.wait(wait):
                    break
    finally:
        players.close()
    return played


def _session(ws: Any, spec: str, token: str, seats: tuple[str, ...] | None, games: int | None, seed: int,
             say: Callable[[str], None], stop: threading.Event, players: Players, played: int, started: int,
             url: str, tables: list[_Table | None]) -> tuple[int, int]:
    """One connection's frames, until the games are played or ``stop``; (played, started)."""
    ws.send(json.dumps({"op": "auth", "token": token}))
    welcome = json.loads(ws.recv())
    if welcome.get("op") != "welcome":
        raise ConnectError(f"the server refused the bot: {welcome.get('message', welcome)}")
    game, name = Game.from_dict(welcome["settings"]), welcome["bot"]
    if not players.made:  # an isolated bot's moves are timed by the server's clock
        players.referee = Referee(move_timeout=float(welcome.get("move_timeout", Referee.move_timeout or 5.0)))
    say(f"connected to {url} as {name}: {game.describe()}")
    seats = _playable(players, spec, seats, game)
    leaving = games is not None and started >= games
    left = owed = False  # out of the queue: no game starts after that, but the one it was just given
    ws.send(json.dumps({"op": "leave"} if leaving else {"op": "join", "seats": list(seats)}))
    while True:
        table = tables[0]
        if stop.is_set() and not leaving:
            ws.send(json.dumps({"op": "leave"}))  # Ctrl-C: this game is the last
            leaving = True
        if left and table is None and not owed:
            break
        try:
            msg = json.loads(ws.recv(timeout=0.25))
        except TimeoutError:
            continue
        op = msg.get("op")
        if op == "start":
            started += 1
            seat = Seat.parse(msg["seat"])
            table = tables[0] = _Table(seat, game)
            try:
                table.sit(players.prepared(spec, seat.value, game), seed * 1_000_003 + started, name)
            except Exception as exc:  # the bot's fault (its process would not start, say): it resigns
                _resign(ws, msg["game"], exc, say)
            owed = False
            if games is not None and started >= games and not leaving:
                ws.send(json.dumps({"op": "leave"}))
                leaving = True
        elif op == "turn" and table is not None and table.bot is not None:
            try:
                answer = table.answer(msg)
            except Exception as exc:  # the bot's fault, as in tournaments: this game is lost, the next is played
                table.bot = None
                _resign(ws, msg["game"], exc, say)
            else:
                ws.send(json.dumps(answer))
        elif op == "over":
            played += 1
            tables[0] = None
            say(f"game {msg['game']}: {msg['result']} ({msg['reason']})"
                + (f": {msg['error']}" if msg.get("error") else ""))
        elif op == "left":
            left = True
            owed = bool(msg.get("playing")) and table is None  # its start frame is on the way
        elif op == "error":
            say(f"server: {msg.get('code')}: {msg.get('message')}")
    return played, started


def _resign(ws: Any, game_id: int, exc: Exception, say: Callable[[str], None]) -> None:
    """Resign game ``game_id``: the bot raised ``exc`` (an isolated bot that crashed or ran out of
    time is started again for the next game)."""
    reason = f"{type(exc).__name__}: {exc}"
    say(f"game {game_id}: the bot failed ({reason}); resigning")
    ws.send(json.dumps({"op": "resign", "game": game_id, "reason": reason[:200]}))


def _playable(players: Players, spec: str, seats: tuple[str, ...] | None, game: Game) -> tuple[str, ...]:
    """The seats to join: those asked for (all the bot plays, if None), each one it can sit."""
    plays = [s for s in ("blind", "sighted") if s in players.prepared(spec, s, game).seats]
    if seats is None:
        if not plays:
            raise ConnectError(f"bot {spec!r} plays no seat")
        return tuple(plays)
    refused = [s for s in seats if s not in plays]
    if refused:
        raise ConnectError(f"bot {spec!r} cannot sit {', '.join(refused)}; it plays {', '.join(plays) or 'no seat'}")
    return seats


def _why(exc: BaseException) -> str:
    """A dropped connection's cause in a few words: ``ConnectionRefusedError: [Errno 111] ...``."""
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _is_dropped(exc: BaseException) -> bool:
    """Whether ``exc`` is a connection that closed, dropped or could not be made (try again),
    rather than a bug."""
    return type(exc).__name__.startswith("ConnectionClosed") or isinstance(exc, (OSError, EOFError))


__all__ = ["BadServerURL", "ConnectError", "play", "server_url"]
