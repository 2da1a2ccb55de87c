"""The move rule of :meth:`rbt_arena.rules.game.Geometry.place`, as arrays and compiled kernels:
what the engines beyond the 3x3 board compute on.

A board's :class:`BoardArrays` are its line masks and, for each cell, the lines through it (in
CSR form); :func:`place` is ``Geometry.place`` for a kernel (codes of
:data:`~rbt_arena.rules.game.MOVE_RESULTS`), and ``tests/test_scale_engine.py`` checks the two agree
on random positions of every board. Masks are :data:`~rbt_arena.rules.board.MASK`
(``uint64``, 64 cells at most); a kernel keeps every mask operand unsigned (numba types
``uint64 | int64`` as ``int64``), so pass masks as ``np.uint64``.

    >>> from rbt_arena.rules.game import geometry
    >>> arrays = board_arrays(geometry(4, 4, 3))
    >>> own, other = np.uint64(0b011), np.uint64(0)
    >>> int(place(own, other, 2, arrays.full, arrays.through_start, arrays.through_lines)[1])  # three in a row
    1
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np

from rbt_arena.jit import njit
from rbt_arena.rules.board import DRAW_CODE, GOES_ON_CODE, ILLEGAL_CODE, MASK, MOVE_RESULTS, MOVER_RETURN, WIN_CODE

if TYPE_CHECKING:
    from rbt_arena.rules.board import Geometry

ENDS = np.array([0.0 if r is None else MOVER_RETURN[r] for r in MOVE_RESULTS])
""":data:`~rbt_arena.rules.game.MOVER_RETURN` by the result code of a move that ends the game
(:data:`~rbt_arena.rules.game.MOVE_RESULTS`), for the kernels."""
ENDS.flags.writeable = False


@dataclass(frozen=True, eq=False)
class BoardArrays:
    """A board's cells, full mask, line masks and the lines through each cell (``through_lines``
    from ``through_start[c]`` to ``through_start[c + 1]``)."""

    cells: int
    full: np.uint64
    lines: np.ndarray
    through_start: np.ndarray
    through_lines: np.ndarray


@cache
def board_arrays(geometry: Geometry) -> BoardArrays:
    """The :class:`BoardArrays` of a board (made once per board)."""
    through = [list(geometry.lines_through[c]) for c in range(geometry.cells)]
    start = np.zeros(geometry.cells + 1, dtype=np.int64)
    start[1:] = np.cumsum([len(t) for t in through])
    flat = np.array([line for t in through for line in t], dtype=MASK)
    arrays = BoardArrays(geometry.cells, np.uint64(geometry.full), np.array(geometry.lines, dtype=MASK), start, flat)
    for a in (arrays.lines, arrays.through_start, arrays.through_lines):
        a.flags.writeable = False
    return arrays


def bit(cells: Any) -> np.ndarray:
    """The mask of each cell of ``cells`` (an array of cell numbers), as :data:`MASK`."""
    return np.left_shift(np.uint64(1), np.asarray(cells, dtype=MASK))


def bits(masks: Any, cells: int) -> np.ndarray:
    """The 0/1 cells of each mask (Python ints or a :data:`MASK` array), as ``uint64`` of shape
    ``masks.shape + (cells,)``: ``bits(m, n)[..., c]`` is bit ``c`` of ``m``.

        >>> bits([0b101, 1 << 63], 64)[:, [0, 1, 2, 63]].tolist()
        [[1, 0, 1, 0], [0, 0, 0, 1]]
    """
    return (np.asarray(masks, dtype=MASK)[..., None] >> np.arange(cells, dtype=MASK)) & np.uint64(1)


@njit
def is_set(mask: int | np.uint64, cell: int) -> bool:
    """Whether ``cell`` is set in ``mask`` (the shift unsigned: numba would shift a mixed pair
    as signed)."""
    return (mask >> np.uint64(cell)) & np.uint64(1) != 0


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
def place(own: int, other: int, cell: int, full: np.uint64, through_start: np.ndarray,
          through_lines: np.ndarray) -> tuple[int, int]:
    """``Geometry.place``: the mover's marks after it plays ``cell`` and the move's result code."""
    bit = np.uint64(1) << np.uint64(cell)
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
        mask &= mask - np.uint64(1)
        count += 1
    return count


__all__ = ["ENDS", "MASK", "BoardArrays", "bit", "bits", "board_arrays", "completes_line", "holds_line", "is_set",
           "place", "popcount"]
