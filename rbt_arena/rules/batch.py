"""Many games at once: the rules of :class:`~rbt_arena.rules.game.State` over numpy arrays.

:class:`Games` holds ``n`` games of one :class:`~rbt_arena.rules.game.Game` of the paper's
observation model (random windows, one blind seat), any board, window, rotation and move order.
Each game is a row: the seats' marks as bit masks, the window of this turn and what it showed,
the moves and windows so far, and the outcome. Two calls drive the games named by an index
array, as :meth:`State.sense` and :meth:`State.move` drive one:

    >>> games = Games(Game(), seeds=[0, 1, 2])
    >>> games.sense(games.blind_to_sense())        # each game's window, from its chance stream
    >>> games.move(np.arange(3), np.array([4, 4, 4]))
    >>> games.state(0).to_text(), games.outcome.tolist()
    ('w4,5,7,8 4', [0, 0, 0])

The window before the blind seat's ``t``-th turn is word ``t`` of the game's chance stream
(:mod:`rbt_arena.rules.streams`), as :func:`bots.play_game` and the env draw it, so game ``i``
here is the game of seed ``seeds[i]`` there. The move rule is
:meth:`~rbt_arena.rules.game.Geometry.place_many`, the one array form of
:meth:`~rbt_arena.rules.game.Geometry.place`; ``tests/test_batch.py`` plays random move orders on
every board and window through both and compares them game by game. With ``compiled=True``
(where numba is installed) the two steps run as the loops of
:mod:`rbt_arena.rules.batch_kernels`, tested to give the same arrays.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rbt_arena import jit
from rbt_arena.errors import IllegalAction, InvalidGame
from rbt_arena.rules.game import (
    BLIND,
    DRAW_CODE,
    GOES_ON_CODE,
    ILLEGAL_CODE,
    MASK,
    SIGHTED,
    WIN_CODE,
    Game,
    Outcome,
    Reason,
    State,
)
from rbt_arena.rules.streams import below_at, chance_keys

OUTCOMES: tuple[Outcome | None, ...] = (None, *Outcome)
"""Outcome codes: ``OUTCOMES[code]`` (code 0: the game goes on)."""
CODE = {o: i for i, o in enumerate(OUTCOMES)}
RETURNS = {seat: np.array([0.0 if o is None else float(o.returns(seat)) for o in OUTCOMES])
           for seat in (BLIND, SIGHTED)}
"""Each seat's final reward by outcome code: ``RETURNS[seat][games.outcome]``."""


