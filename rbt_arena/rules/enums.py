"""The game's vocabulary as small value types: the seats, how a game ends, how a window is placed.

    >>> Outcome.after_move(Seat.BLIND, Reason.ILLEGAL)
    <Outcome.BLIND_ILLEGAL: (<Reason.ILLEGAL: 'illegal'>, <Seat.SIGHTED: 'sighted'>)>
"""

from __future__ import annotations

from enum import Enum
from typing import Any

from rbt_arena.errors import InvalidGame

MARKS = ".XO"


class Seat(str, Enum):
    """The two seats. A seat compares equal to its name (``Seat.BLIND == "blind"``).

        >>> Seat.BLIND.other, Seat.BLIND.agent
        (<Seat.SIGHTED: 'sighted'>, 'blind_0')
    """

    BLIND = "blind"
    SIGHTED = "sighted"

    @property
    def other(self) -> Seat:
        return _OTHER[self]

    @property
    def agent(self) -> str:
        """The seat's PettingZoo agent name."""
        return f"{self.value}_0"

    @classmethod
    def parse(cls, value: Any) -> Seat:
        """A seat from ``"blind"``, ``"sighted"``, an agent name or a seat."""
        if isinstance(value, Seat):
            return value
        if isinstance(value, str):
            name = value.removesuffix("_0")
            if name in ("blind", "sighted"):
                return cls(name)
        raise ValueError(f"a seat is 'blind' or 'sighted', got {value!r}")

    def __str__(self) -> str:
        return self.value


_OTHER = {Seat.BLIND: Seat.SIGHTED, Seat.SIGHTED: Seat.BLIND}
BLIND, SIGHTED = Seat.BLIND, Seat.SIGHTED  # module names: quicker than the class attributes on hot paths
SEATS = (BLIND, SIGHTED)
AGENTS: tuple[str, str] = (Seat.BLIND.agent, Seat.SIGHTED.agent)
BOTH_BLIND_AGENTS: tuple[str, str] = ("blind_0", "blind_1")
"""The agent names when both seats are blind: the blind seat's, then the second seat's."""


class Reason(str, Enum):
    """How a game ended: three in a row, a full board, a move onto an occupied cell, or a bot
    fault in a tournament (an error, a bad action or the clock)."""

    WIN = "win"
    DRAW = "draw"
    ILLEGAL = "illegal"
    FORFEIT = "forfeit"

    def __str__(self) -> str:
        return self.value


class Sensing(str, Enum):
    """How a blind seat's window is placed before each of its moves: drawn at random (the
    paper's game) or chosen by the seat itself (reconnaissance blind chess's rule). A sensing
    compares equal to its name (``Sensing.CHOSEN == "chosen"``)."""

    RANDOM = "random"
    CHOSEN = "chosen"

    @classmethod
    def parse(cls, value: Any) -> Sensing:
        if isinstance(value, Sensing):
            return value
        if isinstance(value, str) and value in ("random", "chosen"):
            return cls(value)
        raise InvalidGame(f"sensing must be 'random' or 'chosen', got {value!r}")

    def __str__(self) -> str:
        return self.value


class Outcome(Enum):
    """The end of a game: how it ended and who won.

        >>> Outcome.BLIND_ILLEGAL.winner, Outcome.BLIND_ILLEGAL.blind_return
        (<Seat.SIGHTED: 'sighted'>, -1)
    """

    BLIND_WINS = (Reason.WIN, Seat.BLIND)
    SIGHTED_WINS = (Reason.WIN, Seat.SIGHTED)
    DRAW = (Reason.DRAW, None)
    BLIND_ILLEGAL = (Reason.ILLEGAL, Seat.SIGHTED)
    """The blind seat moved onto an occupied cell: the sighted seat wins."""
    SIGHTED_ILLEGAL = (Reason.ILLEGAL, Seat.BLIND)
    BLIND_FORFEITS = (Reason.FORFEIT, Seat.SIGHTED)
    SIGHTED_FORFEITS = (Reason.FORFEIT, Seat.BLIND)

    # Plain attributes, set once per member: outcomes are read per game on the runner's hot path.
    reason: Reason
    winner: Seat | None
    blind_return: int
    """The blind seat's final reward: +1, 0 or −1."""

    def __init__(self, reason: Reason, winner: Seat | None) -> None:
        self.reason, self.winner = reason, winner
        self.blind_return = 0 if winner is None else 1 if winner == "blind" else -1

    @property
    def loser(self) -> Seat | None:
        return None if self.winner is None else self.winner.other

    def returns(self, seat: Seat) -> int:
        """The final reward of ``seat``: +1, 0 or −1."""
        return 0 if self.winner is None else 1 if self.winner == seat else -1

    @classmethod
    def of(cls, reason: Reason | str, winner: Seat | str | None) -> Outcome:
        """The outcome with this reason and winner (as stored: ``"illegal"``, ``"sighted"``)."""
        key = (Reason(reason), None if winner is None else Seat.parse(winner))
        for outcome in cls:
            if outcome.value == key:
                return outcome
        raise ValueError(f"no outcome has reason {reason!r} and winner {winner!r}")

    @classmethod
    def after_move(cls, mover: Seat, reason: Reason) -> Outcome:
        """The outcome when ``mover``'s move ends the game for ``reason`` (win, draw, illegal)."""
        return _AFTER_MOVE[mover, reason]

    @classmethod
    def forfeit(cls, seat: Seat) -> Outcome:
        """``seat`` forfeits: it loses."""
        return cls.BLIND_FORFEITS if seat == Seat.BLIND else cls.SIGHTED_FORFEITS


_AFTER_MOVE = {
    (mover, reason): Outcome.DRAW if reason is Reason.DRAW
    else Outcome.of(reason, mover if reason is Reason.WIN else mover.other)
    for mover in SEATS for reason in (Reason.WIN, Reason.DRAW, Reason.ILLEGAL)
}

