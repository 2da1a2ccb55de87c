"""The rules of Reconnaissance Blind TicTacToe, as pure functions and precomputed tables.

A board is a pair of 9-bit masks ``(x, o)``; bit ``c`` is cell ``c`` (row-major, row 0 on top).
Its text form is 9 characters over ``.XO``::

    >>> board_from_text("....X....")
    (16, 0)
    >>> board_to_text(16, 0)
    '....X....'

The 5,478 legal positions (every board reachable in play, terminal ones included) are numbered
once at import; ``CHILD``, ``OUTCOME``, ``CELLS`` and friends are numpy tables over those numbers
so that beliefs, Q-values and evaluation can work on arrays instead of boards.
"""

from __future__ import annotations

import re
from functools import lru_cache

import numpy as np

EMPTY, X, O = 0, 1, 2
MARKS = ".XO"
FULL = 0x1FF
LINES = (0x007, 0x038, 0x1C0, 0x049, 0x092, 0x124, 0x111, 0x054)

# Outcome codes of a position.
ONGOING, X_WINS, O_WINS, DRAW = 0, 1, 2, 3

_IS_LINE = np.zeros(512, dtype=bool)
for _m in range(512):
    _IS_LINE[_m] = any((_m & line) == line for line in LINES)
IS_LINE: tuple[bool, ...] = tuple(bool(v) for v in _IS_LINE)
"""``IS_LINE[mask]``: the marks in ``mask`` contain three in a row."""


def board_from_text(text: str) -> tuple[int, int]:
    """Parse a 9-character board over ``.XO`` into ``(x_mask, o_mask)``.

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


def outcome(x: int, o: int) -> int:
    """``X_WINS``, ``O_WINS``, ``DRAW`` or ``ONGOING`` for a board."""
    if IS_LINE[x]:
        return X_WINS
    if IS_LINE[o]:
        return O_WINS
    if (x | o) == FULL:
        return DRAW
    return ONGOING


def play(own: int, other: int, cell: int) -> tuple[int, str | None]:
    """The mover's marks after it plays ``cell`` against ``other``'s, and how that ends the game:
    ``"illegal"`` (the cell is occupied: the mover loses), ``"win"``, ``"draw"`` or None.

    >>> play(0b011, 0b11000, 2)
    (7, 'win')
    """
    if (own | other) >> cell & 1:
        return own, "illegal"
    own |= 1 << cell
    if IS_LINE[own]:
        return own, "win"
    return own, "draw" if own | other == FULL else None


def mover(x: int, o: int) -> int:
    """The mark to move: X moves first, so X is to move when the counts are equal."""
    return X if bin(x).count("1") == bin(o).count("1") else O


def cells_of(mask: int) -> list[int]:
    """The cells set in a 9-bit mask, in increasing order."""
    return [c for c in range(9) if mask >> c & 1]


# --- the legal positions ------------------------------------------------------------------


def mask_of(cells) -> int:
    """The 9-bit mask of ``cells`` (the inverse of :func:`cells_of`)."""
    return sum(1 << c for c in cells)


def _enumerate_positions() -> list[tuple[int, int]]:
    seen = {(0, 0): None}
    frontier = [(0, 0)]
    while frontier:
        nxt = []
        for x, o in frontier:
            if outcome(x, o) != ONGOING:
                continue
            turn = mover(x, o)
            for c in range(9):
                if (x | o) >> c & 1:
                    continue
                child = (x | 1 << c, o) if turn == X else (x, o | 1 << c)
                if child not in seen:
                    seen[child] = None
                    nxt.append(child)
        frontier = nxt
    return list(seen)


POSITIONS: tuple[tuple[int, int], ...] = tuple(_enumerate_positions())
"""Every legal position as ``(x_mask, o_mask)``, breadth-first from the empty board (index 0)."""
N_POSITIONS = len(POSITIONS)
INDEX: dict[tuple[int, int], int] = {b: i for i, b in enumerate(POSITIONS)}
"""Position number of a legal board."""

X_MASK = np.array([x for x, _ in POSITIONS], dtype=np.int32)
O_MASK = np.array([o for _, o in POSITIONS], dtype=np.int32)
OUTCOME = np.array([outcome(x, o) for x, o in POSITIONS], dtype=np.int8)
DEPTH = np.array([bin(x).count("1") + bin(o).count("1") for x, o in POSITIONS], dtype=np.int8)
"""``DEPTH[i]``: the number of marks on position ``i``."""
MOVER = np.array([mover(x, o) for x, o in POSITIONS], dtype=np.int8)
CELLS = np.array(
    [[X if x >> c & 1 else O if o >> c & 1 else EMPTY for c in range(9)] for x, o in POSITIONS],
    dtype=np.int8,
)
"""``CELLS[i, c]``: the content (EMPTY, X or O) of cell ``c`` in position ``i``."""


def _children() -> np.ndarray:
    child = np.full((N_POSITIONS, 9), -1, dtype=np.int32)
    for i, (x, o) in enumerate(POSITIONS):
        if OUTCOME[i] != ONGOING:
            continue
        for c in range(9):
            if not (x | o) >> c & 1:
                child[i, c] = INDEX[(x | 1 << c, o) if MOVER[i] == X else (x, o | 1 << c)]
    return child


CHILD = _children()
"""``CHILD[i, c]``: the position after the mover of ``i`` plays ``c``; −1 if ``c`` is occupied or
``i`` is over."""

EMPTY_CELLS = CELLS == EMPTY
"""``EMPTY_CELLS[i]``: boolean mask of the empty cells of position ``i``."""


# --- sensing windows ----------------------------------------------------------------------

_WINDOW_RE = re.compile(r"^\s*(\d+)\s*[xX×]\s*(\d+)\s*$")


def parse_window(window: str | tuple[int, int] | list[int]) -> tuple[int, int]:
    """Parse ``"RxC"`` or ``(rows, cols)`` into ``(rows, cols)`` with 0 ≤ rows, cols ≤ 3.

    >>> parse_window("3x2")
    (3, 2)
    """
    if isinstance(window, str):
        m = _WINDOW_RE.match(window)
        if not m:
            raise ValueError(f"window must look like 'RxC' (for example '2x2'), got {window!r}")
        rows, cols = int(m.group(1)), int(m.group(2))
    elif isinstance(window, (tuple, list)) and len(window) == 2 and all(
        isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in window
    ):
        rows, cols = int(window[0]), int(window[1])
    else:
        raise ValueError(f"window must be 'RxC' or a (rows, cols) pair, got {window!r}")
    if not (0 <= rows <= 3 and 0 <= cols <= 3):
        raise ValueError(f"window rows and cols must each be 0..3, got {rows}x{cols}")
    return rows, cols


def _rectangles(rows: int, cols: int) -> list[tuple[int, ...]]:
    if rows == 0 or cols == 0:
        return [()] * ((4 - rows) * (4 - cols))
    return [
        tuple(3 * (top + r) + left + c for r in range(rows) for c in range(cols))
        for top in range(4 - rows)
        for left in range(4 - cols)
    ]


@lru_cache(maxsize=None)
def placements(window: tuple[int, int], rotate: bool = False) -> tuple[tuple[int, ...], ...]:
    """All placements of a window fully inside the board, each as a sorted tuple of cells.

    With ``rotate`` the (cols, rows) placements are added, once for a square window. A window with
    zero rows or columns has (4−rows)·(4−cols) empty placements.

    >>> placements((2, 2))
    ((0, 1, 3, 4), (1, 2, 4, 5), (3, 4, 6, 7), (4, 5, 7, 8))
    """
    rows, cols = parse_window(window)
    result = _rectangles(rows, cols)
    if rotate and rows != cols:
        result += _rectangles(cols, rows)
    return tuple(result)


def window_text(window: tuple[int, int]) -> str:
    """``(2, 1)`` → ``"2x1"``."""
    return f"{window[0]}x{window[1]}"


_POWERS = [3**k for k in range(10)]
WINDOW_CODE = np.array(_POWERS[:9], dtype=np.int64)
"""``CELLS[i][:, cells] @ WINDOW_CODE[:len(cells)]``: a window's contents as one integer."""


