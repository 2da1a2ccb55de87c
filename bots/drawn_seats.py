"""The fast runner's drawn seats: a blind PolicyBot whose information states are drawn from its
generator (a particle belief) but that moves a batch of them in one call (see :mod:`bots.batch`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from bots.base import Bot, PolicyBot
from bots.play import _bot_fault, fast_playable, name_of, timed
from bots.table_seats import CHUNK, _NoRandom, _uniforms, draw_rows
from rbt_arena.policies import checked_cdf
from rbt_arena.rules.batch import Games
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import Rng


class DrawnSeat:
    """A blind PolicyBot whose information states are drawn from its generator (a sampled
    belief, so not a table bot) with a batch form of them (:meth:`bots.base.PolicyBot.batch_info`):
    each game keeps its state and its own generator, seeded as :func:`bots.play_game` seeds it,
    and a ply of every game moves them all in one call; the moves are drawn from each state's
    ``info_policy`` with the bot's stream, as ``PolicyBot.act`` draws them. ``watch(rows, states,
    cells)``, if given, sees each ply: the games' rows in the batch, their new states and moves."""

    seat = Seat.BLIND

    def __init__(self, bot: PolicyBot, game: Game, watch: Callable[[np.ndarray, list, np.ndarray], None] | None = None
                 ) -> None:
        self.bot, self.game, self.watch = bot, game, watch
        self.name = name_of(bot)
        self.cells = game.geometry.cells
        bot.reset(Seat.BLIND, _NoRandom(), game)  # type: ignore[arg-type]
        batch = bot.batch_info()
        if batch is None:
            raise ValueError(f"{self.name} has no batch form of its information states (batch_info)")
        self.next_states = batch
        self.seconds, self.moves = 0.0, 0  # the bot's time in its calls, and the moves it made
        self.chunk = min(CHUNK, max(1, int(getattr(bot, "batch_games", CHUNK))))
        """Games per batch: the bot's ``batch_games`` if it says (a belief of many particles
        fills memory sooner), else :data:`CHUNK`."""
        self.states: list[Any] = []

    @staticmethod
    def of(bot: Bot, game: Game, move_timeout: float | None = None) -> DrawnSeat | None:
        """The bot's drawn seat for ``game``; None if it has no batch form there, or if its moves
        must be timed one by one (a ``move_timeout`` on a bot the runners time)."""
        if not (isinstance(bot, PolicyBot) and type(bot).act is PolicyBot.act and type(bot).game_over is Bot.game_over
                and game.paper_model and not fast_playable(bot, game)) or (move_timeout is not None and timed(bot)):
            return None
        try:
            return DrawnSeat(bot, game)
        except Exception:
            return None  # play_game records the forfeit

    def begin(self, keys: np.ndarray, move_timeout: float | None = None) -> None:
        """A new batch of games, the bot's stream key in each (a drawn seat is never timed move by
        move: :meth:`of` leaves a timed bot to the game-by-game runner)."""
        self.keys = keys
        self.rngs = [Rng(k) for k in keys.tolist()]
        self.states = [self.bot.info_start()] * len(keys)
        self.last: list[int | None] = [None] * len(keys)

    def moves_in(self, games: Games, part: np.ndarray) -> tuple[np.ndarray, dict[int, str]]:
        """The seat's moves in the games ``part`` (:meth:`play`); a bot fault plays the batch
        again game by game, so no move fails here."""
        return self.play(games, part, self.keys), {}

    def play(self, games: Games, part: np.ndarray, keys: np.ndarray) -> np.ndarray:
        """The moves in the games ``part`` (the bot to move in each), after showing their windows."""
        games.sense(part)
        u = _uniforms(keys[part], games.turns[part] - 1, games.compiled)
        rows = part.tolist()
        observations = [self._observation(games, g) for g in rows]
        start = time.perf_counter()
        try:
            new = self.next_states([self.states[g] for g in rows], [self.last[g] for g in rows], observations,
                                   [self.rngs[g] for g in rows])
            cdfs = np.array([checked_cdf(self.bot.info_policy(s), self.cells, self.name, s) for s in new])
        except BaseException as exc:
            if not _bot_fault(exc):
                raise
            raise _GameByGame from exc
        self.seconds += time.perf_counter() - start
        self.moves += len(rows)
        cells = draw_rows(cdfs.reshape(len(rows), self.cells), np.arange(len(rows)), u, games.compiled)
        for g, state, cell in zip(rows, new, cells.tolist()):
            self.states[g], self.last[g] = state, cell
        if self.watch is not None:
            self.watch(part, new, cells)
        return cells

    def _observation(self, games: Games, g: int) -> tuple:
        p = int(games.placement[g])
        cells = self.game.placements[p]
        return cells, self.game.shown(int(games.blind[g]) & int(games.masks[p]), int(games.visible[g]), cells)


class _GameByGame(Exception):
    """A drawn seat's batch call failed: its games are played again one by one, where the fault
    is the game's own (the same games, the same records as :func:`bots.play_game`)."""


__all__ = ["DrawnSeat"]
