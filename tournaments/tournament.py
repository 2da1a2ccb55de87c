"""Run a tournament: play the games its store lacks and return the results (the library behind
``rbt tournament``; the command line and the benchmarks call it).

    >>> run = run_tournament(TournamentConfig(bots=["random", "qmix"], games=5, db="results/doc.sqlite", jobs=1))
    >>> run.results["games"], run.played
    (10, 10)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

from bots import BotLoadError
from bots.loading import check_spec
from rbt_arena.errors import RBTError, UnsupportedGame
from rbt_arena.rules.game import Game
from tournaments.config import ConfigError, TournamentConfig
from tournaments.reports import tables
from tournaments.running import runner, schedule
from tournaments.running.players import Players, Referee
from tournaments.storage.paths import check_writable_dir
from tournaments.storage.store import Store


@dataclass(frozen=True)
class TournamentRun:
    """What :func:`run_tournament` did: the results (the ``results.json`` structure), how many
    games the store held before, how many it played, with how many workers, in how long."""

    results: dict[str, Any]
    stored: int
    played: int
    jobs: int
    seconds: float


def seats_of(specs: list[str], game: Game, referee: Referee) -> dict[str, tuple[str, ...]]:
    """Make every bot once, before any game, so that a bad spec or a bot that cannot play the
    game is reported up front: the seats each can sit. An isolated bot is loaded in a process of
    its own (the tournament's process never runs its code)."""
    seats, refused = {}, []
    players = Players(replace(referee, logs=None))  # a bot that fails here says why in the error itself
    try:
        for spec in specs:
            check_spec(spec)
            try:
                bot = players.prepared(spec, "any", game)
            except UnsupportedGame as exc:  # named with every other bot that cannot play this game
                refused.append(f"{spec} ({exc})")
                continue
            except RBTError:
                raise
            except Exception as exc:
                raise BotLoadError(f"bot {spec!r} failed to load: {type(exc).__name__}: {exc}") from None
            seats[spec] = tuple(bot.seats)
            if not seats[spec]:
                raise BotLoadError(f"bot {spec!r} can sit no seat")
    finally:
        players.close()
    if refused:
        raise UnsupportedGame(f"{len(refused)} of {len(specs)} bots cannot play {game.describe()}: "
                              + "; ".join(refused))
    return seats


def referee_of(config: TournamentConfig) -> Referee:
    """How the games of ``config`` are refereed (isolated bots' logs go to ``<out>/logs``)."""
    return Referee(config.move_timeout, config.load_timeout, config.isolate, str(config.out_dir / "logs"))


def run_tournament(config: TournamentConfig, on_start: Callable[[int, int, int], None] | None = None,
                   on_played: Callable[[int], None] | None = None) -> TournamentRun:
    """Play ``config``'s missing games into its store and summarize every game of it.

    ``on_start(stored, to_play, jobs)`` is called once play is about to start, ``on_played(n)``
    as each batch of ``n`` games is stored. The output directory is checked writable first, so
    no long run ends in an error, and so is the store."""
    check_writable_dir(config.out_dir, "the output")
    Store.check(config.db_path, config.identity())  # a wrong store is refused before any bot loads
    referee = referee_of(config)
    seats = seats_of(config.bots, config.game, referee)
    pairs = schedule.pairings(config.bots, seats, config.gauntlet, config.game.both_blind)
    if not pairs:
        second = "second blind-seat" if config.game.both_blind else "sighted-seat"
        raise ConfigError(f"no pairing: bots {config.bots} include no blind-seat bot or no {second} bot")
    store = Store.open(config.db_path, config.identity())
    session = None
    try:
        pending = [schedule.Games(b, s, store.missing(b, s, config.games), config.seed) for b, s in pairs]
        to_play = sum(len(g) for g in pending)
        jobs = config.jobs or runner.default_jobs()
        if config.backend == "ray" and to_play:
            from tournaments.running.ray_backend import RaySession

            session = RaySession(config.address, config.jobs)
            jobs = session.cpus
        total = len(pairs) * config.games
        if on_start:
            on_start(total - to_play, to_play, jobs)
        start = time.perf_counter()
        done = (lambda keys: on_played(len(keys))) if on_played else (lambda keys: None)
        if session is not None:
            session.run(pending, config.game, referee, done, store=config.db_path)
        else:
            runner.run(pending, config.game, referee, jobs, done, store=config.db_path)
        seconds = time.perf_counter() - start
        results = tables.summarize(store.tallies(pairs, config.games), pairs, config.describe())
    finally:
        if session is not None:
            session.close()
        store.close()
    return TournamentRun(results, total - to_play, to_play, jobs, seconds)
