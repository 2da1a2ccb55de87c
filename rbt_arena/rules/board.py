"""A board: its cells and lines, and the rule of one move on bit masks.

:meth:`Geometry.place` is the rule (an occupied cell loses, k in a row wins, a full board
draws) on one pair of masks, :meth:`Geometry.place_many` the same rule on arrays of them, and
:func:`rbt_arena.rules.kernels.place` the same rule for compiled kernels; ``tests/test_game.py``
and ``tests/test_kernels.py`` check that the three agree. Cells are numbered row-major from the
top left, ``r * cols + c``; a mask holds one bit per cell: a Python ``int`` here, a
:data:`MASK` (``uint64``) in arrays and kernels, wide enough for the 64 cells of an 8x8 board.

    >>> geometry(3, 3, 3).place(0b011, 0b11000, 2)
    (7, <Reason.WIN: 'win'>)
"""

from __future__ import annotations

from collections.abc import Iterable
from functools import cache
from typing import Any

from rbt_arena.rules.enums import Reason


class Geometry:
    """A board's cells and lines, shared by every game on it (see :func:`geometry`)."""

    def __init__(self, rows: int, cols: int, k: int) -> None:
        self.rows, self.cols, self.k = rows, cols, k
        self.cells = rows * cols
        self.full = (1 << self.cells) - 1
        lines = []
        for r in range(rows):
            for c in range(cols):
                for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
                    end_r, end_c = r + dr * (k - 1), c + dc * (k - 1)
                    if 0 <= end_r < rows and 0 <= end_c < cols:
                        lines.append(sum(1 << ((r + dr * i) * cols + c + dc * i) for i in range(k)))
        self.lines = tuple(sorted(lines))
        self.lines_through = tuple(tuple(line for line in self.lines if line >> cell & 1) for cell in range(self.cells))
        # On the 3x3 board a table of every mask is quicker than testing lines (the fast runner's hot path).
        self._has_line = None if self.cells != 9 else tuple(
            any(m & line == line for line in self.lines) for m in range(512))

    def __deepcopy__(self, memo: dict) -> Geometry:
        return self  # immutable tables

    def __reduce__(self) -> tuple:
        # Unpickled (a game sent to a worker) as the process's own shared geometry, so that what
        # is cached per board (the engines' tables) is found again rather than built anew.
        return geometry, (self.rows, self.cols, self.k)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Geometry) and (self.rows, self.cols, self.k) == (other.rows, other.cols, other.k)

    def __hash__(self) -> int:
        return hash((self.rows, self.cols, self.k))

    def has_line(self, mask: int) -> bool:
        """Whether ``mask`` holds k in a row."""
        if self._has_line is not None:
            return self._has_line[mask]
        return any(mask & line == line for line in self.lines)

    def place(self, own: int, other: int, cell: int) -> tuple[int, Reason | None]:
        """The rule of one move (see :meth:`~rbt_arena.rules.game.Game.place`)."""
        bit = 1 << cell
        if (own | other) & bit:
            return own, _ILLEGAL
        own |= bit
        table = self._has_line
        if table[own] if table is not None else any(own & line == line for line in self.lines_through[cell]):
            return own, _WIN
        return own, _DRAW if own | other == self.full else None

    def place_many(self, own: Any, other: Any, cell: Any) -> tuple[Any, Any]:
        """:meth:`place` on numpy arrays of masks and cells (broadcast together): the marks
        after each move and what it does, as a code of :data:`MOVE_RESULTS` (the position tables
        of the exact engines are built with it)."""
        import numpy as np

        own, other = np.asarray(own, dtype=MASK), np.asarray(other, dtype=MASK)
        bit = np.left_shift(np.uint64(1), np.asarray(cell, dtype=MASK))
        occupied = ((own | other) & bit) != 0
        after = np.where(occupied, own, own | bit)
        if self._has_line is not None:
            table = self.__dict__.get("_has_line_array")
            if table is None:
                table = self.__dict__["_has_line_array"] = np.array(self._has_line)
            won = table[after]
        else:
            won = np.zeros(after.shape, dtype=bool)
            for line in self.lines:
                won |= (after & np.uint64(line)) == np.uint64(line)
        full = (after | other) == np.uint64(self.full)
        code = np.where(occupied, ILLEGAL_CODE, np.where(won, WIN_CODE, np.where(full, DRAW_CODE, GOES_ON_CODE)))
        return after, code

    def cells_of(self, mask: int) -> list[int]:
        """The cells set in ``mask``, in increasing order."""
        return [c for c in range(self.cells) if mask >> c & 1]


MASK = "uint64"
"""The numpy dtype of bit masks in arrays and kernels: unsigned, so that cell 63 (an 8x8 board's
last) is a bit like any other, and a Python ``int`` mask converts to it as it is."""
_WIN, _DRAW, _ILLEGAL = Reason.WIN, Reason.DRAW, Reason.ILLEGAL
MOVE_RESULTS: tuple[Reason | None, ...] = (None, Reason.WIN, Reason.DRAW, Reason.ILLEGAL)
"""What a move does, by code (:meth:`Geometry.place_many`): the game goes on, the mover wins, the
board is full, the cell was occupied."""
GOES_ON_CODE, WIN_CODE, DRAW_CODE, ILLEGAL_CODE = range(4)
MOVER_RETURN = {Reason.WIN: 1.0, Reason.DRAW: 0.0, Reason.ILLEGAL: -1.0}
"""The mover's return when its move ends the game: a line wins, a full board draws, an occupied
cell loses at once."""


@cache
def geometry(rows: int = 3, cols: int = 3, k: int = 3) -> Geometry:
    """The shared :class:`Geometry` of a board."""
    return Geometry(rows, cols, k)


@cache
def placements(rows: int, cols: int, window: tuple[int, int], rotate: bool) -> tuple[tuple[int, ...], ...]:
    def rectangles(h: int, w: int) -> list[tuple[int, ...]]:
        spots = [(top, left) for top in range(rows - h + 1) for left in range(cols - w + 1)]
        if h == 0 or w == 0:  # a window that shows nothing still has its number of placements
            return [()] * len(spots)
        return [tuple((top + r) * cols + left + c for r in range(h) for c in range(w)) for top, left in spots]

    h, w = window
    found = rectangles(h, w)
    if rotate and h != w:
        found += rectangles(w, h)
    return tuple(found)


def mask_of(cells: Iterable[int]) -> int:
    """The mask of ``cells``."""
    mask = 0
    for c in cells:
        mask |= 1 << c
    return mask

