"""How often a learned Q's best move is an exact best move, where exact Q exists.

    >>> from rbt_arena.fully_observable import network
    >>> share, positions = best_move_agreement(network.load("models/q_3x3_k3.npz"))
    >>> positions, round(share, 3)
    (2423, 0.962)

The positions are every ongoing position of the board with the first mover (the blind seat, X)
to move, as :func:`rbt_arena.fully_observable.retrograde.layers` lists them: each is reachable,
since a position with no line has none on the way to it either. A learned best move agrees if
the exact Q of the network's opponent model is at its maximum there (ties count: any exact best
move). ``sample`` draws that many positions at random (seeded) instead of taking all; on 4x4 there
are 1,815,621. Needs the board's exact tables (up to 16 cells: 3x3 to 4x4).
"""

from __future__ import annotations

import numpy as np

from rbt_arena.fully_observable import retrograde
from rbt_arena.fully_observable.engine import engine_for
from rbt_arena.fully_observable.network import QNetwork
from rbt_arena.rules.game import MASK, geometry


def best_move_agreement(net: QNetwork, sample: int | None = None, seed: int = 0) -> tuple[float, int]:
    """The share of positions (first mover to move) where ``net``'s best move is an exact best
    move, and the number of positions measured (all, or ``sample`` drawn with ``seed``)."""
    board = geometry(net.rows, net.cols, net.k)
    order, starts = retrograde.layers(board)  # raises, naming the board, where it cannot be solved
    marks = np.searchsorted(starts, np.arange(len(order)), side="right") - 1  # each code's number of marks
    codes = order[marks % 2 == 0]  # an even number of marks: the first mover to move
    if sample is not None and len(codes) > sample:
        codes = np.random.default_rng(seed).choice(codes, sample, replace=False)
    n = board.cells
    digits = (codes[:, None] // 3 ** np.arange(n)) % 3
    weights = np.uint64(1) << np.arange(n, dtype=np.uint64)
    own = ((digits == 1) * weights).sum(axis=1, dtype=MASK)
    other = ((digits == 2) * weights).sum(axis=1, dtype=MASK)
    exact = engine_for(board, net.opponent).q_rows(own, other)
    learned = net.q_rows(own, other)
    best = exact >= exact.max(axis=1, keepdims=True) - 1e-9
    return float(best[np.arange(len(codes)), learned.argmax(axis=1)].mean()), len(codes)


__all__ = ["best_move_agreement"]
