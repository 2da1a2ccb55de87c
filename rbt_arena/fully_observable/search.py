"""The fully observable game searched to a depth, on boards too large to solve (more than 16
cells): the blind seat's action values against an opponent model, and perfect-play search.

**The values.** The blind seat's Q(s, a) is searched ``depth`` plies deep: its move, the
opponent model's reply (the expectation over it for ``q="expectimax"``, the worst for
``q="minimax"``), its next move, and so on; a game that ends scores +1, 0 or −1 as in the exact
tables, and a position ``depth`` plies down is scored by the heuristic below.

**The heuristic** ``h`` (the blind seat's view, in (−1, 1)): every line of k cells that holds no
sighted mark counts ``3 ** m`` for its ``m`` blind marks, every line with no blind mark counts
``−3 ** m`` for its sighted marks, and ``h = tanh(total / 3 ** (k - 1))``: one line a mark short of
a win is worth about 0.76. (Lines both seats hold count nothing: neither can complete them.)

**The models.** ``uniform`` replies uniformly over the empty cells; ``minimax`` uniformly over the
replies that are best by a ``model_depth``-ply negamax with the same heuristic (default 1: a
win at once, else the best position the heuristic sees; :func:`best_moves`); ``epsilon:<e>`` mixes
the two. **Perfect-play search** (:func:`best_moves`, the ``minimax`` bot
beyond the exact range) is negamax with alpha-beta pruning to ``depth`` plies, the heuristic at the
leaves and quicker wins preferred; it returns every move within 1e-9 of the best. Everything is
deterministic: ties are left to the caller's stream.

    >>> from rbt_arena.rules.game import geometry
    >>> board = geometry(5, 5, 4)
    >>> q = searched_q_rows(board, "uniform", "expectimax", 2, [0b1110], [0b11 << 10])[0]   # 1, 2, 3 held
    >>> int(q.argmax()) in (0, 4)                                                  # complete the four
    True
"""

from __future__ import annotations

import math

import numpy as np

from rbt_arena.errors import InvalidValue
from rbt_arena.fully_observable.models import ModelKind, OpponentModel
from rbt_arena.jit import njit
from rbt_arena.rules.game import DRAW_CODE, GOES_ON_CODE, ILLEGAL_CODE, MASK, WIN_CODE, Geometry
from rbt_arena.rules.kernels import ENDS as _ENDS
from rbt_arena.rules.kernels import board_arrays, is_set, place, popcount

_UNIFORM, _MINIMAX, _EPSILON = (int(k) for k in ModelKind)  # the kinds as the kernels compare them (frozen ints)

DEPTH = 2
"""The default depth of the blind seat's values: its move and the model's reply."""
MODEL_DEPTH = 1
"""The depth of the ``minimax`` opponent model's own search beyond the exact range: a win now,
else the best position by the heuristic (a deeper model inside the blind seat's search costs a
factor of the board's cells per ply)."""
MINIMAX_DEPTH = 3
"""The default depth of perfect-play search (the ``minimax`` bot beyond the exact range)."""
_WIN = 1000.0  # a negamax win, plus the empty cells left (quicker wins score more)


@njit
def heuristic(blind: int, sighted: int, lines: np.ndarray, k: int) -> float:
    """``h`` of the module docstring."""
    total = 0.0
    for i in range(lines.shape[0]):
        line = lines[i]
        mine = blind & line
        theirs = sighted & line
        if theirs == 0 and mine != 0:
            total += 3.0 ** popcount(mine)
        elif mine == 0 and theirs != 0:
            total -= 3.0 ** popcount(theirs)
    return math.tanh(total / 3.0 ** (k - 1))


