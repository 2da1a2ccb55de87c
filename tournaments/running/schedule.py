"""The round-robin schedule: who meets whom, and each game's seed.

    >>> [(b, s) for b, s in pairings(["qmix", "random"], {"qmix": ("blind",), "random": ("blind", "sighted")})]
    [('qmix', 'random'), ('random', 'random')]

Game ``i`` of every pairing has the seed ``game_seed(tournament_seed, i)``
(:func:`rbt_arena.rules.streams.game_seed`): the same windows and, for a bot in the same seat, the same
draws, whoever it meets.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

from rbt_arena.rules.streams import game_seed, game_seeds


def pairings(bots: Sequence[str], seats: Mapping[str, Sequence[str]], gauntlet: str | None = None,
             both_blind: bool = False) -> list[tuple[str, str]]:
    """Every bot that can sit blind against every bot that can sit sighted (itself included; with
    ``both_blind``, every bot that can sit blind in either seat); with ``gauntlet``, only that
    bot's games against each other bot, in every seat it can take."""
    second = "blind" if both_blind else "sighted"
    every = [(b, s) for b in bots if "blind" in seats[b] for s in bots if second in seats[s]]
    if gauntlet is None:
        return every
    return [(b, s) for b, s in every if gauntlet in (b, s) and b != s]


@dataclass(frozen=True)
class GameTask:
    """One scheduled game: what a worker needs to play it."""

    blind: str
    sighted: str
    index: int
    seed: int


def tasks(bots: Sequence[str], seats: Mapping[str, Sequence[str]], games: int, seed: int) -> Iterator[GameTask]:
    """All games of the tournament, pairing by pairing, in index order (generated as needed)."""
    for blind, sighted in pairings(bots, seats):
        for i in range(games):
            yield GameTask(blind, sighted, i, game_seed(seed, i))


class Games:
    """The games of one pairing still to play, as ranges of game indices: tasks are made only
    as they are taken, so a pairing of a billion games costs a few bytes.

        >>> games = Games("qmix", "random", [range(0, 3), range(5, 7)], seed=0)
        >>> [t.index for t in games.take(2)], [t.index for t in games.take(2, back=True)], len(games)
        ([0, 1], [5, 6], 1)
    """

    def __init__(self, blind: str, sighted: str, ranges: Iterable[range], seed: int | None = None,
                 seed_of: Callable[[int], int] | None = None) -> None:
        self.blind, self.sighted = blind, sighted
        self.ranges = deque(r for r in ranges if len(r))
        self.count = sum(len(r) for r in self.ranges)
        if seed_of is None and seed is None:
            raise ValueError("Games needs a tournament seed or a seed_of function")
        self.seed, self.seed_of = seed, seed_of

    def __len__(self) -> int:
        return self.count

    def take(self, n: int, back: bool = False) -> list[GameTask]:
        """Up to ``n`` games from the front (or the back), in index order."""
        indices: list[int] = []
        while len(indices) < n and self.ranges:
            r = self.ranges.pop() if back else self.ranges.popleft()
            k = min(n - len(indices), len(r))
            part, rest = (r[len(r) - k:], r[:len(r) - k]) if back else (r[:k], r[k:])
            if len(rest):
                (self.ranges.append if back else self.ranges.appendleft)(rest)
            indices = list(part) + indices if back else indices + list(part)
        self.count -= len(indices)
        if self.seed_of is None:  # the tournament's seeds, for the whole batch at once
            seeds = game_seeds(self.seed, indices).tolist()  # type: ignore[arg-type]
        else:
            seeds = [self.seed_of(i) for i in indices]
        return [GameTask(self.blind, self.sighted, i, s) for i, s in zip(indices, seeds)]

    def put_back(self, tasks: Sequence[GameTask]) -> None:
        """Games taken and not played, back at the front, in the order given."""
        for task in reversed(tasks):
            self.ranges.appendleft(range(task.index, task.index + 1))
        self.count += len(tasks)


__all__ = ["GameTask", "Games", "game_seed", "pairings", "tasks"]
