"""The positions of the 3x3 board as numbered tables: the rules of :mod:`rbt_arena.game` in the
form that the exact engines (beliefs, Q-values, the solver, exact evaluation) compute on.

A position is a pair of 9-bit masks ``(x, o)``. The 5,478 legal positions (every board
reachable in play, finished ones included) are numbered breadth-first from the empty board by
playing :meth:`rbt_arena.game.Game.place`; ``CHILD``, ``RESULT``, ``OUTCOME``, ``CELLS`` and
friends are numpy tables over those numbers.

    >>> POSITIONS[INDEX[board_from_text("X...O....")]]
    (1, 16)
    >>> int(RESULT[INDEX[board_from_text("XX..OO...")], 2]) == WINS
    True
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from rbt_arena.game import MARKS, Game, Reason, parse_size

CLASSIC = Game()
_GEO = CLASSIC.geometry
EMPTY, X, O = 0, 1, 2
FULL = _GEO.full

# Status of a position (OUTCOME).
ONGOING, X_WINS, O_WINS, DRAW = 0, 1, 2, 3
# What a move does for its mover (RESULT): the game goes on, it wins, it fills the board, or the
# cell was occupied.
GOES_ON, WINS, DRAWS, ILLEGAL = 0, 1, 2, 3
_CODE_OF = {None: GOES_ON, Reason.WIN: WINS, Reason.DRAW: DRAWS, Reason.ILLEGAL: ILLEGAL}


def board_from_text(text: str) -> tuple[int, int]:
    """A 9-character board over ``.XO`` as ``(x_mask, o_mask)``.

        >>> board_from_text("X...O....")
        (1, 16)
    """
    if not isinstance(text, str) or len(text) != 9 or set(text) - set(MARKS):
        raise ValueError(f"a board is 9 characters over '.XO', got {text!r}")
    x = sum(1 << c for c, ch in enumerate(text) if ch == "X")
    o = sum(1 << c for c, ch in enumerate(text) if ch == "O")
    return x, o


def board_to_text(x: int, o: int) -> str:
    """The 9-character text form of ``(x_mask, o_mask)``."""
    return "".join("X" if x >> c & 1 else "O" if o >> c & 1 else "." for c in range(9))


def status(x: int, o: int) -> int:
    """``X_WINS``, ``O_WINS``, ``DRAW`` or ``ONGOING``."""
    if _GEO.has_line(x):
        return X_WINS
    if _GEO.has_line(o):
        return O_WINS
    return DRAW if x | o == FULL else ONGOING


def mover(x: int, o: int) -> int:
    """The mark to move: X moves first, so X is to move when the counts are equal."""
    return X if bin(x).count("1") == bin(o).count("1") else O


def _enumerate() -> tuple[list[tuple[int, int]], list[list[int]], list[list[int]]]:
    """Every position breadth-first from the empty board, with each move's child and result."""
    index = {(0, 0): 0}
    boards = [(0, 0)]
    child: list[list[int]] = []
    result: list[list[int]] = []
    at = 0
    while at < len(boards):
        x, o = boards[at]
        at += 1
        kids, codes = [-1] * 9, [ILLEGAL] * 9
        if status(x, o) == ONGOING:
            x_moves = mover(x, o) == X
            for c in range(9):
                own, other = (x, o) if x_moves else (o, x)
                after, reason = _GEO.place(own, other, c)
                codes[c] = _CODE_OF[reason]
                if reason is not Reason.ILLEGAL:
                    board = (after, o) if x_moves else (x, after)
                    if board not in index:
                        index[board] = len(boards)
                        boards.append(board)
                    kids[c] = index[board]
        child.append(kids)
        result.append(codes)
    return boards, child, result


_BOARDS, _CHILD, _RESULT = _enumerate()
POSITIONS: tuple[tuple[int, int], ...] = tuple(_BOARDS)
"""Every legal position as ``(x_mask, o_mask)``, breadth-first from the empty board (index 0)."""
N_POSITIONS = len(POSITIONS)
INDEX: dict[tuple[int, int], int] = {b: i for i, b in enumerate(POSITIONS)}
"""Position number of a legal board."""

