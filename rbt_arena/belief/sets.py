"""The blind seat's exact belief on any board, as arrays: every set of sighted marks that agrees
with what it has seen, weighted by the opponent model.

The blind seat knows its own marks; a board of its belief is the sighted seat's marks, one
``uint64`` mask (:data:`~rbt_arena.rules.board.MASK`). An update is the paper's (Eq. 2), as
:mod:`rbt_arena.belief.exact` does it on the 3x3 position tables: play the blind move on every board
(dropping those where it was illegal or ended the game), spread each board over the opponent model's
replies (dropping those that ended it), keep the boards that show what the window showed, merge
equal boards and renormalise. On the 3x3 board it is that belief (``tests/test_belief_sets.py``);
beyond, it is what the bots keep while it is small (``belief=auto``), and what the particle filter
is checked against.

    >>> from rbt_arena.rules.game import Game
    >>> tracker = SetTracker(Game.make(window="2x2", board="4x4"))
    >>> b = tracker.start(((0, 1, 4, 5), "...."))
    >>> b = tracker.update(b, 5, ((1, 2, 5, 6), "..X."))   # X played 5; the reply is out of view
    >>> len(b), round(float(b.probs.sum()), 12)             # any of the 12 empty cells not shown empty
    (12, 1.0)

When the sighted seat does what its model rules out (a ``minimax`` model meeting a random
player), the history has probability 0 under the model; the belief is then the posterior under
the ``uniform`` model, and the model is used again from there, as the 3x3 tracker does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rbt_arena.errors import ImpossibleObservation, InvalidValue
from rbt_arena.fully_observable.engine import Engine, engine_for
from rbt_arena.jit import njit
from rbt_arena.rules.game import GOES_ON_CODE, MASK, Game, Seat
from rbt_arena.rules.history import Observation, window_masks
from rbt_arena.rules.kernels import bits, board_arrays, is_set, place


@dataclass(frozen=True, eq=False)
class BoardSet:
    """The belief: the blind seat's marks ``own``, each possible mask of sighted marks
    (``sighted``, sorted, distinct) with its probability, and the history it follows."""

    own: int
    sighted: np.ndarray
    probs: np.ndarray
    history: tuple = ()

    def __len__(self) -> int:
        return len(self.sighted)

    def texts(self, game: Game) -> dict[str, float]:
        """``{text board: probability}`` (X and O as the game marks them)."""
        blind, other = game.mark(Seat.BLIND), game.mark(Seat.SIGHTED)
        out = {}
        for mask, p in zip(self.sighted.tolist(), self.probs.tolist()):
            out["".join(blind if self.own >> c & 1 else other if mask >> c & 1 else "."
                        for c in range(game.geometry.cells))] = p
        return out


@njit
def _replies(own: np.ndarray, sighted: np.ndarray, probs: np.ndarray, pi: np.ndarray, full: np.uint64,
             through_start: np.ndarray, through_lines: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every board after each reply the model gives it a chance, where the game goes on, with
    its weight (unmerged)."""
    n = pi.shape[1]
    boards = np.empty(sighted.shape[0] * n, dtype=np.uint64)
    weights = np.empty(sighted.shape[0] * n)
    count = 0
    for i in range(sighted.shape[0]):
        occupied = own[i] | sighted[i]
        for c in range(n):
            w = probs[i] * pi[i, c]
            if w <= 0.0 or is_set(occupied, c):
                continue
            after, result = place(sighted[i], own[i], c, full, through_start, through_lines)
            if result != GOES_ON_CODE:
                continue  # the reply won or filled the board
            boards[count] = after
            weights[count] = w
            count += 1
    return boards[:count], weights[:count]


