"""The arena's ASGI app (Starlette): WebSocket endpoints for bots and for the play page, the
pages, and a JSON API of the games.

    >>> from starlette.testclient import TestClient
    >>> import tempfile, pathlib
    >>> app = create_app(pathlib.Path(tempfile.mkdtemp()) / "arena.sqlite", Game())
    >>> with TestClient(app) as client:
    ...     client.get("/api/games").json()
    []

The store (the tournaments' SQLite format, with the accounts' table beside the games) is
opened when the app starts, in its event loop's thread, for ``game``, ``seed`` and the move
timeout: a store made for other settings is refused, as a tournament's is.

``/bot`` (WebSocket): a bot's connection (``/play/ws``: the play page's, the same protocol, from
a page whose origin is this server's only). Its first frame is ``auth`` with its token
(:mod:`tournaments.server.accounts`), within :data:`AUTH_TIMEOUT` seconds; anything else closes
the connection after one error frame, with nothing served. Then the frames of
:mod:`tournaments.server.protocol`, each answered by :class:`~tournaments.server.arena.Arena`.
A frame that is not text, not JSON or larger than :data:`~tournaments.server.protocol.MAX_FRAME`
costs one error frame; the connection and its game go on. A bot that sends more than
:data:`RATE` frames a second (bursts of :data:`BURST`), besides its answers to its turns, has
the excess dropped; a token connects at most :data:`CONNECTS_BURST` times, then
:data:`CONNECTS_PER_MINUTE` a minute; at most :data:`MAX_UNAUTHENTICATED` connections wait to
authenticate at once.

``GET /``: the leaderboard page (self-contained: nothing is fetched, and its policy forbids it).
``GET /bots/NAME``: a bot's page, its standing and games; ``GET /games/ID``: a finished game in
the replay viewer, with the blind seat's beliefs; ``GET /play``: the page where a person signed
in with a token plays a game (:mod:`tournaments.server.pages`).
``GET /api/arena``: bots connected and queued, games in progress, the latency the server adds
to a move (median and 99th percentile of the last moves).
``GET /api/standings``: the ladder, as a tournament's standings (:mod:`tournaments.reports.tables`:
Elo from the Bradley–Terry fit with its blind-seat term, ± its 95 % interval, games, W/D/L).
``GET /api/games[?bot=NAME]``: the finished games (of one bot), newest first: id, bots, result.
``GET /api/games/ID``: one finished game in the game-history format
(:mod:`tournaments.storage.history`, what ``rbt replay`` reads). A game in progress is not
served until it is over.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import AsyncIterator, Awaitable, Callable
from contextlib import asynccontextmanager
from dataclasses import dataclass
from enum import IntEnum
from html import escape
from pathlib import Path
from typing import Any

from rbt_arena.extras import missing
from rbt_arena.rules.game import Game
from tournaments.reports import tables
from tournaments.reports.html import PER_PAIRING, page
from tournaments.server import accounts
from tournaments.server.accounts import AccountError, check_name
from tournaments.server.arena import Arena, Client
from tournaments.server.pages import bot_page, play_page
from tournaments.server.protocol import Message, ProtocolError, error, parse
from tournaments.storage import arena as arena_tables
from tournaments.storage.history import ReplayError, from_store
from tournaments.storage.store import Store, store_identity

try:
    from starlette.applications import Starlette
    from starlette.requests import Request
    from starlette.responses import HTMLResponse, JSONResponse, Response
    from starlette.routing import Route, WebSocketRoute
    from starlette.websockets import WebSocket, WebSocketDisconnect
except ImportError as exc:
    raise missing("server", "tournaments.server.app", exc) from None

AUTH_TIMEOUT = 10.0
"""Seconds a new connection has to authenticate."""
RATE, BURST = 50.0, 100
"""Frames a second a bot may send on average, and in a burst, besides its answers to the turns it
is given (those are paced by the server); beyond, frames are dropped (one ``rate-limited``
error a second says so)."""
CONNECTS_PER_MINUTE, CONNECTS_BURST = 6.0, 10
"""How often one token may authenticate: bursts of 10, then 6 a minute (``rbt connect``'s
backoff stays below that); beyond, the connection is refused (:attr:`Close.TOO_MANY_CONNECTS`)."""
MAX_UNAUTHENTICATED = 256
"""Connections that have not authenticated yet, at most, at once; beyond, a new one is closed at
once (:attr:`Close.TRY_LATER`), so a flood of idle sockets cannot hold the server."""


@dataclass(frozen=True)
class Limits:
    """What the server allows a connection: frames a second on average and in a burst (answers
    to turns aside), connections waiting to authenticate at once, a token's authentications a
    minute and in a burst, and the seconds a new connection has to authenticate."""

    rate: float = RATE
    burst: int = BURST
    unauthenticated: int = MAX_UNAUTHENTICATED
    connects_per_minute: float = CONNECTS_PER_MINUTE
    connects_burst: int = CONNECTS_BURST
    auth_timeout: float = AUTH_TIMEOUT


class Close(IntEnum):
    """Why the server closed a connection (the 4000s are the application's codes)."""

    UNAUTHORIZED = 4401
    """The first frame was not ``auth`` with a valid token."""
    FOREIGN_ORIGIN = 4403
    """The play page's socket, opened from a page of another site."""
    AUTH_TOO_SLOW = 4408
    ALREADY_CONNECTED = 4409
    TOO_MANY_CONNECTS = 4429
    TRY_LATER = 1013
    """Too many connections wait to authenticate: try again later."""


class _Bucket:
    """A token bucket: ``take()`` is True while the sender keeps to ``rate`` a second on average."""

    def __init__(self, rate: float, burst: int) -> None:
        self.rate, self.burst = rate, burst
        self.tokens, self.at, self.warned = float(burst), time.monotonic(), -1.0

    def take(self) -> bool:
        now = time.monotonic()
        self.tokens = min(self.burst, self.tokens + (now - self.at) * self.rate)
        self.at = now
        if self.tokens >= 1:
            self.tokens -= 1
            return True
        return False

    def warn(self) -> bool:
        """Whether to tell the sender (once a second)."""
        if self.at - self.warned >= 1.0:
            self.warned = self.at
            return True
        return False

def create_app(db: str | Path, game: Game, seed: int = 0, move_timeout: float = 10.0, rate: float = RATE,
               burst: int = BURST, on_start: Callable[[Arena], None] | None = None,
               unauthenticated: int = MAX_UNAUTHENTICATED, connects: tuple[float, int] = (CONNECTS_PER_MINUTE,
                                                                                          CONNECTS_BURST),
               **arena: Any) -> Starlette:
    """The app over the store at ``db``; ``rate`` and ``burst`` limit each bot's frames,
    ``unauthenticated`` the connections yet to authenticate and ``connects`` (per minute, burst)
    each token's authentications (together the app's :class:`Limits`); ``on_start`` is told the
    arena once the app has started; ``arena`` are :class:`Arena`'s other options."""
    limits = Limits(rate, burst, unauthenticated, *connects)

    @asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        store = Store.open(db, store_identity(game, seed, move_timeout))
        app.state.store, app.state.limits = store, limits
        app.state.pending, app.state.buckets = 0, {}
        app.state.arena = Arena(store, game, seed=seed, move_timeout=move_timeout, **arena)
        if on_start is not None:
            on_start(app.state.arena)
        try:
            yield
        finally:
            store.close()

    return Starlette(routes=[WebSocketRoute("/bot", _bot), WebSocketRoute("/play/ws", _browser),
                             Route("/", _index), Route("/play", _play),
                             Route("/bots/{name}", _bot_page), Route("/games/{game_id:int}", _game_page),
                             Route("/api/arena", _arena),
                             Route("/api/standings", _standings),
                             Route("/api/games", _games), Route("/api/games/{game_id:int}", _game)], lifespan=lifespan)


async def _receive(ws: WebSocket) -> str | None:
    """The next text frame (None when the connection closed); a binary frame is refused."""
    while True:
        message = await ws.receive()
        if message["type"] == "websocket.disconnect":
            return None
        if message.get("text") is not None:
            return str(message["text"])
        await ws.send_text(error("bad-json", "frames are text (JSON), not binary"))


async def _bot(ws: WebSocket) -> None:
    """A bot's connection: admitted (authenticated within the limits), then served."""
    admitted = await _admit(ws)
    if admitted is not None:
        await _serve(ws, *admitted)


async def _admit(ws: WebSocket) -> tuple[Client, Callable[[str], Awaitable[None]]] | None:
    """Accept the connection, read its ``auth`` within the time allowed, check the token and how
    often it connects, and hand the bot to the arena: its client and how to send to it; None
    (the connection closed, with its :class:`Close` code) if it is not admitted."""
    arena: Arena = ws.app.state.arena
    state, limits = ws.app.state, ws.app.state.limits
    if state.pending >= limits.unauthenticated:  # a flood of sockets: refused before the handshake
        await ws.close(Close.TRY_LATER)
        return None
    state.pending += 1
    try:
        await ws.accept()
        first = await asyncio.wait_for(_receive(ws), limits.auth_timeout)
    except asyncio.TimeoutError:
        await ws.send_text(error("auth-timeout", f"authenticate within {limits.auth_timeout:g} s"))
        await ws.close(Close.AUTH_TOO_SLOW)
        return None
    finally:
        state.pending -= 1
    if first is None:
        return None

    async def send(text: str) -> None:
        await ws.send_text(text)

    try:
        name = arena.authenticate(parse(first))
    except ProtocolError:
        name = None
    if name is None:  # the same answer for a bad frame, a wrong token and a revoked one
        await send(error("unauthorized", "the first frame must be auth with a valid token"))
        await ws.close(Close.UNAUTHORIZED)
        return None
    connects = state.buckets.setdefault(name, _Bucket(limits.connects_per_minute / 60, limits.connects_burst))
    if not connects.take():
        await send(error("too-many-connections", f"a bot may connect {limits.connects_burst} times, then "
                                                 f"{limits.connects_per_minute:g} times a minute"))
        await ws.close(Close.TOO_MANY_CONNECTS)
        return None

    async def close() -> None:
        await ws.close()

    client = await arena.connected(name, send, close)
    if client is None:
        await ws.close(Close.ALREADY_CONNECTED)
        return None
    return client, send


async def _serve(ws: WebSocket, client: Client, send: Callable[[str], Awaitable[None]]) -> None:
    """An admitted bot's frames, each parsed and handed to the arena, within its frame rate,
    until the connection closes or the arena drops it."""
    arena: Arena = ws.app.state.arena
    limits: Limits = ws.app.state.limits
    bucket = _Bucket(limits.rate, limits.burst)
    try:
        while True:
            text = await _receive(ws)
            if text is None or client.send is not send:  # closed, or dropped (it took no frame in time)
                break
            try:
                message: Message | None = parse(text)
            except ProtocolError as exc:
                message, refusal = None, error(exc.code, exc.message)
            # The answer to the turn the server waits for is never limited: the server sets the
            # pace of those (a fast pair of bots plays many games a second); every other frame is.
            if (message is None or not arena.expects(client, message)) and not bucket.take():
                if bucket.warn():
                    await send(error("rate-limited", f"at most {limits.rate:g} frames a second (bursts of "
                                                     f"{limits.burst}), answers to turns aside; frames beyond are "
                                                     "dropped"))
                continue
            if message is None:
                await send(refusal)
            else:
                await arena.received(client, message)
    except WebSocketDisconnect:
        pass
    finally:
        if client.send is send:
            await arena.disconnected(client)


async def _browser(ws: WebSocket) -> None:
    """The play page's connection: a bot's protocol, from a page of this server only (a page of
    another site that a person has open cannot play here in their name)."""
    origin, host = ws.headers.get("origin"), ws.headers.get("host")
    if origin is None or host is None or origin.split("://", 1)[-1] != host:
        await ws.close(Close.FOREIGN_ORIGIN)
        return
    await _bot(ws)


def _results(request: Request) -> dict[str, Any] | None:
    """The ladder as a tournament's results (None before its first game)."""
    arena: Arena = request.app.state.arena
    return arena.standings()


async def _arena(request: Request) -> JSONResponse:
    return JSONResponse(request.app.state.arena.snapshot())


async def _standings(request: Request) -> JSONResponse:
    results = _results(request)
    if results is None:
        return JSONResponse({"standings": [], "blind_advantage": None})
    return JSONResponse({"standings": results["standings"], "blind_advantage": results["blind_advantage"]})


PAGE_POLICY = "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:"
"""The pages' Content-Security-Policy: their script and styles are inline, and nothing is fetched."""


async def _index(request: Request) -> Response:
    """The leaderboard: the tournament report's page of the ladder (standings, crosstable, and
    each pairing's games in the replay viewer, with the blind seat's beliefs)."""
    store: Store = request.app.state.store
    results = _results(request)
    if results is None:
        text = "<!doctype html><title>RBT Arena</title><p>No games yet: the ladder starts with the first game."
    else:
        text = page(results, store.games([(p["blind"], p["sighted"]) for p in results["pairings"]], PER_PAIRING),
                    bot_links=True)
    return _html(text)


def _html(text: str, policy: str = PAGE_POLICY, status: int = 200) -> HTMLResponse:
    return HTMLResponse(text, status, headers={"Content-Security-Policy": policy, "X-Content-Type-Options": "nosniff"})


async def _games(request: Request) -> JSONResponse:
    bot = request.query_params.get("bot")
    if bot is not None:
        try:
            check_name(bot)
        except AccountError as exc:
            return JSONResponse({"error": str(exc)}, status_code=400)
    return JSONResponse(arena_tables.finished_games(request.app.state.store.conn, bot))


async def _bot_page(request: Request) -> Response:
    """A bot's page: its standing and its games."""
    store: Store = request.app.state.store
    name = request.path_params["name"]
    try:
        check_name(name)
    except AccountError as exc:
        return _html(f"<!doctype html><title>RBT Arena</title><p>{escape(str(exc))}", status=400)
    if not accounts.exists(store.conn, name):
        return _html(f"<!doctype html><title>RBT Arena</title><p>no bot {escape(name)}", status=404)
    results = _results(request)
    rows = tables.standings_rows(results) if results is not None else []
    standing = next((r for r in rows if r[1] == name), None)
    return _html(bot_page(name, standing, arena_tables.finished_games(store.conn, name)))


async def _game_page(request: Request) -> Response:
    """A finished game in the replay viewer, with the blind seat's beliefs."""
    store: Store = request.app.state.store
    game_id = int(request.path_params["game_id"])
    row = store.game(game_id)
    results = _results(request)
    if row is None or results is None:
        return _html(f"<!doctype html><title>RBT Arena</title><p>no finished game {game_id}", status=404)
    return _html(page(results, [row], open_game=game_id, bot_links=True))


PLAY_POLICY = PAGE_POLICY + "; connect-src 'self'"
"""The play page's policy: the page's own, and a WebSocket to this server."""


async def _play(request: Request) -> Response:
    return _html(play_page(), PLAY_POLICY)


async def _game(request: Request) -> JSONResponse:
    store: Store = request.app.state.store
    try:
        history = from_store(store, game_id=int(request.path_params["game_id"]))
    except ReplayError:
        return JSONResponse({"error": f"no finished game {request.path_params['game_id']}"}, status_code=404)
    return JSONResponse(history.to_dict())


__all__ = ["AUTH_TIMEOUT", "Close", "Limits", "create_app"]
