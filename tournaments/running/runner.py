"""Play a tournament's missing games in worker processes and store each as it finishes.

Each worker makes its bots once (:class:`tournaments.running.players.Players`: in-process, or isolated in
processes of their own) and resets them before every game; a game's result depends only on its
seed, never on which worker played it, in what order, or after what interruption (for bots whose
play depends only on what ``reset`` gives them). Bots the fast runner plays on the game model
(:func:`bots.play.fast_playable`) play a chunk's games of a pairing in one
:func:`bots.batch.play_games` call, which gives the same games. Each worker keeps to a pairing
while it has games left, and then to pairings whose bots share its caches (see :class:`_Work`).
A worker that dies is replaced and its games are played again; a game that kills its worker twice
is replayed alone in a probe process to find the seat at fault, which forfeits it.
"""

from __future__ import annotations

import gc
import json
import multiprocessing
import multiprocessing.connection
import os
import subprocess
import sys
import traceback
from collections import deque
from collections.abc import Callable, Hashable, Sequence
from dataclasses import asdict
from itertools import groupby
from operator import attrgetter
from typing import Any

import bots
from bots.batch import play_games, play_tables, table_seats
from bots.isolation.host import die_with_parent
from bots.play import (
    STORED,
    GameRecord,
    collector_paused,
    ctrl_c_pressed,
    note_ctrl_c,
    play_game,
)
from rbt_arena import memo
from rbt_arena.rules.game import Game, Outcome, Seat
from tournaments.running.players import Players, Referee
from tournaments.running.schedule import Games, GameTask
from tournaments.storage.store import batch_rows, connect, insert, insert_rows, row_of

MAX_CRASHES = 2  # times a game may take its worker down before the probe decides it


