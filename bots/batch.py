"""PolicyBots played in batches: the fast runner, :func:`play_games`, on the batched engine.

    >>> import bots
    >>> recs = play_games(bots.load("random"), bots.load("random"), Game(), range(100))
    >>> recs[7].moves == bots.play_game(bots.load("random"), bots.load("random"), Game(), 7).moves
    True

A :class:`~bots.base.PolicyBot` whose information states recur (``random``, ``minimax``, the
belief bots on 3x3: see :func:`bots.play.fast_playable`) is a *table bot* here: its information
states are numbered as games meet them, and each number's move distribution is a row of a table
(a :class:`TableSeat`). A batch of games (:class:`rbt_arena.rules.batch.Games`) then moves one
ply at a time: the window from each game's chance stream, the next information state of every
game from an array look-up of ``(state, last move, window, what it showed)``, the move drawn
from its row with the ``t``-th uniform of the bot's stream, exactly as
:meth:`bots.base.PolicyBot.act` draws it. Only transitions met for the first time call the bot
(``info_next``/``info_policy``/``policy``, under the move clock).

A blind PolicyBot whose information states are drawn from its generator (a particle belief)
but that has a batch form of them (:meth:`bots.base.PolicyBot.batch_info`) is a *drawn seat*
(:class:`DrawnSeat`) against a table bot: each game keeps its own state and generator, a ply of
every game moves them all in one call, and the moves are drawn as ``PolicyBot.act`` draws them.
Any other bot, and any game outside the paper's model, is played by :func:`bots.play_game`.
"""

from __future__ import annotations

import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

from bots.base import Bot
from bots.drawn_seats import DrawnSeat, _GameByGame
from bots.play import GameRecord, collector_paused, play_game
from bots.table_seats import (
    CHUNK,
    BatchSeat,
    Clock,
    KeyIndex,
    TableSeat,
    Transitions,
    _kernels,
    draw_rows,
    seat_moves,
    unique_rows,
)
from rbt_arena import jit
from rbt_arena.rules.batch import OUTCOMES, Games
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import bot_keys, seed_words

__all__ = ["CHUNK", "BatchSeat", "Clock", "DrawnSeat", "KeyIndex", "Played", "TableSeat", "Transitions", "draw_rows",
           "play_batch", "play_games", "play_tables", "records", "seat_moves", "table_seats", "unique_rows"]

COMPILED = jit.AVAILABLE
"""Whether batches may run on the compiled kernels (:mod:`rbt_arena.rules.batch_kernels`); the
numpy path gives the same games (tests compare the two)."""
COMPILE_AT = 2_000_000
"""A run of fewer games uses numpy unless the kernels are loaded already: loading them costs
≈ 0.9 s (numba's own start), and they save 0.3–0.8 µs a game on 3x3 (benchmarks/batch_throughput.py)."""


def compiled_for(games: int) -> bool:
    """Whether a run of ``games`` games uses the compiled kernels (see :data:`COMPILE_AT`)."""
    return COMPILED and (games >= COMPILE_AT or _kernels().loaded())


@dataclass
class Played:
    """A batch of games played on tables: the engine's arrays and each forfeit's error."""

    games: Games
    errors: dict[int, str]
    seconds: float
    seeds: list[int]
    move_times: list[list[float]] | None = None
    """With a drawn seat: each game's time per ply, its share of the batch's call for that ply
    (table bots' batches time no single move)."""


def play_batch(blind: BatchSeat, sighted: BatchSeat, game: Game, seeds: Sequence[int],
               streams: tuple[str, str], move_timeout: float | None = None, compiled: bool | None = None) -> Played:
    """Play one game per seed, every ply of every game at once (see the module docstring)."""
    start = time.perf_counter()
    words = seed_words(seeds)  # once, for the three streams of each game
    games = Games(game, words, compiled=compiled_for(len(seeds)) if compiled is None else compiled)
    blind.begin(bot_keys(words, Seat.BLIND.value, streams[0]), move_timeout)
    sighted.begin(bot_keys(words, Seat.SIGHTED.value, streams[1]), move_timeout)
    errors: dict[int, str] = {}
    times: list[list[float]] | None = [[] for _ in range(games.n)] if isinstance(blind, DrawnSeat) else None
    while True:
        index = games.active()
        if not len(index):
            break
        to_blind = games.blind_to_move(index)
        for s, seat in enumerate((blind, sighted)):
            part = index[to_blind] if s == 0 else index[~to_blind]
            if not len(part):
                continue
            ply_start = time.perf_counter()
            cells, failed = seat.moves_in(games, part)
            if failed:
                errors.update(failed)
                games.forfeit(part[cells < 0], np.full(len(failed), s == 0))
            games.move(part[cells >= 0], cells[cells >= 0])
            if times is not None:
                share = (time.perf_counter() - ply_start) / len(part)
                for g in part.tolist():
                    times[g].append(share)
    return Played(games, errors, time.perf_counter() - start, list(seeds), times)


