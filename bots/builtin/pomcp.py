"""``pomcp``: an online POMDP planner for the blind seat, on every board (beyond the paper).

POMCP (Silver & Veness, 2010) plans each move by Monte Carlo tree search over histories: every
simulation draws a board from the belief, walks the tree of (move, window) histories choosing
moves by UCB1, draws the sighted reply from the opponent model and the window as the game draws
it, rolls out at random past the tree's edge, and backs the outcome up (+1, 0, −1). The move
played is the most visited one at the root. It is the standard baseline of the POMDP literature,
and unlike the Q-mixture it values what a move lets the bot see.

    >>> import bots
    >>> bot = bots.load("pomcp:simulations=500")

The belief is the particle filter of :mod:`rbt_arena.belief.particles` (``particles`` boards; it
never depletes), so the tree is built afresh each move from particles that agree with everything
seen. Parameters: ``simulations`` (per move, default 1000), ``particles`` (default 256),
``c`` (the exploration constant, default 1), ``opponent_model`` (``uniform``, ``minimax``,
``epsilon:<e>``). Every draw comes from the bot's own generator, so a seed replays a game; ties
between equally visited moves are broken by the bot's stream.

**The fully observable Q in the search** (``pomcp:leaf=q``). With ``leaf=q`` every history of the
tree holds particles: the root the belief's, a new history the simulated board and those of its
parent's particles, after its move and one reply each from the model
(:meth:`~rbt_arena.belief.particles.ParticleFilter.advance`, drawn once per move of the parent and
shared by the move's child histories), that its window shows, at most ``leaf_particles`` (default
16) in all. Their mean Q row is the history's Q-mixture, and it values the tree's edge instead of a
random rollout: a move's first visit returns its Q-mixture, and a new history returns the best
Q-mixture of its moves not known to be taken (the QMDP value of its particles, so what the next
window will show counts). ``prior=q`` (the default with ``leaf=q``) chooses moves by PUCT, as
AlphaZero does: ``mean(a) + c P(a) sqrt(N) / (1 + n(a))``, with ``P`` the softmax (temperature
``tau``, default 0.1) of the Q-mixture over the moves not known to be taken, and a move not yet
tried scored by its Q-mixture; ``prior=none`` keeps UCB1 (untried moves first). The Q is the
engine's (:mod:`rbt_arena.fully_observable.engine`: exact tables up to 16 cells, the ``depth``-ply
search beyond, default 2) for ``opponent_model`` and ``q``: ``minimax`` (the default: adversarial
values, which met the targets of ``docs/reproduction.md`` where expectimax values, saturated at +1
on boards the first player wins, did not), ``expectimax``, or a learned one (``q=net:model=PATH``,
:mod:`rbt_arena.fully_observable.network`). ``leaf=rollout``, the default, is the POMCP above, draw
for draw.

**Where to look** (chosen sensing, ``--sensing chosen``). ``sense=random`` (the default) draws
the window uniformly; ``sense=entropy`` and ``sense=voi`` choose it as the belief bots do
(:mod:`rbt_arena.belief.sensing`), at the predictive belief of the bot's particles, ``voi`` by the
Q-mixture of ``q`` after the window (``pomcp:leaf=q,sense=voi`` values its windows and its moves
with the same Q). A rule other than ``random`` in a game that draws its windows is an error.
"""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np

from bots.base import Bot, window_of
from rbt_arena import jit
from rbt_arena.belief import sensing
from rbt_arena.belief.particles import ParticleBelief, ParticleFilter
from rbt_arena.belief.trackers import Particles, step
from rbt_arena.fully_observable import network
from rbt_arena.fully_observable.engine import engine_for, q_source, scale_model
from rbt_arena.fully_observable.qvalues import check_q, q_table
from rbt_arena.fully_observable.search import DEPTH
from rbt_arena.rules.game import MASK, MOVER_RETURN, Game, Seat
from rbt_arena.rules.positions import position_numbers

LEAVES = ("rollout", "q")
"""How the tree's edge is valued (``leaf=``): a random rollout, or the fully observable Q."""
PRIORS = ("q", "none")
"""The tree policy (``prior=``): PUCT with the Q-mixture's softmax as the prior, or UCB1."""


