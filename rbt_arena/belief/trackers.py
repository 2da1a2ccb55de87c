"""One interface to every belief a blind bot keeps: :class:`BeliefTracker`.

A tracker moves a belief along a blind seat's history and says what the belief holds. Each kind
of belief implements it:

- :class:`ExactTracker`: the exact belief on the 3x3 board, as nodes of
  :class:`rbt_arena.belief.nodes.Tracker` (a belief is a function of the history);
- :class:`SetBeliefs`: the exact set of boards on any board (:mod:`rbt_arena.belief.sets`);
- :class:`Particles`: the particle filter (:mod:`rbt_arena.belief.particles`);
- :class:`SetsThenParticles`: the exact set while it holds at most ``n`` boards, then ``n``
  particles drawn from it;
- :class:`BlindOpponentBeliefs`: the belief about a blind opponent, both seats blind
  (:mod:`rbt_arena.belief.blind_opponent`).

A bot picks one when it is reset and keeps only its decision rule; a planner plugs into the same
calls. Every call is told the seat's own marks ``own`` (before the move, for :meth:`update` and
:meth:`predictive`) and the seat's generator ``rng`` (used by the sampled beliefs only).

    >>> import numpy as np
    >>> from rbt_arena.belief.nodes import tracker
    >>> beliefs = ExactTracker(tracker("uniform", True))
    >>> node = beliefs.start(((0, 1, 3, 4), "...."), np.random.default_rng(0))
    >>> node = beliefs.update(node, 0, 4, ((1, 2, 4, 5), "..X."), np.random.default_rng(0))
    >>> states, probs = beliefs.positions(node, 1 << 4)
    >>> len(states), float(probs.sum())
    (5, 1.0)
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from rbt_arena.belief.blind_opponent import BlindOpponentTracker, JointBelief
from rbt_arena.belief.exact import Belief, advance, initial
from rbt_arena.belief.nodes import Tracker
from rbt_arena.belief.particles import ParticleBelief, ParticleFilter, systematic
from rbt_arena.belief.sets import BoardSet, SetTracker
from rbt_arena.rules.game import MASK, Game
from rbt_arena.rules.history import Observation
from rbt_arena.rules.positions import O_MASK, X_MASK

Generator = np.random.Generator


class BeliefTracker(Protocol):
    """How a blind seat's belief is tracked (see the module). ``B`` below is the tracker's own
    belief value: a node number, a :class:`~rbt_arena.belief.sets.BoardSet`, a
    :class:`~rbt_arena.belief.particles.ParticleBelief`, a
    :class:`~rbt_arena.belief.blind_opponent.JointBelief`."""

    before: Any
    """The belief slot of an information state before the seat's first window."""
    deterministic: bool
    """Whether the belief is a function of the history (then decisions may be memoised by it)."""

    def start(self, obs: Observation, rng: Generator) -> Any:
        """The belief at the seat's first turn, after its first window ``obs``."""

    def update(self, belief: Any, own: int, action: int, obs: Observation, rng: Generator) -> Any:
        """The belief after the seat (holding ``own``) plays ``action``, the opponent replies and
        the window ``obs`` is shown."""

    def masks(self, belief: Any, own: int) -> tuple[np.ndarray, np.ndarray]:
        """The opponent's marks on each board the belief holds (:data:`~rbt_arena.rules.board.MASK`
        masks) and their probabilities."""

    def positions(self, belief: Any, own: int) -> tuple[np.ndarray, np.ndarray]:
        """On the 3x3 board: the belief's boards as position numbers (sorted) and their probabilities."""

    def predictive(self, belief: Any, own: int, action: int | None) -> tuple[int, np.ndarray, np.ndarray,
                                                                               np.ndarray | None]:
        """The belief after ``action`` (None: before the first window) and the opponent's reply,
        before the window: the seat's marks, the opponent's marks on each board, their weights
        (unnormalised: they sum to the probability that the game goes on) and, on the 3x3 board,
        the boards' position numbers (None beyond)."""


def step(beliefs: BeliefTracker, belief: Any, own: int, action: int | None, obs: Observation,
         rng: Generator) -> Any:
    """:meth:`BeliefTracker.start` before the first move (``action`` None), else :meth:`~BeliefTracker.update`."""
    return beliefs.start(obs, rng) if action is None else beliefs.update(belief, own, action, obs, rng)


def _theirs(game_blind_first: bool) -> np.ndarray:
    """The opponent's marks of each 3x3 position number (the blind seat plays X when first)."""
    return O_MASK if game_blind_first else X_MASK


