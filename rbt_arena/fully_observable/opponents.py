"""Opponent models: distributions over the sighted seat's move given the full board.

``uniform`` (uniform over empty cells), ``minimax`` (uniform over the perfect-play moves of
:mod:`rbt_arena.fully_observable.minimax`) and ``epsilon:<e>`` (minimax with probability 1−e, else uniform).
Any sighted policy becomes a model too: :func:`register` takes its table (see
:func:`sighted_table`) and returns the model's name, ``table:<digest of the table>``.

    >>> table = policy_table("epsilon:0.2")
    >>> table.shape
    (5478, 9)
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rbt_arena import memo
from rbt_arena.errors import InvalidValue
from rbt_arena.fully_observable import minimax
from rbt_arena.policies import check_distribution
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import (
    EMPTY_CELLS,
    MOVER,
    O_MASK,
    ONGOING,
    OUTCOME,
    POSITIONS,
    X_MASK,
    O,
    X,
    board_to_text,
    position_permutation,
)

MODELS = ("uniform", "minimax", "epsilon:<e>")
_REGISTERED: dict[str, np.ndarray] = memo.table("opponent models")  # table:<digest> -> table


def canonical(name: str) -> str:
    """Validate a model name and return its canonical spelling (``"epsilon:0.2"``)."""
    if name in ("uniform", "minimax") or name in _REGISTERED:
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
        "with 0 <= e <= 1, bot:<sighted bot spec>"
    )


@memo.function("opponent model tables")
def policy_table(name: str) -> np.ndarray:
    """``table[i, c]``: probability that the mover of position ``i`` plays ``c`` (rows of finished
    positions are zero). Read-only."""
    name = canonical(name)
    if name == "uniform":
        table = EMPTY_CELLS.astype(np.float64)
    elif name in _REGISTERED:
        return _REGISTERED[name]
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


def sighted_table(policy: Callable[[str], object], game: Game, who: str) -> np.ndarray:
    """The table of a sighted policy (a function of the full text board) at every position where
    the sighted seat of ``game`` is to move; checked like every move distribution."""
    sighted_mover = X if game.mark(Seat.SIGHTED) == "X" else O
    table = np.zeros((len(POSITIONS), 9))
    for i in np.flatnonzero((OUTCOME == ONGOING) & (MOVER == sighted_mover)):
        board = board_to_text(*POSITIONS[i])
        table[i] = check_distribution(policy(board), 9, who, board)
    return table


def register(table: np.ndarray) -> str:
    """Make ``table`` (rows: positions, columns: cells) an opponent model; returns its name."""
    table = np.array(table, dtype=np.float64)
    table.flags.writeable = False
    import hashlib

    name = "table:" + hashlib.sha256(table.tobytes()).hexdigest()[:16]
    _REGISTERED.setdefault(name, table)
    return name


def invariant(name: str, g: tuple[int, ...]) -> bool:
    """Whether the model plays the same under the board symmetry ``g`` (the named models do)."""
    table = policy_table(name)
    if name not in _REGISTERED:
        return True
    return bool(np.allclose(table[position_permutation(g)][:, list(g)], table, rtol=0, atol=1e-12))
