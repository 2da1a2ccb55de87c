"""The two bots that need no belief: ``random`` (any board) and ``minimax`` (the 3x3 board)."""

from __future__ import annotations

from typing import Any

import numpy as np

from bots.base import PolicyBot, known_board, known_image, next_known, position, uniform_over
from rbt_arena.fully_observable import minimax
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.rules.game import Game


class KnownBoardBot(PolicyBot):
    """A blind bot whose move depends only on the board it knows: its information state is
    ``(own marks, seen opponent marks)`` as bit masks."""

    def info_image(self, state: Any, g: tuple[int, ...]) -> tuple[int, int]:
        own, seen = state
        return known_image(own, seen, g)

    def info_start(self) -> tuple[int, int]:
        return (0, 0)

    def info_next(self, state: Any, action: int | None, obs: Any) -> tuple[int, int]:
        own, seen = state
        return next_known(own, seen, action, obs, self.game)

    def blind_policy(self, history: Any) -> np.ndarray:
        return self.info_policy(known_board(history, self.game))


class RandomBot(KnownBoardBot):
    """Uniform over its action mask, in either seat, on any board."""

    symmetric = True

    def info_policy(self, state: Any) -> np.ndarray:
        own, seen = state
        geometry = self.game.geometry
        return uniform_over(geometry.cells_of(geometry.full & ~(own | seen)), geometry.cells)

    def prepare(self, game: Game) -> None:
        if game.is_classic:
            policy_table("uniform")  # built once, before tournament workers fork

    def policy(self, board: str) -> np.ndarray:
        if len(board) == 9:  # the 3x3 table: one look-up (and the same numbers)
            return policy_table("uniform")[position(board)].copy()
        return uniform_over([c for c, ch in enumerate(board) if ch == "."], len(board))


class MinimaxBot(KnownBoardBot):
    """Perfect tic-tac-toe play on the board it knows (the 3x3 board only).

    Sighted: perfect play on the true board (quicker wins, slower losses), uniform among equally
    good moves; this is also the ``minimax`` opponent model. Blind: the same search on its known
    board, unknown cells taken as empty — the naive baseline that ignores hidden information.
    """

    symmetric = True

    def check(self, game: Game) -> None:
        game.require_classic("the minimax bot")

    def prepare(self, game: Game) -> None:
        policy_table("minimax")  # the search of every legal position, built before workers fork

    def info_policy(self, state: Any) -> np.ndarray:
        return uniform_over(minimax.best_moves(*state))

    def policy(self, board: str) -> np.ndarray:
        return policy_table("minimax")[position(board)].copy()