class _Node:
    """A history of the search tree: its visits, per move its visits and summed return, and
    (with ``leaf=q`` or ``prior=q``) its particles and their Q-mixture."""

    __slots__ = ("visits", "counts", "totals", "children", "allowed", "boards", "mixture", "prior", "edges")

    def __init__(self, allowed: list[int], boards: np.ndarray | None = None,
                 mixture: np.ndarray | None = None) -> None:
        self.allowed = allowed
        """The moves not known to be taken (a history fixes the bot's marks and every window)."""
        self.visits = 0
        self.counts: dict[int, int] = {}
        self.totals: dict[int, float] = {}
        self.children: dict[tuple[int, int, int], _Node] = {}
        self.boards = boards
        """The sighted marks the history may have led to (the root's: the belief's particles)."""
        self.mixture = mixture
        """Their mean fully observable Q row: the Q-mixture of each move."""
        self.prior: tuple[list[tuple[int, float, float]], float] | None = None
        """PUCT's (move, Q-mixture, prior weight) of each move not known to be taken, and the
        weights' sum (made when first asked)."""
        self.edges: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        """Per move tried, the particles after it and one reply each, and their Q rows: every
        child history of the move keeps those its window shows (drawn once per move, not per
        child)."""


class POMCPBot(Bot):
    """POMCP for the blind seat (see the module docstring)."""

    seats = ("blind",)

    def __init__(self, simulations: int = 1000, particles: int = 256, c: float = 1.0,
                 opponent_model: str = "uniform", leaf: str = "rollout", prior: str | None = None,
                 q: str = "minimax", tau: float = 0.1, leaf_particles: int = 16, depth: int = DEPTH,
                 sense: str = "random") -> None:
        for name, value in (("simulations", simulations), ("particles", particles), ("leaf_particles", leaf_particles),
                            ("depth", depth)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} is a whole number of at least 1, got {value!r}")
        for name, number, low in (("c", c, 0.0), ("tau", tau, None)):
            if not (isinstance(number, (int, float)) and not isinstance(number, bool) and math.isfinite(number)
                    and (number >= 0 if low is not None else number > 0)):
                raise ValueError(f"{name} is a number {'of at least 0' if low is not None else 'above 0'}, "
                                 f"got {number!r}")
        if leaf not in LEAVES:
            raise ValueError(f"unknown leaf {leaf!r}; choose one of: {', '.join(LEAVES)}")
        prior = ("q" if leaf == "q" else "none") if prior is None else prior
        if prior not in PRIORS:
            raise ValueError(f"unknown prior {prior!r}; choose one of: {', '.join(PRIORS)}")
        self.simulations, self.particles, self.c, self.tau = simulations, particles, float(c), float(tau)
        self.opponent_model = scale_model(opponent_model)
        self.leaf, self.prior, self.q, self.leaf_particles = leaf, prior, check_q(q), leaf_particles
        self.depth = depth
        self.sense_rule = sensing.check_rule(sense)
        self.uses_q = leaf == "q" or prior == "q"
        self.needs_q = self.uses_q or self.sense_rule == "voi"  # the search's Q, or the window's value

    def check(self, game: Game) -> None:
        game.require_observation("the pomcp bot", chosen=True)
        sensing.require_chosen("the pomcp bot", self.sense_rule, game)
        if not game.is_classic and self.opponent_model != "uniform":
            jit.require(f"the pomcp bot's {self.opponent_model} model on the {game.rows}x{game.cols} board")
        if not game.is_classic and self.needs_q:
            jit.require(f"the pomcp bot's fully observable Q on the {game.rows}x{game.cols} board")
        path = network.parse_q(self.q)
        if path is not None and self.needs_q:  # a learned Q is for one board and move order
            network.fitted(path, game)

    def prepare(self, game: Game) -> None:
        self.check(game)
        if self.opponent_model != "uniform" and not game.is_classic:
            engine_for(game.geometry, self.opponent_model).model_rows([0], [0])
        if self.needs_q:
            self._q_rows(game, np.zeros(1, dtype=MASK), np.zeros(1, dtype=MASK))  # tables solved before workers fork

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        self.check(game)
        super().reset(seat, rng, game)
        if getattr(self, "_filter_game", None) != game:
            self.beliefs = Particles(ParticleFilter(game, self.particles, self.opponent_model))
            self._filter_game = game
            self._place = game.geometry.place  # the rule of a move, from the one place it lives
            self._masks = game.placement_masks
        self.belief: ParticleBelief | None = None
        self.last: int | None = None
        self.seen = 0  # the sighted marks any window has shown

    # --- the game --------------------------------------------------------------------------

    def sense(self, observation: dict, info: dict) -> int:
        """Under chosen sensing, before each move: ``sense=random`` (the default) draws the window
        uniformly; ``entropy`` and ``voi`` score each placement at the predictive belief, the
        particles after the bot's last move and the model's reply (:mod:`rbt_arena.belief.sensing`),
        ``voi`` with the Q-mixture of ``q`` as a belief's value. Ties: the bot's generator."""
        if self.sense_rule == "random":
            return super().sense(observation, info)
        own = 0 if self.belief is None else self.belief.own
        own, boards, weights, _ = self.beliefs.predictive(self.belief, own, self.last)
        value = None
        if self.sense_rule == "voi":
            q = self._q_rows(self.game, np.full(len(boards), own, dtype=MASK), np.asarray(boards, dtype=MASK))
            value = sensing.mixture_value(q, weights)
        masks = self.game.placement_masks
        return sensing.draw(sensing.sense_distribution(self.sense_rule, boards, weights, masks, value), self.rng)

    def act(self, observation: dict, info: dict) -> int:
        obs = window_of(observation, info, self.game)
        own = 0 if self.belief is None else self.belief.own
        self.belief = step(self.beliefs, self.belief, own, None if self.belief is None else self.last, obs, self.rng)
        window = sum(1 << c for c in obs[0])
        self.seen |= int(self.belief.boards[0]) & window  # every particle shows the window's marks
        own = self.belief.own
        allowed = self._allowed(own, self.seen)
        root = self._node(own, self.seen, self.belief.boards) if self.uses_q else _Node(allowed)
        boards = self.belief.boards.tolist()
        self._random = random.Random(int(self.rng.integers(2**63)))  # the search's draws, from the bot's generator
        if self.uses_q:  # the particles' replies, drawn from the bot's generator too
            self._replies = np.random.default_rng(int(self.rng.integers(2**63)))
        for _ in range(self.simulations):
            self._simulate(root, own, boards[self._random.randrange(len(boards))], self.seen, 0)
        most = max(root.counts.get(c, 0) for c in allowed)
        best = [c for c in allowed if root.counts.get(c, 0) == most]
        cell = best[int(self.rng.integers(len(best)))] if len(best) > 1 else best[0]
        self.last = cell
        return cell

    # --- the search ------------------------------------------------------------------------

    def _reply(self, own: int, sighted: int) -> int:
        """The opponent model's reply on a board (the sighted seat to move)."""
        if self.opponent_model == "uniform":
            empty = self._allowed(own, sighted)
            return empty[self._random.randrange(len(empty))]
        row = engine_for(self.game.geometry, self.opponent_model).model_rows([sighted], [own])[0].tolist()
        return self._random.choices(range(len(row)), weights=row)[0]

    def _step(self, own: int, sighted: int, cell: int) -> tuple[float | None, int, int]:
        """The blind move ``cell`` and the model's reply: the return if the game ended, and the
        boards after."""
        own, ended = self._place(own, sighted, cell)
        if ended is not None:  # onto a hidden mark the blind seat loses; k in a row wins
            return MOVER_RETURN[ended], own, sighted
        sighted, ended = self._place(sighted, own, self._reply(own, sighted))
        if ended is not None:
            return 0.0 - MOVER_RETURN[ended], own, sighted  # the model's return, negated (0.0, not -0.0)
        return None, own, sighted

    def _q_rows(self, game: Game, own: np.ndarray, sighted: np.ndarray) -> np.ndarray:
        """The blind seat's fully observable Q rows at boards (the blind seat to move)."""
        if game.is_classic:
            x, o = (own, sighted) if game.blind_first else (sighted, own)
            return q_table(self.opponent_model, self.q)[position_numbers(x, o)]
        return q_source(game, self.opponent_model, self.q, self.depth).q_rows(own, sighted)

    def _allowed(self, own: int, seen: int) -> list[int]:
        """The cells not in ``own | seen``, in order (a list: the search draws from it)."""
        return [c for c in range(self.game.geometry.cells) if not (own | seen) >> c & 1]

    def _node(self, own: int, seen: int, boards: np.ndarray) -> _Node:
        """The root: the history holding particles ``boards`` (the blind seat holding ``own``, to
        move, the windows having shown ``seen``)."""
        rows = self._q_rows(self.game, np.full(len(boards), own, dtype=MASK), boards)
        return _Node(self._allowed(own, seen), boards, rows.mean(axis=0))

    def _child(self, parent: _Node, own: int, seen: int, cell: int, placement: int, shown: int,
               sighted: int) -> _Node:
        """The history after ``parent``'s move ``cell`` and the window ``placement`` showing
        ``shown``, where the simulation's board is ``sighted``: its particles are the simulation's
        board and those of the parent's propagated through the move (the edge's) that the window
        shows, at most ``leaf_particles`` in all."""
        assert parent.boards is not None
        moved = own | 1 << cell
        edge = parent.edges.get(cell)
        if edge is None:
            after = self.beliefs.filter.advance(self._replies, own, parent.boards, cell)
            edge = parent.edges[cell] = after, self._q_rows(self.game, np.full(len(after), moved, dtype=MASK), after)
        after, rows = edge
        window = np.uint64(self._masks[placement])
        keep = np.flatnonzero((after & window) == np.uint64(shown))[: self.leaf_particles - 1]
        boards = np.concatenate([np.array([sighted], dtype=MASK), after[keep]])
        row = self._q_rows(self.game, np.array([moved], dtype=MASK), boards[:1])[0]
        mixture = (row + rows[keep].sum(axis=0)) / len(boards)
        return _Node(self._allowed(moved, seen | shown), boards, mixture)

    def _puct(self, node: _Node, allowed: list[int]) -> int:
        """PUCT's move: the mean return (an untried move: its Q-mixture) plus the prior's bonus."""
        if node.prior is None:  # a history's moves and mixture are fixed: its prior is made once
            assert node.mixture is not None
            mixture = node.mixture[allowed].tolist()
            top = max(mixture)
            weights = [math.exp((v - top) / self.tau) for v in mixture]
            node.prior = (list(zip(allowed, mixture, weights)), sum(weights))
        prior, total = node.prior
        scale = self.c * math.sqrt(node.visits) / total
        counts, totals = node.counts, node.totals
        best, cell = -math.inf, allowed[0]
        for c, v, w in prior:
            n = counts.get(c, 0)
            score = (totals[c] / n if n else v) + scale * w / (1 + n)
            if score > best:
                best, cell = score, c
        return cell

    def _simulate(self, node: _Node, own: int, sighted: int, seen: int, depth: int) -> float:
        allowed = node.allowed
        if self.leaf == "q" and depth and not node.visits:  # a new history: the QMDP value of its particles
            assert node.mixture is not None
            node.visits = 1
            return float(node.mixture[allowed].max())
        if self.prior == "q":
            cell = self._puct(node, allowed)
        else:
            untried = [c for c in allowed if c not in node.counts]
            if untried:
                cell = untried[self._random.randrange(len(untried))]
            else:
                log_n = math.log(node.visits)
                cell = max(allowed, key=lambda c: node.totals[c] / node.counts[c]
                           + self.c * math.sqrt(log_n / node.counts[c]))
        if cell not in node.counts:  # the tree's edge: the move's first value
            if self.leaf == "q":
                assert node.mixture is not None
                value = float(node.mixture[cell])
            else:
                value = self._rollout_from(own, sighted, seen, cell)
        else:
            ended, own2, sighted2 = self._step(own, sighted, cell)
            if ended is not None:
                value = ended
            else:
                placement = self._random.randrange(len(self._masks))
                shown = sighted2 & self._masks[placement]
                key = (cell, placement, shown)
                child = node.children.get(key)
                if child is None:
                    child = node.children[key] = (self._child(node, own, seen, cell, placement, shown, sighted2)
                                                  if self.uses_q else _Node(self._allowed(own2, seen | shown)))
                value = self._simulate(child, own2, sighted2, seen | shown, depth + 1)
        node.visits += 1
        node.counts[cell] = node.counts.get(cell, 0) + 1
        node.totals[cell] = node.totals.get(cell, 0.0) + value
        return value

    def _rollout_from(self, own: int, sighted: int, seen: int, cell: int) -> float:
        """Play ``cell``, then random blind moves (onto cells not known to be taken) against the
        model, to the end."""
        while True:
            ended, own, sighted = self._step(own, sighted, cell)
            if ended is not None:
                return ended
            seen |= sighted & self._masks[self._random.randrange(len(self._masks))]
            allowed = self._allowed(own, seen)
            cell = allowed[self._random.randrange(len(allowed))]

    def cache_group(self) -> Any:
        return self.spec


__all__ = ["POMCPBot"]