def merged(sighted: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Equal boards as one, their weights added (sorted by mask)."""
    unique, inverse = np.unique(sighted, return_inverse=True)
    return unique, np.bincount(inverse.reshape(-1), weights=weights, minlength=len(unique))


class SetTracker:
    """Exact beliefs of one game's settings under one opponent model (see the module)."""

    def __init__(self, game: Game, opponent_model: str = "uniform", engine: Engine | None = None) -> None:
        self.game = game
        self.engine = engine or engine_for(game.geometry, opponent_model)
        self.opponent_model = self.engine.opponent_model
        self.arrays = board_arrays(game.geometry)
        self._uniform = None if self.opponent_model == "uniform" else SetTracker(game, "uniform")

    def _pi(self, own: int, sighted: np.ndarray) -> np.ndarray:
        """The model's reply distribution at each board (the sighted seat to move)."""
        if self.opponent_model == "uniform":
            empty = 1.0 - bits(np.uint64(own) | sighted, self.game.geometry.cells)
            return empty / empty.sum(axis=1, keepdims=True)
        return self.engine.model_rows(sighted, np.full(len(sighted), own, dtype=MASK))

    def replies(self, own: int, sighted: np.ndarray, probs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every board after the model's reply, where the game goes on, merged, with its weight
        (unnormalised: the weights sum to the probability that the game goes on)."""
        boards, weights = _replies(np.full(len(sighted), own, dtype=MASK), sighted, probs, self._pi(own, sighted),
                                   self.arrays.full, self.arrays.through_start, self.arrays.through_lines)
        return merged(boards, weights)

    def opening(self) -> tuple[np.ndarray, np.ndarray]:
        """The boards after the sighted seat's opening move (when it moves first), with their weights."""
        return self.replies(0, np.zeros(1, dtype=MASK), np.ones(1))

    def moved(self, belief: BoardSet, action: int) -> tuple[int, np.ndarray, np.ndarray]:
        """The blind move ``action`` on every board: the blind seat's marks after it, and the boards
        where the game goes on with their (unnormalised) probabilities."""
        geometry = self.game.geometry
        own, ends = geometry.place(belief.own, 0, action)  # on its own marks: onto one of them, or a line
        if ends is not None:
            raise InvalidValue(f"after move {action} the game does not go on: there is no next window")
        goes_on = geometry.place_many(belief.own, belief.sighted, action)[1] == GOES_ON_CODE
        return own, belief.sighted[goes_on], belief.probs[goes_on]

    def _observe(self, own: int, sighted: np.ndarray, weights: np.ndarray, obs: Observation,
                 history: tuple) -> BoardSet:
        window, shown_own, shown = window_masks(self.game, obs)
        keep = (sighted & window) == shown
        if (own & window) != shown_own or not keep.any() or weights[keep].sum() <= 0:
            raise ImpossibleObservation(f"no board of the belief shows {obs[1]!r} at cells {list(obs[0])}")
        return BoardSet(own, sighted[keep], weights[keep] / weights[keep].sum(), history)

    def _fall_back(self, history: tuple) -> BoardSet:
        """The uniform model's belief after ``history`` (the model ruled the history out)."""
        if self._uniform is None:
            raise ImpossibleObservation(f"no board agrees with the history {history!r}")
        belief = self._uniform.start(history[0])
        for i in range(1, len(history), 2):
            belief = self._uniform.update(belief, history[i], history[i + 1])
        return BoardSet(belief.own, belief.sighted, belief.probs, history)

    def start(self, obs: Observation) -> BoardSet:
        """The belief at the blind seat's first turn, after its first window ``obs``."""
        sighted, weights = np.zeros(1, dtype=MASK), np.ones(1)
        if not self.game.blind_first:  # the sighted seat opened on the empty board
            sighted, weights = self.opening()
        try:
            return self._observe(0, sighted, weights, obs, (obs,))
        except ImpossibleObservation:
            return self._fall_back((obs,))

    def update(self, belief: BoardSet, action: int, obs: Observation) -> BoardSet:
        """The belief after the blind seat's ``action``, the sighted reply and the window ``obs``."""
        history = belief.history + (action, obs)
        own, sighted, probs = self.moved(belief, action)
        sighted, weights = self.replies(own, sighted, probs)
        try:
            return self._observe(own, sighted, weights, obs, history)
        except ImpossibleObservation:
            return self._fall_back(history)

    def belief(self, history: tuple) -> BoardSet:
        """The belief after a whole blind history ``(obs_0, a_0, obs_1, ...)``."""
        belief = self.start(history[0])
        for i in range(1, len(history), 2):
            belief = self.update(belief, history[i], history[i + 1])
        return belief


__all__ = ["BoardSet", "Observation", "SetTracker", "merged", "window_masks"]
