"""Fully observable action values Q(s, a) for the blind seat (SPEC §3).

The blind seat sees the board ``s`` and moves; the sighted seat answers with an opponent model.
``q="expectimax"`` (default) is the optimal value against that model; ``q="minimax"`` the
adversarial value. Q(s, a) = −1 when ``a`` is occupied. Tables cover all 5,478 positions with the
mover playing the blind role, so one table serves both move orders.

    >>> Q = q_table("uniform")
    >>> float(Q[0].max()) > 0.9     # the empty board, blind to move
    True
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from rbt_arena.opponents import canonical, policy_table
from rbt_arena.rules import CHILD, DEPTH, DRAW, EMPTY_CELLS, N_POSITIONS, ONGOING, OUTCOME

Q_KINDS = ("expectimax", "minimax")


def check_q(q: str) -> str:
    if q not in Q_KINDS:
        raise ValueError(f"unknown q {q!r}; choose one of: {', '.join(Q_KINDS)}")
    return q


@lru_cache(maxsize=None)
def q_table(opponent_model: str = "uniform", q: str = "expectimax") -> np.ndarray:
    """``Q[i, a]`` for the mover of position ``i`` (read-only; rows of finished positions are 0)."""
    check_q(q)
    pi = policy_table(canonical(opponent_model))
    Q = np.zeros((N_POSITIONS, 9))
    V = np.zeros(N_POSITIONS)  # value for the mover, defined at ongoing positions
    for depth in range(8, -1, -1):
        rows = np.flatnonzero((DEPTH == depth) & (OUTCOME == ONGOING))
        for i in rows:
            for a in range(9):
                j = CHILD[i, a]
                if j < 0:
                    Q[i, a] = -1.0
                elif OUTCOME[j] != ONGOING:
                    Q[i, a] = 0.0 if OUTCOME[j] == DRAW else 1.0
                else:
                    Q[i, a] = _reply_value(j, pi[j], V, q)
            V[i] = Q[i].max()
    Q.flags.writeable = False
    return Q


def _reply_value(j: int, policy: np.ndarray, V: np.ndarray, q: str) -> float:
    """Value for the blind seat after the sighted seat replies at position ``j``."""
    values = []
    for b in np.flatnonzero(EMPTY_CELLS[j]):
        k = CHILD[j, b]
        values.append(0.0 if OUTCOME[k] == DRAW else -1.0 if OUTCOME[k] != ONGOING else V[k])
    values = np.array(values)
    if q == "minimax":
        return float(values.min())
    return float(policy[np.flatnonzero(EMPTY_CELLS[j])] @ values)


def maximisers(values: np.ndarray, allowed: np.ndarray | None = None) -> np.ndarray:
    """Indices within 1e-9 of the maximum of ``values`` (over ``allowed`` cells if given)."""
    if allowed is not None:
        values = np.where(allowed, values, -np.inf)
    return np.flatnonzero(values >= values.max() - 1e-9)


def mixture_values(states: np.ndarray, probs: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """The paper's Q-tilde: expected Q over the belief, one value per cell."""
    return probs @ Q[states]


def most_probable(states: np.ndarray, probs: np.ndarray) -> np.ndarray:
    """S_max: the states within 1e-9 of the highest probability."""
    return states[probs >= probs.max() - 1e-9]
