"""Fully observable action values Q(s, a) for the blind seat.

The blind seat sees the board ``s`` and moves; the sighted seat answers with an opponent model.
``q="expectimax"`` (default) is the optimal value against that model; ``q="minimax"`` the
adversarial value. Q(s, a) = −1 when ``a`` is occupied. Tables cover all 5,478 positions with the
mover playing the blind role, so one table serves both move orders.

    >>> Q = q_table("uniform")
    >>> float(Q[0].max()) > 0.9     # the empty board, blind to move
    True
"""

from __future__ import annotations

import math

import numpy as np

from rbt_arena import memo
from rbt_arena.errors import InvalidValue
from rbt_arena.fully_observable import network
from rbt_arena.fully_observable.opponents import canonical, policy_table
from rbt_arena.rules.positions import CHILD, DEPTH, GOES_ON, ILLEGAL, N_POSITIONS, ONGOING, OUTCOME, RESULT

Q_KINDS = ("expectimax", "minimax")


def check_q(q: str) -> str:
    """``q`` if it names a Q: an engine's kind (:data:`Q_KINDS`) or a learned one
    (``net:model=PATH``, :mod:`rbt_arena.fully_observable.network`)."""
    if q not in Q_KINDS and network.parse_q(q) is None:
        raise InvalidValue(f"unknown q {q!r}; choose one of: {', '.join(Q_KINDS)}, net:model=PATH")
    return q


@memo.function("Q tables")
def q_table(opponent_model: str = "uniform", q: str = "expectimax") -> np.ndarray:
    """``Q[i, a]`` for the mover of position ``i`` (read-only; rows of finished positions are 0).

    Computed backwards one depth (number of marks) at a time, as array operations on the move
    tables of :mod:`rbt_arena.rules.positions`.
    """
    kind = check_q(q)
    path = network.parse_q(kind)
    if path is not None:  # a learned Q: its values at every position (the model is its own)
        return network.table(path)
    pi = policy_table(canonical(opponent_model))
    Q = np.zeros((N_POSITIONS, 9))
    V = np.zeros(N_POSITIONS)  # value for the mover, defined at ongoing positions
    for depth in range(8, -1, -1):
        rows = np.flatnonzero((DEPTH == depth) & (OUTCOME == ONGOING))
        result = RESULT[rows]  # (r, 9): what the blind move does
        values = FINAL[result]
        live = result == GOES_ON
        values[live] = _reply_values(CHILD[rows][live], pi, V, kind)
        Q[rows], V[rows] = values, values.max(axis=1)
    Q.flags.writeable = False
    return Q


FINAL = np.array([0.0, 1.0, 0.0, -1.0])
"""A move's value to its mover by its RESULT code, where it ends the game (GOES_ON: filled in)."""
AFTER_REPLY = np.array([0.0, -1.0, 0.0, 0.0])
"""The blind seat's value when the sighted reply ends the game, by the reply's RESULT code."""


def _reply_values(positions: np.ndarray, pi: np.ndarray, V: np.ndarray, kind: str) -> np.ndarray:
    """The blind seat's value after the sighted seat replies at each of ``positions``."""
    replies, result = CHILD[positions], RESULT[positions]  # (m, 9)
    legal = result != ILLEGAL
    value = np.where(result == GOES_ON, V[np.where(legal, replies, 0)], AFTER_REPLY[result])
    if kind == "minimax":
        return np.where(legal, value, np.inf).min(axis=1)
    return (np.where(legal, pi[positions] * value, 0.0)).sum(axis=1)


def maximisers(values: np.ndarray, allowed: np.ndarray | None = None) -> np.ndarray:
    """Indices within 1e-9 of the maximum of ``values`` (over ``allowed`` cells if given)."""
    numbers: list[float] = np.asarray(values, dtype=np.float64).tolist()  # on 9 numbers plain Python is quicker
    if allowed is not None:
        numbers = [v if ok else -math.inf for v, ok in zip(numbers, np.asarray(allowed).tolist())]
    top = max(numbers) - 1e-9
    return np.array([i for i, v in enumerate(numbers) if v >= top], dtype=np.intp)


def uniform_over_maximisers(values: np.ndarray, allowed: np.ndarray) -> np.ndarray:
    """Row by row, the uniform distribution over :func:`maximisers` of ``values`` among the
    ``allowed`` cells (both ``(n, 9)``)."""
    masked = np.where(allowed, values, -np.inf)
    top = masked >= masked.max(axis=1, keepdims=True) - 1e-9
    return top / top.sum(axis=1, keepdims=True)


def mixture_values(states: np.ndarray, probs: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The paper's Q-tilde: expected Q over the belief, one value per cell."""
    return probs @ Q[states]


def most_probable(states: np.ndarray, probs: np.ndarray) -> np.ndarray:
    """S_max: the states within 1e-9 of the highest probability."""
    return states[probs >= probs.max() - 1e-9]
