"""The fast informed bound (Hauskrecht, 2000) on the 3x3 board: the classical successor of QMDP,
which accounts for the next observation.

QMDP (the paper's Q-mixture) values a move as if the board were seen after it: its
``Q(s, a) = r + Σ_s' T(s' | s, a) max_a' Q(s', a')`` takes the best next move for each next
board. The fast informed bound takes it for each next *observation* instead:

    α_a(s) = r(s, a) + Σ_o max_a' Σ_s' T(s' | s, a) O(o | s') α_a'(s')

so one next move must serve every board the window cannot tell apart. Here ``s`` is a position
with the blind seat to move, ``a`` its move, ``s'`` the position after the opponent model's reply
and ``o`` the next window (a placement, drawn at random, and what it shows). The bound is
computed backwards one number of marks at a time on the position tables of
:mod:`rbt_arena.rules.positions`. At any belief ``b``, ``max_a Σ_s b(s) α_a(s)`` lies between
the optimal value and QMDP's (``tests/test_fib.py`` checks both at every belief of many games).

    >>> alpha = fib_table("uniform", (2, 2))
    >>> from rbt_arena.fully_observable.qvalues import q_table
    >>> bool((alpha <= q_table("uniform") + 1e-12).all())   # tighter than QMDP everywhere
    True
"""

from __future__ import annotations

import numpy as np

from rbt_arena import memo
from rbt_arena.fully_observable.opponents import canonical, policy_table
from rbt_arena.fully_observable.qvalues import AFTER_REPLY, FINAL, q_table
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import (
    CHILD,
    DEPTH,
    GOES_ON,
    ILLEGAL,
    N_POSITIONS,
    ONGOING,
    OUTCOME,
    RESULT,
    window_codes,
)


@memo.function("fast informed bound tables")
def fib_table(opponent_model: str = "uniform", window: tuple[int, int] = (2, 2), rotate: bool = False) -> np.ndarray:
    """``α[i, a]``: the fast informed bound of the blind seat's move ``a`` at position ``i`` (the
    blind seat the mover; rows of finished positions are 0), for the windows of ``window`` and
    ``rotate`` placed at random; read-only.

    (A window the blind seat chooses is not a maximum over placements here: that would choose it
    knowing the board. Its bound takes the move and the next window as one action, since nothing
    is seen between them; that table is not built.)"""
    pi, codes = policy_table(canonical(opponent_model)), _codes(window, rotate)
    alpha = np.zeros((N_POSITIONS, 9))
    for depth in range(8, -1, -1):
        rows = np.flatnonzero((DEPTH == depth) & (OUTCOME == ONGOING))
        alpha[rows] = _backup(rows, pi, alpha, codes)
    alpha.flags.writeable = False
    return alpha


@memo.function("informed backups of a Q")
def informed_backup(q: str, opponent_model: str = "uniform", window: tuple[int, int] = (2, 2),
                    rotate: bool = False) -> np.ndarray:
    """``α[i, a]``: one step of the bound's rule over a given Q instead of over the bound itself,

        α_a(s) = r(s, a) + Σ_o max_a' Σ_s' T(s' | s, a) O(o | s') Q(s', a'),

    so the next move must serve every board the next window cannot tell apart, and from there on
    the position is valued by ``q`` (``net:model=PATH``, a learned Q: ``fib:q=net:...``). Read-only,
    as :func:`fib_table`."""
    pi, codes = policy_table(canonical(opponent_model)), _codes(window, rotate)
    rows = np.flatnonzero(OUTCOME == ONGOING)
    alpha = np.zeros((N_POSITIONS, 9))
    alpha[rows] = _backup(rows, pi, q_table(opponent_model, q), codes)
    alpha.flags.writeable = False
    return alpha


def _codes(window: tuple[int, int], rotate: bool) -> np.ndarray:
    """What each placement of the window shows at each position: (placements, positions)."""
    return np.stack([window_codes(cells) for cells in Game(window, rotate).placements])


def _backup(rows: np.ndarray, pi: np.ndarray, after: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """The rule's values of every move at positions ``rows`` (the blind seat to move), with
    ``after`` the values of the blind seat's moves at the positions after the reply."""
    result = RESULT[rows]  # (r, 9): what the blind move does
    values = FINAL[result]
    live = np.flatnonzero((result == GOES_ON).ravel())
    values.ravel()[live] = _after_reply(CHILD[rows].ravel()[live], pi, after, codes)
    return values


def _after_reply(positions: np.ndarray, pi: np.ndarray, alpha: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """The bound after the reply at each of ``positions`` (the sighted seat to move): the replies
    that end the game at their value, and per placement the best next move of each group of
    replies the window shows alike."""
    replies, result = CHILD[positions], RESULT[positions]  # (m, 9)
    weight = np.where(result != ILLEGAL, pi[positions], 0.0)
    ends = (weight * np.where(result == GOES_ON, 0.0, AFTER_REPLY[result])).sum(axis=1)
    going = np.where(result == GOES_ON, weight, 0.0)
    nxt = np.where(result == GOES_ON, replies, 0)
    terms = going[:, :, None] * alpha[nxt]  # (m, reply, next move)
    per_placement = []
    for code in codes:  # each reply's group: the first reply whose window shows the same
        shown = code[nxt]
        group = np.argmax(shown[:, :, None] == shown[:, None, :], axis=2)  # (m, reply)
        one_hot = group[:, :, None] == np.arange(9)[None, None, :]  # (m, reply, group)
        grouped = np.einsum("mrg,mra->mga", one_hot, terms)
        per_placement.append(grouped.max(axis=2).sum(axis=1))
    return ends + np.mean(per_placement, axis=0)


__all__ = ["fib_table", "informed_backup"]
