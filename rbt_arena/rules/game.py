"""The game model of Reconnaissance Blind TicTacToe: the one place where the rules live.

A :class:`Game` is the settings of a game (board, k in a row, window, rotation, move order) as
one validated, hashable value; a :class:`State` is a game in progress, driven by two calls:
:meth:`State.sense` (the chance event that shows the blind seat a window) and
:meth:`State.move`. :meth:`Game.place` is the rule of a single move as a pure function on bit
masks, which the state, the fast runner and the position tables of the exact engines all use.

    >>> state = Game(window=(2, 2)).new_state()
    >>> state.sense(0); state.move(4); state.move(0)
    >>> state.board_text()
    'O...X....'

Cells are numbered row-major from the top left, ``r * cols + c``. A mask holds one bit per
cell. The first mover plays X. The rules, with examples, are in ``docs/rules.md``.

The model lives in rooms, and this module gathers them, so ``from rbt_arena.rules.game import
...`` reaches all of it: :mod:`~rbt_arena.rules.enums` (seats, reasons, sensing, outcomes),
:mod:`~rbt_arena.rules.board` (:class:`Geometry` and the rule of a move),
:mod:`~rbt_arena.rules.settings` (what :class:`Game` holds), :mod:`~rbt_arena.rules.state`
(:class:`State`) and :mod:`~rbt_arena.rules.history` (a game's history as text and as the blind
seat's observations).
"""

from __future__ import annotations

from rbt_arena.rules.board import (
    DRAW_CODE,
    GOES_ON_CODE,
    ILLEGAL_CODE,
    MASK,
    MOVE_RESULTS,
    MOVER_RETURN,
    WIN_CODE,
    Geometry,
    geometry,
    mask_of,
    placements,
)
from rbt_arena.rules.enums import (
    AGENTS,
    BLIND,
    BOTH_BLIND_AGENTS,
    MARKS,
    SEATS,
    SIGHTED,
    Outcome,
    Reason,
    Seat,
    Sensing,
)
from rbt_arena.rules.history import blind_history, windows_of
from rbt_arena.rules.settings import BOARD_SIZES, SETTINGS, Settings, parse_size, size_text
from rbt_arena.rules.state import State, replay


class Game(Settings):
    """The settings of a game (every field and method of :class:`~rbt_arena.rules.settings.Settings`:
    window, rotation, move order, board, sensing) and the start of its states.

        >>> game = Game(window="3x2", rotate=True)
        >>> game.new_state().to_move, game.describe()
        (<Seat.BLIND: 'blind'>, 'window 3x2 rotate')
    """

    def new_state(self) -> State:
        """The state of the game before its first step."""
        return State(self)

__all__ = [
    "AGENTS", "BLIND", "BOARD_SIZES", "BOTH_BLIND_AGENTS", "DRAW_CODE", "GOES_ON_CODE", "ILLEGAL_CODE",
    "MARKS", "MASK", "MOVER_RETURN", "MOVE_RESULTS", "SEATS", "SETTINGS", "SIGHTED", "WIN_CODE", "Game", "Geometry",
    "Outcome", "Reason", "Seat", "Sensing", "Settings", "State", "blind_history", "geometry", "mask_of", "parse_size",
    "placements", "replay", "size_text", "windows_of",
]
