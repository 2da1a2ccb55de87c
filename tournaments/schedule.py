"""The round-robin schedule: who meets whom, and each game's seed.

    >>> [(b, s) for b, s in pairings(["qmix", "random"], {"qmix": ("blind",), "random": ("blind", "sighted")})]
    [('qmix', 'random'), ('random', 'random')]

Game ``i`` of every pairing has the seed ``game_seed(tournament_seed, i)``
(:func:`rbt_arena.streams.game_seed`): the same windows and, for a bot in the same seat, the same
draws, whoever it meets.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

from rbt_arena.streams import game_seed


def pairings(bots: Sequence[str], seats: Mapping[str, Sequence[str]]) -> list[tuple[str, str]]:
    """Every bot that can sit blind against every bot that can sit sighted (itself included)."""
    return [(b, s) for b in bots if "blind" in seats[b] for s in bots if "sighted" in seats[s]]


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


__all__ = ["GameTask", "game_seed", "pairings", "tasks"]
