"""The paper's blind bots: ``qmix`` (Q-mixture, i.e. QMDP) and ``maxbelief``."""

from __future__ import annotations

from typing import Any

import numpy as np

from bots.base import Bot, PolicyBot, allowed_cells, known_image, next_known, uniform_over
from bots.loading import load
from rbt_arena import memo
from rbt_arena.belief.exact import History, tracker
from rbt_arena.belief.layers import Beliefs
from rbt_arena.belief.particles import ParticleFilter
from rbt_arena.fully_observable.opponents import canonical, invariant, register, sighted_table
from rbt_arena.fully_observable.qvalues import (
    check_q,
    maximisers,
    mixture_values,
    most_probable,
    q_table,
    uniform_over_maximisers,
)
from rbt_arena.policies import reset_for_engine
from rbt_arena.rules.game import Game, Seat

# (bot key, information state) -> move distribution
_DECISIONS: dict[tuple, np.ndarray] = memo.table("belief bot decisions")


def _belief_kind(text: str) -> tuple[str, int | None]:
    """``"exact"``, or ``"particles"`` / ``"particles:n=N"`` and its number of particles."""
    if text == "exact":
        return text, None
    name, _, option = text.partition(":")
    if name == "particles":
        n_text = option.removeprefix("n=") if option.startswith("n=") or not option else None
        if n_text is None:
            raise ValueError(f"a particle belief takes n=N, got {option!r}")
        try:
            n = int(n_text) if n_text else 64
        except ValueError:
            n = 0
        if n < 1:
            raise ValueError(f"a particle belief needs n, a whole number of particles of at least 1, got {n_text!r}")
        return "particles", n
    raise ValueError(f"unknown belief {text!r}; choose exact or particles[:n=N]")


# (sighted spec, game) -> registered model name
_MODELS: dict[tuple[str, Game], str] = memo.table("bot opponent models")


def model_bot(name: str) -> Any:
    """The sighted bot of an opponent model ``bot:<spec>`` (None for the named models)."""
    if not (isinstance(name, str) and name.startswith("bot:")):
        return None
    bot = load(name.removeprefix("bot:"))
    if "sighted" not in bot.seats or type(bot).policy is Bot.policy:
        raise ValueError(f"opponent model {name!r} needs a sighted bot with a policy(board) (a bots.PolicyBot)")
    return bot


def model_for(bot: Bot, game: Game) -> str:
    """The registered opponent model of a sighted bot in ``game`` (its table built once)."""
    key = (bot.spec, game)
    found = _MODELS.get(key)
    if found is None:
        reset_for_engine(bot, Seat.SIGHTED, game)
        found = _MODELS[key] = register(sighted_table(bot.policy, game, bot.spec))
    return found


