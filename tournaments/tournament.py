"""Run a tournament: play the games its store lacks and return the results (the library behind
``rbt tournament``; the command line and the benchmarks call it).

    >>> run = run_tournament(TournamentConfig(bots=["random", "qmix"], games=5, db="results/doc.sqlite", jobs=1))
    >>> run.results["games"], run.played
    (10, 10)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import bots
from rbt_arena.errors import RBTError
from rbt_arena.game import Game
from tournaments import report, runner, schedule
from tournaments.config import ConfigError, TournamentConfig
from tournaments.store import Store


@dataclass(frozen=True)
class TournamentRun:
    """What :func:`run_tournament` did: the results (the ``results.json`` structure), how many
    games the store held before, how many it played, with how many workers, in how long."""

    results: dict[str, Any]
    stored: int
    played: int
    jobs: int
    seconds: float


def seats_of(specs: list[str], game: Game) -> dict[str, tuple[str, ...]]:
    """Load every bot once, before any game, so that a bad spec or a bot that cannot play the
    game is reported up front; the seats each can sit."""
    seats = {}
    for spec in specs:
        try:
            bot = bots.load(spec)
            bot.check(game)
        except RBTError:
            raise
        except Exception as exc:
            raise bots.BotLoadError(f"bot {spec!r} failed to load: {type(exc).__name__}: {exc}") from None
        seats[spec] = tuple(bot.seats)
    return seats


def run_tournament(config: TournamentConfig, on_start: Callable[[int, int, int], None] | None = None,
                   on_played: Callable[[int], None] | None = None) -> TournamentRun:
    """Play ``config``'s missing games into its store and summarize every game of it.

    ``on_start(stored, to_play, jobs)`` is called once play is about to start, ``on_played(n)``
    as each batch of ``n`` games is stored."""
    seats = seats_of(config.bots, config.game)
    pairs = schedule.pairings(config.bots, seats)
    if not pairs:
        raise ConfigError(f"no pairing: bots {config.bots} include no blind-seat bot or no sighted-seat bot")
    store = Store.open(config.db_path, config.identity())
    try:
        done = store.done()
        pending = [t for t in schedule.tasks(config.bots, seats, config.games, config.seed)
                   if (t.blind, t.sighted, t.index) not in done]
        jobs = config.jobs or runner.default_jobs()
        total = len(pairs) * config.games
        if on_start:
            on_start(total - len(pending), len(pending), jobs)
        start = time.perf_counter()
        runner.run(pending, config.game, config.move_timeout, jobs,
                   (lambda keys: on_played(len(keys))) if on_played else (lambda keys: None), store=config.db_path)
        seconds = time.perf_counter() - start
        results = report.summarize(store.games(pairs, config.games), pairs, config.describe())
    finally:
        store.close()
    return TournamentRun(results, total - len(pending), len(pending), jobs, seconds)
