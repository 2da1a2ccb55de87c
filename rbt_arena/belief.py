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
from functools import cached_property, lru_cache
from typing import Sequence

import numpy as np

from rbt_arena.opponents import canonical, policy_table
from rbt_arena.rules import (
    CELLS, CHILD, MARKS, ONGOING, OUTCOME, POSITIONS, WINDOW_CODE, board_to_text, code_texts,
    position_permutation,
)

Observation = tuple[tuple[int, ...], str]
History = tuple  # (Observation, int, Observation, int, ..., Observation)

_CODE = {ch: i for i, ch in enumerate(MARKS)}


class ImpossibleObservation(ValueError):
    """A window shows contents that no board of the belief has: the history has probability 0."""


@dataclass(eq=False)
class Belief:
    """Probabilities ``probs`` over the positions ``states`` (sorted, unique)."""

    states: np.ndarray
    probs: np.ndarray

    @cached_property
    def fingerprint(self) -> tuple[bytes, bytes]:
        """A hashable form (probabilities rounded to 12 decimals)."""
        return self.states.tobytes(), self.probs.round(12).tobytes()

    def as_dict(self) -> dict[str, float]:
        """``{text board: probability}``."""
        return {board_to_text(*POSITIONS[s]): float(p) for s, p in zip(self.states, self.probs)}

    def __len__(self) -> int:
        return len(self.states)


def permuted(belief: Belief, g: tuple[int, ...]) -> Belief:
    """``belief`` with every cell moved by the board symmetry ``g`` (cell c to g[c])."""
    mapped = position_permutation(g)[belief.states]
    order = np.argsort(mapped)
    return Belief(mapped[order], belief.probs[order])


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


@lru_cache(maxsize=None)
def _window_codes(cells: tuple[int, ...]) -> np.ndarray:
    """What the window ``cells`` shows on every position, as one integer (see ``WINDOW_CODE``)."""
    return CELLS[:, list(cells)] @ WINDOW_CODE[: len(cells)]


def group_by_window(states: np.ndarray, cells: tuple[int, ...]) -> dict[str, list[int]]:
    """Row indices of ``states`` grouped by what the window ``cells`` shows (contents text)."""
    codes = _window_codes(tuple(cells))[states].tolist()
    texts = code_texts(len(cells))
    groups: dict[str, list[int]] = {}
    for i, code in enumerate(codes):
        groups.setdefault(texts[code], []).append(i)
    return groups


