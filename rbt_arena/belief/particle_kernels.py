"""The sighted ply of the particle filter's regeneration sampler as one compiled loop (numba):
:func:`rbt_arena.belief.regeneration._numpy_step`, the reference, is some twenty numpy passes
over the samples; this is one.

It computes the same numbers: a row's total is summed as numpy's pairwise sum adds it
(:func:`rbt_arena.fully_observable.retrograde.pairwise_sum`), the cumulative sum left to right
as ``np.cumsum``, the move is
:func:`rbt_arena.rules.kernels.place`, and the logarithms stay with numpy (the caller's).
``tests/test_particle_batch.py`` compares the two paths.
"""

from __future__ import annotations

import numpy as np

from rbt_arena.fully_observable.retrograde import pairwise_sum
from rbt_arena.jit import njit
from rbt_arena.rules.game import GOES_ON_CODE
from rbt_arena.rules.kernels import is_set, place, popcount


@njit
def sighted_step(boards: np.ndarray, own: np.ndarray, alive: np.ndarray, table: np.ndarray, rows: np.ndarray,
                 seg: np.ndarray, forbidden: np.ndarray, required: np.ndarray, u: np.ndarray, full: np.uint64,
                 through_start: np.ndarray, through_lines: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One sighted ply for every sample: the boards after it, which samples its weight counts
    for, which live on, and the probability in its weight (``_numpy_step``'s four arrays).
    Sample i's model row is ``table[rows[i]]`` if it is alive (a dead one's is all zeros), and
    its game's masks of forbidden and required cells are ``forbidden[seg[i]]``, ``required[seg[i]]``."""
    m, cells = boards.shape[0], table.shape[1]
    out_boards = np.zeros(m, dtype=np.uint64)
    weighed = np.zeros(m, dtype=np.bool_)
    after = np.zeros(m, dtype=np.bool_)
    arg = np.zeros(m, dtype=np.float64)
    weights = np.zeros(cells, dtype=np.float64)
    pi = np.zeros(cells, dtype=np.float64)
    for i in range(m):
        board, mine = boards[i], own[i]
        taken = board | mine
        if alive[i]:
            pi[:] = table[rows[i]]
        else:
            pi[:] = 0.0
        banned, needed = forbidden[seg[i]], required[seg[i]] & ~taken
        n_forced = popcount(needed)
        for c in range(cells):
            ok = pi[c] > 0 and not is_set(banned, c)
            if ok:
                ok = place(board, mine, c, full, through_start, through_lines)[1] == GOES_ON_CODE
            if n_forced == 1 and not is_set(needed, c):
                ok = False
            weights[c] = pi[c] if ok else 0.0
        total = pairwise_sum(weights, cells)
        live = alive[i] and n_forced <= 1 and total > 0
        x = u[i] * total
        cdf = 0.0
        cell = 0
        for c in range(cells):
            cdf += weights[c]
            if cdf <= x:
                cell = c + 1
        cell = min(cell, cells - 1)
        arg[i] = pi[cell] if n_forced == 1 else total
        weighed[i] = live
        lands = live and not is_set(taken, cell)
        after[i] = lands
        out_boards[i] = board | (np.uint64(1) << np.uint64(cell)) if lands else np.uint64(0)
    return out_boards, weighed, after, arg


@njit
def replies(boards: np.ndarray, own: np.ndarray, table: np.ndarray, rows: np.ndarray, u: np.ndarray, full: np.uint64,
            through_start: np.ndarray, through_lines: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The filter's replies (``ParticleFilter._replies``): board i's reply drawn from the model
    row ``table[rows[i]]`` with the uniform ``u[i]``; the boards after it, and which go on."""
    m, cells = boards.shape[0], table.shape[1]
    out = np.empty(m, dtype=np.uint64)
    goes_on = np.empty(m, dtype=np.bool_)
    for i in range(m):
        r = rows[i]
        total = 0.0
        for c in range(cells):
            total += table[r, c]  # the cdf's last entry, as np.cumsum adds it
        x = u[i] * total
        cdf = 0.0
        cell = 0
        for c in range(cells):
            cdf += table[r, c]
            if cdf <= x:
                cell = c + 1
        cell = min(cell, cells - 1)
        out[i] = boards[i] | (np.uint64(1) << np.uint64(cell))
        goes_on[i] = total > 0 and place(boards[i], own[i], cell, full, through_start, through_lines)[1] == GOES_ON_CODE
    return out, goes_on


@njit
def goes_on(mover: np.ndarray, other: np.ndarray, cell: np.ndarray, full: np.uint64, through_start: np.ndarray,
            through_lines: np.ndarray) -> np.ndarray:
    """Whether the mover playing ``cell[i]`` leaves game i going on (``Geometry.place_many``'s code)."""
    out = np.empty(mover.shape[0], dtype=np.bool_)
    for i in range(mover.shape[0]):
        out[i] = place(mover[i], other[i], cell[i], full, through_start, through_lines)[1] == GOES_ON_CODE
    return out


def loaded() -> bool:
    """Whether the kernel is compiled and loaded in this process."""
    return bool(getattr(sighted_step, "signatures", None))


__all__ = ["goes_on", "loaded", "replies", "sighted_step"]
