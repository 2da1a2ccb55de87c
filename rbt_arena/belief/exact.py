"""Exact beliefs of the blind seat over full boards (the paper's belief update, Eq. 2).

A belief is a pair of arrays: position numbers (see :mod:`rbt_arena.rules.positions`) and probabilities.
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

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np

from rbt_arena import memo
from rbt_arena.errors import ImpossibleObservation, InvalidValue
from rbt_arena.fully_observable.opponents import canonical, policy_table
from rbt_arena.rules.game import MARKS
from rbt_arena.rules.positions import (
    CELLS,
    CHILD,
    ONGOING,
    OUTCOME,
    POSITIONS,
    board_to_text,
    code_texts,
    position_permutation,
    window_codes,
)

Observation = tuple[tuple[int, ...], str]
History = tuple  # (Observation, int, Observation, int, ..., Observation)

_CODE = {ch: i for i, ch in enumerate(MARKS)}


@dataclass(eq=False)
class Belief:
    """Probabilities ``probs`` over the positions ``states`` (sorted, unique)."""

    states: np.ndarray
    probs: np.ndarray

    @cached_property
    def fingerprint(self) -> tuple[bytes, bytes]:
        """A hashable form (probabilities rounded to 12 decimals)."""
        return self.states.tobytes(), self.probs.round(12).tobytes()

    @classmethod
    def of_lists(cls, states: list[int], probs: list[float]) -> Belief:
        """The belief of plain lists (see :meth:`lists`)."""
        return cls(np.array(states, dtype=np.int32), np.array(probs, dtype=np.float64))

    def lists(self) -> tuple[list[int], list[float]]:
        """States and probabilities as plain lists, which the updates below work on: beliefs hold
        a few dozen states, where a Python loop is 10x quicker than numpy's cost per call."""
        return self.states.tolist(), self.probs.tolist()

    def as_dict(self) -> dict[str, float]:
        """``{text board: probability}``."""
        return {board_to_text(*POSITIONS[s]): float(p) for s, p in zip(self.states, self.probs)}

    def __len__(self) -> int:
        return len(self.states)


def permuted(belief: Belief, g: tuple[int, ...]) -> Belief:
    """``belief`` with every cell moved by the board symmetry ``g`` (cell c to g[c])."""
    return Belief.of_lists(*_moved(*belief.lists(), g))


def _moved(states: list[int], probs: list[float], g: tuple[int, ...]) -> tuple[list[int], list[float]]:
    """:func:`permuted` on lists (states kept sorted)."""
    perm = _permutation_list(g)
    pairs = sorted(zip([perm[s] for s in states], probs))
    return [s for s, _ in pairs], [p for _, p in pairs]


@cache
def _permutation_list(g: tuple[int, ...]) -> list[int]:
    return position_permutation(g).tolist()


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
    return Belief.of_lists(*_advance(*belief.lists(), action, _moves(canonical(opponent_model))))


def _advance(states: list[int], probs: list[float], action: int, moves: _Moves) -> tuple[list[int], list[float]]:
    """:func:`advance` on plain lists. Each reply's weights are added state by state, the order of
    the ``np.bincount`` this replaced, so the numbers are the same to the last bit."""
    acc: dict[int, float] = {}
    for state, p in zip(states, probs):
        for reply, w in moves.replies(state, action):
            weight = p * w
            if weight > 0:
                acc[reply] = acc.get(reply, 0.0) + weight
    order = sorted(acc)
    return order, [acc[s] for s in order]


class _Moves:
    """Per (position, blind move): the positions after each reply of the opponent model that the
    game goes on from, with the model's probability of that reply (computed when first asked)."""

    def __init__(self, opponent_model: str) -> None:
        self.opponent_model = opponent_model
        self.found: dict[int, list[tuple[int, float]]] = {}

    @cached_property
    def _lists(self) -> tuple[list, list, list]:
        """The tables as lists, made on first use (a tracker that is never asked costs nothing)."""
        return policy_table(self.opponent_model).tolist(), CHILD.tolist(), (OUTCOME == ONGOING).tolist()

    def replies(self, state: int, action: int) -> list[tuple[int, float]]:
        key = state * 9 + action
        found = self.found.get(key)
        if found is None:
            pi, child, ongoing = self._lists
            after = child[state][action]
            found = self.found[key] = [] if after < 0 or not ongoing[after] else [
                (reply, w) for reply, w in zip(child[after], pi[after]) if reply >= 0 and w > 0 and ongoing[reply]
            ]
        return found