@njit
def _negamax(mover: int, other: int, depth: int, n: int, full: np.uint64, lines: np.ndarray, k: int,
             through_start: np.ndarray, through_lines: np.ndarray) -> float:
    """The mover's negamax value with alpha-beta pruning, ``depth`` plies deep (a win scores
    ``_WIN`` plus the empty cells left after it; the heuristic at the leaves, in (−1, 1)).

    The search is a loop over an explicit stack, a frame per ply: numba cannot cache a kernel
    that calls itself."""
    movers = np.empty(depth + 1, dtype=np.uint64)
    others = np.empty(depth + 1, dtype=np.uint64)
    nxt = np.zeros(depth + 1, dtype=np.int64)
    best = np.empty(depth + 1)
    alpha = np.empty(depth + 1)
    beta = np.empty(depth + 1)
    movers[0], others[0], best[0], alpha[0], beta[0] = mover, other, -np.inf, -np.inf, np.inf
    sp = 0
    while True:
        v = 0.0
        if sp == depth:
            v = heuristic(movers[sp], others[sp], lines, k)
        else:
            pushed = done = False
            m, o = movers[sp], others[sp]
            occupied = m | o
            a = nxt[sp]
            while a < n:
                after, result = place(m, o, a, full, through_start, through_lines)
                if result != ILLEGAL_CODE:
                    if result == WIN_CODE:
                        v = _WIN + n - popcount(occupied) - 1  # nothing beats winning now
                        done = True
                        break
                    if result == DRAW_CODE:
                        value = 0.0
                        if value > best[sp]:
                            best[sp] = value
                        if best[sp] > alpha[sp]:
                            alpha[sp] = best[sp]
                        if alpha[sp] >= beta[sp]:
                            break
                    else:
                        nxt[sp] = a + 1
                        movers[sp + 1], others[sp + 1] = o, after
                        nxt[sp + 1], best[sp + 1] = 0, -np.inf
                        alpha[sp + 1], beta[sp + 1] = -beta[sp], -alpha[sp]
                        sp += 1
                        pushed = True
                        break
                a += 1
            if pushed:
                continue
            if not done:
                v = best[sp]
        while True:  # the frame is done with value v: hand it to its parent
            if sp == 0:
                return v
            sp -= 1
            value = -v
            if value > best[sp]:
                best[sp] = value
            if best[sp] > alpha[sp]:
                alpha[sp] = best[sp]
            if alpha[sp] < beta[sp]:
                break
            v = best[sp]


@njit
def _move_scores(mover: int, other: int, depth: int, n: int, full: np.uint64, lines: np.ndarray, k: int,
                 through_start: np.ndarray, through_lines: np.ndarray, out: np.ndarray) -> None:
    """Each empty cell's negamax score for the mover (``-inf`` on occupied cells), into ``out``:
    exact full-window searches, so that equal moves tie."""
    occupied = mover | other
    empties = n - popcount(occupied)
    for a in range(n):
        out[a] = -np.inf
        after, result = place(mover, other, a, full, through_start, through_lines)
        if result == ILLEGAL_CODE:
            continue
        if result == WIN_CODE:
            out[a] = _WIN + empties - 1
        elif result == DRAW_CODE:
            out[a] = 0.0
        elif depth <= 1:
            out[a] = -heuristic(other, after, lines, k)
        else:
            out[a] = -_negamax(other, after, depth - 1, n, full, lines, k, through_start, through_lines)


@njit
def _model(mover: int, other: int, n: int, full: np.uint64, lines: np.ndarray, k: int, through_start: np.ndarray,
           through_lines: np.ndarray, model: int, eps: float, model_depth: int, scores: np.ndarray,
           out: np.ndarray) -> None:
    """The opponent model's distribution at a position where it is to move, into ``out``."""
    occupied = mover | other
    empty = n - popcount(occupied)
    if model == _UNIFORM:
        for c in range(n):
            out[c] = 0.0 if is_set(occupied, c) else 1.0 / empty
        return
    _move_scores(mover, other, model_depth, n, full, lines, k, through_start, through_lines, scores)
    best = -np.inf
    for c in range(n):
        if scores[c] > best:
            best = scores[c]
    count = 0
    for c in range(n):
        if scores[c] >= best - 1e-9:
            count += 1
    for c in range(n):
        mm = 1.0 / count if scores[c] >= best - 1e-9 else 0.0
        uni = 0.0 if is_set(occupied, c) else 1.0 / empty
        out[c] = mm if model == _MINIMAX else (1 - eps) * mm + eps * uni


