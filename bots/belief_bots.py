"""The paper's blind bots: ``qmix`` (Q-mixture, i.e. QMDP) and ``maxbelief``."""

from __future__ import annotations

import numpy as np

from bots.base import PolicyBot, allowed_cells, known_image, next_known, uniform_over
from rbt_arena.belief import History, tracker
from rbt_arena.game import Game, Seat
from rbt_arena.opponents import canonical
from rbt_arena.qvalues import check_q, maximisers, mixture_values, most_probable, q_table

_DECISIONS: dict[tuple, np.ndarray] = {}  # (bot key, information state) -> move distribution


class BeliefBot(PolicyBot):
    """A blind bot that tracks the exact belief and decides from fully observable Q-values.

    Decisions are cached per information state (the belief is a function of the history), so a
    bot pays for each distinct history once per process.
    """

    seats = ("blind",)

    def __init__(self, opponent_model: str = "uniform", q: str = "expectimax") -> None:
        self.opponent_model = canonical(opponent_model)
        self.q = check_q(q)

    def check(self, game: Game) -> None:
        game.require_classic(f"the {self.spec or type(self).__name__} bot (exact beliefs)")

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        self.check(game)
        super().reset(seat, rng, game)
        self.tracker = tracker(self.opponent_model, game.blind_first)
        self._key: tuple = (type(self).__name__, self.opponent_model, self.q, game.blind_first, self.extra_key())

    @property
    def Q(self) -> np.ndarray:
        """The fully observable Q table the bot mixes (computed once per process)."""
        return q_table(self.opponent_model, self.q)

    def prepare(self, game: Game) -> None:
        self.Q  # noqa: B018 - builds the cached table
        tracker(self.opponent_model, game.blind_first)  # and the tracker's move tables

    def cache_group(self) -> tuple:
        return ("belief tracker", self.opponent_model)  # the one of rbt_arena.belief.tracker()

    def extra_key(self) -> tuple:
        return ()

    # Information state: (belief node of the tracker, own marks, seen opponent marks).
    def info_start(self):
        return (-1, 0, 0)

    def info_next(self, state, action, obs):
        node, own, seen = state
        return (self.tracker.child(node, action, obs), *next_known(own, seen, action, obs, self.game))

    def info_image(self, state, g):
        node, own, seen = state
        return (self.tracker.image(node, g), *known_image(own, seen, g))

    def info_policy(self, state) -> np.ndarray:
        key = (self._key, state)
        found = _DECISIONS.get(key)
        if found is None:
            node, own, seen = state
            found = _DECISIONS[key] = self.decide_node(node, allowed_cells(own, seen))
        return found

    def decide_node(self, node: int, allowed: np.ndarray) -> np.ndarray:
        """The move distribution at a belief node of the tracker."""
        belief = self.tracker.beliefs[node]
        return self.decide(belief.states, belief.probs, allowed)

    def blind_policy(self, history: History) -> np.ndarray:
        return self.info_policy(self.info_of(history))

    def decide(self, states: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class QMixBot(BeliefBot):
    """The paper's Q-mixture policy: argmax_a Σ_s β(s) Q(s, a) — the QMDP heuristic of Littman,
    Cassandra & Kaelbling (1995). Ties uniform; cells known to be occupied are never chosen."""

    symmetric = True

    def decide(self, states, probs, allowed):
        return uniform_over(maximisers(mixture_values(states, probs, self.Q), allowed))


class MaxBeliefBot(BeliefBot):
    """The paper's alternative: act on the most probable states S_max only.

    ``ties="average"`` (the paper's equation): argmax of the mean Q over S_max.
    ``ties="sample"``: greedy on one state drawn uniformly from S_max.
    """

    TIES = ("average", "sample")
    symmetric = True

    def __init__(self, opponent_model: str = "uniform", q: str = "expectimax", ties: str = "average"):
        super().__init__(opponent_model, q)
        if ties not in self.TIES:
            raise ValueError(f"unknown ties {ties!r}; choose one of: {', '.join(self.TIES)}")
        self.ties = ties

    def extra_key(self) -> tuple:
        return (self.ties,)

    def decide(self, states, probs, allowed):
        top = most_probable(states, probs)
        if self.ties == "average":
            return uniform_over(maximisers(self.Q[top].mean(axis=0), allowed))
        return np.mean([uniform_over(maximisers(self.Q[s], allowed)) for s in top], axis=0)


