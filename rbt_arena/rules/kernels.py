"""The move rule of :meth:`rbt_arena.rules.game.Geometry.place`, as arrays and compiled kernels:
what the engines beyond the 3x3 board compute on.

A board's :class:`BoardArrays` are its line masks and, for each cell, the lines through it (in
CSR form); :func:`place` is ``Geometry.place`` for a kernel (codes of
:data:`~rbt_arena.rules.game.MOVE_RESULTS`), and ``tests/test_scale_engine.py`` checks the two agree
on random positions of every board. Masks are ``int64`` (36 cells at most).

    >>> from rbt_arena.rules.game import geometry
    >>> arrays = board_arrays(geometry(4, 4, 3))
    >>> int(place(0b011, 0, 2, arrays.full, arrays.through_start, arrays.through_lines)[1])  # three in a row
    1
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from rbt_arena.jit import njit
from rbt_arena.rules.board import DRAW_CODE, GOES_ON_CODE, ILLEGAL_CODE, MOVE_RESULTS, MOVER_RETURN, WIN_CODE, Geometry

ENDS = np.array([0.0 if r is None else MOVER_RETURN[r] for r in MOVE_RESULTS])
""":data:`~rbt_arena.rules.game.MOVER_RETURN` by the result code of a move that ends the game
(:data:`~rbt_arena.rules.game.MOVE_RESULTS`), for the kernels."""
ENDS.flags.writeable = False


@dataclass(frozen=True, eq=False)
class BoardArrays:
    """A board's cells, full mask, line masks and the lines through each cell (``through_lines``
    from ``through_start[c]`` to ``through_start[c + 1]``)."""

    cells: int
    full: int
    lines: np.ndarray
    through_start: np.ndarray
    through_lines: np.ndarray


@cache
def board_arrays(geometry: Geometry) -> BoardArrays:
    """The :class:`BoardArrays` of a board (made once per board)."""
    through = [list(geometry.lines_through[c]) for c in range(geometry.cells)]
    start = np.zeros(geometry.cells + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(t) for t in through])
    flat = np.array([line for t in through for line in t], dtype=np.int64)
    arrays = BoardArrays(geometry.cells, geometry.full, np.array(geometry.lines, dtype=np.int64), start, flat)
    for a in (arrays.lines, arrays.through_start, arrays.through_lines):
        a.flags.writeable = False
    return arrays


@njit
def completes_line(mask: int, cell: int, through_start: np.ndarray, through_lines: np.ndarray) -> bool:
    """Whether ``mask`` holds a whole line through ``cell``."""
    for i in range(through_start[cell], through_start[cell + 1]):
        line = through_lines[i]
        if mask & line == line:
            return True
    return False


@njit
def holds_line(mask: int, lines: np.ndarray) -> bool:
    """Whether ``mask`` holds any whole line."""
    for i in range(lines.shape[0]):
        if mask & lines[i] == lines[i]:
            return True
    return False


@njit
def place(own: int, other: int, cell: int, full: int, through_start: np.ndarray,
          through_lines: np.ndarray) -> tuple[int, int]:
    """``Geometry.place``: the mover's marks after it plays ``cell`` and the move's result code."""
    bit = np.int64(1) << cell
    if (own | other) & bit:
        return own, ILLEGAL_CODE
    own = own | bit
    if completes_line(own, cell, through_start, through_lines):
        return own, WIN_CODE
    if own | other == full:
        return own, DRAW_CODE
    return own, GOES_ON_CODE


@njit
def popcount(mask: int) -> int:
    """The number of cells set in ``mask``."""
    count = 0
    while mask:
        mask &= mask - 1
        count += 1
    return count


__all__ = ["ENDS", "BoardArrays", "board_arrays", "completes_line", "holds_line", "place", "popcount"]
