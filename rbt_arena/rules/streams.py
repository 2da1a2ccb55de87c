"""Where every random number of a game comes from: small counter-based streams the project owns.

A *stream* is SplitMix64 (Steele, Lea & Flood, 2014) started at a 64-bit *key*: its word ``i``
is ``mix64(key + (i + 1) * GAMMA)``, so any word can be computed on its own, for one game in
plain Python or for a batch of games at once with numpy, and both give the same numbers.

    >>> s = Stream(chance_key(7))
    >>> s.below(4), s.below(4), Stream(chance_key(7)).below(4)
    (3, 0, 3)

A game seed ``g`` (any integer) keys every stream of the game:

- the *chance* stream, ``chance_key(g)``: word ``t`` picks the window placement shown before the
  blind seat's ``t``-th turn, ``below(n)`` of it for ``n`` placements (in a both-blind game the
  second seat's windows come from ``chance_key(g, "sighted")``, the same way);
- each *bot's* stream, ``bot_key(g, seat, spec)``: a :class:`bots.PolicyBot` draws its ``t``-th
  move with ``uniform()`` of word ``t``, and under chosen sensing its ``t``-th window with
  ``uniform()`` of word ``t`` of the stream ``sense_key(bot_key(...))``; any bot also gets a
  numpy ``Generator`` seeded with the bot's key (:class:`Rng`) for whatever else it draws.

In a tournament the seed of game ``i`` is ``game_seed(tournament_seed, i)``, the same for every
pairing: the chance stream depends on (tournament seed, game index) only, and a bot's stream on
(tournament seed, game index, its seat, its spec). Two blind bots meeting the same sighted bot
in game ``i`` are shown the same windows and face the same sighted draws (common random numbers).

Draws: ``uniform`` is ``(word >> 11) / 2**53`` in [0, 1); ``below(n)`` is
``((word >> 11) * n) >> 53`` in [0, n). A seed word is the seed itself for ``0 <= g < 2**64``,
else the first 8 bytes (big-endian) of BLAKE2b of its decimal text; a label is the same hash of
a short text. These formulas are the project's and are tested against fixed values, so a store
of games means the same games in every version that reads it.
"""

from __future__ import annotations

import hashlib
import secrets
from collections.abc import Sequence
from functools import lru_cache

import numpy as np

M64 = (1 << 64) - 1
GAMMA = 0x9E3779B97F4A7C15
C1, C2 = 0xBF58476D1CE4E5B9, 0x94D049BB133111EB
"""SplitMix64's two multipliers (with :data:`GAMMA`, its increment)."""
MAX_TURNS = 32
"""The most turns any seat has on the largest board (8x8): enough words for any game."""


def mix64(z: int) -> int:
    """SplitMix64's output function on a 64-bit integer."""
    z = (z ^ (z >> 30)) * C1 & M64
    z = (z ^ (z >> 27)) * C2 & M64
    return z ^ (z >> 31)


@lru_cache(maxsize=4096)
def label(text: str) -> int:
    """A 64-bit constant for ``text``: the first 8 bytes of its BLAKE2b hash."""
    return int.from_bytes(hashlib.blake2b(text.encode(), digest_size=8).digest(), "big")


def seed_word(seed: int) -> int:
    """A game seed as 64 bits: itself below 2**64, else a hash of its decimal text."""
    if type(seed) is not int and not (hasattr(seed, "__index__") and not isinstance(seed, bool)):
        raise TypeError(f"a seed must be an integer, got {seed!r}")
    seed = int(seed)
    return seed if 0 <= seed <= M64 else label(f"seed {seed}")


def chance_key(seed: int, seat: str = "blind") -> int:
    """The key of a game's chance stream: the window placements of its blind seat (or, in a
    both-blind game, of ``seat``)."""
    return mix64(seed_word(seed) ^ label("chance" if seat == "blind" else f"chance {seat}"))


def sense_key(key: int) -> int:
    """The key of the stream a bot with stream key ``key`` draws its windows from (chosen sensing)."""
    return mix64(key ^ label("sense"))


def bot_key(seed: int, seat: str, spec: str) -> int:
    """The key of the stream of the bot ``spec`` sitting ``seat`` in game ``seed``."""
    return mix64(mix64(seed_word(seed)) ^ label(f"bot {seat} {spec}"))


def game_seed(tournament_seed: int, index: int) -> int:
    """The seed of game ``index`` of a tournament (a 63-bit integer)."""
    key = mix64(seed_word(tournament_seed) ^ label("tournament"))
    return Stream(key).word(index) >> 1


def game_seeds(tournament_seed: int, indices: Sequence[int] | np.ndarray) -> np.ndarray:
    """:func:`game_seed` of each game index, as a uint64 array."""
    index = np.asarray(indices, dtype=np.int64)
    key = mix64(seed_word(tournament_seed) ^ label("tournament"))
    return word_at(np.full(len(index), key, dtype=np.uint64), index) >> np.uint64(1)


def fresh_seed() -> int:
    """A seed from the operating system, for a reset without one."""
    return secrets.randbits(63)