@lru_cache(maxsize=None)
def code_texts(n: int) -> tuple[str, ...]:
    """``code_texts(n)[code]``: the contents string over ``.XO`` of an n-cell window code."""
    return tuple("".join(MARKS[code // _POWERS[k] % 3] for k in range(n)) for code in range(3**n))


def _dihedral() -> tuple[tuple[int, ...], ...]:
    maps = [lambda r, c: (r, c), lambda r, c: (c, 2 - r), lambda r, c: (2 - r, 2 - c), lambda r, c: (2 - c, r),
            lambda r, c: (r, 2 - c), lambda r, c: (2 - r, c), lambda r, c: (c, r), lambda r, c: (2 - c, 2 - r)]
    return tuple(tuple(3 * f(c // 3, c % 3)[0] + f(c // 3, c % 3)[1] for c in range(9)) for f in maps)


SYMMETRIES = _dihedral()
"""The 8 symmetries of the board as cell permutations: cell ``c`` goes to ``g[c]``."""


@lru_cache(maxsize=None)
def mask_permutation(g: tuple[int, ...]) -> tuple[int, ...]:
    """``perm[mask]``: the 9-bit cell mask ``mask`` with its cells moved by ``g``."""
    return tuple(sum(1 << g[c] for c in cells_of(m)) for m in range(512))


@lru_cache(maxsize=None)
def position_permutation(g: tuple[int, ...]) -> np.ndarray:
    """``perm[i]``: the position number of position ``i`` with its cells moved by ``g``."""
    moved = mask_permutation(g)
    return np.array([INDEX[(moved[x], moved[o])] for x, o in POSITIONS], dtype=np.int32)


def window_symmetries(window: tuple[int, int], rotate: bool = False) -> tuple[tuple[int, ...], ...]:
    """The board symmetries that map the set of window placements onto itself."""
    places = {frozenset(p) for p in placements(window, rotate)}
    return tuple(g for g in SYMMETRIES if {frozenset(g[c] for c in p) for p in places} == places)
