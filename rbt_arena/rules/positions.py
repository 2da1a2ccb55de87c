"""The positions of the 3x3 board as numbered tables: the rules of :mod:`rbt_arena.rules.game` in the
form that the exact engines (beliefs, Q-values, the solver, exact evaluation) compute on.

A position is a pair of 9-bit masks ``(x, o)``. The 5,478 legal positions (every board
reachable in play, finished ones included) are numbered breadth-first from the empty board by
playing :meth:`rbt_arena.rules.game.Game.place`; ``CHILD``, ``RESULT``, ``OUTCOME``, ``CELLS`` and
friends are numpy tables over those numbers.

    >>> POSITIONS[INDEX[board_from_text("X...O....")]]
    (1, 16)
    >>> int(RESULT[INDEX[board_from_text("XX..OO...")], 2]) == WINS
    True
"""

from __future__ import annotations

from functools import cache

import numpy as np

from rbt_arena.rules.game import DRAW_CODE, GOES_ON_CODE, ILLEGAL_CODE, MARKS, WIN_CODE, Game, parse_size

CLASSIC = Game()
_GEO = CLASSIC.geometry
EMPTY, X, O = 0, 1, 2  # noqa: E741 - the marks are called X and O
FULL = _GEO.full

# Status of a position (OUTCOME).
ONGOING, X_WINS, O_WINS, DRAW = 0, 1, 2, 3
# What a move does for its mover (RESULT): the game goes on, it wins, it fills the board, or the
# cell was occupied (the codes of rbt_arena.rules.game.MOVE_RESULTS).
GOES_ON, WINS, DRAWS, ILLEGAL = GOES_ON_CODE, WIN_CODE, DRAW_CODE, ILLEGAL_CODE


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


def _enumerate() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every position breadth-first from the empty board, a layer (number of marks) at a time,
    with each move's child and result, by :meth:`~rbt_arena.rules.game.Geometry.place_many`.

    Positions are numbered in the order a breadth-first search that tries cells 0..8 from each
    position in turn first meets them (the numbering of RBT Arena 0.1). Returns the x and o
    masks, the status of each position, and the CHILD and RESULT tables."""
    cells = np.arange(9)
    xs, os_ = [np.zeros(1, dtype=np.int64)], [np.zeros(1, dtype=np.int64)]
    layers_child, layers_code = [], []
    for depth in range(10):
        x, o = xs[-1], os_[-1]
        x_moves = depth % 2 == 0  # X moves first
        own, other = (x, o) if x_moves else (o, x)
        after, code = _GEO.place_many(own[:, None], other[:, None], cells[None, :])
        after = after.astype(np.int64)  # 9-bit masks, used as table indices below
        ongoing = _status(x, o) == ONGOING
        code = np.where(ongoing[:, None], code, ILLEGAL)
        layers_code.append(code)
        unmoved = np.broadcast_to(other[:, None], after.shape)
        new_x, new_o = (after, unmoved) if x_moves else (unmoved, after)
        keys = (new_x * 512 + new_o)[code != ILLEGAL]  # row-major: the order of the search
        unique, first = np.unique(keys, return_index=True)
        order = unique[np.argsort(first, kind="stable")]
        layers_child.append((keys, code != ILLEGAL))
        if not len(order):
            break
        xs.append(order // 512)
        os_.append(order % 512)
    x_all, o_all = np.concatenate(xs), np.concatenate(os_)
    key_all = x_all * 512 + o_all
    sorter = np.argsort(key_all)
    child = np.full((len(x_all), 9), -1, dtype=np.int32)
    row = 0
    for (keys, moved), code in zip(layers_child, layers_code):
        rows = np.arange(row, row + len(code))
        block = np.full(code.shape, -1, dtype=np.int64)
        block[moved] = sorter[np.searchsorted(key_all, keys, sorter=sorter)]
        child[rows] = block
        row += len(code)
    result = np.concatenate(layers_code)[: len(x_all)].astype(np.int8)
    return x_all, o_all, _status(x_all, o_all), child, result


def _status(x: np.ndarray, o: np.ndarray) -> np.ndarray:
    """The status of each position (X_WINS, O_WINS, DRAW or ONGOING), by the board's lines."""
    lines = np.array([_GEO.has_line(m) for m in range(512)])
    full = np.where((x | o) == FULL, DRAW, ONGOING)
    return np.where(lines[x], X_WINS, np.where(lines[o], O_WINS, full)).astype(np.int8)


_X, _O, _STATUS, _CHILD, _RESULT = _enumerate()
POSITIONS: tuple[tuple[int, int], ...] = tuple(zip(_X.tolist(), _O.tolist()))
"""Every legal position as ``(x_mask, o_mask)``, breadth-first from the empty board (index 0)."""
N_POSITIONS = len(POSITIONS)
INDEX: dict[tuple[int, int], int] = {b: i for i, b in enumerate(POSITIONS)}
"""Position number of a legal board."""

X_MASK = _X.astype(np.int32)
O_MASK = _O.astype(np.int32)
@cache
def _numbers() -> np.ndarray:
    """Position number by ``x | o << 9`` (-1: not a legal position); 2 MB, made when first used."""
    table = np.full(1 << 18, -1, dtype=np.int64)
    table[_X | _O << 9] = np.arange(N_POSITIONS)
    return table


def position_numbers(x: np.ndarray, o: np.ndarray) -> np.ndarray:
    """:data:`INDEX` of each board ``(x[i], o[i])``, for arrays of boards at once (a KeyError
    names the first that is not a legal position)."""
    found = _numbers()[np.asarray(x, dtype=np.int64) | np.asarray(o, dtype=np.int64) << 9]
    if len(found) and found.min() < 0:
        i = int(np.argmin(found))
        raise KeyError((int(np.asarray(x).reshape(-1)[i]), int(np.asarray(o).reshape(-1)[i])))
    return found

