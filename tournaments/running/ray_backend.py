"""Play a tournament's missing games on a Ray cluster (``rbt tournament --backend ray``).

    >>> session = RaySession(address=None, cpus=2)  # a local Ray instance  # doctest: +SKIP
    >>> session.run(pending, game, referee, on_done, store="results/x.sqlite")  # doctest: +SKIP

The games are the local backend's: a game's result depends only on its seed, so results.json is
the same whatever the cluster. Games go out in tasks of one pairing each, sized from what that
pairing's games have cost so far (about :data:`TARGET` seconds of play a task, never under
:data:`FLOOR`: shorter tasks do not pay for their scheduling); the first task of a pairing is
:data:`FIRST` games, to measure. Each Ray worker process makes its bots once
(:func:`tournaments.running.runner.play_chunk`), and the driver alone writes the store, one transaction
per finished task (workers on other machines cannot reach the SQLite file).

Faults: a bot fault forfeits its game, as locally. A task whose worker or node dies is re-run by
Ray (up to :data:`RETRIES` times); if its games keep killing workers, each is played alone, and a
game that still does is judged by the crash probe, as locally. Nothing is stored twice: a
finished task's rows are stored once, by the driver.

What workers need: the project and the bots' packages installed, and every bot file given by
path at that same path, on every node. A task checks the files first and stops the tournament
with a clear error where one is missing. Needs ``pip install -e ".[ray]"``.
"""

from __future__ import annotations

import math
import os
import socket
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from bots.loading import bot_file
from rbt_arena.errors import RBTError
from rbt_arena.rules.game import Game
from tournaments.running import runner
from tournaments.running.players import Referee
from tournaments.running.schedule import Games, GameTask

INSTALL = 'pip install -e ".[ray]"'
TARGET = 0.2
"""Seconds of play a task aims at, once a pairing's cost per game is known."""
FLOOR = 0.01
"""The fewest seconds of play a task is cut to (Ray's guidance: tasks of at least ~10 ms)."""
FIRST = 8
"""Games in a pairing's first task, which measures what its games cost."""
MAX_GAMES = 4096
RETRIES = 3
CONNECT_TIMEOUT = 3.0


class RayError(RBTError):
    """The Ray backend cannot run: no Ray, an unreachable cluster, a bot file missing on a node."""


class MissingBotFile(Exception):
    """Raised in a task: a bot file is not at its path on that node."""


def _ray() -> Any:
    try:
        import ray
    except ImportError:
        raise RayError(f"the ray backend needs Ray: {INSTALL}") from None
    return ray


def _reachable(address: str) -> None:
    """Fail fast (a few seconds) if nothing listens at ``HOST:PORT``."""
    host, sep, port = address.rpartition(":")
    if not sep or not port.isdigit() or not host:
        raise RayError(f"--address must be auto or HOST:PORT, got {address!r}")
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT).close()
    except OSError as exc:
        raise RayError(f"cannot reach the Ray cluster at {address}: {exc.strerror or exc}") from None


def _play(blind: str, sighted: str, indices: list[int], seeds: list[int], game: Game, referee: Referee,
          files: list[str], cwd: str) -> tuple[list[dict[str, Any]], float]:
    """A task: play games of one pairing on this node, in the driver's working directory (bot
    files are named relative to it); their rows and the seconds they took."""
    if os.getcwd() != cwd:
        try:
            os.chdir(cwd)
        except OSError:
            raise MissingBotFile(f"the tournament's directory {cwd!r} is not on node {socket.gethostname()}: "
                                 "it must exist at the same path on every node of the cluster") from None
    for path in files:
        if not os.path.isfile(path):
            raise MissingBotFile(f"bot file {path!r} is not on node {socket.gethostname()}: a bot file "
                                 "must exist at the same path on every node of the cluster")
    start = time.perf_counter()
    rows = runner.play_chunk([GameTask(blind, sighted, i, s) for i, s in zip(indices, seeds)], game, referee)
    return rows, time.perf_counter() - start


def task_size(per_game: float, games_left: int, cpus: int) -> int:
    """Games in the next task of a pairing whose games cost ``per_game`` seconds, with
    ``games_left`` games of the tournament not yet sent to ``cpus`` CPUs: about :data:`TARGET`
    seconds of play, fewer toward the end (two tasks per CPU of what is left, so all stay busy),
    never under :data:`FLOOR` seconds' worth, and from 1 to :data:`MAX_GAMES` games.

        >>> task_size(0.001, 100_000, 2), task_size(0.001, 100, 2), task_size(1.0, 100, 2)
        (200, 25, 1)
    """
    per_game = max(per_game, 1e-9)
    n = min(math.ceil(TARGET / per_game), math.ceil(games_left / (2 * cpus)))
    return max(1, min(MAX_GAMES, max(n, math.ceil(FLOOR / per_game))))


def _files(specs: Iterable[str]) -> list[str]:
    """The bot files the specs name, as absolute paths."""
    return [os.path.abspath(path) for path in map(bot_file, specs) if path is not None]