class BeliefBot(PolicyBot):
    """A blind bot that tracks the exact belief and decides from fully observable Q-values.

    Decisions are cached per information state (the belief is a function of the history), so a
    bot pays for each distinct history once per process.
    """

    seats = ("blind",)

    def __init__(self, opponent_model: str = "uniform", q: str = "expectimax", belief: str = "exact") -> None:
        self.model_bot = model_bot(opponent_model)
        self.opponent_model = opponent_model if self.model_bot else canonical(opponent_model)
        self.q = check_q(q)
        self.belief, self.particles = _belief_kind(belief)
        self.deterministic = self.particles is None  # a sampled belief is not a function of the history
        self.filter: ParticleFilter | None = None

    def check(self, game: Game) -> None:
        game.require_classic(f"the {self.spec or type(self).__name__} bot (exact beliefs)")

    def resolve_model(self, game: Game) -> None:
        """With ``opponent_model=bot:<spec>``: the sighted bot's table for ``game``, registered."""
        if self.model_bot is not None:
            self.opponent_model = model_for(self.model_bot, game)

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        self.check(game)
        self.resolve_model(game)
        if self.particles is not None and (self.filter is None or self.filter.game != game):
            self.filter = ParticleFilter(game, self.particles, self.opponent_model)
        super().reset(seat, rng, game)
        self.tracker = tracker(self.opponent_model, game.blind_first)
        self._key: tuple = (type(self).__name__, self.opponent_model, self.q, game.blind_first, self.extra_key())

    @property
    def Q(self) -> np.ndarray:
        """The fully observable Q table the bot mixes (computed once per process)."""
        return q_table(self.opponent_model, self.q)

    def prepare(self, game: Game) -> None:
        self.resolve_model(game)
        self.Q  # noqa: B018 - builds the cached table
        tracker(self.opponent_model, game.blind_first)  # and the tracker (its move lists are made on first use)

    def cache_group(self) -> tuple:
        return ("belief tracker", self.opponent_model)  # the one of rbt_arena.belief.exact.tracker()

    def extra_key(self) -> tuple:
        return ()

    # Information state: (belief node of the tracker, own marks, seen opponent marks); with a
    # particle belief, the ParticleBelief in place of the node (None before the first window).
    def info_start(self):
        return (-1, 0, 0) if self.filter is None else (None, 0, 0)

    def info_next(self, state, action, obs):
        node, own, seen = state
        known = next_known(own, seen, action, obs, self.game)
        if self.filter is not None:  # drawn from the bot's own seeded generator
            if node is None:
                return (self.filter.start(self.rng, obs), *known)
            return (self.filter.update(node, self.rng, action, obs), *known)
        return (self.tracker.child(node, action, obs), *known)

    def invariant(self, g: tuple[int, ...]) -> bool:
        """Whether the bot's play is unchanged by the board symmetry ``g`` (its opponent model is)."""
        return invariant(self.opponent_model, g)

    def info_image(self, state, g):
        node, own, seen = state
        return (self.tracker.image(node, g), *known_image(own, seen, g))

    def info_policy(self, state) -> np.ndarray:
        if self.filter is not None:
            belief, own, seen = state
            states, probs = belief.distribution()
            return self.decide(states, probs, allowed_cells(own, seen))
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

    def belief_policy(self, states: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        """The move distribution at the exact belief ``(states, probs)`` when ``allowed`` are the
        cells not known to be occupied (what :mod:`rbt_arena.exact.layered_evaluation` asks)."""
        return self.decide(states, probs, allowed)

    def belief_policies(self, beliefs: Beliefs, allowed: np.ndarray) -> np.ndarray:
        """:meth:`belief_policy` of every belief of ``beliefs`` (one row each) with its row of
        ``allowed``. The built-in bots compute all rows at once; a subclass that overrides
        :meth:`decide` or :meth:`belief_policy` is asked belief by belief."""
        off, states, probs = beliefs.offsets, beliefs.states, beliefs.probs
        return np.array([self.belief_policy(states[off[i]:off[i + 1]], probs[off[i]:off[i + 1]], allowed[i])
                         for i in range(len(beliefs))]).reshape(len(beliefs), 9)

    def _own_rules(self, cls: type[BeliefBot]) -> bool:
        """Whether this bot decides by ``cls``'s own rule (no subclass changed it)."""
        return type(self).decide is cls.decide and type(self).belief_policy is BeliefBot.belief_policy

    def decide(self, states: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class QMixBot(BeliefBot):
    """The paper's Q-mixture policy: argmax_a Σ_s β(s) Q(s, a) — the QMDP heuristic of Littman,
    Cassandra & Kaelbling (1995). Ties uniform; cells known to be occupied are never chosen."""

    symmetric = True

    def decide(self, states, probs, allowed):
        return uniform_over(maximisers(mixture_values(states, probs, self.Q), allowed))

    def belief_policies(self, beliefs: Beliefs, allowed: np.ndarray) -> np.ndarray:
        if not self._own_rules(QMixBot) or not len(beliefs):
            return super().belief_policies(beliefs, allowed)
        mixed = np.add.reduceat(beliefs.probs[:, None] * self.Q[beliefs.states], beliefs.offsets[:-1], axis=0)
        return uniform_over_maximisers(mixed, allowed)


class MaxBeliefBot(BeliefBot):
    """The paper's alternative: act on the most probable states S_max only.

    ``ties="average"`` (the paper's equation): argmax of the mean Q over S_max.
    ``ties="sample"``: greedy on one state drawn uniformly from S_max.
    """

    TIES = ("average", "sample")
    symmetric = True

    def __init__(self, opponent_model: str = "uniform", q: str = "expectimax", ties: str = "average",
                 belief: str = "exact"):
        super().__init__(opponent_model, q, belief)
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

    def belief_policies(self, beliefs: Beliefs, allowed: np.ndarray) -> np.ndarray:
        if not self._own_rules(MaxBeliefBot) or not len(beliefs):
            return super().belief_policies(beliefs, allowed)
        owner, starts = beliefs.owner, beliefs.offsets[:-1]
        high = np.maximum.reduceat(beliefs.probs, starts)
        top = beliefs.probs >= high[owner] - 1e-9  # S_max, entry by entry
        count = np.add.reduceat(top.astype(np.float64), starts)[:, None]
        if self.ties == "average":
            mean = np.add.reduceat(np.where(top[:, None], self.Q[beliefs.states], 0.0), starts, axis=0) / count
            return uniform_over_maximisers(mean, allowed)
        greedy = uniform_over_maximisers(self.Q[beliefs.states], allowed[owner])
        return np.add.reduceat(np.where(top[:, None], greedy, 0.0), starts, axis=0) / count