X_MASK = np.array([x for x, _ in POSITIONS], dtype=np.int32)
O_MASK = np.array([o for _, o in POSITIONS], dtype=np.int32)
OUTCOME = np.array([status(x, o) for x, o in POSITIONS], dtype=np.int8)
"""``OUTCOME[i]``: the status of position ``i``."""
DEPTH = np.array([bin(x).count("1") + bin(o).count("1") for x, o in POSITIONS], dtype=np.int8)
"""``DEPTH[i]``: the number of marks on position ``i``."""
MOVER = np.array([mover(x, o) for x, o in POSITIONS], dtype=np.int8)
CELLS = np.array(
    [[X if x >> c & 1 else O if o >> c & 1 else EMPTY for c in range(9)] for x, o in POSITIONS],
    dtype=np.int8,
)
"""``CELLS[i, c]``: the content (EMPTY, X or O) of cell ``c`` in position ``i``."""
CHILD = np.array(_CHILD, dtype=np.int32)
"""``CHILD[i, c]``: the position after the mover of ``i`` plays ``c``; −1 if ``c`` is occupied or
``i`` is over."""
RESULT = np.array(_RESULT, dtype=np.int8)
"""``RESULT[i, c]``: what playing ``c`` does for the mover of ongoing position ``i`` (GOES_ON,
WINS, DRAWS, ILLEGAL); ILLEGAL throughout the rows of finished positions."""
EMPTY_CELLS = CELLS == EMPTY
"""``EMPTY_CELLS[i]``: boolean mask of the empty cells of position ``i``."""
for _table in (X_MASK, O_MASK, OUTCOME, DEPTH, MOVER, CELLS, CHILD, RESULT, EMPTY_CELLS):
    _table.flags.writeable = False


def placements(window: tuple[int, int] | str, rotate: bool = False) -> tuple[tuple[int, ...], ...]:
    """The window placements of the 3x3 board (see :attr:`rbt_arena.game.Game.placements`).

        >>> placements((2, 2))
        ((0, 1, 3, 4), (1, 2, 4, 5), (3, 4, 6, 7), (4, 5, 7, 8))
    """
    return Game(parse_size(window), rotate).placements


# --- window contents as integers -----------------------------------------------------------

_POWERS = [3**k for k in range(10)]
WINDOW_CODE = np.array(_POWERS[:9], dtype=np.int64)
"""``CELLS[i][:, cells] @ WINDOW_CODE[:len(cells)]``: a window's contents as one integer."""


@lru_cache(maxsize=None)
def code_texts(n: int) -> tuple[str, ...]:
    """``code_texts(n)[code]``: the contents string over ``.XO`` of an n-cell window code."""
    return tuple("".join(MARKS[code // _POWERS[k] % 3] for k in range(n)) for code in range(3**n))


# --- symmetries ------------------------------------------------------------------------------


def _dihedral() -> tuple[tuple[int, ...], ...]:
    maps = [lambda r, c: (r, c), lambda r, c: (c, 2 - r), lambda r, c: (2 - r, 2 - c), lambda r, c: (2 - c, r),
            lambda r, c: (r, 2 - c), lambda r, c: (2 - r, c), lambda r, c: (c, r), lambda r, c: (2 - c, 2 - r)]
    return tuple(tuple(3 * f(c // 3, c % 3)[0] + f(c // 3, c % 3)[1] for c in range(9)) for f in maps)


SYMMETRIES = _dihedral()
"""The 8 symmetries of the board as cell permutations: cell ``c`` goes to ``g[c]``."""


@lru_cache(maxsize=None)
def mask_permutation(g: tuple[int, ...]) -> tuple[int, ...]:
    """``perm[mask]``: the 9-bit cell mask ``mask`` with its cells moved by ``g``."""
    return tuple(sum(1 << g[c] for c in range(9) if m >> c & 1) for m in range(512))


@lru_cache(maxsize=None)
def position_permutation(g: tuple[int, ...]) -> np.ndarray:
    """``perm[i]``: the position number of position ``i`` with its cells moved by ``g``."""
    moved = mask_permutation(g)
    perm = np.array([INDEX[(moved[x], moved[o])] for x, o in POSITIONS], dtype=np.int32)
    perm.flags.writeable = False
    return perm


def window_symmetries(game: Game) -> tuple[tuple[int, ...], ...]:
    """The board symmetries that map the game's set of window placements onto itself."""
    game.require_classic("board symmetries")
    places = {frozenset(p) for p in game.placements}
    return tuple(g for g in SYMMETRIES if {frozenset(g[c] for c in p) for p in places} == places)