class Stream:
    """A counter-based stream of 64-bit words. ``next()``, ``uniform()`` and ``below(n)`` each
    take the next word; :meth:`word` reads any word without moving on."""

    __slots__ = ("key", "count")

    def __init__(self, key: int) -> None:
        self.key = key & M64
        self.count = 0

    def word(self, i: int) -> int:
        return mix64((self.key + (i + 1) * GAMMA) & M64)

    def next(self) -> int:
        """The next word."""
        self.count += 1
        return mix64((self.key + self.count * GAMMA) & M64)

    def uniform(self) -> float:
        """The next number in [0, 1)."""
        return (self.next() >> 11) * (1.0 / (1 << 53))

    def below(self, n: int) -> int:
        """The next integer in [0, n)."""
        return ((self.next() >> 11) * n) >> 53

    def __repr__(self) -> str:
        return f"Stream(key={self.key:#018x}, count={self.count})"


class Rng(np.random.Generator):
    """The generator a bot is reset with: a numpy ``Generator`` seeded with the bot's stream key,
    for anything the bot draws itself, which also carries that :class:`Stream` (``.stream``), from
    which :class:`bots.PolicyBot` draws its moves."""

    def __init__(self, key: int) -> None:
        super().__init__(np.random.PCG64(key & M64))
        self.stream = Stream(key)
        self.senses = Stream(sense_key(key))
        """The stream :class:`bots.PolicyBot` draws its windows from under chosen sensing."""


# --- the same numbers for a batch of games, with numpy ---------------------------------------

_U64 = np.uint64


def mix64s(z: np.ndarray) -> np.ndarray:
    """:func:`mix64` of each word of a uint64 array."""
    z = (z ^ (z >> _U64(30))) * _U64(C1)
    z = (z ^ (z >> _U64(27))) * _U64(C2)
    return z ^ (z >> _U64(31))


def seed_words(seeds: Sequence[int] | np.ndarray) -> np.ndarray:
    """:func:`seed_word` of each seed, as a uint64 array (a uint64 array is its own)."""
    if isinstance(seeds, np.ndarray) and seeds.dtype == np.uint64:
        return seeds
    if len(seeds) and (min(seeds) < 0 or max(seeds) > M64):
        return np.array([seed_word(s) for s in seeds], dtype=np.uint64)
    return np.array(seeds, dtype=np.uint64)


def chance_keys(seeds: Sequence[int] | np.ndarray, seat: str = "blind") -> np.ndarray:
    """:func:`chance_key` of each seed."""
    return mix64s(seed_words(seeds) ^ _U64(label("chance" if seat == "blind" else f"chance {seat}")))


def sense_keys(keys: np.ndarray) -> np.ndarray:
    """:func:`sense_key` of each key."""
    return mix64s(keys.astype(np.uint64) ^ _U64(label("sense")))


def bot_keys(seeds: Sequence[int] | np.ndarray, seat: str, spec: str) -> np.ndarray:
    """:func:`bot_key` of each seed for one bot and seat."""
    return mix64s(mix64s(seed_words(seeds)) ^ _U64(label(f"bot {seat} {spec}")))


def words(keys: np.ndarray, count: int) -> np.ndarray:
    """Words ``0 .. count-1`` of each key's stream: shape ``(len(keys), count)``."""
    steps = (np.arange(1, count + 1, dtype=np.uint64) * _U64(GAMMA))[None, :]
    return mix64s(keys.astype(np.uint64)[:, None] + steps)


def uniforms(keys: np.ndarray, count: int) -> np.ndarray:
    """``uniform()`` draws ``0 .. count-1`` of each key's stream."""
    return (words(keys, count) >> _U64(11)).astype(np.float64) * (1.0 / (1 << 53))


def belows(keys: np.ndarray, n: int, count: int) -> np.ndarray:
    """``below(n)`` draws ``0 .. count-1`` of each key's stream (``n`` at most 2**11)."""
    if not 1 <= n <= 2048:
        raise ValueError(f"below(n) needs 1 <= n <= 2048 here, got {n}")
    return ((words(keys, count) >> _U64(11)) * _U64(n)) >> _U64(53)


def word_at(keys: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Word ``index[i]`` of the stream keyed ``keys[i]``, for each ``i``
    (:meth:`~rbt_arena.rules.streams.Stream.word`)."""
    return mix64s(keys.astype(np.uint64) + (index.astype(np.uint64) + _U64(1)) * _U64(GAMMA))


def uniform_at(keys: np.ndarray, index: np.ndarray) -> np.ndarray:
    """``uniform()`` draw ``index[i]`` of each stream."""
    return (word_at(keys, index) >> _U64(11)).astype(np.float64) * (1.0 / (1 << 53))


def below_at(keys: np.ndarray, index: np.ndarray, n: int) -> np.ndarray:
    """``below(n)`` draw ``index[i]`` of each stream (``n`` at most 2**11)."""
    return (((word_at(keys, index) >> _U64(11)) * _U64(n)) >> _U64(53)).astype(np.int64)
