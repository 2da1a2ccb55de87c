"""The paper's blind bots: ``qmix`` (Q-mixture, i.e. QMDP) and ``maxbelief``, on every board.

Each tracks a belief over the boards it cannot see and decides from fully observable Q-values
under it. On the 3x3 board the belief is exact (:mod:`rbt_arena.belief.exact`) and Q is a table
(:mod:`rbt_arena.fully_observable.qvalues`): these bots are exactly evaluated. Beyond, the belief is
the exact set of boards (:mod:`rbt_arena.belief.sets`) while it is small and particles after
(:mod:`rbt_arena.belief.particles`), and Q comes from :mod:`rbt_arena.fully_observable.engine`
(exact up to 4x4, searched ``depth`` plies beyond):

- ``belief=auto`` (the default; ``auto:n=N``, N = 256 unless given): the exact belief while it
  holds at most N boards, then N particles drawn from it; on 3x3 always the exact belief;
- ``belief=exact``: the exact belief however large it grows;
- ``belief=particles`` (``particles:n=N``, N = 64 unless given): N particles from the start.

Both seats blind (3x3), the belief is over the opponent's marks *and* what it has seen
(:mod:`rbt_arena.belief.blind_opponent`), with the opponent a blind bot: ``opponent_model=uniform``
is the ``random`` bot (uniform over the cells it does not know to be taken), ``minimax`` the
blind ``minimax`` bot, ``bot:<spec>`` any blind ``PolicyBot``. Q stays the fully observable
game's (the opponent seen, uniform or minimax), as the paper's method has it: the belief is
where the opponent's blindness enters.

Under chosen sensing they choose their windows by ``sense`` (:mod:`rbt_arena.belief.sensing`):
``random`` (the default: a uniform placement, today's game), ``entropy`` (the smallest expected
entropy of the belief after the window) or ``voi`` (the largest expected Q-mixture value after
it). Ties are broken with the bot's sense stream.

    >>> import bots
    >>> bot = bots.load("qmix:belief=auto:n=512,depth=3,sense=voi")
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bots.base import PolicyBot, allowed_cells, known_image, marks_in, next_known, uniform_over
from bots.builtin.belief_options import _belief_kind, blind_opponent, model_bot, model_for
from rbt_arena import jit, memo
from rbt_arena.belief import sensing
from rbt_arena.belief.exact import History
from rbt_arena.belief.layers import Beliefs
from rbt_arena.belief.nodes import tracker
from rbt_arena.belief.particles import ParticleBelief, ParticleFilter
from rbt_arena.belief.sets import SetTracker
from rbt_arena.belief.trackers import (
    BeliefTracker,
    BlindOpponentBeliefs,
    ExactTracker,
    Particles,
    SetBeliefs,
    SetsThenParticles,
    step,
)
from rbt_arena.errors import UnsupportedGame
from rbt_arena.fully_observable import network
from rbt_arena.fully_observable.engine import TABLE_MODELS, QSource, engine_for, q_source
from rbt_arena.fully_observable.opponents import canonical, invariant
from rbt_arena.fully_observable.qvalues import (
    check_q,
    maximisers,
    q_table,
    uniform_over_maximisers,
)
from rbt_arena.fully_observable.search import DEPTH
from rbt_arena.rules.game import MASK, Game, Seat
from rbt_arena.rules.positions import O_MASK, X_MASK

# (bot key, information state) -> move distribution
_DECISIONS: dict[tuple, np.ndarray] = memo.table("belief bot decisions")


class BeliefBot(PolicyBot):
    """A blind bot that tracks a belief and decides from fully observable Q-values.

    The belief is one :class:`~rbt_arena.belief.trackers.BeliefTracker`, chosen by :meth:`reset`
    from ``belief=`` and the game; a subclass gives only its rule (:meth:`decide_rows`). Where the
    belief is a function of the history, decisions are cached per information state, so a bot
    pays for each distinct history once per process.
    """

    seats = ("blind",)

    def __init__(self, opponent_model: str = "uniform", q: str = "expectimax", belief: str = "auto",
                 depth: int = DEPTH, sense: str = "random") -> None:
        self.sense_rule = sensing.check_rule(sense)
        self.model_spec = opponent_model
        self.model_error = ""  # why the model cannot be a sighted one (a blind bot: both-blind games only)
        try:
            self.model_bot = model_bot(opponent_model)
        except ValueError as exc:
            self.model_bot, self.model_error = None, str(exc)
        self.opponent_model = opponent_model if self.model_bot or self.model_error else canonical(opponent_model)
        self.q_model = self.opponent_model
        self.q = check_q(q)
        self.belief, self.particles = _belief_kind(belief)
        if not isinstance(depth, int) or isinstance(depth, bool) or depth < 1:
            raise ValueError(f"depth is a whole number of plies of at least 1, got {depth!r}")
        self.depth = depth
        self.deterministic = self.belief != "particles"  # a sampled belief is not a function of the history
        self.beliefs: BeliefTracker | None = None
        """The belief the bot tracks in its game (chosen by :meth:`reset`)."""

    def check(self, game: Game) -> None:
        who = f"the {self.spec or type(self).__name__} bot"
        sensing.require_chosen(who, self.sense_rule, game)
        if game.both_blind:
            if not game.is_classic:
                raise UnsupportedGame(f"{who} plays both-blind games on the 3x3 board only, got board "
                                      f"{game.rows}x{game.cols} k={game.k}")
            if self.belief == "particles":
                raise UnsupportedGame(f"{who} plays both-blind games on its exact belief only (belief=auto or exact)")
            return
        if self.model_error:
            raise UnsupportedGame(f"{self.model_error}; a blind bot is an opponent model in both-blind games only")
        path = network.parse_q(self.q)
        if path is not None:  # a learned Q is for one board and move order
            network.fitted(path, game)
        game.require_observation(who, chosen=True)
        if game.is_classic:
            return
        if type(self).decide is not BeliefBot.decide:
            raise UnsupportedGame(f"{who} decides on 3x3 position numbers (decide): it plays the 3x3 board only; "
                                  "a rule for any board is decide_rows")
        jit.require(f"{who} on the {game.rows}x{game.cols} board")
        if self.model_bot is not None:
            raise UnsupportedGame(TABLE_MODELS)

    def states_recur(self, game: Game) -> bool:
        return game.is_classic  # beyond, a belief is seldom met twice: no memo for the fast runner

    def blind_model(self) -> str:
        """The opponent model in a both-blind game: ``bot:<spec>`` (a blind bot) or a named one."""
        return self.model_spec if self.model_spec.startswith("bot:") else canonical(self.model_spec)

    def resolve_model(self, game: Game) -> None:
        """With ``opponent_model=bot:<spec>``: the sighted bot's table for ``game``, registered."""
        if game.both_blind:  # the model is a blind bot; Q is the fully observable game's
            model = self.blind_model()
            self.q_model = "uniform" if model.startswith("bot:") else model
            return
        if self.model_bot is not None:
            self.opponent_model = self.q_model = model_for(self.model_bot, game)

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        self.check(game)
        self.resolve_model(game)
        if game.both_blind:
            self.beliefs = BlindOpponentBeliefs(blind_opponent(self.blind_model(), game, Seat.parse(seat)))
            self.deterministic = True
            PolicyBot.reset(self, seat, rng, game)
            self._key: tuple = (type(self).__name__, "both blind", self.model_spec, self.q, game, self.seat,
                                self.extra_key())
            return
        self.beliefs = self._tracking(game)
        self.deterministic = self.beliefs.deterministic
        super().reset(seat, rng, game)
        self.tracker = tracker(self.opponent_model, game.blind_first)
        self._key = (type(self).__name__, self.opponent_model, self.q, game.blind_first, self.extra_key())

    def _tracking(self, game: Game) -> BeliefTracker:
        """The belief of ``belief=`` in ``game`` (its particle filter and board sets kept from the
        last game of the same settings)."""
        previous = self.beliefs
        if game.is_classic and self.belief != "particles":  # the 3x3 board's exact belief is the tracker's
            return ExactTracker(tracker(self.opponent_model, game.blind_first))
        if isinstance(previous, (Particles, SetBeliefs, SetsThenParticles)) and previous.game == game:
            return previous
        if self.belief == "particles":
            assert self.particles is not None
            return Particles(ParticleFilter(game, self.particles, self.opponent_model))
        sets = SetTracker(game, self.opponent_model)
        if self.belief == "exact":
            return SetBeliefs(sets)
        assert self.particles is not None
        return SetsThenParticles(sets, ParticleFilter(game, self.particles, self.opponent_model))

    @property
    def Q(self) -> np.ndarray:
        """The fully observable Q table the bot mixes on the 3x3 board (computed once per process)."""
        return q_table(self.q_model, self.q)

    def engine(self, game: Game) -> QSource:
        """The fully observable Q the bot mixes on a board beyond 3x3: the engine (one per
        process) or the learned model of ``q=net:model=PATH``."""
        return q_source(game, self.opponent_model, self.q, self.depth)

    def prepare(self, game: Game) -> None:
        self.resolve_model(game)
        if not game.is_classic:  # the exact tables or the compiled search, before workers fork
            self.check(game)
            engine = self.engine(game)
            engine.q_rows([0], [0])
            engine_for(game.geometry, self.opponent_model).model_rows([0], [0])
            return
        self.Q  # noqa: B018 - builds the cached table
        tracker(self.opponent_model, game.blind_first)  # and the tracker (its move lists are made on first use)

    def cache_group(self) -> tuple:
        return ("belief tracker", self.opponent_model)  # the one of rbt_arena.belief.nodes.tracker()

    def extra_key(self) -> tuple:
        return ()

    # Information state: (belief, own marks, seen opponent marks), the belief the tracker's own
    # value (rbt_arena.belief.trackers): a node of the 3x3 tracker, a BoardSet, a ParticleBelief,
    # a JointBelief; before the first window the tracker's ``before``.
    def info_start(self):
        assert self.beliefs is not None
        return (self.beliefs.before, 0, 0)

    def info_next(self, state, action, obs):
        node, own, seen = state
        assert self.beliefs is not None  # a sampled belief draws from the bot's own seeded generator
        return (step(self.beliefs, node, own, action, obs, self.rng),
                *next_known(own, seen, action, obs, self.game, self.seat))

    def info_dynamics(self) -> Any:
        # The 3x3 exact belief: (tracker node, own marks, seen marks), whatever the decision rule.
        if (not isinstance(self.beliefs, ExactTracker) or not self.game.is_classic
                or type(self).info_start is not BeliefBot.info_start
                or type(self).info_next is not BeliefBot.info_next):
            return None
        return ("belief tracker", self.opponent_model, self.game.blind_first)

    @property
    def batch_games(self) -> int:
        """Games per batch for the fast runner (:class:`bots.batch.DrawnSeat`): about half a
        million particles at once."""
        return max(64, (1 << 19) // (self.particles or 1))

    def batch_info(self) -> Any:
        if isinstance(self.beliefs, BlindOpponentBeliefs) or type(self).info_next is not BeliefBot.info_next:
            return None  # a subclass that moves its belief otherwise
        return self._next_exact if isinstance(self.beliefs, ExactTracker) else self._next_many

    def _next_exact(self, states: list, actions: list, observations: list, rngs: list) -> list:
        """:meth:`info_next` of many steps on the 3x3 exact belief: the tracker's children at once."""
        nodes = self.tracker.children([s[0] for s in states], actions, observations)
        mark = self.game.mark(self.seat.other)
        shown = self.__dict__.setdefault("_shown_marks", {}).setdefault(mark, {})  # a window's opponent marks
        out = []
        for node, (_, own, seen), action, obs in zip(nodes, states, actions, observations):
            marks = shown.get(obs)
            if marks is None:
                marks = shown[obs] = marks_in(obs, mark)
            out.append((node, own if action is None else own | 1 << action, seen | marks))
        return out

    def _next_many(self, states: list, actions: list, observations: list, rngs: list) -> list:
        """:meth:`info_next` of a batch of games: the particle beliefs of games at one turn in one
        call of :meth:`~rbt_arena.belief.particles.ParticleFilter.update_many`, exact sets (beyond
        3x3) game by game."""
        beliefs = self.beliefs
        particles = beliefs if isinstance(beliefs, Particles) else beliefs.particles if isinstance(
            beliefs, SetsThenParticles) else None
        out: list[Any] = [None] * len(states)
        starts: list[int] = []
        turns: dict[int, list[int]] = {}  # particle beliefs by turn: update_many takes one turn
        for i, (node, _, _) in enumerate(states):
            if isinstance(node, ParticleBelief):
                turns.setdefault(len(node.history), []).append(i)
            elif node is None and isinstance(beliefs, Particles):
                starts.append(i)
            else:
                rng, self.rng = self.rng, rngs[i]
                try:
                    out[i] = self.info_next(states[i], actions[i], observations[i])
                finally:
                    self.rng = rng
        if starts:
            assert particles is not None
            for i, b in zip(starts, particles.filter.start_many([rngs[i] for i in starts],
                                                                [observations[i] for i in starts])):
                out[i] = (b, *next_known(0, 0, None, observations[i], self.game, self.seat))
        for group in turns.values():
            assert particles is not None
            moved = particles.filter.update_many([states[i][0] for i in group], [rngs[i] for i in group],
                                                 [actions[i] for i in group], [observations[i] for i in group])
            for i, b in zip(group, moved):
                _, own, seen = states[i]
                out[i] = (b, *next_known(own, seen, actions[i], observations[i], self.game, self.seat))
        return out

    def invariant(self, g: tuple[int, ...]) -> bool:
        """Whether the bot's play is unchanged by the board symmetry ``g`` (its opponent model is)."""
        return invariant(self.opponent_model, g)

    def info_image(self, state, g):
        node, own, seen = state
        return (self.tracker.image(node, g), *known_image(own, seen, g))

    def info_policy(self, state) -> np.ndarray:
        beliefs = self.beliefs
        assert beliefs is not None
        belief, own, seen = state
        if not self.game.is_classic:
            boards, probs = beliefs.masks(belief, own)
            rows = self.engine(self.game).q_rows(np.full(len(boards), own, dtype=MASK), boards)
            return self.decide_rows(rows, probs, allowed_cells(own, seen, self.game.geometry.cells))
        if not beliefs.deterministic:
            return self.decide(*beliefs.positions(belief, own), allowed_cells(own, seen))
        key = (self._key, state)
        found = _DECISIONS.get(key)
        if found is None:
            if isinstance(beliefs, ExactTracker):
                found = self.decide_node(belief, allowed_cells(own, seen))
            else:
                found = self.decide(*beliefs.positions(belief, own), allowed_cells(own, seen))
            _DECISIONS[key] = found
        return found

    batches = False
    """Whether the rule's batch form (:meth:`belief_policies`) gives :meth:`decide`'s floats bit for
    bit (``tests/test_table_seats.py`` checks every belief of every paper window), so that the fast runner
    may take a ply's new decisions in one call."""

    def info_policies(self, states: list[Any]) -> np.ndarray | None:
        # The 3x3 exact belief only: the tracker's nodes, one batch of the rule for those not yet decided.
        if (not self.batches or not isinstance(self.beliefs, ExactTracker)
                or not self.game.is_classic or type(self).info_policy is not BeliefBot.info_policy):
            return None
        out = np.empty((len(states), 9))
        todo = []
        for i, state in enumerate(states):
            found = _DECISIONS.get((self._key, state))
            if found is None:
                todo.append(i)
            else:
                out[i] = found
        if todo:
            beliefs = [self.tracker.beliefs[states[i][0]] for i in todo]
            offsets = np.zeros(len(todo) + 1, dtype=np.int64)
            np.cumsum([len(b) for b in beliefs], out=offsets[1:])
            flat = Beliefs(offsets, np.concatenate([b.states for b in beliefs]),
                           np.concatenate([b.probs for b in beliefs]))
            rows = self.belief_policies(flat, np.array([allowed_cells(states[i][1], states[i][2]) for i in todo]))
            for i, row in zip(todo, rows):
                out[i] = _DECISIONS[(self._key, states[i])] = row
        return out

    # --- chosen sensing ---------------------------------------------------------------------

    def info_sense(self, state, action) -> np.ndarray:
        """The window distribution of the bot's ``sense`` rule after its ``action`` (None before its
        first window), from its predictive belief (memoised on the 3x3 exact belief)."""
        n = len(self.game.placements)
        if self.sense_rule == "random":
            return sensing.uniform(n)
        assert self.beliefs is not None
        exact_node = self.game.is_classic and self.beliefs.deterministic
        key = (self._key, "sense", self.sense_rule, self.game, state[0], action) if exact_node else None
        found = _DECISIONS.get(key) if key is not None else None
        if found is None:
            own, boards, weights, q = self.predictive(state, action)
            found = self.sense_from(own, boards, weights, q)
            if key is not None:
                _DECISIONS[key] = found
        return found

    def sense_from(self, own: int, boards: np.ndarray, weights: np.ndarray,
                   q: Any) -> np.ndarray:
        """The window distribution at a predictive belief: the opponent's marks on each board,
        their weights, and ``q()``, the boards' Q rows (asked only by ``voi``)."""
        masks = self.game.placement_masks
        if self.sense_rule != "voi":
            return sensing.sense_distribution(self.sense_rule, boards, weights, masks)
        return sensing.sense_distribution("voi", boards, weights, masks, self.belief_value(own, boards, weights, q()))

    def belief_sense(self, states: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """The window distribution at the predictive belief ``(states, weights)`` of 3x3 position
        numbers (what :mod:`rbt_arena.exact.layered_evaluation` asks under chosen sensing)."""
        if self.sense_rule == "random":
            return sensing.uniform(len(self.game.placements))
        theirs = O_MASK if self.game.blind_first else X_MASK
        own = int((X_MASK if self.game.blind_first else O_MASK)[states[0]]) if len(states) else 0
        return self.sense_from(own, theirs[states].astype(MASK), np.asarray(weights), lambda: self.Q[states])

    def belief_value(self, own: int, boards: np.ndarray, weights: np.ndarray, q: np.ndarray) -> Any:
        """The bot's (unnormalised) value of a sub-belief, for ``voi``: the Q-mixture's."""
        return sensing.mixture_value(q, weights)

    def predictive(self, state, action) -> tuple[int, np.ndarray, np.ndarray, Any]:
        """The belief after ``action`` and the model's reply, before the window: the bot's marks,
        the opponent's marks on each board, the weights (unnormalised), and a function giving
        the boards' Q rows."""
        node, own, seen = state
        assert self.beliefs is not None
        own, boards, weights, states = self.beliefs.predictive(node, own, action)
        if states is not None:  # the 3x3 board: the Q table's rows by position number
            return own, boards, weights, lambda: self.Q[states]
        engine = self.engine(self.game)
        return own, boards, weights, lambda: engine.q_rows(np.full(len(boards), own, dtype=MASK), boards)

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
        return (type(self).decide is BeliefBot.decide and type(self).decide_rows is cls.decide_rows
                and type(self).belief_policy is BeliefBot.belief_policy)

    def decide(self, states: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        """The move distribution at the belief ``(states, probs)`` of 3x3 position numbers: the
        bot's rule (:meth:`decide_rows`) on the Q table's rows of those positions."""
        return self.decide_rows(self.Q[states], probs, allowed)

    def decide_rows(self, q: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        """The bot's rule: the move distribution given the Q row of each board of the belief
        (``q``, one row per board, any board size), the boards' probabilities and the cells not
        known to be occupied."""
        raise NotImplementedError


class QMixBot(BeliefBot):
    """The paper's Q-mixture policy: argmax_a Σ_s β(s) Q(s, a) — the QMDP heuristic of Littman,
    Cassandra & Kaelbling (1995). Ties uniform; cells known to be occupied are never chosen."""

    symmetric = True

    @property
    def batches(self) -> bool:  # type: ignore[override]
        return self._own_rules(QMixBot) and type(self).belief_policies is QMixBot.belief_policies

    def decide_rows(self, q, probs, allowed):
        return uniform_over(maximisers(probs @ q, allowed), q.shape[1])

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
                 belief: str = "auto", depth: int = DEPTH, sense: str = "random"):
        super().__init__(opponent_model, q, belief, depth, sense)
        if ties not in self.TIES:
            raise ValueError(f"unknown ties {ties!r}; choose one of: {', '.join(self.TIES)}")
        self.ties = ties

    def extra_key(self) -> tuple:
        return (self.ties,)

    @property
    def batches(self) -> bool:  # type: ignore[override]
        # sampled ties average their rows in another order in the batch: not bit for bit
        return (self.ties == "average" and self._own_rules(MaxBeliefBot)
                and type(self).belief_policies is MaxBeliefBot.belief_policies)

    def decide_rows(self, q, probs, allowed):
        top = q[probs >= probs.max() - 1e-9]  # the rows of S_max (most_probable's states, in order)
        if self.ties == "average":
            return uniform_over(maximisers(top.mean(axis=0), allowed), q.shape[1])
        return np.mean([uniform_over(maximisers(row, allowed), q.shape[1]) for row in top], axis=0)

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


