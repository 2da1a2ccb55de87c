"""The outcome row of the exact engines: the probability of each way a game can end, in one order.

    >>> import numpy as np
    >>> row = np.zeros(len(Column)); row[Column.DRAW] = 1.0
    >>> dict(zip(COLUMNS, row.tolist()))[Outcome.DRAW]
    1.0

Every exact engine (evaluation, the best response and their layered paths) sums into rows of
these columns; forfeits do not happen in exact play.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from rbt_arena.rules.game import Outcome


class Column(IntEnum):
    """A column of an outcome row, named after the :class:`~rbt_arena.rules.game.Outcome` it counts."""

    BLIND_WINS = 0
    SIGHTED_WINS = 1
    DRAW = 2
    BLIND_ILLEGAL = 3
    SIGHTED_ILLEGAL = 4

    @property
    def outcome(self) -> Outcome:
        return Outcome[self.name]


COLUMNS: tuple[Outcome, ...] = tuple(column.outcome for column in Column)
"""The outcomes of exact play (no forfeits), in the order of the rows' columns."""

# The columns as plain ints, for the engines' inner loops: indexing a list by an enum member costs
# about ten times an int there (Python 3.11).
BLIND_WINS, SIGHTED_WINS, DRAW, BLIND_ILLEGAL, SIGHTED_ILLEGAL = (int(column) for column in Column)

@dataclass(frozen=True)
class Evaluation:
    """Exact outcome probabilities; ``win``, ``draw``, ``loss`` and ``illegal`` are the blind
    seat's view (a sighted illegal move is a blind win, ``illegal`` is the blind seat's own)."""

    blind_wins: float
    sighted_wins: float
    draw: float
    blind_illegal: float
    sighted_illegal: float
    nodes: int = 0
    """Information states evaluated (up to symmetry)."""

    @property
    def win(self) -> float:
        return self.blind_wins + self.sighted_illegal

    @property
    def loss(self) -> float:
        return self.sighted_wins

    @property
    def illegal(self) -> float:
        return self.blind_illegal

    @property
    def expected_return(self) -> float:
        return self.win - self.loss - self.illegal

    def probability(self, outcome: Outcome) -> float:
        """The probability of one outcome (0 for forfeits)."""
        return dict(zip(COLUMNS, self.row)).get(outcome, 0.0)

    @property
    def row(self) -> tuple[float, ...]:
        return self.blind_wins, self.sighted_wins, self.draw, self.blind_illegal, self.sighted_illegal

    def to_dict(self) -> dict[str, float]:
        """The documented JSON form (``rbt evaluate --json``)."""
        return {"expected_return": self.expected_return, "win": self.win, "draw": self.draw,
                "loss": self.loss, "illegal": self.illegal}


__all__ = ["BLIND_ILLEGAL", "BLIND_WINS", "COLUMNS", "DRAW", "SIGHTED_ILLEGAL", "SIGHTED_WINS", "Column", "Evaluation"]