def split(belief: Belief, cells: Sequence[int]) -> dict[Observation, Belief]:
    """:func:`observe` for every contents the window ``cells`` can show, in one pass."""
    cells = tuple(cells)
    out = {}
    for contents, rows in group_by_window(belief.states, cells).items():
        probs = belief.probs[rows]
        out[(cells, contents)] = Belief(belief.states[rows], probs / probs.sum())
    return out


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
    """Beliefs of blind histories as a graph of interned nodes (a belief is a function of its
    history, and histories with equal beliefs share their continuations).

    A node is a small integer: :meth:`root` and :meth:`child` move through the graph, ``beliefs``
    holds each node's belief. :meth:`belief` does the same for a whole history.

    When the opponent does something its model rules out (a ``minimax`` model meeting a random
    player), the history has probability zero under the model; the tracker then falls back to the
    posterior under the ``uniform`` model, which gives every legal history positive probability,
    and goes on with the model from there. A node therefore also remembers its fallback node.

    >>> t = Tracker("uniform", blind_first=True)
    >>> len(t.beliefs[t.root(((0, 1, 3, 4), "...."))])
    1
    """

    def __init__(self, opponent_model: str = "uniform", blind_first: bool = True) -> None:
        self.opponent_model = canonical(opponent_model)
        self.blind_first = blind_first
        self._fallback = None if self.opponent_model == "uniform" else Tracker("uniform", blind_first)
        self.beliefs: list[Belief] = []
        self._fallback_of: list[int | None] = []
        self._index: dict[tuple, int] = {}
        self.start = initial(self.opponent_model, blind_first)
        # (node, move) -> {window: child node}; node -1 with move None is the start.
        self._kids: dict[tuple, dict[Observation, int]] = {}
        self._priors: dict[tuple, Belief] = {}
        self._splits: dict[tuple, list] = {}  # (node, move, window cells) -> window_children
        self._images: dict[tuple, int] = {}  # (node, symmetry) -> node

    def intern(self, belief: Belief, fallback: int | None = None) -> int:
        """The node of ``belief`` (created if new)."""
        key = (belief.fingerprint, fallback)
        found = self._index.get(key)
        if found is None:
            found = self._index[key] = len(self.beliefs)
            self.beliefs.append(belief)
            self._fallback_of.append(fallback)
        return found

    def root(self, obs: Observation) -> int:
        """The node after the first window."""
        return self.child(-1, None, obs)

    def prior(self, node: int, action: int | None) -> Belief:
        """The belief after ``action`` and the opponent's reply, before the window, *unnormalised*
        (its weights sum to the probability that the game goes on); node −1 is the start."""
        found = self._priors.get((node, action))
        if found is None:
            found = self.start if node < 0 else advance(self.beliefs[node], action, self.opponent_model)
            self._priors[(node, action)] = found
        return found

    def window_children(self, node: int, action: int | None, cells: tuple[int, ...]) -> list[tuple[Observation, int, float]]:
        """Every ``(window, child node, probability)`` that the window ``cells`` can show after
        ``action``; the probabilities sum to P(game goes on)."""
        key = (node, action, cells)
        found = self._splits.get(key)
        if found is None:
            prior = self.prior(node, action)
            found = []
            for contents, rows in group_by_window(prior.states, cells).items():
                probs = prior.probs[rows]
                mass = float(probs.sum())
                obs = (cells, contents)
                fallback = None
                if self._fallback is not None:
                    fallback = self._fallback_child(node, action, obs)
                found.append((obs, self.intern(Belief(prior.states[rows], probs / mass), fallback), mass))
            self._splits[key] = found
        return found

    def _fallback_child(self, node: int, action: int | None, obs: Observation) -> int:
        """The fallback tracker's node after ``action`` and ``obs`` from ``node``'s fallback."""
        return self._fallback.child(self._fallback_of[node] if node >= 0 else -1, action, obs)

    def child(self, node: int, action: int | None, obs: Observation) -> int:
        """The node after ``action`` from ``node`` and the window ``obs``."""
        kids = self._kids.get((node, action))
        if kids is None:
            kids = self._kids[(node, action)] = {}
        found = kids.get(obs)
        if found is None:
            for seen, child, _ in self.window_children(node, action, obs[0]):
                kids[seen] = child
            found = kids.get(obs)
            if found is None:  # the model rules this window out
                if self._fallback is None:
                    observe(self.prior(node, action), *obs)  # raises, naming the window
                fallback = self._fallback_child(node, action, obs)
                found = kids[obs] = self.intern(self._fallback.beliefs[fallback], fallback)
        return found

    def image(self, node: int, g: tuple[int, ...]) -> int:
        """The node of ``node``'s belief with every cell moved by the board symmetry ``g``
        (cell c to g[c]). The start (−1) is its own image: the opening belief is symmetric."""
        if node < 0:
            return node
        found = self._images.get((node, g))
        if found is None:
            fallback = self._fallback_of[node]
            if fallback is not None:
                fallback = self._fallback.image(fallback, g)
            found = self._images[(node, g)] = self.intern(permuted(self.beliefs[node], g), fallback)
        return found

    def node(self, history: History) -> int:
        """The node of a whole history ``(obs_0, a_0, ..., obs_k)``."""
        node = self.root(history[0])
        for i in range(1, len(history), 2):
            node = self.child(node, history[i], history[i + 1])
        return node

    def belief(self, history: History) -> Belief:
        """The exact belief after ``history``."""
        return self.beliefs[self.node(history)]


_TRACKERS: dict[tuple[str, bool], Tracker] = {}


def tracker(opponent_model: str, blind_first: bool) -> Tracker:
    """The shared :class:`Tracker` of a model and move order (one per process)."""
    key = (canonical(opponent_model), bool(blind_first))
    if key not in _TRACKERS:
        _TRACKERS[key] = Tracker(*key)
    return _TRACKERS[key]
