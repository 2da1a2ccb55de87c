"""The fully observable game solved exactly, by retrograde analysis, on boards of up to 16 cells
(3x3 to 4x4, k in a row): perfect play and the blind seat's action values against an opponent
model, for every position at once.

A position is indexed by its ternary code, ``sum(digit(c) * 3**c)`` with digit 0 for an empty
cell, 1 for X, 2 for O (X moves first: a position's mover is X when both have as many marks).
Positions are solved a number of marks at a time, from the full board down, as
:mod:`rbt_arena.fully_observable.minimax` and :mod:`rbt_arena.fully_observable.qvalues` do on the
3x3 tables, with the same arithmetic in the same order: on the 3x3 board the values are those
tables' to the last bit (``tests/test_scale_engine.py``).

- :func:`scores` ``S[code]``: the mover's perfect-play score (a win with ``e`` empty cells left
  scores ``1 + e``, a draw 0, else minus the opponent's score after the move), int8;
- :func:`reply_values` ``W[code]``: the blind seat's value when the *sighted* seat (the opponent
  model) is to move at ``code`` and the blind seat moves after it, for ``q="expectimax"`` (the
  expectation over the model's reply) or ``q="minimax"`` (its worst reply).

The blind seat's Q row at a position it is to move in is then one look-up per cell
(:func:`exact_q_rows`), and the opponent model's move distribution one row of scores
(:func:`model_rows`). A 4x4 board has 3**16 = 43 million codes: ``S`` is 43 MB, each ``W`` 344 MB,
and a solve takes seconds with compiled kernels (:mod:`rbt_arena.jit`).

    >>> from rbt_arena.rules.game import geometry
    >>> board = geometry(3, 3, 3)
    >>> q = exact_q_rows(board, reply_values(board, "uniform", "expectimax"), [0], [0])[0]   # the empty board
    >>> round(float(q.max()), 4)
    0.9948
"""

from __future__ import annotations

import numpy as np

from rbt_arena import memo
from rbt_arena.errors import InvalidValue
from rbt_arena.fully_observable.models import ModelKind, OpponentModel
from rbt_arena.jit import njit
from rbt_arena.rules.game import DRAW_CODE, GOES_ON_CODE, ILLEGAL_CODE, MASK, WIN_CODE, Geometry
from rbt_arena.rules.kernels import ENDS, board_arrays, is_set, place, popcount

_UNIFORM, _MINIMAX, _EPSILON = (int(k) for k in ModelKind)  # the kinds as the kernels compare them (frozen ints)

MAX_CELLS = 16
"""The largest board solved exactly: 3**16 codes."""
MODELS = tuple(kind.name.lower() for kind in ModelKind)
_WHAT = "the exact engine beyond the 3x3 board"
KINDS = ("expectimax", "minimax")


def fits(geometry: Geometry) -> bool:
    """Whether ``geometry`` is solved exactly (at most :data:`MAX_CELLS` cells)."""
    return geometry.cells <= MAX_CELLS


@njit
def pairwise_sum(values: np.ndarray, n: int) -> float:
    """numpy's sum of ``values[:n]``, to the last bit (its pairwise summation: eight running sums
    from 8 numbers on): what ``ndarray.sum(axis=1)`` gives on the 3x3 tables."""
    if n < 8:
        total = 0.0
        for i in range(n):
            total += values[i]
        return total
    r0, r1, r2, r3 = values[0], values[1], values[2], values[3]
    r4, r5, r6, r7 = values[4], values[5], values[6], values[7]
    i = 8
    while i < n - n % 8:
        r0 += values[i]
        r1 += values[i + 1]
        r2 += values[i + 2]
        r3 += values[i + 3]
        r4 += values[i + 4]
        r5 += values[i + 5]
        r6 += values[i + 6]
        r7 += values[i + 7]
        i += 8
    total = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        total += values[i]
        i += 1
    return total


@njit
def _decode(code: int, n: int) -> tuple[int, int, int, int]:
    """``(x mask, o mask, x count, o count)`` of a code."""
    x = o = np.uint64(0)
    nx = no = 0
    for c in range(n):
        digit = code % 3
        code //= 3
        if digit == 1:
            x |= np.uint64(1) << np.uint64(c)
            nx += 1
        elif digit == 2:
            o |= np.uint64(1) << np.uint64(c)
            no += 1
    return x, o, nx, no


