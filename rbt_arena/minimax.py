"""Perfect-play search for ordinary tic-tac-toe on any board, from the mover's point of view.

Scores prefer quicker wins and slower losses: a win with ``e`` empty cells left scores
``1 + e``, a loss ``-(1 + e)``, a draw 0.

    >>> best_moves(0b000000011, 0b000011000)   # mover has 0 and 1: complete the row at 2
    (2,)
"""

from __future__ import annotations

from functools import lru_cache

from rbt_arena.rules import FULL, IS_LINE


@lru_cache(maxsize=None)
def value(mine: int, theirs: int) -> int:
    """The score of the board for the player about to place a mark in ``mine``."""
    return max(move_scores(mine, theirs).values())


@lru_cache(maxsize=None)
def move_scores(mine: int, theirs: int) -> dict[int, int]:
    """Score of every empty cell for the mover (``mine``) against perfect replies."""
    scores = {}
    occupied = mine | theirs
    for c in range(9):
        if occupied >> c & 1:
            continue
        after = mine | 1 << c
        empty = 8 - bin(occupied).count("1")
        if IS_LINE[after]:
            scores[c] = 1 + empty
        elif (occupied | 1 << c) == FULL:
            scores[c] = 0
        else:
            scores[c] = -value(theirs, after)
    return scores


def best_moves(mine: int, theirs: int) -> tuple[int, ...]:
    """The empty cells with the best score for the mover, in increasing order."""
    scores = move_scores(mine, theirs)
    top = max(scores.values())
    return tuple(c for c, s in scores.items() if s == top)
