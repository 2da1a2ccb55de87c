"""The two bots that need no belief: ``random`` and ``minimax`` (SPEC §4)."""

from __future__ import annotations

import numpy as np

from bots.base import PolicyBot, known_board, known_image, next_known, position, uniform_over
from rbt_arena import minimax
from rbt_arena.opponents import policy_table
from rbt_arena.rules import FULL, cells_of


class KnownBoardBot(PolicyBot):
    """A blind bot whose move depends only on the board it knows: its information state is
    ``(own marks, seen opponent marks)`` as bit masks."""

    def info_image(self, state, g):
        return known_image(*state, g)

    def info_start(self):
        return (0, 0)

    def info_next(self, state, action, obs):
        return next_known(*state, action, obs, self.game)

    def blind_policy(self, history) -> np.ndarray:
        return self.info_policy(known_board(history, self.game))


class TableBot(KnownBoardBot):
    """A known-board bot whose sighted play is the opponent-model table ``TABLE``."""

    TABLE = ""

    def prepare(self, game):
        policy_table(self.TABLE)  # built once, before tournament workers fork

    def policy(self, board: str) -> np.ndarray:
        return policy_table(self.TABLE)[position(board)].copy()


class RandomBot(TableBot):
    """Uniform over its action mask, in either seat."""

    symmetric = True
    TABLE = "uniform"

    def info_policy(self, state) -> np.ndarray:
        own, seen = state
        return uniform_over(cells_of(FULL & ~(own | seen)))


class MinimaxBot(TableBot):
    """Perfect tic-tac-toe play on the board it knows.

    Sighted: perfect play on the true board (quicker wins, slower losses), uniform among equally
    good moves; this is also the ``minimax`` opponent model. Blind: the same search on its known
    board, unknown cells taken as empty — the naive baseline that ignores hidden information.
    """

    symmetric = True
    TABLE = "minimax"  # the search of every legal position, which the blind seat's search reuses

    def info_policy(self, state) -> np.ndarray:
        return uniform_over(minimax.best_moves(*state))