class Games:
    """``n`` games of ``game`` (the paper's model) as arrays; see the module docstring.

    Arrays, one entry per game, named as :class:`State`'s attributes: ``blind``, ``sighted`` (marks,
    as :data:`~rbt_arena.rules.board.MASK`), ``needs_window``, ``placement`` (the last window shown,
    -1 before the first), ``visible`` (the sighted marks it showed), ``seen`` (every sighted mark
    shown so far), ``plies`` (moves made), ``turns`` (windows shown), ``outcome`` (a code of
    :data:`OUTCOMES`), ``moves`` (``n x cells``, -1 past the last), ``windows`` (``n x turns``:
    placement numbers) and ``shown`` (``n x turns``: what each window showed), -1 and 0 past the
    last.
    """

    def __init__(self, game: Game, seeds: Sequence[int] | np.ndarray | None = None, n: int | None = None,
                 compiled: bool | None = None) -> None:
        if not game.paper_model:
            raise InvalidGame("the batched engine plays the paper's model (random windows, one blind seat); "
                              f"{game.describe()} is played game by game")
        self.game = game
        self.compiled = jit.AVAILABLE if compiled is None else compiled and jit.AVAILABLE
        """Whether the steps run as compiled loops (:mod:`rbt_arena.rules.batch_kernels`)."""
        if self.compiled:  # imported here: numba's import costs a command's start-up 0.4 s
            from rbt_arena.rules import batch_kernels
            from rbt_arena.rules.kernels import board_arrays

            self._kernels, self._board = batch_kernels, board_arrays(game.geometry)
        geo = game.geometry
        self.cells = geo.cells
        self.masks = np.array(game.placement_masks, dtype=MASK)
        self.count = len(game.placements)
        self.max_turns = (geo.cells + 1) // 2 if game.blind_first else geo.cells // 2
        self.blind_parity = 0 if game.blind_first else 1  # plies % 2 of the blind seat's moves
        size = len(seeds) if seeds is not None else int(n or 0)
        self.n = size
        self.blind, self.sighted, self.visible, self.seen = (np.zeros(size, dtype=MASK) for _ in range(4))
        self.placement = np.full(size, -1, dtype=np.int64)
        self.needs_window = np.zeros(size, dtype=bool)
        self.plies, self.turns = np.zeros(size, dtype=np.int64), np.zeros(size, dtype=np.int64)
        self.outcome = np.zeros(size, dtype=np.int8)
        self.moves = np.full((size, geo.cells), -1, dtype=np.int8)
        self.windows = np.full((size, max(self.max_turns, 1)), -1, dtype=np.int8)
        self.shown = np.zeros((size, max(self.max_turns, 1)), dtype=MASK)
        self.keys = np.zeros(size, dtype=np.uint64)
        if seeds is not None:  # the arrays are those of new games already
            self.keys[:] = chance_keys(seeds)
            self.needs_window[:] = game.blind_first

    def reset(self, index: np.ndarray, seeds: Sequence[int] | np.ndarray) -> None:
        """Start new games of seeds ``seeds`` in rows ``index``."""
        for array in (self.blind, self.sighted, self.visible, self.seen, self.plies, self.turns, self.outcome):
            array[index] = 0
        self.placement[index] = -1
        self.needs_window[index] = self.game.blind_first
        self.moves[index] = -1
        self.windows[index] = -1
        self.shown[index] = 0
        self.keys[index] = chance_keys(seeds)

    # --- whose turn ----------------------------------------------------------------------

    def active(self) -> np.ndarray:
        """The rows whose game goes on."""
        return np.flatnonzero(self.outcome == 0)

    def blind_to_move(self, index: np.ndarray) -> np.ndarray:
        """Which of the games ``index`` (going on) have the blind seat to move."""
        return self.plies[index] % 2 == self.blind_parity

    def blind_to_sense(self) -> np.ndarray:
        """The rows whose blind seat is to move and has not been shown this turn's window."""
        return np.flatnonzero(self.needs_window & (self.outcome == 0))

    # --- the two steps -------------------------------------------------------------------

    def sense(self, index: np.ndarray) -> None:
        """Show the blind seat of each game ``index`` its window, drawn from the game's chance
        stream (:meth:`State.sense` with the draw of that turn)."""
        if not np.all(self.needs_window[index] & (self.outcome[index] == 0)):
            raise IllegalAction("no window is due in some of these games")
        if self.compiled:
            self._kernels.sense(index, self.keys, self.count, self.masks, self.sighted, self.placement, self.visible,
                          self.seen, self.turns, self.windows, self.shown, self.needs_window)
            return
        p = below_at(self.keys[index], self.turns[index], self.count)
        visible = self.sighted[index] & self.masks[p]
        self.placement[index], self.visible[index] = p, visible
        self.windows[index, self.turns[index]], self.shown[index, self.turns[index]] = p, visible
        self.turns[index] += 1
        self.seen[index] |= visible
        self.needs_window[index] = False

    def move(self, index: np.ndarray, cells: np.ndarray) -> None:
        """The seat to move in each game ``index`` plays ``cells`` (:meth:`State.move`)."""
        if not len(index):
            return
        cells = np.asarray(cells, dtype=np.int64)
        if (np.any(self.outcome[index] | self.needs_window[index]) or cells.min() < 0 or cells.max() >= self.cells):
            raise IllegalAction(f"a move is a cell 0..{self.cells - 1} of a game going on, after its window")
        if self.compiled:
            board = self._board
            self._kernels.move(index, cells, self.blind, self.sighted, self.plies, self.blind_parity, self.moves,
                         self.outcome, self.needs_window, _OUTCOME_OF, board.full, board.through_start,
                         board.through_lines)
            return
        plies = self.plies[index]
        blind = plies % 2 == self.blind_parity
        movers = (self.blind, self.sighted)
        if blind.all() or not blind.any():  # one seat moves in every game (a runner's ply)
            own, other = movers if blind[0] else movers[::-1]
            after, code = self.game.geometry.place_many(own[index], other[index], cells)
            own[index] = after
        else:
            own_now = np.where(blind, self.blind[index], self.sighted[index])
            after, code = self.game.geometry.place_many(own_now, np.where(blind, self.sighted[index],
                                                                          self.blind[index]), cells)
            self.blind[index] = np.where(blind, after, self.blind[index])
            self.sighted[index] = np.where(blind, self.sighted[index], after)
        self.moves[index, plies] = cells
        self.plies[index] = plies + 1
        outcome = _OUTCOME_OF[blind.view(np.int8), code]
        self.outcome[index] = outcome
        self.needs_window[index] = ~blind & (outcome == 0)

    def forfeit(self, index: np.ndarray, blind: np.ndarray) -> None:
        """The blind seat (``blind`` True) or the sighted seat of each game ``index`` forfeits."""
        self.outcome[index] = np.where(blind, CODE[Outcome.BLIND_FORFEITS], CODE[Outcome.SIGHTED_FORFEITS])
        self.needs_window[index] = False

    # --- reading games back --------------------------------------------------------------

    def outcomes(self) -> list[Outcome | None]:
        return [OUTCOMES[c] for c in self.outcome.tolist()]

    def state(self, i: int) -> State:
        """Game ``i`` as a :class:`State` (replayed from its moves and windows)."""
        game = self.game
        moves = self.moves[i, :self.plies[i]].tolist()
        windows = [game.placements[p] for p in self.windows[i, :self.turns[i]].tolist()]
        state = State.replay(game, moves, windows)
        if self.outcome[i] and state.outcome is None:  # a forfeit
            state.forfeit(BLIND if OUTCOMES[self.outcome[i]] is Outcome.BLIND_FORFEITS else SIGHTED)
        return state

    def states(self) -> list[State]:
        return [self.state(i) for i in range(self.n)]


def _outcome_table() -> np.ndarray:
    """``[mover is blind, move code]`` -> outcome code."""
    table = np.zeros((2, 4), dtype=np.int8)
    reasons = {WIN_CODE: Reason.WIN, DRAW_CODE: Reason.DRAW, ILLEGAL_CODE: Reason.ILLEGAL}
    for is_blind, mover in ((0, SIGHTED), (1, BLIND)):
        table[is_blind, GOES_ON_CODE] = 0
        for code, reason in reasons.items():
            table[is_blind, code] = CODE[Outcome.after_move(mover, reason)]
    return table


_OUTCOME_OF = _outcome_table()

__all__ = ["CODE", "OUTCOMES", "RETURNS", "Games"]
