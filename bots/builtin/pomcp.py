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
``c`` (UCB1's exploration constant, default 1), ``opponent_model`` (``uniform``, ``minimax``,
``epsilon:<e>``). Every draw comes from the bot's own generator, so a seed replays a game; ties
between equally visited moves are broken by the bot's stream.
"""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np

from bots.base import Bot, window_of
from rbt_arena import jit
from rbt_arena.belief.particles import ParticleBelief, ParticleFilter
from rbt_arena.belief.trackers import Particles, step
from rbt_arena.fully_observable.engine import engine_for, scale_model
from rbt_arena.rules.game import MOVER_RETURN, Game, Seat


class _Node:
    """A history of the search tree: its visits, and per move its visits and summed return."""

    __slots__ = ("visits", "counts", "totals", "children")

    def __init__(self) -> None:
        self.visits = 0
        self.counts: dict[int, int] = {}
        self.totals: dict[int, float] = {}
        self.children: dict[tuple[int, int, int], _Node] = {}


class POMCPBot(Bot):
    """POMCP for the blind seat (see the module docstring)."""

    seats = ("blind",)

    def __init__(self, simulations: int = 1000, particles: int = 256, c: float = 1.0,
                 opponent_model: str = "uniform") -> None:
        for name, value in (("simulations", simulations), ("particles", particles)):
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} is a whole number of at least 1, got {value!r}")
        if not (isinstance(c, (int, float)) and math.isfinite(c) and c >= 0):
            raise ValueError(f"c is a number of at least 0, got {c!r}")
        self.simulations, self.particles, self.c = simulations, particles, float(c)
        self.opponent_model = scale_model(opponent_model)

    def check(self, game: Game) -> None:
        game.require_observation("the pomcp bot", chosen=True)
        if not game.is_classic and self.opponent_model != "uniform":
            jit.require(f"the pomcp bot's {self.opponent_model} model on the {game.rows}x{game.cols} board")

    def prepare(self, game: Game) -> None:
        self.check(game)
        if self.opponent_model != "uniform" and not game.is_classic:
            engine_for(game.geometry, self.opponent_model).model_rows([0], [0])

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

    def act(self, observation: dict, info: dict) -> int:
        obs = window_of(observation, info, self.game)
        own = 0 if self.belief is None else self.belief.own
        self.belief = step(self.beliefs, self.belief, own, None if self.belief is None else self.last, obs, self.rng)
        window = sum(1 << c for c in obs[0])
        self.seen |= int(self.belief.boards[0]) & window  # every particle shows the window's marks
        own = self.belief.own
        allowed = [c for c in range(self.game.geometry.cells) if not (own | self.seen) >> c & 1]
        root = _Node()
        boards = self.belief.boards.tolist()
        self._random = random.Random(int(self.rng.integers(2**63)))  # the search's draws, from the bot's generator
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
            empty = [c for c in range(self.game.geometry.cells) if not (own | sighted) >> c & 1]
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

    def _simulate(self, node: _Node, own: int, sighted: int, seen: int, depth: int) -> float:
        cells = self.game.geometry.cells
        allowed = [c for c in range(cells) if not (own | seen) >> c & 1]
        untried = [c for c in allowed if c not in node.counts]
        if untried:  # the tree's edge: try a new move, then roll out
            cell = untried[self._random.randrange(len(untried))]
            value = self._rollout_from(own, sighted, seen, cell)
        else:
            log_n = math.log(node.visits)
            cell = max(allowed, key=lambda c: node.totals[c] / node.counts[c]
                       + self.c * math.sqrt(log_n / node.counts[c]))
            ended, own2, sighted2 = self._step(own, sighted, cell)
            if ended is not None:
                value = ended
            else:
                placement = self._random.randrange(len(self._masks))
                shown = sighted2 & self._masks[placement]
                key = (cell, placement, shown)
                child = node.children.get(key)
                if child is None:
                    child = node.children[key] = _Node()
                value = self._simulate(child, own2, sighted2, seen | shown, depth + 1)
        node.visits += 1
        node.counts[cell] = node.counts.get(cell, 0) + 1
        node.totals[cell] = node.totals.get(cell, 0.0) + value
        return value

    def _rollout_from(self, own: int, sighted: int, seen: int, cell: int) -> float:
        """Play ``cell``, then random blind moves (onto cells not known to be taken) against the
        model, to the end."""
        cells = self.game.geometry.cells
        while True:
            ended, own, sighted = self._step(own, sighted, cell)
            if ended is not None:
                return ended
            seen |= sighted & self._masks[self._random.randrange(len(self._masks))]
            allowed = [c for c in range(cells) if not (own | seen) >> c & 1]
            cell = allowed[self._random.randrange(len(allowed))]

    def cache_group(self) -> Any:
        return self.spec


__all__ = ["POMCPBot"]