def records(played: Played, names: tuple[str, str], seeds: Sequence[int]) -> list[GameRecord]:
    """The :class:`~bots.play.GameRecord` of each game of a batch (its share of the batch's
    time as its duration)."""
    games = played.games
    places = [list(p) for p in games.game.placements]
    moves, windows = games.moves.tolist(), games.windows.tolist()
    plies, turns = games.plies.tolist(), games.turns.tolist()
    outcomes, errors = [OUTCOMES[c] for c in games.outcome.tolist()], played.errors
    each = played.seconds / max(games.n, 1)
    blind, sighted = names
    times = played.move_times
    return [GameRecord(blind, sighted, seed, moves[i][:plies[i]], [places[p][:] for p in windows[i][:turns[i]]],
                       outcomes[i], errors.get(i), each if times is None else sum(times[i]),
                       None if times is None else times[i])
            for i, seed in enumerate(seeds)]


def table_seats(blind: Bot, sighted: Bot, game: Game) -> tuple[TableSeat, TableSeat] | None:
    """Both bots as table seats for ``game``, or None if either is not a table bot there."""
    seats = TableSeat.of(blind, Seat.BLIND, game), TableSeat.of(sighted, Seat.SIGHTED, game)
    if seats[0] is None or seats[1] is None or blind is sighted:
        return None
    return seats[0], seats[1]


def play_tables(seats: tuple[TableSeat | DrawnSeat, TableSeat], game: Game, seeds: Sequence[int],
                move_timeout: float | None = None, streams: str | None = None) -> Iterator[Played]:
    """The games of ``seeds`` in batches of :data:`CHUNK`, as arrays (see :func:`play_games`)."""
    names = seats[0].name, seats[1].name
    keys = (streams or names[0], streams or names[1])
    compiled = compiled_for(len(seeds))
    chunk = seats[0].chunk if isinstance(seats[0], DrawnSeat) else CHUNK
    with collector_paused():
        for first in range(0, len(seeds), chunk):
            yield play_batch(seats[0], seats[1], game, seeds[first:first + chunk], keys, move_timeout, compiled)


def play_games(blind: Bot, sighted: Bot, game: Game, seeds: Sequence[int], move_timeout: float | None = None,
               streams: str | None = None) -> list[GameRecord]:
    """Play one game per seed: the same records as ``[play_game(blind, sighted, game, s,
    move_timeout, streams) for s in seeds]`` (durations aside), many times faster when both bots
    are table bots (see the module docstring); any other pairing is played by
    :func:`bots.play_game`, game by game."""
    seeds = list(seeds)
    seats: tuple[TableSeat | DrawnSeat, TableSeat] | None = table_seats(blind, sighted, game)
    if seats is None:
        drawn, table = DrawnSeat.of(blind, game, move_timeout), TableSeat.of(sighted, Seat.SIGHTED, game)
        seats = (drawn, table) if drawn is not None and table is not None and blind is not sighted else None
    if seats is None:
        return [play_game(blind, sighted, game, s, move_timeout, streams) for s in seeds]
    names = seats[0].name, seats[1].name
    out: list[GameRecord] = []
    first = 0
    chunks = play_tables(seats, game, seeds, move_timeout, streams)
    while first < len(seeds):
        try:
            played = next(chunks)
        except _GameByGame:  # a drawn seat's bot failed in this batch: its games one by one
            rest = seeds[first:first + cast(DrawnSeat, seats[0]).chunk]
            out += [play_game(blind, sighted, game, s, move_timeout, streams) for s in rest]
            first += len(rest)
            chunks = play_tables(seats, game, seeds[first:], move_timeout, streams)
            continue
        out += records(played, names, seeds[first:first + played.games.n])
        first += played.games.n
    return out