OUTCOME = _STATUS
"""``OUTCOME[i]``: the status of position ``i``."""
_BITS = (np.arange(512)[:, None] >> np.arange(9)) & 1
DEPTH = (_BITS[_X].sum(axis=1) + _BITS[_O].sum(axis=1)).astype(np.int8)
"""``DEPTH[i]``: the number of marks on position ``i``."""
MOVER = np.where(_BITS[_X].sum(axis=1) == _BITS[_O].sum(axis=1), X, O).astype(np.int8)
CELLS = (_BITS[_X] * X + _BITS[_O] * O).astype(np.int8)
"""``CELLS[i, c]``: the content (EMPTY, X or O) of cell ``c`` in position ``i``."""
CHILD = _CHILD
"""``CHILD[i, c]``: the position after the mover of ``i`` plays ``c``; −1 if ``c`` is occupied or
``i`` is over."""
RESULT = _RESULT
"""``RESULT[i, c]``: what playing ``c`` does for the mover of ongoing position ``i`` (GOES_ON,
WINS, DRAWS, ILLEGAL); ILLEGAL throughout the rows of finished positions."""
EMPTY_CELLS = CELLS == EMPTY
"""``EMPTY_CELLS[i]``: boolean mask of the empty cells of position ``i``."""
ALLOWED = (np.arange(512)[:, None] >> np.arange(9) & 1) == 0
"""``ALLOWED[mask]``: the cells outside the 9-bit ``mask`` (a blind seat's known-occupied cells)."""
for _table in (X_MASK, O_MASK, OUTCOME, DEPTH, MOVER, CELLS, CHILD, RESULT, EMPTY_CELLS, ALLOWED):
    _table.flags.writeable = False


def placements(window: tuple[int, int] | str, rotate: bool = False) -> tuple[tuple[int, ...], ...]:
    """The window placements of the 3x3 board (see :attr:`rbt_arena.rules.game.Game.placements`).

        >>> placements((2, 2))
        ((0, 1, 3, 4), (1, 2, 4, 5), (3, 4, 6, 7), (4, 5, 7, 8))
    """
    return Game(parse_size(window), rotate).placements


# --- window contents as integers -----------------------------------------------------------

_POWERS = [3**k for k in range(10)]
WINDOW_CODE = np.array(_POWERS[:9], dtype=np.int64)
"""``CELLS[i][:, cells] @ WINDOW_CODE[:len(cells)]``: a window's contents as one integer."""


@cache
def window_codes(cells: tuple[int, ...]) -> np.ndarray:
    """What the window ``cells`` shows on every position, as one integer (see ``WINDOW_CODE``)."""
    codes = CELLS[:, list(cells)] @ WINDOW_CODE[: len(cells)]
    codes.flags.writeable = False
    return codes


@cache
def code_texts(n: int) -> tuple[str, ...]:
    """``code_texts(n)[code]``: the contents string over ``.XO`` of an n-cell window code."""
    return tuple("".join(MARKS[code // _POWERS[k] % 3] for k in range(n)) for code in range(3**n))


# --- symmetries ------------------------------------------------------------------------------


def changed_cell(before: int, after: int) -> int:
    """The cell that is empty in position ``before`` and marked in ``after`` (one move later):
    how a sighted bot learns the blind seat's move from the board.

        >>> changed_cell(0, INDEX[board_from_text("....X....")])
        4
    """
    (x, o), (bx, bo) = POSITIONS[after], POSITIONS[before]
    return ((x ^ bx) | (o ^ bo)).bit_length() - 1


def _dihedral() -> tuple[tuple[int, ...], ...]:
    maps = [lambda r, c: (r, c), lambda r, c: (c, 2 - r), lambda r, c: (2 - r, 2 - c), lambda r, c: (2 - c, r),
            lambda r, c: (r, 2 - c), lambda r, c: (2 - r, c), lambda r, c: (c, r), lambda r, c: (2 - c, 2 - r)]
    return tuple(tuple(3 * f(c // 3, c % 3)[0] + f(c // 3, c % 3)[1] for c in range(9)) for f in maps)


SYMMETRIES = _dihedral()
"""The 8 symmetries of the board as cell permutations: cell ``c`` goes to ``g[c]``."""


@cache
def mask_permutation(g: tuple[int, ...]) -> tuple[int, ...]:
    """``perm[mask]``: the 9-bit cell mask ``mask`` with its cells moved by ``g``."""
    return tuple(sum(1 << g[c] for c in range(9) if m >> c & 1) for m in range(512))


@cache
def _by_masks() -> np.ndarray:
    """``INDEX`` as an array over ``x_mask * 512 + o_mask`` (−1: not a legal position)."""
    table = np.full(512 * 512, -1, dtype=np.int32)
    table[_X * 512 + _O] = np.arange(N_POSITIONS, dtype=np.int32)
    return table


@cache
def position_permutation(g: tuple[int, ...]) -> np.ndarray:
    """``perm[i]``: the position number of position ``i`` with its cells moved by ``g``."""
    moved = np.array(mask_permutation(g), dtype=np.int64)
    perm = _by_masks()[moved[_X] * 512 + moved[_O]]
    perm.flags.writeable = False
    return perm


def window_symmetries(game: Game) -> tuple[tuple[int, ...], ...]:
    """The board symmetries that map the game's set of window placements onto itself."""
    game.require_classic("board symmetries", chosen=True, both_blind=True)
    places = {frozenset(p) for p in game.placements}
    return tuple(g for g in SYMMETRIES if {frozenset(g[c] for c in p) for p in places} == places)