def _on_3x3(own: int, states: np.ndarray, weights: np.ndarray, blind_first: bool
            ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """A 3x3 predictive belief of position numbers as :meth:`BeliefTracker.predictive` gives it."""
    return own, _theirs(blind_first)[states].astype(MASK), np.asarray(weights), states


def _start_prior(own: int, opponent_model: str, blind_first: bool) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """The 3x3 predictive belief before the first window: the boards the game starts on."""
    start = initial(opponent_model, blind_first)
    return _on_3x3(own, start.states, start.probs, blind_first)


class ExactTracker:
    """The exact belief on the 3x3 board: nodes of the shared :class:`~rbt_arena.belief.nodes.Tracker`
    (node −1 is the start)."""

    before = -1
    deterministic = True

    def __init__(self, tracker: Tracker) -> None:
        self.tracker = tracker

    def start(self, obs: Observation, rng: Generator) -> int:
        return self.tracker.child(-1, None, obs)

    def update(self, belief: int, own: int, action: int, obs: Observation, rng: Generator) -> int:
        return self.tracker.child(belief, action, obs)

    def masks(self, belief: int, own: int) -> tuple[np.ndarray, np.ndarray]:
        states, probs = self.positions(belief, own)
        return _theirs(self.tracker.blind_first)[states].astype(MASK), probs

    def positions(self, belief: int, own: int) -> tuple[np.ndarray, np.ndarray]:
        found = self.tracker.beliefs[belief]
        return found.states, found.probs

    def predictive(self, belief: int, own: int, action: int | None) -> tuple[int, np.ndarray, np.ndarray,
                                                                               np.ndarray | None]:
        t = self.tracker
        if action is None:
            return _start_prior(own, t.opponent_model, t.blind_first)
        states, weights = t.prior(belief, action)
        return _on_3x3(own | 1 << action, np.asarray(states, dtype=np.int64), np.asarray(weights), t.blind_first)


class SetBeliefs:
    """The exact set of boards, on any board (:class:`~rbt_arena.belief.sets.SetTracker`)."""

    before = None
    deterministic = True

    def __init__(self, sets: SetTracker) -> None:
        self.sets = sets
        self.game: Game = sets.game

    def start(self, obs: Observation, rng: Generator) -> BoardSet:
        return self.sets.start(obs)

    def update(self, belief: BoardSet, own: int, action: int, obs: Observation, rng: Generator) -> BoardSet:
        return self.sets.update(belief, action, obs)

    def masks(self, belief: BoardSet, own: int) -> tuple[np.ndarray, np.ndarray]:
        return belief.sighted, belief.probs

    def positions(self, belief: BoardSet, own: int) -> tuple[np.ndarray, np.ndarray]:
        raise ValueError("the board sets are kept beyond the 3x3 board: use masks()")

    def predictive(self, belief: BoardSet | None, own: int, action: int | None
                   ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray | None]:
        return _set_predictive(self.sets, belief, own, action)


def _set_predictive(sets: SetTracker, belief: BoardSet | None, own: int, action: int | None
                    ) -> tuple[int, np.ndarray, np.ndarray, None]:
    """The predictive belief of a board set (any board), as :meth:`BeliefTracker.predictive`."""
    if action is None:
        boards, weights = (np.zeros(1, dtype=np.int64), np.ones(1)) if sets.game.blind_first else sets.opening()
        return own, boards, weights, None
    assert belief is not None
    own, boards, probs = sets.moved(belief, action)
    boards, weights = sets.replies(own, boards, probs)
    return own, boards, weights, None


class Particles:
    """``n`` particles (:class:`~rbt_arena.belief.particles.ParticleFilter`), drawn from the
    seat's generator: a belief is not a function of the history."""

    before = None
    deterministic = False

    def __init__(self, filter: ParticleFilter, sets: SetTracker | None = None) -> None:
        self.filter = filter
        self.game: Game = filter.game
        self._sets = sets  # the predictive beyond 3x3 (made when first asked)

    def start(self, obs: Observation, rng: Generator) -> ParticleBelief:
        return self.filter.start(rng, obs)

    def update(self, belief: ParticleBelief, own: int, action: int, obs: Observation,
               rng: Generator) -> ParticleBelief:
        return self.filter.update(belief, rng, action, obs)

    def masks(self, belief: ParticleBelief, own: int) -> tuple[np.ndarray, np.ndarray]:
        return belief.masks()

    def positions(self, belief: ParticleBelief, own: int) -> tuple[np.ndarray, np.ndarray]:
        return belief.distribution()

    def predictive(self, belief: ParticleBelief | None, own: int, action: int | None
                   ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray | None]:
        model = self.filter.opponent_model
        if self.game.is_classic:
            if action is None:
                return _start_prior(own, model, self.game.blind_first)
            assert belief is not None
            states, weights = belief.distribution()
            moved = advance(Belief(np.asarray(states, dtype=np.int32), np.asarray(weights)), action, model)
            return _on_3x3(own | 1 << action, moved.states, moved.probs, self.game.blind_first)
        if self._sets is None:
            self._sets = SetTracker(self.game, model)
        if action is None:
            return _set_predictive(self._sets, None, own, None)
        assert belief is not None
        boards, probs = belief.masks()
        return _set_predictive(self._sets, BoardSet(belief.own, boards, probs, belief.history), own, action)


class SetsThenParticles:
    """The exact set of boards while it holds at most ``n`` boards, then ``n`` particles drawn
    from it (systematically, from the seat's generator) and filtered from there."""

    before = None
    deterministic = False

    def __init__(self, sets: SetTracker, filter: ParticleFilter) -> None:
        self.exact, self.particles, self.n = SetBeliefs(sets), Particles(filter, sets), filter.n
        self.game: Game = sets.game

    def _bounded(self, belief: BoardSet, rng: Generator) -> BoardSet | ParticleBelief:
        if len(belief) <= self.n:
            return belief
        picks = systematic(rng, belief.probs, self.n)
        return ParticleBelief(belief.sighted[picks], np.full(self.n, 1.0 / self.n), belief.history,
                              own=belief.own, game=self.particles.game)

    def start(self, obs: Observation, rng: Generator) -> BoardSet | ParticleBelief:
        return self._bounded(self.exact.start(obs, rng), rng)

    def update(self, belief: BoardSet | ParticleBelief, own: int, action: int, obs: Observation,
               rng: Generator) -> BoardSet | ParticleBelief:
        if isinstance(belief, ParticleBelief):
            return self.particles.update(belief, own, action, obs, rng)
        return self._bounded(self.exact.update(belief, own, action, obs, rng), rng)

    def _of(self, belief: Any) -> Any:
        return self.particles if isinstance(belief, ParticleBelief) else self.exact

    def masks(self, belief: BoardSet | ParticleBelief, own: int) -> tuple[np.ndarray, np.ndarray]:
        return self._of(belief).masks(belief, own)

    def positions(self, belief: BoardSet | ParticleBelief, own: int) -> tuple[np.ndarray, np.ndarray]:
        return self._of(belief).positions(belief, own)

    def predictive(self, belief: BoardSet | ParticleBelief | None, own: int, action: int | None
                   ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray | None]:
        return self._of(belief).predictive(belief, own, action)


class BlindOpponentBeliefs:
    """The belief about a blind opponent's marks and what it has seen (both seats blind, 3x3)."""

    before = None
    deterministic = True

    def __init__(self, tracker: BlindOpponentTracker) -> None:
        self.tracker = tracker

    def start(self, obs: Observation, rng: Generator) -> JointBelief:
        return self.tracker.observe(self.tracker.start(), obs)

    def update(self, belief: JointBelief, own: int, action: int, obs: Observation, rng: Generator) -> JointBelief:
        return self.tracker.observe(self.tracker.moved(belief, own, action), obs)

    def masks(self, belief: JointBelief, own: int) -> tuple[np.ndarray, np.ndarray]:
        return belief.boards()

    def _numbers(self, own: int, boards: np.ndarray) -> np.ndarray:
        return np.array([self.tracker.position(own, int(b)) for b in boards], dtype=np.int64)

    def positions(self, belief: JointBelief, own: int) -> tuple[np.ndarray, np.ndarray]:
        """The boards' position numbers, in the order of :meth:`masks` (as the bot's decision
        rule has always met them), and their probabilities."""
        boards, probs = belief.boards()
        return self._numbers(own, boards), probs

    def predictive(self, belief: JointBelief | None, own: int, action: int | None
                   ) -> tuple[int, np.ndarray, np.ndarray, np.ndarray | None]:
        t = self.tracker
        joint = t.start() if action is None else t.moved(belief, own, action)  # type: ignore[arg-type]
        own = own if action is None else own | 1 << action
        boards, weights = joint.boards()
        return own, boards, weights, self._numbers(own, boards)


__all__ = ["BeliefTracker", "BlindOpponentBeliefs", "ExactTracker", "Particles", "SetBeliefs", "SetsThenParticles",
           "step"]
