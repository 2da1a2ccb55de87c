"""Exact beliefs of the blind seat over full boards (the paper's Eq. belief_update, SPEC §3).

A belief is a pair of arrays: position numbers (see :mod:`rbt_arena.rules`) and probabilities.
Because the window placement is drawn independently of the board and is itself observed, one
update is: play the blind move in every state (dropping states where it was illegal or ended the
game), spread each state by the opponent model (dropping states where the reply ended the game),
keep the states that agree with the window's contents, renormalise.

    >>> posterior([4, 1], [([0, 1, 3, 4], "...X"), ([1, 2, 4, 5], "X.XO")])["OX..XO..."]
    0.125

A blind *history* is ``(obs_0, a_0, obs_1, a_1, ..., obs_k)``: the windows it was shown, each as
``(cells, contents)`` with contents over ``.XO`` in the order of ``cells``, and its own moves.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from rbt_arena.opponents import canonical, policy_table
from rbt_arena.rules import CELLS, CHILD, MARKS, ONGOING, OUTCOME, POSITIONS, board_to_text

Observation = tuple[tuple[int, ...], str]
History = tuple  # (Observation, int, Observation, int, ..., Observation)

_CODE = {ch: i for i, ch in enumerate(MARKS)}


class ImpossibleObservation(ValueError):
    """A window shows contents that no board of the belief has: the history has probability 0."""


@dataclass(frozen=True, eq=False)
class Belief:
    """Probabilities ``probs`` over the positions ``states`` (sorted, unique)."""

    states: np.ndarray
    probs: np.ndarray

    def as_dict(self) -> dict[str, float]:
        """``{text board: probability}``."""
        return {board_to_text(*POSITIONS[s]): float(p) for s, p in zip(self.states, self.probs)}

    def __len__(self) -> int:
        return len(self.states)


def _merge(states: np.ndarray, weights: np.ndarray) -> Belief:
    keep = weights > 0
    uniq, inverse = np.unique(states[keep], return_inverse=True)
    return Belief(uniq.astype(np.int32), np.bincount(inverse, weights=weights[keep]))


def initial(opponent_model: str = "uniform", blind_first: bool = True) -> Belief:
    """The belief before the blind seat's first window: the empty board, or the sighted seat's
    opening move spread by the opponent model."""
    if blind_first:
        return Belief(np.zeros(1, dtype=np.int32), np.ones(1))
    pi = policy_table(canonical(opponent_model))[0]
    return _merge(CHILD[0], pi)


def advance(belief: Belief, action: int, opponent_model: str = "uniform") -> Belief:
    """The blind move ``action`` and the opponent's reply, *unnormalised*: the weights sum to the
    probability that the game goes on."""
    after = CHILD[belief.states, action]
    ok = after >= 0
    ok[ok] = OUTCOME[after[ok]] == ONGOING
    after, probs = after[ok], belief.probs[ok]
    pi = policy_table(canonical(opponent_model))[after]  # (k, 9)
    replies = CHILD[after]  # (k, 9)
    weights = probs[:, None] * pi
    live = (replies >= 0) & (weights > 0)
    live[live] = OUTCOME[replies[live]] == ONGOING
    return _merge(replies[live], weights[live])


def observe(belief: Belief, cells: Sequence[int], contents: str) -> Belief:
    """Keep the states whose ``cells`` hold ``contents`` (over ``.XO``), renormalised."""
    cells = list(cells)
    if len(contents) != len(cells) or set(contents) - set(MARKS):
        raise ValueError(
            f"window contents must be {len(cells)} characters over '.XO' for cells {cells}, "
            f"got {contents!r}"
        )
    want = np.array([_CODE[ch] for ch in contents], dtype=np.int8)
    keep = np.all(CELLS[belief.states][:, cells] == want, axis=1)
    total = belief.probs[keep].sum()
    if total <= 0:
        raise ImpossibleObservation(f"no board in the belief shows {contents!r} at cells {cells}")
    return Belief(belief.states[keep], belief.probs[keep] / total)


def posterior(
    blind_moves: Sequence[int],
    windows: Sequence[tuple[Sequence[int], str]],
    opponent_model: str = "uniform",
    blind_first: bool = True,
) -> dict[str, float]:
    """The exact belief after ``blind_moves``, where ``windows[i]`` is the ``(cells, contents)``
    revealed after the i-th sighted move.

    >>> sorted(posterior([4], [([0, 1, 3, 4], "...X")]).values())[-1]
    0.2
    """
    expected = len(blind_moves) + (0 if blind_first else 1)
    if len(windows) != expected:
        raise ValueError(
            f"expected {expected} windows for {len(blind_moves)} blind moves "
            f"(blind_first={blind_first}), got {len(windows)}"
        )
    belief = initial(opponent_model, blind_first)
    pending = list(windows)
    if not blind_first:
        belief = observe(belief, *pending.pop(0))
    for move, (cells, contents) in zip(blind_moves, pending):
        belief = observe(advance(belief, move, opponent_model), cells, contents)
    return belief.as_dict()


class Tracker:
    """Beliefs of blind histories, memoised (a belief is a function of its history).

    When the opponent does something its model rules out (a ``minimax`` model meeting a random
    player), the history has probability zero under the model; the tracker then falls back to the
    posterior under the ``uniform`` model, which gives every legal history positive probability,
    and goes on with the model from there.

    >>> t = Tracker("uniform", blind_first=True)
    >>> len(t.belief((((0, 1, 3, 4), "...."),)))
    1
    """

    def __init__(self, opponent_model: str = "uniform", blind_first: bool = True) -> None:
        self.opponent_model = canonical(opponent_model)
        self.blind_first = blind_first
        self._start = initial(self.opponent_model, blind_first)
        self._memo: dict[History, Belief] = {}
        self._fallback = None if self.opponent_model == "uniform" else Tracker("uniform", blind_first)

    def belief(self, history: History) -> Belief:
        found = self._memo.get(history)
        if found is None:
            if len(history) == 1:
                prior = self._start
            else:
                prior = advance(self.belief(history[:-2]), history[-2], self.opponent_model)
            try:
                found = observe(prior, *history[-1])
            except ImpossibleObservation:
                if self._fallback is None:
                    raise
                found = self._fallback.belief(history)
            self._memo[history] = found
        return found


_TRACKERS: dict[tuple[str, bool], Tracker] = {}


def tracker(opponent_model: str, blind_first: bool) -> Tracker:
    """The shared :class:`Tracker` of a model and move order (one per process)."""
    key = (canonical(opponent_model), bool(blind_first))
    if key not in _TRACKERS:
        _TRACKERS[key] = Tracker(*key)
    return _TRACKERS[key]
