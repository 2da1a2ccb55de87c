"""Perfect-play search for ordinary 3x3 tic-tac-toe, from the mover's point of view, on every pair of
masks (reachable or not).

Scores prefer quicker wins and slower losses: a move that wins with ``e`` empty cells left
scores ``1 + e``, one that fills the board without a line 0, any other the negated value of the
board it leaves to the opponent (a board's value is its best move's score).

    >>> best_moves(0b000000011, 0b000011000)   # mover has 0 and 1: complete the row at 2
    (2,)

Every board is scored at once, by retrograde analysis: a move fills a cell, so the boards with
``e`` empty cells need only the values of those with ``e − 1``.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from rbt_arena.rules.game import DRAW_CODE, WIN_CODE, geometry

OCCUPIED = -128
"""The score table's entry for a cell that is not empty."""


@lru_cache(maxsize=1)
def scores() -> np.ndarray:
    """``scores()[mine, theirs, c]``: the score of cell ``c`` for the mover holding ``mine``
    against ``theirs`` (9-bit masks, disjoint), or :data:`OCCUPIED`. Read-only."""
    table = np.full((512, 512, 9), OCCUPIED, dtype=np.int8)
    value = np.zeros((512, 512), dtype=np.int8)
    board = geometry(3, 3, 3)
    masks = np.arange(512)
    empties = 9 - np.array([bin(m).count("1") for m in range(512)])
    mine, theirs = np.nonzero((masks[:, None] & masks[None, :]) == 0)  # every disjoint pair
    left = empties[mine | theirs]
    for e in range(1, 10):
        m, t = mine[left == e], theirs[left == e]
        for c in range(9):
            free = ((m | t) >> c & 1) == 0
            mc, tc = m[free], t[free]
            after, code = board.place_many(mc, tc, c)  # the rule of a move, from the one place it lives
            score = np.where(code == WIN_CODE, e, np.where(code == DRAW_CODE, 0, -value[tc, after]))
            table[mc, tc, c] = score
        value[m, t] = table[m, t].max(axis=1)
    table.flags.writeable = False
    return table


def best_moves(mine: int, theirs: int) -> tuple[int, ...]:
    """The empty cells with the best score for the mover, in increasing order."""
    row = scores()[mine, theirs]
    top = row.max()
    if top == OCCUPIED:
        raise ValueError(f"no empty cell on the board {mine:09b}/{theirs:09b}")
    return tuple(int(c) for c in np.flatnonzero(row == top))
