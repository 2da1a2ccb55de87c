"""The two steps of :class:`rbt_arena.rules.batch.Games` as compiled loops (numba), and the
stream draw they use: one pass over the games of a ply instead of numpy's thirty.

The numpy methods of ``Games`` are the reference; ``Games(..., compiled=True)`` uses these
where numba is installed (:mod:`rbt_arena.jit`), and ``tests/test_batch.py`` plays every board
through both and compares the arrays. Each kernel does what its numpy twin does, game by game:
the window is ``below(count)`` of word ``turns[g]`` of the game's chance stream
(:mod:`rbt_arena.rules.streams`); the move is :func:`rbt_arena.rules.kernels.place`.
"""

from __future__ import annotations

import numpy as np

from rbt_arena.jit import njit
from rbt_arena.rules.kernels import place
from rbt_arena.rules.streams import C1, C2, GAMMA

_GAMMA, _C1, _C2 = np.uint64(GAMMA), np.uint64(C1), np.uint64(C2)  # streams' SplitMix64, as kernel constants


@njit
def word(key: np.uint64, i: int) -> np.uint64:
    """Word ``i`` of the stream keyed ``key`` (:meth:`~rbt_arena.rules.streams.Stream.word`)."""
    z = key + np.uint64(i + 1) * _GAMMA
    z = (z ^ (z >> np.uint64(30))) * _C1
    z = (z ^ (z >> np.uint64(27))) * _C2
    return z ^ (z >> np.uint64(31))


@njit
def uniforms_at(keys: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``uniform()`` draw ``index[i]`` of stream ``keys[i]`` (:func:`~rbt_arena.rules.streams.uniform_at`)."""
    out = np.empty(keys.shape[0], dtype=np.float64)
    for i in range(keys.shape[0]):
        out[i] = np.float64(word(keys[i], index[i]) >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    return out


@njit
def sense(index: np.ndarray, keys: np.ndarray, count: int, masks: np.ndarray, sighted: np.ndarray,
          placement: np.ndarray, visible: np.ndarray, seen: np.ndarray, turns: np.ndarray, windows: np.ndarray,
          shown: np.ndarray, needs_window: np.ndarray) -> None:
    """``Games.sense`` of the games ``index``."""
    for g in index:
        t = turns[g]
        p = np.int64(((word(keys[g], t) >> np.uint64(11)) * np.uint64(count)) >> np.uint64(53))
        v = sighted[g] & masks[p]
        placement[g], visible[g] = p, v
        windows[g, t], shown[g, t] = p, v
        turns[g] = t + 1
        seen[g] |= v
        needs_window[g] = False


@njit
def move(index: np.ndarray, cells: np.ndarray, blind: np.ndarray, sighted: np.ndarray, plies: np.ndarray,
         parity: int, moves: np.ndarray, outcome: np.ndarray, needs_window: np.ndarray, outcome_of: np.ndarray,
         full: np.uint64, through_start: np.ndarray, through_lines: np.ndarray) -> None:
    """``Games.move`` of the games ``index`` (checked by the caller)."""
    for i in range(index.shape[0]):
        g, cell = index[i], cells[i]
        ply = plies[g]
        is_blind = ply % 2 == parity
        if is_blind:
            blind[g], code = place(blind[g], sighted[g], cell, full, through_start, through_lines)
        else:
            sighted[g], code = place(sighted[g], blind[g], cell, full, through_start, through_lines)
        moves[g, ply] = cell
        plies[g] = ply + 1
        result = outcome_of[1 if is_blind else 0, code]
        outcome[g] = result
        needs_window[g] = (not is_blind) and result == 0  # code 0: the game goes on


@njit
def draw(table: np.ndarray, rows: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The cell each uniform ``u[i]`` picks from row ``rows[i]`` of the cdf ``table``
    (:func:`bots.base.draw`: the first entry above ``u * total``)."""
    cells = table.shape[1]
    out = np.empty(rows.shape[0], dtype=np.int64)
    for i in range(rows.shape[0]):
        r = rows[i]
        x = u[i] * table[r, cells - 1]
        c = 0
        while c < cells and table[r, c] <= x:
            c += 1
        out[i] = min(c, cells - 1)
    return out


def loaded() -> bool:
    """Whether the kernels are compiled and loaded in this process (numba loads them on first call)."""
    return bool(getattr(move, "signatures", None))


__all__ = ["draw", "loaded", "move", "sense", "uniforms_at", "word"]
