"""The round-robin schedule and per-game seeds (SPEC §5).

    >>> [(b, s) for b, s in pairings(["qmix", "random"], {"qmix": ("blind",), "random": ("blind", "sighted")})]
    [('qmix', 'random'), ('random', 'random')]
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence


def game_seed(tournament_seed: int, blind: str, sighted: str, index: int) -> int:
    """A 63-bit seed from (tournament seed, blind spec, sighted spec, game index), stable across
    processes and Python versions."""
    digest = hashlib.sha256(f"{tournament_seed}|{blind}|{sighted}|{index}".encode()).digest()
    return int.from_bytes(digest[:8], "big") >> 1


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


def tasks(bots: Sequence[str], seats: Mapping[str, Sequence[str]], games: int, seed: int) -> Iterable[GameTask]:
    """All games of the tournament, pairing by pairing, in index order."""
    for blind, sighted in pairings(bots, seats):
        for i in range(games):
            yield GameTask(blind, sighted, i, game_seed(seed, blind, sighted, i))
