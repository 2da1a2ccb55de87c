"""The arena's live state on the server: who is connected, who waits for a game, the games in
progress, their clocks, and the store the finished games go to. It runs in the server's event
loop (one thread), so it needs no locks; the transport (:mod:`tournaments.server.app`) hands it
each connection and frame.

A connection authenticates first (:mod:`tournaments.server.accounts`), then ``join``\\ s the queue
for one or both seats. The arena pairs waiting bots as a ladder: the bot that has waited longest
plays the waiting bot nearest to it in rating (``Arena.ratings``, the standings' Elo), at
most ``concurrency`` games at once, a bot in one game at a time and never against itself; a bot
that joined both seats takes the seat it has played less. Each game is a :class:`~tournaments.server.session.Session`;
its seed is ``game_seed(seed, id)``. The seat to move has ``move_timeout`` seconds (the clock
starts when its ``turn`` frame is sent) or forfeits. A bot whose connection drops forfeits the
game it is in unless it is back within ``grace`` seconds, when its pending ``turn`` is sent
again. A finished game is stored at once in the tournaments' store format (its id the game's
id), and its bots go back to the queue. A game is in ``arena_live`` while it is played, so the
games a killed server leaves are recorded as aborted (``arena_aborted``) when it starts again.
"""

from __future__ import annotations

import asyncio
import sys
import time
from collections import deque
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from typing import Any

from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import game_seed
from tournaments.server import accounts
from tournaments.server.ladder import Ladder
from tournaments.server.protocol import Auth, Join, Leave, Message, Move, Ping, Resign, Sense, ServerOp, error, frame
from tournaments.server.session import Out, Session
from tournaments.storage import arena as tables
from tournaments.storage.store import Store

Send = Callable[[str], Awaitable[None]]


@dataclass
class Client:
    """A bot's place in the arena: its name, how to send to it now (None while disconnected), the
    seats it joined, its game and seat in it, and how often it has played each seat."""

    name: str
    send: Send | None
    close: Callable[[], Awaitable[None]] | None = None
    seats: tuple[Seat, ...] = ()
    session: Session | None = None
    seat: Seat | None = None
    played: dict[Seat, int] = field(default_factory=lambda: {Seat.BLIND: 0, Seat.SIGHTED: 0})
    pending: str | None = None  # the last turn frame sent, resent after a reconnect


@dataclass
class _Clock:
    """A game's clock: the timer of the frame it waits for, when that frame was asked for, the
    time each answered frame took, and when the game began."""

    handle: asyncio.TimerHandle | None = None
    started: float = 0.0
    times: list[float] = field(default_factory=list)
    began: float = field(default_factory=time.perf_counter)


async def _within(seconds: float, step: Awaitable[None]) -> None:
    """Await ``step`` or raise TimeoutError after ``seconds``. From Python 3.11 with
    ``asyncio.timeout``, which, unlike ``wait_for``, makes no task: a send that need not wait
    does not yield to the loop, so a move is answered before other connections' frames are read
    (the server's latency per move, p99: 34 ms with wait_for, 1.3 ms without, under
    benchmarks/server_load.py)."""
    if sys.version_info >= (3, 11):
        async with asyncio.timeout(seconds):
            await step
    else:
        await asyncio.wait_for(step, seconds)