@contextmanager
def _quiet_stderr() -> Iterator[None]:
    """Send what this process writes to file descriptor 2 (Ray's C++ logging too) nowhere."""
    sys.stderr.flush()
    saved = os.dup(2)
    with open(os.devnull, "w") as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


class RaySession:
    """A connection to Ray for one tournament: a local instance of ``cpus`` CPUs (``address``
    None), or the cluster at ``address`` (``auto`` or ``HOST:PORT``). If Ray is already
    initialised in this process (a test's cluster), that is used and left running."""

    def __init__(self, address: str | None, cpus: int | None) -> None:
        self.ray = ray = _ray()
        self.owned = not ray.is_initialized()
        if self.owned:
            if address not in (None, "auto"):
                _reachable(address)
            if address is not None:  # fail in seconds where something else listens at the address
                os.environ.setdefault("RAY_gcs_server_port_wait_time_s", str(int(CONNECT_TIMEOUT)))
            try:
                with _quiet_stderr():  # Ray's own start-up and retry lines: ours is the one line
                    if address is None:
                        ray.init(num_cpus=cpus or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False,
                                 logging_level="ERROR")
                    else:
                        ray.init(address=address, log_to_driver=False, logging_level="ERROR")
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise RayError(f"cannot join the Ray cluster at {address}: {exc}") from None
        self.cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        self.task = ray.remote(max_retries=RETRIES)(_play)

    def close(self) -> None:
        if self.owned and self.ray.is_initialized():
            self.ray.shutdown()  # a local instance stops; a cluster's driver disconnects

    def run(self, pending: Sequence[Games], game: Game, referee: Referee, on_done: Callable[[list[Any]], None],
            store: str | os.PathLike | None = None) -> None:
        """Play the ``pending`` games; ``on_done`` receives each batch's keys once stored (its rows
        without a ``store``)."""
        ray = self.ray
        store = None if store is None else os.fspath(store)
        files = _files({spec for g in pending for spec in (g.blind, g.sighted)})
        queue = [g for g in pending if len(g)]
        cost: dict[tuple[str, str], float] = {}  # seconds per game, by pairing
        singles: list[GameTask] = []  # games to play alone: their task's workers kept dying
        running: dict[Any, tuple[list[GameTask], bool]] = {}  # ref -> (games, played alone)

        def submit(chunk: list[GameTask], alone: bool = False) -> None:
            task = self.task.options(max_retries=runner.MAX_CRASHES - 1) if alone else self.task
            ref = task.remote(chunk[0].blind, chunk[0].sighted, [t.index for t in chunk], [t.seed for t in chunk],
                              game, referee, files, os.getcwd())
            running[ref] = (chunk, alone)

        def size(games: Games) -> int:
            per_game = cost.get((games.blind, games.sighted))
            return FIRST if per_game is None else task_size(per_game, sum(len(g) for g in queue), self.cpus)

        measuring: set[tuple[str, str]] = set()  # pairings whose first task is out

        def next_chunk() -> list[GameTask] | None:
            for games in queue:
                key = (games.blind, games.sighted)
                if key in measuring:
                    continue  # its first task will say how large the next should be
                chunk = games.take(size(games))
                if key not in cost:
                    measuring.add(key)
                if not len(games):
                    queue.remove(games)
                return chunk
            return None

        try:
            while queue or running or singles:
                while singles:
                    submit([singles.pop()], alone=True)
                while len(running) < 2 * self.cpus and (chunk := next_chunk()) is not None:
                    submit(chunk)
                [ref], _ = ray.wait(list(running), num_returns=1)
                chunk, alone = running.pop(ref)
                key = (chunk[0].blind, chunk[0].sighted)
                try:
                    rows, seconds = ray.get(ref)
                except ray.exceptions.RayTaskError as exc:
                    if isinstance(exc.cause, MissingBotFile):
                        raise RayError(str(exc.cause)) from None
                    raise exc.cause from None
                except ray.exceptions.RayError:  # its worker died, retries and all
                    if not alone:
                        singles += chunk
                        continue
                    rows, seconds = [runner.probe(chunk[0], game, referee)], FLOOR
                cost[key] = seconds / len(chunk)
                measuring.discard(key)
                on_done(runner.store_rows(store, rows))
        finally:
            # Tasks still out are stopped by ``close``: a local instance ends, and a cluster kills
            # the workers of a driver that disconnects. Only a caller's own Ray instance (this
            # session does not own it) outlives us, so only there are they cancelled, one by one:
            # Ray 2.x can abort the driver when a cancel races a reply, as it did on Ctrl-C.
            if not self.owned:
                for ref in running:
                    try:
                        ray.cancel(ref, force=True)
                    except Exception:  # already finished or gone
                        pass


__all__ = ["FIRST", "FLOOR", "INSTALL", "TARGET", "RayError", "RaySession", "task_size"]
