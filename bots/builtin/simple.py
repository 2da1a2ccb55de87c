"""The two bots that need no belief: ``random`` and ``minimax``, on every board."""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from typing import Any

import numpy as np

from bots.base import PolicyBot, known_board, known_image, next_known, position, uniform_over
from rbt_arena import jit
from rbt_arena.fully_observable import minimax
from rbt_arena.fully_observable.engine import best_moves
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.fully_observable.search import MINIMAX_DEPTH
from rbt_arena.policies import checked_cdf, checked_cdfs
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.kernels import bits
from rbt_arena.rules.positions import position_numbers


def _uniform_cdfs_of(free: np.ndarray, cells: int) -> np.ndarray:
    allowed = bits(free, cells)
    return np.cumsum(allowed * (1.0 / np.maximum(allowed.sum(axis=1), 1))[:, None], axis=1)


@cache
def _uniform_cdfs(cells: int) -> np.ndarray:
    """Row ``m``: the uniform cdf over the cells of mask ``m`` (boards of up to 12 cells)."""
    return _uniform_cdfs_of(np.arange(1 << cells), cells)


class KnownRows:
    """The batch form of a bot whose move depends only on the board it knows (see
    :meth:`bots.base.PolicyBot.batch_policy`) in one seat: a table of move cdfs that grows by one
    row per known board the first time a batch meets it, each row what the bot's own
    ``info_policy`` (blind) or ``policy`` (sighted) gives, through :func:`checked_cdf`, as the fast
    runner's tables take it. A known board is looked up by its base-3 number (own mark 1, the
    other's 2), so boards of up to 12 cells.

        >>> import bots
        >>> from rbt_arena.rules.game import Game, Seat
        >>> bot = bots.load("minimax"); bot.reset(Seat.BLIND, None, Game())
        >>> table, rows = KnownRows(bot, Seat.BLIND)(np.array([0b10000]), np.array([0b1]))
        >>> table[rows[0]].tolist() == np.cumsum(bot.info_policy((0b10000, 0b1))).tolist()
        True
    """

    def __init__(self, bot: PolicyBot, seat: Seat,
                 many: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> None:
        self.bot, self.seat, self.game, self.many = bot, seat, bot.game, many
        cells = self.cells = bot.game.geometry.cells
        self.name = bot.spec or type(bot).__name__
        masks = np.arange(1 << cells)
        self.base3 = ((masks[:, None] >> np.arange(cells) & 1) * 3 ** np.arange(cells)).sum(axis=1)
        self.rows = np.full(3**cells, -1, dtype=np.int64)  # known board's number -> its row
        self.table = np.zeros((0, cells))

    def __call__(self, own: np.ndarray, known: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        codes = self.base3[own] + 2 * self.base3[known]
        new, first = np.unique(codes[self.rows[codes] < 0], return_index=True)
        if len(new):
            at = np.flatnonzero(self.rows[codes] < 0)[first]
            if self.many is not None:  # the bot's own rows of many boards at once: the same floats
                wheres = [(int(own[i]), int(known[i])) for i in at]
                cdfs = checked_cdfs(self.many(own[at], known[at]), self.cells, self.name, wheres)
            else:
                cdfs = [self._cdf(int(own[i]), int(known[i])) for i in at]
            self.rows[new] = len(self.table) + np.arange(len(new))
            self.table = np.concatenate([self.table, np.array(cdfs, dtype=np.float64)])
        return self.table, self.rows[codes]

    def _cdf(self, own: int, known: int) -> list[float]:
        if self.seat is Seat.BLIND:
            return checked_cdf(self.bot.info_policy((own, known)), self.cells, self.name, (own, known))
        board = self.game.shown(known, own, range(self.cells))
        return checked_cdf(self.bot.policy(board), self.cells, self.name, board)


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
        return next_known(own, seen, action, obs, self.game, self.seat)

    def blind_policy(self, history: Any) -> np.ndarray:
        return self.info_policy(known_board(history, self.game, self.seat))


class RandomBot(KnownBoardBot):
    """Uniform over its action mask, in either seat, on any board."""

    symmetric = True

    def info_policy(self, state: Any) -> np.ndarray:
        own, seen = state
        geometry = self.game.geometry
        return uniform_over(geometry.cells_of(geometry.full & ~(own | seen)), geometry.cells)

    def batch_policy(self) -> Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None:
        if any(getattr(type(self), name) is not getattr(RandomBot, name)
               for name in ("info_start", "info_next", "info_policy", "policy")):
            return None  # a subclass that plays otherwise
        return self._uniform_rows

    def _uniform_rows(self, own: np.ndarray, known: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The cdfs of the uniform moves over the cells not known to be occupied (as
        :func:`uniform_over` and ``np.cumsum`` give them): rows of a table of every free-cell
        mask on boards of up to 12 cells, else one row per game."""
        geometry = self.game.geometry
        free = geometry.full & ~(own | known)
        if geometry.cells <= 12:
            return _uniform_cdfs(geometry.cells), free
        return _uniform_cdfs_of(free, geometry.cells), np.arange(len(free))

    def prepare(self, game: Game) -> None:
        if game.is_classic:
            policy_table("uniform")  # built once, before tournament workers fork

    def policy(self, board: str) -> np.ndarray:
        if len(board) == 9:  # the 3x3 table: one look-up (and the same numbers)
            return policy_table("uniform")[position(board)].copy()
        return uniform_over([c for c, ch in enumerate(board) if ch == "."], len(board))


class MinimaxBot(KnownBoardBot):
    """Perfect play on the board it knows, uniform among equally good moves.

    Sighted: perfect play on the true board (quicker wins, slower losses); this is also the
    ``minimax`` opponent model. Blind: the same search on its known board, unknown cells taken as
    empty — the naive baseline that ignores hidden information. Perfect play is exact on boards of
    up to 16 cells (4x4: :mod:`rbt_arena.fully_observable.retrograde`); beyond, it is negamax
    ``depth`` plies deep (:mod:`rbt_arena.fully_observable.search`, default 3).

        >>> import bots
        >>> bot = bots.load("minimax:depth=4")
    """

    symmetric = True

    def __init__(self, depth: int = MINIMAX_DEPTH) -> None:
        if not isinstance(depth, int) or isinstance(depth, bool) or depth < 1:
            raise ValueError(f"depth is a whole number of plies of at least 1, got {depth!r}")
        self.depth = depth

    def check(self, game: Game) -> None:
        if not game.is_classic:
            jit.require(f"the minimax bot on the {game.rows}x{game.cols} board")

    def prepare(self, game: Game) -> None:
        if game.is_classic:
            policy_table("minimax")  # the search of every legal position, built before workers fork
        else:
            self.check(game)
            best_moves(game.geometry, 0, 0, 1)  # the exact tables, or the compiled search

    def batch_policy(self) -> Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]] | None:
        if any(getattr(type(self), name) is not getattr(MinimaxBot, name)
               for name in ("info_start", "info_next", "info_policy", "policy")) or self.game.geometry.cells > 12:
            return None  # a subclass that plays otherwise, or too many boards to number
        return KnownRows(self, self.seat, self._known_policies if self.game.is_classic else None)

    def _known_policies(self, own: np.ndarray, known: np.ndarray) -> np.ndarray:
        """On the 3x3 board, :meth:`info_policy` (blind: own marks, seen ones) or :meth:`policy`
        (sighted: own marks, the blind seat's) of many boards at once, the same floats."""
        if self.seat is Seat.SIGHTED:  # policy(board) is the minimax table's row of the position
            x, o = (known, own) if self.game.mark(Seat.BLIND) == "X" else (own, known)
            return policy_table("minimax")[position_numbers(x, o)]
        row = minimax.scores()[own, known]
        best = row == row.max(axis=1, keepdims=True)
        if (row.max(axis=1) == minimax.OCCUPIED).any():
            raise ValueError("a known board with no empty cell")  # as minimax.best_moves
        return np.where(best, 1.0 / best.sum(axis=1, keepdims=True), 0.0)  # uniform_over(best_moves)

    def info_policy(self, state: Any) -> np.ndarray:
        if self.game.is_classic:
            return uniform_over(minimax.best_moves(*state))
        own, seen = state
        geometry = self.game.geometry
        return uniform_over(best_moves(geometry, own, seen, self.depth), geometry.cells)

    def policy(self, board: str) -> np.ndarray:
        if len(board) == 9:
            return policy_table("minimax")[position(board)].copy()
        own, other = self.game.mark(Seat.SIGHTED), self.game.mark(Seat.BLIND)
        mine = sum(1 << c for c, ch in enumerate(board) if ch == own)
        theirs = sum(1 << c for c, ch in enumerate(board) if ch == other)
        return uniform_over(best_moves(self.game.geometry, mine, theirs, self.depth), len(board))