@njit
def _value(blind: int, sighted: int, blind_to_move: bool, depth: int, n: int, full: np.uint64, lines: np.ndarray,
           k: int, through_start: np.ndarray, through_lines: np.ndarray, model: int, eps: float, model_depth: int,
           adversarial: bool, nodes: np.ndarray) -> float:
    """The blind seat's value, ``depth`` plies deep, with the blind seat or the opponent model to
    move; a loop over an explicit stack, as :func:`_negamax`."""
    blinds = np.empty(depth + 1, dtype=np.uint64)
    sighteds = np.empty(depth + 1, dtype=np.uint64)
    turn = np.empty(depth + 1, dtype=np.bool_)
    nxt = np.zeros(depth + 1, dtype=np.int64)
    cell = np.zeros(depth + 1, dtype=np.int64)
    acc = np.empty(depth + 1)  # the blind seat's best, or the model's expectation
    worst = np.empty(depth + 1)
    p = np.zeros((depth + 1, n))
    scores = np.zeros(n)
    blinds[0], sighteds[0], turn[0] = blind, sighted, blind_to_move
    sp = 0
    fresh = True  # the top frame has not been set up yet
    nodes[0] += 1
    while True:
        v = 0.0
        if sp == depth:
            v = heuristic(blinds[sp], sighteds[sp], lines, k)
        else:
            b, s = blinds[sp], sighteds[sp]
            occupied = b | s
            if fresh:
                nxt[sp] = 0
                acc[sp] = -1.0 if turn[sp] else 0.0
                worst[sp] = np.inf
                if not turn[sp] and not adversarial:
                    _model(s, b, n, full, lines, k, through_start, through_lines, model, eps, model_depth, scores,
                           p[sp])
            pushed = done = False
            a = nxt[sp]
            while a < n:
                if turn[sp]:
                    after, result = place(b, s, a, full, through_start, through_lines)
                    if result != ILLEGAL_CODE:
                        if result == WIN_CODE:
                            v = 1.0
                            done = True
                            break
                        if result == DRAW_CODE:
                            if 0.0 > acc[sp]:
                                acc[sp] = 0.0
                        else:
                            nxt[sp], cell[sp] = a + 1, a
                            blinds[sp + 1], sighteds[sp + 1], turn[sp + 1] = after, s, False
                            sp += 1
                            nodes[0] += 1
                            pushed = True
                            break
                elif not is_set(occupied, a) and (adversarial or p[sp, a] != 0.0):
                    after, result = place(s, b, a, full, through_start, through_lines)
                    if result != GOES_ON_CODE:  # the reply won or filled the board (0.0, never -0.0)
                        value = -1.0 if result == WIN_CODE else 0.0
                        acc[sp] += p[sp, a] * value
                        if value < worst[sp]:
                            worst[sp] = value
                    else:
                        nxt[sp], cell[sp] = a + 1, a
                        blinds[sp + 1], sighteds[sp + 1], turn[sp + 1] = b, after, True
                        sp += 1
                        nodes[0] += 1
                        pushed = True
                        break
                a += 1
            if pushed:
                fresh = True
                continue
            if not done:
                v = acc[sp] if turn[sp] or not adversarial else worst[sp]
        fresh = False
        while True:  # the frame is done with value v: hand it to its parent
            if sp == 0:
                return v
            sp -= 1
            if turn[sp]:
                if v > acc[sp]:
                    acc[sp] = v
            else:
                acc[sp] += p[sp, cell[sp]] * v
                if v < worst[sp]:
                    worst[sp] = v
            break


@njit
def _q_rows(blind: np.ndarray, sighted: np.ndarray, depth: int, n: int, full: np.uint64, lines: np.ndarray, k: int,
            through_start: np.ndarray, through_lines: np.ndarray, model: int, eps: float, model_depth: int,
            adversarial: bool, nodes: np.ndarray) -> np.ndarray:
    out = np.empty((blind.shape[0], n))
    for i in range(blind.shape[0]):
        for a in range(n):
            after, result = place(blind[i], sighted[i], a, full, through_start, through_lines)
            if result != GOES_ON_CODE:
                out[i, a] = _ENDS[result]  # an occupied cell loses at once, a line wins, a full board draws
            else:
                out[i, a] = _value(after, sighted[i], False, depth - 1, n, full, lines, k, through_start,
                                   through_lines, model, eps, model_depth, adversarial, nodes)
    return out


