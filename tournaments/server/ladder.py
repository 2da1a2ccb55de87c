"""The arena's ladder, with no I/O: who plays whom next, and the ratings and standings of every
game finished so far.

The ladder counts each pairing's outcomes. :meth:`Ladder.fit` turns them into the standings of a
tournament (:func:`tournaments.reports.tables.summarize`: Elo from the Bradley–Terry fit with its
blind-seat term, ± its 95 % interval, W/D/L), which the pages show and the pairing reads. The
arena refits as games finish, at most once every ``refit`` seconds, and when a page asks for the
standings while games are recorded that the last fit has not seen (``Ladder.stale``): one fit
per change, however many pages are read.

:meth:`Ladder.pair` seats the next game: the bot that has waited longest plays the waiting bot
nearest to it in rating (the longer waiting of two as near), never itself, each in the seat it
has played less.

    >>> from rbt_arena.rules.game import Outcome, Seat
    >>> ladder = Ladder({"name": "ladder"})
    >>> ladder.record("a", "b", Outcome.BLIND_WINS); ladder.fit()
    >>> ladder.rating("a") > 1500 > ladder.rating("b"), ladder.rating("c")
    (True, 1500.0)
    >>> a = Waiting("a", (Seat.BLIND, Seat.SIGHTED), {Seat.BLIND: 1, Seat.SIGHTED: 0})
    >>> b = Waiting("b", (Seat.BLIND, Seat.SIGHTED), {Seat.BLIND: 0, Seat.SIGHTED: 1})
    >>> [w.name for w in ladder.pair([a, b])]   # each in the seat it has played less
    ['b', 'a']
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from rbt_arena.rules.game import Outcome, Seat
from tournaments.reports.tables import summarize

START = 1500.0
"""A bot's rating before its first game (the ratings' mean)."""


class Seated(Protocol):
    """What the ladder reads of a waiting bot: its name, the seats it joined, how often it has
    played each seat."""

    @property
    def name(self) -> str: ...

    @property
    def seats(self) -> tuple[Seat, ...]: ...

    @property
    def played(self) -> Mapping[Seat, int]: ...


@dataclass(frozen=True)
class Waiting:
    """A waiting bot as a value (:class:`Seated`)."""

    name: str
    seats: tuple[Seat, ...]
    played: Mapping[Seat, int]


S = TypeVar("S", bound=Seated)


class Ladder:
    """The ladder of one arena: each pairing's outcomes so far, and their fit (see the module)."""

    def __init__(self, config: dict[str, Any], tallies: Mapping[tuple[str, str], Mapping[Outcome, int]] | None = None
                 ) -> None:
        self.config = dict(config)
        """The settings the standings report (the store's, and what names the ladder)."""
        self.tallies: dict[tuple[str, str], dict[Outcome, int]] = {
            pair: dict(counts) for pair, counts in (tallies or {}).items()}
        self.results: dict[str, Any] | None = None
        """The standings as a tournament's results (None before the first game), as of the last fit."""
        self.ratings: dict[str, float] = {}
        """Each bot's Elo as of the last fit (the standings' Elo)."""
        self.stale = False
        """Whether games were recorded since the last fit."""
        self.fit()

    def record(self, blind: str, sighted: str, outcome: Outcome) -> None:
        """A finished game (counted at the next :meth:`fit`)."""
        counts = self.tallies.setdefault((blind, sighted), {})
        counts[outcome] = counts.get(outcome, 0) + 1
        self.stale = True

    def fit(self) -> None:
        """The standings and ratings of every game recorded."""
        pairs = sorted(self.tallies)
        self.stale = False
        if not pairs:
            self.results, self.ratings = None, {}
            return
        config = {**self.config, "games": max(sum(c.values()) for c in self.tallies.values())}
        self.results = summarize(self.tallies, pairs, config)
        self.ratings = {row["bot"]: row["elo"] for row in self.results["standings"]}

    def rating(self, name: str) -> float:
        """A bot's Elo (:data:`START` before its first game)."""
        return self.ratings.get(name, START)

    def pair(self, waiting: Sequence[S]) -> tuple[S, S] | None:
        """The next game, seated (blind, sighted), of the bots ``waiting`` (longest waiting first);
        None if no two of them can play each other."""
        for i, a in enumerate(waiting):
            best: tuple[float, tuple[S, S]] | None = None
            for b in waiting[i + 1:]:
                options = [(x, y) for x, y in ((a, b), (b, a))
                           if x.name != y.name and Seat.BLIND in x.seats and Seat.SIGHTED in y.seats]
                if not options:
                    continue
                gap = abs(self.rating(a.name) - self.rating(b.name))
                seated = min(options, key=lambda p: p[0].played[Seat.BLIND] + p[1].played[Seat.SIGHTED])
                if best is None or gap < best[0]:
                    best = (gap, seated)
            if best is not None:
                return best[1]
        return None


__all__ = ["START", "Ladder", "Seated", "Waiting"]