class Arena:
    """The server's state for ``game`` over ``store`` (see the module docstring)."""

    def __init__(self, store: Store, game: Game, seed: int = 0, concurrency: int = 8, move_timeout: float = 10.0,
                 grace: float = 5.0, send_timeout: float = 30.0, refit: float = 1.0) -> None:
        self.store, self.game, self.seed = store, game, seed
        self.concurrency, self.move_timeout = concurrency, move_timeout
        self.grace, self.send_timeout, self.refit = grace, send_timeout, refit
        self.clients: dict[str, Client] = {}
        self.queue: list[str] = []
        self.sessions: dict[int, Session] = {}
        self.clocks: dict[int, _Clock] = {}
        self._drops: dict[str, asyncio.TimerHandle] = {}
        self.dropped = 0  # connections closed because a frame could not be sent to them in time
        self.latencies: deque[float] = deque(maxlen=100_000)
        """Seconds the server took over each move it applied: from the frame's arrival to the
        next frames sent (the latency the server adds to a game; the last 100,000 moves)."""
        self.aborted, self._next = tables.open_tables(store.conn)
        """Games a previous run of the server left unfinished (it was stopped or killed), now recorded
        in ``arena_aborted``."""
        pairs = tables.pairings(store.conn)
        self.ladder = Ladder({**store.config, "name": "ladder", "ladder": True,
                              "since": tables.first_finished(store.conn)}, store.tallies(pairs, 2**62))
        """The ladder of every finished game, refitted as games finish, at most every ``refit``
        seconds: its standings are the leaderboard's, its ratings the pairing's."""
        self._fitted, self._refit_due = time.monotonic(), False

    @property
    def ratings(self) -> dict[str, float]:
        """Each bot's Elo, the tournaments' Bradley–Terry fit with its blind-seat term (the
        standings' Elo), as of the ladder's last fit."""
        return self.ladder.ratings

    # --- connections ---------------------------------------------------------------------------

    def authenticate(self, message: Message) -> str | None:
        """The bot's name if ``message`` is an ``auth`` with a good token, else None."""
        return accounts.authenticate(self.store.conn, message.token) if isinstance(message, Auth) else None

    async def connected(self, name: str, send: Send, close: Callable[[], Awaitable[None]] | None = None
                        ) -> Client | None:
        """A bot's connection after it authenticated (``close`` ends it); None if it is connected
        already."""
        client = self.clients.get(name)
        if client is not None and client.send is not None:
            await send(error("already-connected", f"bot {name!r} is connected already; one connection a bot"))
            return None
        drop = self._drops.pop(name, None)
        if drop is not None:
            drop.cancel()
        if client is None:
            client = self.clients[name] = Client(name, send)
        client.send, client.close = send, close
        await send(frame(ServerOp.WELCOME, bot=name, settings=self.game.to_dict(), move_timeout=self.move_timeout))
        if client.pending is not None:  # back in time: its turn again
            await self._send(client, client.pending)
        return client

    async def disconnected(self, client: Client) -> None:
        """The bot's connection closed: it leaves the queue, and forfeits its game if it is not
        back within the grace period."""
        client.send = None
        if client.name in self.queue:
            self.queue.remove(client.name)
        if client.session is not None:
            loop = asyncio.get_running_loop()
            self._drops[client.name] = loop.call_later(self.grace, self._dropped, client)
        else:
            self.clients.pop(client.name, None)

    def _dropped(self, client: Client) -> None:
        self._drops.pop(client.name, None)
        session, seat = client.session, client.seat
        if session is not None and seat is not None and client.send is None:
            asyncio.ensure_future(self._outs(session, session.forfeit(seat, f"{seat.value} bot disconnected")))
        if client.send is None:
            self.clients.pop(client.name, None)

    # --- frames --------------------------------------------------------------------------------

    async def received(self, client: Client, message: Message) -> None:
        """A frame from an authenticated bot."""
        if isinstance(message, Ping):
            await self._send(client, frame(ServerOp.PONG))
        elif isinstance(message, Auth):
            await self._send(client, error("already-authenticated", "auth is the first frame only"))
        elif isinstance(message, Leave):
            client.seats = ()
            if client.name in self.queue:
                self.queue.remove(client.name)
            playing = client.session is not None and not client.session.over  # (an ended game is being closed)
            await self._send(client, frame(ServerOp.LEFT, playing=playing))
        elif isinstance(message, Join):
            client.seats = message.seats
            if client.session is None and client.name not in self.queue:
                self.queue.append(client.name)
            await self._match()
        elif client.session is None or client.seat is None:
            await self._send(client, error("not-in-game", f"bot {client.name!r} is in no game"))
        elif isinstance(message, Resign):
            await self._outs(client.session, client.session.handle(client.seat, message))
        else:
            arrived = time.perf_counter()
            session, seat = client.session, client.seat
            outs = session.handle(seat, message)
            applied = not (len(outs) == 1 and outs[0].op is ServerOp.ERROR)
            if applied:
                self._stop_clock(session)  # the seat's time for this frame is up
            await self._outs(session, outs)
            if applied:
                self.latencies.append(time.perf_counter() - arrived)

    def expects(self, client: Client, message: Message) -> bool:
        """Whether ``message`` answers the turn the bot's game waits for (its game, seat and ply)."""
        session, seat = client.session, client.seat
        return (isinstance(message, (Move, Sense)) and session is not None and seat is not None
                and session.accepts(seat, message))

    # --- games ---------------------------------------------------------------------------------

    async def _match(self) -> None:
        """Start games while two waiting bots can play each other and there is room."""
        while len(self.sessions) < self.concurrency:
            pair = self._pair()
            if pair is None:
                return
            blind, sighted = pair
            for name in (blind.name, sighted.name):
                self.queue.remove(name)
            game_id, self._next = self._next, self._next + 1
            session = Session(game_id, self.game, game_seed(self.seed, game_id),
                              {Seat.BLIND: blind.name, Seat.SIGHTED: sighted.name})
            tables.start_game(self.store.conn, game_id, blind.name, sighted.name, session.seed)
            self.sessions[game_id], self.clocks[game_id] = session, _Clock()
            blind.session, blind.seat = session, Seat.BLIND
            sighted.session, sighted.seat = session, Seat.SIGHTED
            await self._outs(session, session.start())

    def _pair(self) -> tuple[Client, Client] | None:
        """The next game of the connected bots in the queue, seated by the ladder (None if no two
        of them can play each other)."""
        waiting = [self.clients[n] for n in self.queue if self.clients.get(n) and self.clients[n].send]
        return self.ladder.pair(waiting)

    def standings(self) -> dict[str, Any] | None:
        """The ladder as a tournament's results (None before its first game), with every game
        finished so far: refitted first if games finished since the last fit."""
        if self.ladder.stale:
            self._fit()
        return self.ladder.results

    def rating(self, name: str) -> float:
        """A bot's Elo on the ladder (1500, the mean, before its first game)."""
        return self.ladder.rating(name)

    def _fit(self) -> None:
        """Refit the ladder (its standings and ratings)."""
        self._fitted, self._refit_due = time.monotonic(), False
        self.ladder.fit()

    async def _outs(self, session: Session, outs: list[Out]) -> None:
        """Send a session's frames to its seats, start the clock of a turn, finish a game (the
        call that carries its ``over`` frames, which are made once)."""
        # The seats' clients, found before the first send: while a send waits, another frame of
        # this game can be handled (a late move, refused), and must not change who is told.
        targets = [(self._client(session, out.seat), out) for out in outs]
        ends = any(out.op is ServerOp.OVER for out in outs) and session.id in self.sessions
        if ends:  # stored before a seat is told, so a bot that reads over can fetch the game
            self._store(session)
        for client, out in targets:
            if client is None:
                continue
            if out.op is ServerOp.TURN:
                client.pending = out.text
                self._start_clock(session, out.seat)
            await self._send(client, out.text)
        if ends:
            await self._requeue(session)

    def _client(self, session: Session, seat: Seat) -> Client | None:
        client = self.clients.get(session.names[seat])
        return client if client is not None and client.session is session else None

    def _start_clock(self, session: Session, seat: Seat) -> None:
        self._stop_clock(session)
        clock = self.clocks[session.id]
        loop = asyncio.get_running_loop()
        clock.started = time.perf_counter()
        ply = len(session.state.moves)
        clock.handle = loop.call_later(self.move_timeout, self._timed_out, session, seat, ply)

    def _stop_clock(self, session: Session) -> None:
        clock = self.clocks.get(session.id)
        if clock is not None and clock.handle is not None:
            clock.handle.cancel()
            clock.handle = None
            clock.times.append(time.perf_counter() - clock.started)  # one per frame the seat answered

    def _timed_out(self, session: Session, seat: Seat, ply: int) -> None:
        if not session.over and session.waiting_for is seat and len(session.state.moves) == ply:
            reason = f"{seat.value} bot exceeded the move timeout of {self.move_timeout:g} s"
            asyncio.ensure_future(self._outs(session, session.forfeit(seat, reason)))

    def _store(self, session: Session) -> None:
        """The game is over: stop its clock and store it."""
        self._stop_clock(session)
        del self.sessions[session.id]
        clock = self.clocks.pop(session.id)
        self.store_game(session, time.perf_counter() - clock.began, clock.times)

    async def _requeue(self, session: Session) -> None:
        """Send a finished game's bots back to the queue, and start the games that can start."""
        for seat in (Seat.BLIND, Seat.SIGHTED):
            client = self.clients.get(session.names[seat])
            if client is None or client.session is not session:
                continue
            client.session, client.seat, client.pending = None, None, None
            client.played[seat] += 1
            if client.send is None:
                self.clients.pop(client.name, None)
            elif client.seats:
                self.queue.append(client.name)
        await self._match()

    def store_game(self, session: Session, duration: float, move_times: list[float]) -> None:
        """The finished game in the store (the tournaments' format: ``rbt replay`` reads it)."""
        rec = session.record(duration, move_times if len(move_times) == len(session.state.moves) else None)
        assert rec.outcome is not None
        tables.finish_game(self.store.conn, session.id, rec.to_dict())  # stored and no longer live, or neither
        if self.ladder.config.get("since") is None:
            self.ladder.config["since"] = tables.first_finished(self.store.conn)
        self.ladder.record(rec.blind, rec.sighted, rec.outcome)
        if time.monotonic() - self._fitted >= self.refit:
            self._fit()
        elif not self._refit_due:  # refit once the interval is up, even if no other game ends
            try:
                loop = asyncio.get_running_loop()
            except RuntimeError:  # (outside the server's loop: the next game's end refits)
                return
            self._refit_due = True
            loop.call_later(self.refit, self._fit)

    async def _send(self, client: Client, text: str) -> None:
        """Send to a bot; one that does not take a frame within ``send_timeout`` is dropped."""
        send = client.send
        if send is None:
            return
        try:
            await _within(self.send_timeout, send(text))
        except Exception:  # a slow or broken connection: closed, and the bot treated as disconnected
            self.dropped += 1
            if client.send is send:
                close = client.close
                await self.disconnected(client)
                if close is not None:
                    try:
                        await asyncio.wait_for(close(), 1.0)
                    except Exception:
                        pass

    def snapshot(self) -> dict[str, Any]:
        """How the arena is doing: bots connected and queued, games in progress, and the latency
        the server added to the last moves (median and 99th percentile, in ms)."""
        times = sorted(self.latencies)
        return {"connected": len([c for c in self.clients.values() if c.send is not None]), "dropped": self.dropped,
                "queued": len(self.queue), "games_in_progress": len(self.sessions), "moves": len(times),
                "latency_ms": {"p50": 1000 * times[len(times) // 2], "p99": 1000 * times[int(0.99 * (len(times) - 1))]}
                if times else None}


__all__ = ["Arena", "Client"]
