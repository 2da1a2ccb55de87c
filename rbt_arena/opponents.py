"""Opponent models: distributions over the sighted seat's move given the full board.

``uniform`` (uniform over empty cells), ``minimax`` (uniform over the perfect-play moves of
:mod:`rbt_arena.minimax`) and ``epsilon:<e>`` (minimax with probability 1−e, else uniform).

    >>> table = policy_table("epsilon:0.2")
    >>> table.shape
    (5478, 9)
"""

from __future__ import annotations

from functools import cache

import numpy as np

from rbt_arena import minimax
from rbt_arena.errors import InvalidValue
from rbt_arena.positions import EMPTY_CELLS, MOVER, O_MASK, ONGOING, OUTCOME, X_MASK, X

MODELS = ("uniform", "minimax", "epsilon:<e>")


def canonical(name: str) -> str:
    """Validate a model name and return its canonical spelling (``"epsilon:0.2"``)."""
    if name in ("uniform", "minimax"):
        return name
    if isinstance(name, str) and name.startswith("epsilon:"):
        try:
            eps = float(name.split(":", 1)[1])
        except ValueError:
            eps = -1.0
        if 0.0 <= eps <= 1.0:
            return f"epsilon:{eps:g}"
    raise InvalidValue(
        f"unknown opponent model {name!r}; choose one of: uniform, minimax, epsilon:<e> "
        "with 0 <= e <= 1"
    )


@cache
def policy_table(name: str) -> np.ndarray:
    """``table[i, c]``: probability that the mover of position ``i`` plays ``c`` (rows of finished
    positions are zero). Read-only."""
    name = canonical(name)
    if name == "uniform":
        table = EMPTY_CELLS.astype(np.float64)
    elif name == "minimax":
        mine, theirs = np.where(MOVER == X, X_MASK, O_MASK), np.where(MOVER == X, O_MASK, X_MASK)
        rows = minimax.scores()[mine, theirs]  # finished rows are zeroed below
        table = (rows == rows.max(axis=1, keepdims=True)).astype(np.float64)
    else:
        eps = float(name.split(":", 1)[1])
        table = (1 - eps) * policy_table("minimax") + eps * policy_table("uniform")
    table[OUTCOME != ONGOING] = 0.0
    sums = table.sum(axis=1, keepdims=True)
    table = np.divide(table, sums, out=np.zeros_like(table), where=sums > 0)
    table.flags.writeable = False
    return table
