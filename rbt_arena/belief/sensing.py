"""Where to look: the sense rules of the belief bots under chosen sensing, as functions of a belief.

Under chosen sensing (:class:`rbt_arena.rules.game.Sensing`) a blind seat picks the window it is
shown. Before it looks, its belief is the *predictive* one: its boards after its own move and
the opponent model's reply, with their probabilities. A window placement splits those boards by
what they would show there (the opponent's marks inside it: the seat knows its own). A rule
scores each placement from that split:

- ``entropy``: the expected entropy of the belief after the window, to be made as small as
  possible; it is the belief's entropy less the entropy of what the window shows, so the rule
  looks where the outcome is least predictable;
- ``voi``: the expected value after the window, ``Σ_c P(c) V(β_c)``, to be made as large as
  possible, with ``V`` the bot's own value of a belief (the Q-mixture's
  ``max_a Σ_s β(s) Q(s, a)``: a one-step value of information; the optimal bot's exact value
  makes it the optimal sense).

The sense is drawn uniformly among the best placements (within 1e-12), with the bot's stream.

    >>> import numpy as np
    >>> boards, probs = np.array([0b001, 0b100]), np.array([0.5, 0.5])   # O at cell 0 or at cell 2
    >>> expected_entropy(boards, probs, [0b011, 0b110, 0b101]).round(3).tolist()
    [0.0, 0.0, 0.0]
    >>> expected_entropy(boards, probs, [0b010, 0b011]).round(3).tolist()   # cell 1 shows nothing
    [0.693, 0.0]
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from rbt_arena.errors import UnsupportedGame
from rbt_arena.rules.board import MASK
from rbt_arena.rules.settings import Settings

RULES = ("random", "entropy", "voi")
"""The sense rules of the belief bots (``sense=...``)."""

TOLERANCE = 1e-12
"""Placements whose scores differ by less are equally good."""


def check_rule(rule: str) -> str:
    if rule not in RULES:
        raise ValueError(f"unknown sense {rule!r}; choose one of: {', '.join(RULES)}")
    return rule


def require_chosen(who: str, rule: str, game: Settings) -> None:
    """An error naming the fix if ``rule`` chooses windows in a game that draws them at random
    (else the rule would be silently unused)."""
    if rule != "random" and not game.chosen:
        raise UnsupportedGame(f"{who} chooses where to look (sense={rule}), but this game draws its windows at "
                              "random: add --sensing chosen, or leave sense out")


def draw(probs: np.ndarray, rng: np.random.Generator) -> int:
    """A placement drawn from a rule's distribution (uniform over its best) with ``rng``."""
    best = np.flatnonzero(probs > 0)  # the distribution is uniform on its support
    return int(best[rng.integers(len(best))]) if len(best) > 1 else int(best[0])


def groups(boards: np.ndarray, mask: int) -> tuple[np.ndarray, int]:
    """Which boards a placement (its cell ``mask``) cannot tell apart: a group number per board
    (numbered in order of first appearance is not promised) and the number of groups."""
    _, inverse = np.unique(np.asarray(boards, dtype=MASK) & np.uint64(mask), return_inverse=True)
    inverse = inverse.reshape(-1)
    return inverse, int(inverse.max()) + 1 if len(inverse) else 0


def _entropy(masses: np.ndarray) -> float:
    p = masses[masses > 0] / masses.sum()
    return float(-(p * np.log(p)).sum())


def expected_entropy(boards: np.ndarray, probs: np.ndarray, masks: Sequence[int]) -> np.ndarray:
    """The expected entropy (nats) of the belief ``(boards, probs)`` after each placement's window
    (``boards``: the opponent's marks on each board, as bit masks; ``probs`` need not sum to 1)."""
    probs = np.asarray(probs, dtype=np.float64)
    total = _entropy(probs)
    out = np.empty(len(masks))
    for i, mask in enumerate(masks):
        group, n = groups(boards, mask)
        out[i] = total - _entropy(np.bincount(group, weights=probs, minlength=n))
    return np.maximum(out, 0.0)


def expected_value(boards: np.ndarray, probs: np.ndarray, masks: Sequence[int],
                   value: Callable[[np.ndarray], float]) -> np.ndarray:
    """For each placement, ``Σ_c value(boards showing c)``: ``value(rows)`` is the *unnormalised*
    value of the sub-belief of those rows (its probability times its value)."""
    out = np.empty(len(masks))
    for i, mask in enumerate(masks):
        group, n = groups(boards, mask)
        out[i] = sum(value(np.flatnonzero(group == g)) for g in range(n))
    return out


def mixture_value(q: np.ndarray, probs: np.ndarray) -> Callable[[np.ndarray], float]:
    """The Q-mixture's unnormalised value of a sub-belief: ``max_a Σ_s p(s) Q(s, a)`` over its rows
    (``q``: a Q row per board; a cell occupied on a board is worth −1 there)."""
    q, probs = np.asarray(q), np.asarray(probs, dtype=np.float64)
    return lambda rows: float((probs[rows] @ q[rows]).max())


def best(scores: np.ndarray, maximise: bool = True) -> np.ndarray:
    """Uniform over the best placements (within :data:`TOLERANCE`)."""
    scores = np.asarray(scores, dtype=np.float64)
    if not maximise:
        scores = -scores
    top = scores >= scores.max() - TOLERANCE
    return top / top.sum()


def uniform(count: int) -> np.ndarray:
    return np.full(count, 1.0 / count)


def sense_distribution(rule: str, boards: np.ndarray, probs: np.ndarray, masks: Sequence[int],
                       value: Callable[[np.ndarray], float] | None = None) -> np.ndarray:
    """The placement distribution of ``rule`` at the predictive belief ``(boards, probs)``
    (``value`` for ``voi``: see :func:`expected_value`)."""
    if rule == "random" or not len(boards) or float(np.sum(probs)) <= 0:
        return uniform(len(masks))
    if rule == "entropy":
        return best(expected_entropy(boards, probs, masks), maximise=False)
    if value is None:
        raise ValueError("the voi rule needs the value of a belief")
    return best(expected_value(boards, probs, masks, value))


__all__ = ["RULES", "TOLERANCE", "best", "check_rule", "draw", "expected_entropy", "expected_value", "groups",
           "mixture_value", "require_chosen", "sense_distribution", "uniform"]