@njit
def _layers(n: int, full: np.uint64, lines: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The codes of every ongoing position (legal counts, no line, not full), sorted by number of
    marks, and where each number of marks starts."""
    total = 3 ** n
    depth = np.full(total, -1, dtype=np.int8)
    counts = np.zeros(n + 2, dtype=np.int64)
    for code in range(total):
        x, o, nx, no = _decode(code, n)
        if nx != no and nx != no + 1 or x | o == full:
            continue
        won = False
        for i in range(lines.shape[0]):
            if x & lines[i] == lines[i] or o & lines[i] == lines[i]:
                won = True
                break
        if not won:
            depth[code] = nx + no
            counts[nx + no + 1] += 1
    starts = np.cumsum(counts)
    order = np.empty(starts[-1], dtype=np.int32)
    fill = starts[:-1].copy()
    for code in range(total):
        d = depth[code]
        if d >= 0:
            order[fill[d]] = code
            fill[d] += 1
    return order, starts


@memo.function("retrograde layers")
def layers(geometry: Geometry) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_layers` of a board (once per process)."""
    if not fits(geometry):
        raise InvalidValue(f"a {geometry.rows}x{geometry.cols} board has too many positions to solve exactly")
    arrays = board_arrays(geometry)
    return _layers(geometry.cells, arrays.full, arrays.lines)


@njit
def _scores(n: int, full: np.uint64, through_start: np.ndarray, through_lines: np.ndarray, order: np.ndarray,
            starts: np.ndarray) -> np.ndarray:
    pow3 = 3 ** np.arange(n)
    table = np.zeros(3 ** n, dtype=np.int8)
    for d in range(n - 1, -1, -1):
        for k in range(starts[d], starts[d + 1]):
            code = order[k]
            x, o, nx, no = _decode(code, n)
            mine, other, digit = (x, o, 1) if nx == no else (o, x, 2)
            empties = n - d
            best = -128
            for a in range(n):
                result = place(mine, other, a, full, through_start, through_lines)[1]
                if result == ILLEGAL_CODE:
                    continue
                if result == WIN_CODE:
                    score = empties
                elif result == DRAW_CODE:
                    score = 0
                else:
                    score = -table[code + digit * pow3[a]]
                if score > best:
                    best = score
            table[code] = best
    return table


@memo.function("retrograde scores")
def scores(geometry: Geometry) -> np.ndarray:
    """``S[code]``: the perfect-play score of the mover at each ongoing position (see the module
    docstring); read-only."""
    order, starts = layers(geometry)
    arrays = board_arrays(geometry)
    table = _scores(geometry.cells, arrays.full, arrays.through_start, arrays.through_lines, order, starts)
    table.flags.writeable = False
    return table


@njit
def _model(x: int, o: int, nx: int, no: int, code: int, n: int, full: np.uint64, pow3: np.ndarray,
           through_start: np.ndarray, through_lines: np.ndarray, table: np.ndarray, model: int, eps: float,
           out: np.ndarray) -> None:
    """The opponent model's move distribution at an ongoing position, into ``out[:n]`` (0 on
    occupied cells), computed as :func:`rbt_arena.fully_observable.opponents.policy_table` does."""
    occupied = x | o
    empty = n - nx - no
    if model == _UNIFORM:  # uniform
        for c in range(n):
            out[c] = 0.0 if is_set(occupied, c) else 1.0 / empty
        return
    mine, other, digit = (x, o, 1) if nx == no else (o, x, 2)
    best = -128
    for c in range(n):
        out[c] = -200.0
        result = place(mine, other, c, full, through_start, through_lines)[1]
        if result == ILLEGAL_CODE:
            continue
        if result == WIN_CODE:
            score = empty
        elif result == DRAW_CODE:
            score = 0
        else:
            score = -table[code + digit * pow3[c]]
        out[c] = score
        if score > best:
            best = score
    count = 0
    for c in range(n):
        if out[c] == best:
            count += 1
    for c in range(n):
        out[c] = 1.0 / count if out[c] == best else 0.0
    if model == _EPSILON:  # epsilon: (1 - eps) minimax + eps uniform, normalised again
        for c in range(n):
            out[c] = (1 - eps) * out[c] + eps * (0.0 if is_set(occupied, c) else 1.0 / empty)
        total = pairwise_sum(out, n)
        for c in range(n):
            out[c] = out[c] / total


@njit
def _values(n: int, full: np.uint64, through_start: np.ndarray, through_lines: np.ndarray, order: np.ndarray,
            starts: np.ndarray, table: np.ndarray, model: int, eps: float, adversarial: bool) -> np.ndarray:
    pow3 = 3 ** np.arange(n)
    total = 3 ** n
    blind = np.zeros(total)  # V: the blind seat to move
    reply = np.zeros(total)  # W: the sighted seat (the model) to move
    p = np.zeros(n)
    terms = np.zeros(n)
    for d in range(n - 1, -1, -1):
        for k in range(starts[d], starts[d + 1]):
            code = order[k]
            x, o, nx, no = _decode(code, n)
            mine, other, digit = (x, o, 1) if nx == no else (o, x, 2)
            # W: each reply of the model, then the blind seat's value after it (V one mark deeper)
            _model(x, o, nx, no, code, n, full, pow3, through_start, through_lines, table, model, eps, p)
            worst = np.inf
            for c in range(n):
                terms[c] = 0.0
                result = place(mine, other, c, full, through_start, through_lines)[1]
                if result == ILLEGAL_CODE:
                    continue
                if result != GOES_ON_CODE:
                    value = -1.0 if result == WIN_CODE else 0.0  # the model's line or a full board
                else:
                    value = blind[code + digit * pow3[c]]
                terms[c] = p[c] * value
                if value < worst:
                    worst = value
            reply[code] = worst if adversarial else pairwise_sum(terms, n)
            # V: the blind seat's best move, then the model's reply (W one mark deeper)
            best = -1.0
            for a in range(n):
                result = place(mine, other, a, full, through_start, through_lines)[1]
                if result == ILLEGAL_CODE:
                    continue
                if result != GOES_ON_CODE:
                    value = ENDS[result]
                else:
                    value = reply[code + digit * pow3[a]]
                if value > best:
                    best = value
            blind[code] = best
    return reply


@memo.function("retrograde reply values")
def reply_values(geometry: Geometry, model: OpponentModel | str, kind: str = "expectimax") -> np.ndarray:
    """``W[code]`` for ``model`` (a canonical name: ``uniform``, ``minimax``, ``epsilon:<e>``) and
    ``kind`` (``expectimax`` or ``minimax``); read-only."""
    opponent = OpponentModel.parse(model, _WHAT)
    if kind not in KINDS:
        raise InvalidValue(f"unknown q {kind!r}; choose one of: {', '.join(KINDS)}")
    order, starts = layers(geometry)
    arrays = board_arrays(geometry)
    table = scores(geometry) if opponent.kind else np.zeros(1, dtype=np.int8)
    values = _values(geometry.cells, arrays.full, arrays.through_start, arrays.through_lines, order, starts,
                     table, int(opponent.kind), opponent.epsilon, kind == "minimax")
    values.flags.writeable = False
    return values


@njit
def _codes(mover: np.ndarray, other: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Each position's code and the mover's digit (1 for X, 2 for O)."""
    codes = np.empty(mover.shape[0], dtype=np.int64)
    digits = np.empty(mover.shape[0], dtype=np.int64)
    for i in range(mover.shape[0]):
        m, t = mover[i], other[i]
        mover_is_x = popcount(m) == popcount(t)
        digit = 1 if mover_is_x else 2
        code = 0
        power = 1
        for c in range(n):
            if is_set(m, c):
                code += digit * power
            elif is_set(t, c):
                code += (3 - digit) * power
            power *= 3
        codes[i], digits[i] = code, digit
    return codes, digits


@njit
def _q_rows(mover: np.ndarray, other: np.ndarray, n: int, full: np.uint64, through_start: np.ndarray,
            through_lines: np.ndarray, reply: np.ndarray) -> np.ndarray:
    codes, digits = _codes(mover, other, n)
    pow3 = 3 ** np.arange(n)
    out = np.empty((mover.shape[0], n))
    for i in range(mover.shape[0]):
        for a in range(n):
            result = place(mover[i], other[i], a, full, through_start, through_lines)[1]
            if result != GOES_ON_CODE:
                out[i, a] = ENDS[result]  # an occupied cell loses at once, a line wins, a full board draws
            else:
                out[i, a] = reply[codes[i] + digits[i] * pow3[a]]
    return out


def exact_q_rows(geometry: Geometry, reply: np.ndarray, mover: np.ndarray | list[int],
           other: np.ndarray | list[int]) -> np.ndarray:
    """The blind seat's Q row at each ongoing position where it is to move, holding ``mover``
    against ``other`` (masks): −1 on an occupied cell, +1 for a win, 0 for a full board, else the
    value of the model's reply (``reply`` from :func:`reply_values`)."""
    arrays = board_arrays(geometry)
    return _q_rows(np.asarray(mover, dtype=MASK), np.asarray(other, dtype=MASK), geometry.cells,
                   arrays.full, arrays.through_start, arrays.through_lines, reply)


@njit
def _model_rows(mover: np.ndarray, other: np.ndarray, n: int, full: np.uint64, through_start: np.ndarray,
                through_lines: np.ndarray, table: np.ndarray, model: int, eps: float) -> np.ndarray:
    codes, _ = _codes(mover, other, n)
    pow3 = 3 ** np.arange(n)
    out = np.zeros((mover.shape[0], n))
    row = np.zeros(n)
    for i in range(mover.shape[0]):
        m, t = mover[i], other[i]
        x, o = (m, t) if popcount(m) == popcount(t) else (t, m)
        _model(x, o, popcount(x), popcount(o), codes[i], n, full, pow3, through_start, through_lines, table, model,
               eps, row)
        out[i, :] = row
    return out


def model_rows(geometry: Geometry, model: OpponentModel | str, mover: np.ndarray | list[int],
               other: np.ndarray | list[int]) -> np.ndarray:
    """The opponent model's move distribution at each ongoing position, its mover holding ``mover``
    against ``other``."""
    opponent = OpponentModel.parse(model, _WHAT)
    arrays = board_arrays(geometry)
    table = scores(geometry) if opponent.kind else np.zeros(1, dtype=np.int8)
    return _model_rows(np.asarray(mover, dtype=MASK), np.asarray(other, dtype=MASK), geometry.cells,
                       arrays.full, arrays.through_start, arrays.through_lines, table, int(opponent.kind),
                       opponent.epsilon)


__all__ = ["KINDS", "MAX_CELLS", "MODELS", "fits", "layers", "model_rows", "pairwise_sum", "exact_q_rows",
           "reply_values", "scores"]
