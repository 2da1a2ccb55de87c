"""What the exact engines need of a player: its move distribution, as a function of what it knows.

A *blind policy* walks its information states: ``info_start()`` before the first window,
``info_next(state, action, obs)`` after its own move ``action`` (None before its first turn) and
the window ``obs = (cells, contents)`` that follows, and ``info_policy(state)``, the probability
of each cell. A *sighted policy* gives ``policy(board)`` for a full text board. Both must be pure
functions of their arguments. :class:`bots.PolicyBot` implements both; any object with these
methods will do.

    >>> check_distribution([0.5, 0.5] + [0.0] * 7, 9, "my bot", "the empty board")
    array([0.5, 0.5, 0. , 0. , 0. , 0. , 0. , 0. , 0. ])
"""

from __future__ import annotations

import math
from collections.abc import Hashable
from itertools import accumulate
from typing import Any, Protocol, runtime_checkable

import numpy as np

from rbt_arena.errors import BadPolicy

TOLERANCE = 1e-9
"""How far from 1 a move distribution may sum."""


@runtime_checkable
class BlindPolicy(Protocol):
    """A blind player whose move distribution depends on its information state."""

    def info_start(self) -> Hashable: ...

    def info_next(self, state: Any, action: int | None, obs: tuple[tuple[int, ...], str]) -> Hashable: ...

    def info_policy(self, state: Any) -> np.ndarray: ...


@runtime_checkable
class SightedPolicy(Protocol):
    """A sighted player whose move distribution depends on the board (None: it has none)."""

    def policy(self, board: str) -> np.ndarray | None: ...


def check_distribution(probs: Any, cells: int, who: str, where: Any) -> np.ndarray:
    """``probs`` as a float array if it is a move distribution over ``cells`` cells: non-negative,
    finite, summing to 1 within :data:`TOLERANCE`; else :class:`~rbt_arena.errors.BadPolicy`
    naming ``who`` and ``where`` (the information state or board)."""
    try:
        arr = np.asarray(probs, dtype=np.float64)
    except (TypeError, ValueError):
        raise BadPolicy(f"{who} gave a move distribution that is not numbers ({probs!r}) at {where!r}") from None
    if arr.shape != (cells,):
        raise BadPolicy(f"{who} gave a move distribution of shape {arr.shape}, not ({cells},), at {where!r}")
    values = arr.tolist()  # plain floats: a few times quicker than numpy's reductions on 9 numbers
    total = sum(values)
    if min(values) >= 0 and math.isfinite(total) and abs(total - 1.0) <= TOLERANCE:
        return arr
    if not all(math.isfinite(v) for v in values):
        raise BadPolicy(f"{who} gave a move distribution with a non-finite value at {where!r}: {values}")
    if min(values) < 0:
        raise BadPolicy(f"{who} gave a move distribution with a negative probability at {where!r}: {values}")
    raise BadPolicy(f"{who} gave a move distribution that sums to {math.fsum(values)!r}, not 1, at {where!r}")


def checked_cdf(probs: Any, cells: int, who: str, where: Any) -> list[float]:
    """The cumulative sums of ``probs`` (as ``np.cumsum`` gives them, in plain floats) once it
    passes :func:`check_distribution`: what a runner draws a move from."""
    values = probs.tolist() if isinstance(probs, np.ndarray) and probs.shape == (cells,) else None
    if values is None:
        values = check_distribution(probs, cells, who, where).tolist()
    cdf = list(accumulate(values))
    total = cdf[-1]
    if min(values) >= 0 and math.isfinite(total) and abs(total - 1.0) <= TOLERANCE:
        return cdf
    check_distribution(probs, cells, who, where)  # raises, naming what is wrong
    return cdf


def name_of(player: Any) -> str:
    """How messages name a player: its spec if it has one, else its class."""
    return getattr(player, "spec", "") or type(player).__name__