def play_task(task: GameTask, game: Game, referee: Referee,
              on_move: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Play one scheduled game with bots made for it (the crash probe's way) and return its row."""
    players: dict[str, Any] = {}
    made = Players(referee)
    for seat, spec in (("blind", task.blind), ("sighted", task.sighted)):
        try:
            players[seat] = made.prepared(spec, seat, game)
        except Exception as exc:  # a bot that stops loading mid-tournament forfeits, like any fault
            made.close()
            return forfeit_row(task, seat, f"{seat} bot could not be loaded: {exc}")
    blind, sighted = players["blind"], players["sighted"]
    if on_move is not None:
        blind, sighted = _Announced(blind, "blind", on_move), _Announced(sighted, "sighted", on_move)
    try:
        return _row(task, play_game(blind, sighted, game, task.seed, referee.move_timeout, referee.streams))
    finally:
        made.close()


def _row(task: GameTask, rec: GameRecord) -> dict[str, Any]:
    """The store row of a played game (the shape of :meth:`GameRecord.to_dict` plus its index)."""
    outcome = rec.outcome
    reason, winner = ("", None) if outcome is None else STORED[outcome]
    return {"blind": task.blind, "sighted": task.sighted, "game_index": task.index, "seed": rec.seed,
            "moves": rec.moves, "windows": rec.windows, "reason": reason, "winner": winner, "error": rec.error,
            "duration": rec.duration, "blind_return": 0 if outcome is None else outcome.blind_return,
            "move_times": rec.move_times}


def forfeit_row(task: GameTask, seat: str, error: str) -> dict[str, Any]:
    """The stored row of a game that ``seat`` forfeited before or without playing it out."""
    outcome = Outcome.forfeit(Seat.parse(seat))
    return _row(task, GameRecord(task.blind, task.sighted, task.seed, outcome=outcome, error=error))


class _Announced(bots.Bot):
    """Wraps a bot to report each move before it is asked for (used by the crash probe)."""

    def __init__(self, bot: bots.Bot, seat: str, on_move: Callable[[str], None]) -> None:
        self.bot, self.seat_name, self.on_move = bot, seat, on_move
        self.spec, self.seats = bot.spec, bot.seats

    def reset(self, *args: Any) -> None:
        self.on_move(self.seat_name)
        self.bot.reset(*args)

    def act(self, observation: dict, info: dict) -> int:
        self.on_move(self.seat_name)
        return self.bot.act(observation, info)


def play_chunk(chunk: Sequence[GameTask], game: Game, referee: Referee, store: str | None = None) -> list[Any]:
    """Play a chunk of games: their rows, or, given a ``store`` path, store them (one
    transaction) and return their keys. The bots are this process's (see :func:`players`)."""
    with collector_paused():  # rows and the insert, too
        if store is None:
            rows: list[dict[str, Any]] = []
            for _, group in groupby(chunk, key=attrgetter("blind", "sighted")):
                rows += _play_pairing(list(group), game, referee)
            return rows
        stored: list[tuple] = []  # the store's columns, in the chunk's order
        for _, group in groupby(chunk, key=attrgetter("blind", "sighted")):
            tasks = list(group)
            stored += _table_rows(tasks, game, referee) or [row_of(r) for r in _play_pairing(tasks, game, referee)]
        insert_rows(_connection(store), stored)
        return [row[:3] for row in stored]


def _table_rows(tasks: list[GameTask], game: Game, referee: Referee) -> list[tuple] | None:
    """The store rows of a pairing of table bots, straight from the batched engine's arrays (no
    records: storing is a third of a tournament's time otherwise); None for other bots."""
    try:
        blind = _player(tasks[0].blind, "blind", game, referee)
        sighted = _player(tasks[0].sighted, "sighted", game, referee)
    except Exception:
        return None  # _play_pairing records the forfeits
    seats = table_seats(blind, sighted, game)  # None unless both are table bots
    if seats is None:
        return None
    rows: list[tuple] = []
    seeds, first = [t.seed for t in tasks], 0
    for played in play_tables(seats, game, seeds, referee.move_timeout, referee.streams):
        part = tasks[first:first + played.games.n]
        rows += batch_rows(part[0].blind, part[0].sighted, [t.index for t in part], played)
        first += len(part)
    return rows


def _close_own(found: dict) -> None:
    """Close what this process opened (keys start with its pid); what a fork inherited is only dropped."""
    for (pid, *_), item in found.items():
        if pid == os.getpid():
            item.close()


_CONNECTIONS: dict[tuple[int, str], Any] = memo.table("store connections", _close_own)


def store_rows(path: str | None, rows: list[dict[str, Any]]) -> list[Any]:
    """``rows`` as they are without a store; else added to the store at ``path`` (on this
    process's own connection), and their keys."""
    if path is None:
        return rows
    insert(_connection(path), rows)
    return [(r["blind"], r["sighted"], r["game_index"]) for r in rows]


def _connection(path: str) -> Any:
    """This process's own connection to the store at ``path``."""
    key = (os.getpid(), path)  # a connection must not cross a fork
    if key not in _CONNECTIONS:
        _CONNECTIONS[key] = connect(path)
    return _CONNECTIONS[key]


_PLAYERS: dict[tuple[int, Referee], Players] = memo.table("worker bots", _close_own)
_READY: dict[tuple[int, str, str, Game], bool] = memo.table("worker bots prepared")


def players(referee: Referee) -> Players:
    """This process's players for ``referee`` (made once per process: a fork starts afresh)."""
    key = (os.getpid(), referee)
    if key not in _PLAYERS:
        _PLAYERS[key] = Players(referee)
    return _PLAYERS[key]


def _player(spec: str, seat: str, game: Game, referee: Referee) -> Any:
    """This process's bot of ``spec`` for ``seat``, checked and prepared for ``game`` once."""
    made = players(referee)
    key = (os.getpid(), spec, seat, game)
    if key not in _READY:
        made.prepared(spec, seat, game)
        _READY[key] = True
    return made.get(spec, seat)


def _play_pairing(tasks: list[GameTask], game: Game, referee: Referee) -> list[dict[str, Any]]:
    """Games of one pairing: by the fast runner if both bots allow it, else one by one."""
    first = tasks[0]
    try:
        blind = _player(first.blind, "blind", game, referee)
    except Exception as exc:  # a bot that cannot be made forfeits its games, like any fault
        return [forfeit_row(t, "blind", f"blind bot could not be loaded: {exc}") for t in tasks]
    try:
        sighted = _player(first.sighted, "sighted", game, referee)
    except Exception as exc:
        return [forfeit_row(t, "sighted", f"sighted bot could not be loaded: {exc}") for t in tasks]
    # Table bots on the batched engine, any other pair game by game (play_games chooses).
    records = play_games(blind, sighted, game, [t.seed for t in tasks], referee.move_timeout, referee.streams)
    return [_row(task, rec) for task, rec in zip(tasks, records)]


def probe(task: GameTask, game: Game, referee: Referee) -> dict[str, Any]:
    """Replay a game that crashes its worker in a child process, to blame the right seat."""
    payload = json.dumps({"task": asdict(task), "game": game.to_dict(), "referee": referee.to_dict()})
    proc = subprocess.run([sys.executable, "-m", "tournaments.running.probe"], input=payload,
                          capture_output=True, text=True)
    lines = proc.stdout.splitlines()
    if proc.returncode == 0 and lines and lines[-1].startswith("{"):
        return json.loads(lines[-1])  # it did not crash this time
    seat = lines[-1] if lines and lines[-1] in ("blind", "sighted") else "blind"
    return forfeit_row(task, seat, f"{seat} bot crashed its worker process (exit status {proc.returncode})")


def _prepare(specs: set[str], game: Game, referee: Referee) -> dict[str, Hashable]:
    """Let each bot that plays in the workers' processes build its tables here, before the
    workers fork, so that they share them; the bots' cache groups (see
    :meth:`bots.base.Bot.cache_group`). An isolated bot is its own group."""
    groups: dict[str, Hashable] = {}
    for spec in sorted(specs):
        groups[spec] = spec
        if referee.isolates(spec):
            continue
        try:
            bot = bots.load(spec)
            bot.prepare(game)
            group = bot.cache_group()
            hash(group)
        except Exception:  # a bot that fails here will forfeit its games in the workers
            continue
        groups[spec] = group
    return groups


class _Work:
    """The games left to play, by pairing, and which a worker plays next.

    What a worker computes for one pairing (its bots' memos, a belief tracker that bots share)
    the next one reuses, and two workers on one pairing would each compute the same. So the
    pairings are grouped by the cache group of their blind bot (:meth:`bots.base.Bot.cache_group`),
    ordered by sighted bot within a group, and a worker keeps to its pairing, then to the pairing
    of its group nearest to it. A worker that has neither takes the group nobody plays with the
    most games left, from its front; else a whole pairing from the far end of the group with the
    most games left; else the back of the pairing with the most games left.

    With several workers, chunks are cut smaller toward the end (at most a quarter of the games
    left per worker, at least ``MIN_CHUNK``), so that the workers finish together. A chunk costs
    ~3 ms whatever its size (the batched engine's numpy calls for each ply, seeding, a commit), and
    256 warm games ~5 ms: smaller chunks at the end made the default tournament of 1,000 games a
    pairing 20 % slower (benchmarks/tournament_throughput.py), so no smaller."""

    MIN_CHUNK = 256

    def __init__(self, pending: Sequence[Games], size: int, workers: int = 1,
                 groups: dict[str, Hashable] | None = None) -> None:
        self.left = {(g.blind, g.sighted): g for g in pending if len(g)}
        self.retries: dict[tuple[str, str], deque[GameTask]] = {p: deque() for p in self.left}
        self.count = {p: len(g) for p, g in self.left.items()}  # games left, both queues
        self.group = {p: (groups or {}).get(p[0], p[0]) for p in self.left}
        self.group_count: dict[Hashable, int] = {}
        rank: dict[Hashable, int] = {}  # groups, sighted bots, blind bots: in order of first appearance
        for (blind, sighted), group in self.group.items():
            self.group_count[group] = self.group_count.get(group, 0) + self.count[blind, sighted]
            for key in (group, sighted, blind):
                rank.setdefault(key, len(rank))
        self.live = sorted(self.left, key=lambda p: (rank[self.group[p]], rank[p[1]], rank[p[0]]))
        self.at = {p: i for i, p in enumerate(self.live)}
        self.size, self.workers, self.games = size, workers, sum(self.count.values())

    def take(self, current: tuple[str, str] | None, others: set) -> list[GameTask] | None:
        """The next chunk for a worker that last played ``current``, while the others play
        ``others``; None when every game is taken."""
        if current is not None and self.count.get(current):
            return self._cut(current, front=True)
        self.live = [p for p in self.live if self.count[p]]  # in order, the pairings with games left
        free = [p for p in self.live if p not in others]
        if not free:
            return self._cut(max(self.live, key=self.count.__getitem__), front=False) if self.live else None
        if current in self.group:
            mine = [p for p in free if self.group[p] == self.group[current]]
            if mine:
                at = self.at[current]
                return self._cut(min(mine, key=lambda p: (abs(self.at[p] - at), self.at[p] < at)), True)
        played = {self.group.get(p) for p in others}
        untouched = [p for p in free if self.group[p] not in played]
        group = max((self.group[p] for p in untouched or free), key=self.group_count.__getitem__)
        ends = [p for p in free if self.group[p] == group]
        return self._cut(ends[0] if untouched else ends[-1], True)

    def _cut(self, pairing: tuple[str, str], front: bool) -> list[GameTask]:
        games, retries = self.left[pairing], self.retries[pairing]
        if retries:  # a game put back after a crash is played alone
            chunk = [retries.popleft()]
        else:
            n = self.size
            if self.workers > 1:
                n = min(n, max(self.MIN_CHUNK, self.games // (4 * self.workers)))
            if len(games) - n < self.MIN_CHUNK and len(games) <= self.size:
                n = len(games)  # no sliver left behind
            chunk = games.take(n, back=not front)
        self._counted(pairing, -len(chunk))
        return chunk

    def put_back(self, chunk: list[GameTask], alone: bool = False) -> None:
        """Games handed out and not played, back before the rest of their pairing; ``alone``:
        a worker died playing them, so each is played again on its own."""
        pairing = _pairing(chunk)
        if alone:
            self.retries[pairing].extendleft(reversed(chunk))
        else:
            self.left[pairing].put_back(chunk)
        self._counted(pairing, len(chunk))
        if pairing not in self.live:
            self.live = sorted([*self.live, pairing], key=self.at.__getitem__)

    def _counted(self, pairing: tuple[str, str], games: int) -> None:
        self.count[pairing] += games
        self.group_count[self.group[pairing]] += games
        self.games += games


def _pairing(chunk: list[GameTask]) -> tuple[str, str]:
    return chunk[0].blind, chunk[0].sighted


class _Worker:
    """One worker process: chunks go down a pipe and their results come back in order, so the
    parent chooses what each worker plays. (Plain pipes, where a one-process pool per worker
    took the parent a millisecond of its threads' time per chunk, on a core the workers need.)"""

    def __init__(self) -> None:
        self.process: Any = None
        self.conn: Any = None
        self.pairing: tuple[str, str] | None = None
        self.running: deque[list[GameTask]] = deque()  # sent, in the order they come back

    def send(self, chunk: list[GameTask], game: Game, referee: Referee, store: str | None) -> bool:
        """Give the worker a chunk (all of one pairing), starting it if need be; False if it
        has died."""
        if self.process is None:
            ctx = multiprocessing.get_context()
            self.conn, theirs = ctx.Pipe()
            # A forked worker inherits the parent's ends of its own and the other workers' pipes:
            # it closes them, so that a worker sees its pipe end when the parent closes it or dies.
            inherited = [self.conn, *_PARENT_ENDS] if ctx.get_start_method() == "fork" else []
            self.process = ctx.Process(target=_serve, args=(theirs, inherited, os.getpid()), daemon=True)
            self.process.start()
            theirs.close()  # so that the worker's death reads as the end of the pipe
            _PARENT_ENDS.add(self.conn)
        blind, sighted = _pairing(chunk)
        try:  # plain lists: GameTasks take the parent ten times longer to pickle
            indices, seeds = [t.index for t in chunk], [t.seed for t in chunk]
            self.conn.send((blind, sighted, indices, seeds, game, referee, store))
        except OSError:
            return False
        self.running.append(chunk)
        return True

    def receive(self) -> list[Any] | None:
        """The result of the oldest chunk sent; None if the worker has died."""
        try:
            status, value, where = self.conn.recv()
        except (EOFError, OSError):
            return None
        self.running.popleft()
        if status == "error":
            value.add_note(f"(raised in a worker process)\n{where}")
            raise value
        return value

    def stop(self) -> Any:
        """Let the worker go: it finishes what it is playing and exits. Returns its process."""
        process = self.process
        if process is not None:
            _PARENT_ENDS.discard(self.conn)
            self.conn.close()
            self.process, self.conn, self.running = None, None, deque()
        return process


_PARENT_ENDS: set[Any] = set()  # the parent's ends of the pipes to live workers


def _serve(conn: Any, inherited: list[Any], parent: int | None = None) -> None:
    """A worker process: play each chunk that comes down the pipe, until it closes."""
    die_with_parent(parent or os.getppid())  # a worker (and its bots' processes) never outlives its tournament
    gc.freeze()  # what it inherits is the parent's: never collect it here (finalizers could wait on the
    # parent's locks), nor copy its pages by walking it
    note_ctrl_c()  # a bot's own KeyboardInterrupt is its forfeit; a real Ctrl-C stops the worker
    for other in inherited:
        other.close()
    try:
        while not ctrl_c_pressed():  # a Ctrl-C whose KeyboardInterrupt a finalizer swallowed
            try:
                blind, sighted, indices, seeds, game, referee, store = conn.recv()
            except (EOFError, OSError):
                return
            result: tuple[str, Any, str]
            try:
                chunk = [GameTask(blind, sighted, i, s) for i, s in zip(indices, seeds)]
                result = ("ok", play_chunk(chunk, game, referee, store), "")
            except BaseException as exc:  # the parent raises it
                result = ("error", exc, traceback.format_exc())
            try:
                conn.send(result)
            except (EOFError, OSError):
                return
            except Exception:  # an exception that does not pickle
                conn.send(("error", RuntimeError(repr(result[1])), result[2]))
            _settle()
    except KeyboardInterrupt:  # Ctrl-C reaches the whole process group: the parent says so
        return
    finally:
        for made in _PLAYERS.values():
            made.close()


def _settle() -> None:
    """After a chunk, in a worker: collect the youngest generation (everything the chunk made, so
    its garbage cycles go) and freeze what survives. The bots' memos only grow; frozen, they are
    not walked again by every later collection (which cost ~7 % of a worker's time)."""
    gc.collect(0)
    gc.freeze()


def run(
    pending: Sequence[Games],
    game: Game,
    referee: Referee,
    jobs: int,
    on_done: Callable[[list[Any]], None],
    chunk_size: int | None = None,
    store: str | os.PathLike | None = None,
) -> None:
    """Play the ``pending`` games of each pairing with ``jobs`` worker processes; ``on_done``
    receives each batch of finished games: their rows, or, with ``store`` (the path of a store
    already opened with :meth:`~tournaments.storage.store.Store.open`), their keys once the
    workers have stored them — so the parent does no per-game work and the workers scale."""
    total = sum(len(g) for g in pending)
    if not total:
        return
    store = None if store is None else os.fspath(store)
    groups = _prepare({spec for g in pending for spec in (g.blind, g.sighted)}, game, referee)
    # Chunks of up to 1,024 games spread the per-chunk costs (a batch's streams, one commit, one
    # message to the parent, a collection) thin; at least 8 chunks per worker keep the workers
    # evenly loaded (and the chunks get smaller toward the end, see _Work).
    size = chunk_size or max(1, min(1024, total // (jobs * 8) or 1))
    work = _Work(pending, size, jobs, groups)
    workers = [_Worker() for _ in range(jobs)]
    crashes: dict[GameTask, int] = {}
    # Workers fork from here: frozen, what they inherit is left alone by their collector (no
    # passes over it, no copy-on-write of the pages it touches).
    gc.freeze()
    try:
        while True:
            for w in workers:
                while len(w.running) < 2:  # one to play, one waiting, so no worker waits for us
                    chunk = work.take(w.pairing, {v.pairing for v in workers if v is not w})
                    if chunk is None:
                        break
                    w.pairing = _pairing(chunk)
                    if not w.send(chunk, game, referee, store):
                        work.put_back(chunk)
                        _lost(w, work, crashes, game, referee, store, on_done)
            busy = {w.conn: w for w in workers if w.running}
            if not busy:
                return
            for conn in multiprocessing.connection.wait(list(busy)):
                w = busy[conn]
                result = w.receive()
                if result is None:
                    _lost(w, work, crashes, game, referee, store, on_done)
                else:
                    on_done(result)
    finally:
        _wait_for([w.stop() for w in workers])
        gc.unfreeze()


def _wait_for(processes: list[Any], timeout: float = 5.0) -> None:
    """Wait for stopped workers to exit (they do as soon as they see their pipe close, or on the
    Ctrl-C that reached their process group); kill one that does not, so none outlives the run."""
    for process in processes:
        if process is not None:
            process.join(timeout)
            if process.is_alive():
                process.kill()
                process.join()


def _lost(w: _Worker, work: _Work, crashes: dict[GameTask, int], game: Game, referee: Referee,
          store: str | None, on_done: Callable[[list[Any]], None]) -> None:
    """A worker died: its chunks go back as single games, and a game that has crashed too often
    is judged by the probe; the worker is replaced."""
    for chunk in w.running:
        for task in reversed(chunk):
            crashes[task] = crashes.get(task, 0) + 1
            if crashes[task] > MAX_CRASHES:
                on_done(store_rows(store, [probe(task, game, referee)]))
            else:
                work.put_back([task], alone=True)
    _wait_for([w.stop()])


def default_jobs() -> int:
    return os.cpu_count() or 1
