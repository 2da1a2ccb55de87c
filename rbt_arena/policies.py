"""What the exact engines need of a player: its move distribution, as a function of what it knows.

A *blind policy* walks its information states: ``info_start()`` before the first window,
``info_next(state, action, obs)`` after its own move ``action`` (None before its first turn) and
the window ``obs = (cells, contents)`` that follows, and ``info_policy(state)``, the probability
of each cell. A *sighted policy* gives ``policy(board)`` for a full text board. Both must be pure
functions of their arguments. :class:`bots.PolicyBot` implements both; any object with these
methods will do. A *belief policy* is a blind policy that decides from its exact belief; the
layered engines evaluate it a blind turn at a time.

    >>> check_distribution([0.5, 0.5] + [0.0] * 7, 9, "my bot", "the empty board")
    array([0.5, 0.5, 0. , 0. , 0. , 0. , 0. , 0. , 0. ])

Before an engine asks a player anything, it resets it with :func:`reset_for_engine`: the seat,
the game, and the fixed generator ``Rng(0)`` (an engine draws nothing: it sums over the moves).
A player that cannot be evaluated is refused with :class:`~rbt_arena.errors.NotEvaluable`, by
:func:`as_blind_policy` and :func:`as_sighted_policy` or by :func:`distribution_missing`.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from itertools import accumulate
from typing import Any, Protocol, cast, runtime_checkable

import numpy as np

from rbt_arena.errors import BadPolicy, NotEvaluable
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import Rng

TOLERANCE = 1e-9
"""How far from 1 a move distribution may sum."""


@runtime_checkable
class BlindPolicy(Protocol):
    """A blind player whose move distribution depends on its information state."""

    def info_start(self) -> Hashable: ...

    def info_next(self, state: Any, action: int | None, obs: tuple[tuple[int, ...], str]) -> Hashable: ...

    def info_policy(self, state: Any) -> np.ndarray: ...


class SymmetricBlindPolicy(BlindPolicy, Protocol):
    """A blind policy that plays the same under the board's symmetries (``symmetric`` set in its
    class) and maps its information states by one (see :attr:`bots.base.PolicyBot.symmetric`)."""

    def info_image(self, state: Any, g: tuple[int, ...]) -> Hashable: ...


@runtime_checkable
class SensingBlindPolicy(BlindPolicy, Protocol):
    """A blind policy that also gives its window distribution under chosen sensing, after its
    move in an information state (:meth:`bots.PolicyBot.info_sense`)."""

    def info_sense(self, state: Any, action: int | None) -> np.ndarray: ...


@runtime_checkable
class SightedPolicy(Protocol):
    """A sighted player whose move distribution depends on the board (None: it has none)."""

    def policy(self, board: str) -> np.ndarray | None: ...


@runtime_checkable
class BeliefPolicy(BlindPolicy, Protocol):
    """A blind player whose moves are a function of its exact belief under its opponent model and
    of the cells it knows to be occupied (every :class:`bots.builtin.belief_bots.BeliefBot`)."""

    opponent_model: str

    def belief_policy(self, states: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray: ...


def reset_for_engine(player: object, seat: Seat, game: Game) -> None:
    """Reset ``player`` (if it has ``reset``) for ``seat`` in ``game`` as the exact engines do:
    with the fixed generator ``Rng(0)``, since an engine asks for distributions, never for draws."""
    reset = getattr(player, "reset", None)
    if callable(reset):
        reset(seat, Rng(0), game)


def distribution_missing(player: object) -> NotEvaluable:
    """The error for a blind player that does not expose its move distribution."""
    return NotEvaluable(f"bot {name_of(player)!r} cannot be evaluated exactly: it does not expose its move "
                        "distribution (subclass bots.PolicyBot and implement blind_policy)")


def as_blind_policy(player: object, game: Game | None = None) -> BlindPolicy:
    """``player`` as a :class:`BlindPolicy`, or :class:`~rbt_arena.errors.NotEvaluable` if its
    moves are not an exact function of its information state (a sampled belief, no
    ``info_policy``), or, under chosen sensing in ``game``, if it gives no window distribution."""
    if not getattr(player, "deterministic", True):
        raise NotEvaluable(f"bot {name_of(player)!r} cannot be evaluated exactly: its belief is sampled, so its "
                           "moves are not a function of what it has seen; play it (rbt match) for a Monte Carlo "
                           "estimate")
    if not isinstance(player, BlindPolicy):
        raise distribution_missing(player)
    if game is not None and game.chosen and not isinstance(player, SensingBlindPolicy):
        raise NotEvaluable(f"bot {name_of(player)!r} cannot be evaluated exactly under chosen sensing: it gives no "
                           "window distribution (subclass bots.PolicyBot; sense_policy is uniform unless overridden)")
    return player


def as_sighted_policy(player: object) -> SightedPolicy:
    """``player`` as a :class:`SightedPolicy` whose ``policy(board)`` gives distributions, or
    :class:`~rbt_arena.errors.NotEvaluable`."""
    if not isinstance(player, SightedPolicy) or player.policy("." * 9) is None:
        raise NotEvaluable(f"bot {name_of(player)!r} cannot be evaluated exactly as the sighted seat: its "
                           "policy(board) returns None")
    return player


def sense_weights(policy: BlindPolicy, game: Game, state: Any, last: int | None) -> np.ndarray:
    """The chance of each window placement (``game.placements`` order) before ``policy``'s next
    move, in its information state ``state`` after its move ``last`` (None before its first):
    uniform when the window is drawn, the policy's sense distribution (checked) when it is chosen.

        >>> sense_weights(None, Game(window=(3, 2)), (), None).tolist()   # drawn: no policy asked
        [0.5, 0.5]
    """
    n = len(game.placements)
    if not game.chosen:
        return np.full(n, 1.0 / n)
    probs = cast(SensingBlindPolicy, policy).info_sense(state, last)
    return check_distribution(probs, n, name_of(policy), state, "sense")


def check_distribution(probs: Any, cells: int, who: str, where: Any, what: str = "move") -> np.ndarray:
    """``probs`` as a float array if it is a move distribution over ``cells`` cells (``what`` may
    say ``"sense"``: over the window placements): non-negative, finite, summing to 1 within
    :data:`TOLERANCE`; else :class:`~rbt_arena.errors.BadPolicy` naming ``who`` and ``where``
    (the information state or board)."""
    try:
        arr = np.asarray(probs, dtype=np.float64)
    except (TypeError, ValueError):
        raise BadPolicy(f"{who} gave a {what} distribution that is not numbers ({probs!r}) at {where!r}") from None
    if arr.shape != (cells,):
        raise BadPolicy(f"{who} gave a {what} distribution of shape {arr.shape}, not ({cells},), at {where!r}")
    values = arr.tolist()  # plain floats: a few times quicker than numpy's reductions on 9 numbers
    total = sum(values)
    if min(values) >= 0 and math.isfinite(total) and abs(total - 1.0) <= TOLERANCE:
        return arr
    if not all(math.isfinite(v) for v in values):
        raise BadPolicy(f"{who} gave a {what} distribution with a non-finite value at {where!r}: {values}")
    if min(values) < 0:
        raise BadPolicy(f"{who} gave a {what} distribution with a negative probability at {where!r}: {values}")
    raise BadPolicy(f"{who} gave a {what} distribution that sums to {math.fsum(values)!r}, not 1, at {where!r}")


def checked_cdf(probs: Any, cells: int, who: str, where: Any, what: str = "move") -> list[float]:
    """The cumulative sums of ``probs`` (as ``np.cumsum`` gives them, in plain floats) once it
    passes :func:`check_distribution`: what a runner draws a move from."""
    values = probs.tolist() if isinstance(probs, np.ndarray) and probs.shape == (cells,) else None
    if values is None:
        values = check_distribution(probs, cells, who, where, what).tolist()
    cdf = list(accumulate(values))
    total = cdf[-1]
    if min(values) >= 0 and math.isfinite(total) and abs(total - 1.0) <= TOLERANCE:
        return cdf
    check_distribution(probs, cells, who, where, what)  # raises, naming what is wrong
    return cdf


def checked_cdfs(probs: np.ndarray, cells: int, who: str, wheres: Sequence[Any]) -> list[list[float]]:
    """:func:`checked_cdf` of each row of ``probs`` (row ``i`` at ``wheres[i]``), the same floats
    (``np.cumsum`` along a row adds in order, as ``accumulate`` does), checked in one pass."""
    cdfs = np.cumsum(probs, axis=1)
    totals = cdfs[:, -1]
    good = ((probs >= 0).all(axis=1) & np.isfinite(totals) & (np.abs(totals - 1.0) <= TOLERANCE)).tolist()
    return [cdf if ok else checked_cdf(row, cells, who, where)  # raises, naming what is wrong
            for cdf, ok, row, where in zip(cdfs.tolist(), good, probs, wheres)]


def name_of(player: object) -> str:
    """How messages name a player: its spec if it has one, else its class."""
    return getattr(player, "spec", "") or type(player).__name__