def _check_depth(depth: int) -> int:
    if not isinstance(depth, int) or isinstance(depth, bool) or depth < 1:
        raise InvalidValue(f"a search depth is a whole number of plies of at least 1, got {depth!r}")
    return depth


def searched_q_rows(geometry: Geometry, model: OpponentModel | str, kind: str, depth: int,
                    blind: np.ndarray | list[int], sighted: np.ndarray | list[int], model_depth: int = MODEL_DEPTH,
                    nodes: np.ndarray | None = None) -> np.ndarray:
    """The blind seat's Q row at each position (the blind seat to move, holding ``blind`` against
    ``sighted``), searched ``depth`` plies deep (see the module docstring). ``nodes``, a one-element
    int64 array, counts the positions searched (the opponent model's own search aside)."""
    opponent = OpponentModel.parse(model, "the search beyond 16 cells")
    arrays = board_arrays(geometry)
    counter = np.zeros(1, dtype=np.int64) if nodes is None else nodes
    return _q_rows(np.asarray(blind, dtype=MASK), np.asarray(sighted, dtype=MASK), _check_depth(depth),
                   geometry.cells, arrays.full, arrays.lines, geometry.k, arrays.through_start,
                   arrays.through_lines, int(opponent.kind), opponent.epsilon, _check_depth(model_depth),
                   kind == "minimax", counter)


@njit
def _model_rows(mover: np.ndarray, other: np.ndarray, n: int, full: np.uint64, lines: np.ndarray, k: int,
                through_start: np.ndarray, through_lines: np.ndarray, model: int, eps: float,
                model_depth: int) -> np.ndarray:
    out = np.zeros((mover.shape[0], n))
    row, scores = np.zeros(n), np.zeros(n)
    for i in range(mover.shape[0]):
        _model(mover[i], other[i], n, full, lines, k, through_start, through_lines, model, eps, model_depth, scores,
               row)
        out[i, :] = row
    return out


def model_rows(geometry: Geometry, model: OpponentModel | str, mover: np.ndarray | list[int],
               other: np.ndarray | list[int], model_depth: int = MODEL_DEPTH) -> np.ndarray:
    """The opponent model's move distribution at each position, its mover holding ``mover``."""
    opponent = OpponentModel.parse(model, "the search beyond 16 cells")
    arrays = board_arrays(geometry)
    return _model_rows(np.asarray(mover, dtype=MASK), np.asarray(other, dtype=MASK), geometry.cells,
                       arrays.full, arrays.lines, geometry.k, arrays.through_start, arrays.through_lines,
                       int(opponent.kind), opponent.epsilon, _check_depth(model_depth))


def move_scores(geometry: Geometry, mover: int, other: int, depth: int = MINIMAX_DEPTH) -> np.ndarray:
    """Each cell's negamax score for the mover, ``depth`` plies deep (``-inf`` where occupied)."""
    arrays = board_arrays(geometry)
    out = np.empty(geometry.cells)
    _move_scores(np.uint64(mover), np.uint64(other), _check_depth(depth), geometry.cells, arrays.full, arrays.lines,
                 geometry.k, arrays.through_start, arrays.through_lines, out)
    return out


def best_moves(geometry: Geometry, mover: int, other: int, depth: int = MINIMAX_DEPTH) -> tuple[int, ...]:
    """The empty cells whose negamax score is within 1e-9 of the best, in increasing order."""
    scores = move_scores(geometry, mover, other, depth)
    top = scores.max()
    if top == -np.inf:
        raise InvalidValue(f"no empty cell on the board {mover:b}/{other:b}")
    return tuple(int(c) for c in np.flatnonzero(scores >= top - 1e-9))


__all__ = ["DEPTH", "MINIMAX_DEPTH", "MODEL_DEPTH", "best_moves", "heuristic", "model_rows", "move_scores",
           "searched_q_rows"]