@memo.function("belief transitions")
def _moves(opponent_model: str) -> _Moves:
    return _Moves(opponent_model)


@memo.function("belief model arrays")
def _model_arrays(opponent_model: str) -> tuple[np.ndarray, np.ndarray]:
    """The model's move table and whether each position goes on, for :meth:`rbt_arena.belief.nodes.Tracker.children`."""
    return policy_table(opponent_model), OUTCOME == ONGOING


def observe(belief: Belief, cells: Sequence[int], contents: str) -> Belief:
    """Keep the states whose ``cells`` hold ``contents`` (over ``.XO``), renormalised."""
    cells = list(cells)
    if len(contents) != len(cells) or set(contents) - set(MARKS):
        raise InvalidValue(
            f"window contents must be {len(cells)} characters over '.XO' for cells {cells}, "
            f"got {contents!r}"
        )
    want = np.array([_CODE[ch] for ch in contents], dtype=np.int8)
    keep = np.all(CELLS[belief.states][:, cells] == want, axis=1)
    total = belief.probs[keep].sum()
    if total <= 0:
        raise ImpossibleObservation(f"no board in the belief shows {contents!r} at cells {cells}")
    return Belief(belief.states[keep], belief.probs[keep] / total)


@cache
def _window_codes(cells: tuple[int, ...]) -> list[int]:
    """:func:`rbt_arena.rules.positions.window_codes` as a list (for the loops over a few states here)."""
    return window_codes(cells).tolist()


def group_by_window(states: Sequence[int] | np.ndarray, cells: tuple[int, ...]) -> dict[str, list[int]]:
    """Row indices of ``states`` grouped by what the window ``cells`` shows (contents text), in
    order of first appearance."""
    codes, texts = _window_codes(tuple(cells)), code_texts(len(cells))
    groups: dict[str, list[int]] = {}
    for i, state in enumerate(states.tolist() if isinstance(states, np.ndarray) else states):
        groups.setdefault(texts[codes[state]], []).append(i)
    return groups


def split(belief: Belief, cells: Sequence[int]) -> dict[Observation, Belief]:
    """:func:`observe` for every contents the window ``cells`` can show, in one pass."""
    return {obs: Belief.of_lists(states, probs) for obs, states, probs, _ in _parts(*belief.lists(), tuple(cells))}


Part = tuple[Observation, list[int], list[float], float]


def _parts(states: list[int], probs: list[float], cells: tuple[int, ...]) -> list[Part]:
    """``(window, states, probabilities given it, its probability)`` for each contents the
    window ``cells`` shows on some of ``states`` (see :func:`group_by_window`)."""
    groups = group_by_window(states, cells)
    return [((cells, contents), *_part(states, probs, rows)) for contents, rows in groups.items()]


def _part(states: list[int], probs: list[float], rows: list[int]) -> tuple[list[int], list[float], float]:
    """The states at ``rows``, their probabilities normalised, and their mass."""
    weights = [probs[i] for i in rows]
    mass = _sum(weights)
    return [states[i] for i in rows], [w / mass for w in weights], mass


@cache
def _content_codes(n: int) -> dict[str, int]:
    return {text: code for code, text in enumerate(code_texts(n))}


def _sum_of(values: np.ndarray, start: int, stop: int) -> float:
    """:func:`_sum` of ``values[start:stop]`` (a contiguous float64 array)."""
    if stop - start >= 8:
        return float(np.add.reduce(values[start:stop]))
    total = 0.0
    for v in values[start:stop].tolist():
        total += v
    return total


def _sum(values: list[float]) -> float:
    """numpy's sum of ``values``, to the last bit: numpy adds fewer than 8 numbers in order (its
    pairwise summation starts at 8). Not ``sum()``, which compensates from Python 3.12 on."""
    if len(values) >= 8:
        return float(np.add.reduce(np.array(values)))
    total = 0.0
    for v in values:
        total += v
    return total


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
        raise InvalidValue(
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
