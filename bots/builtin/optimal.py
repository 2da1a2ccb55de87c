"""``optimal``: the Bayes-optimal blind bot for an opponent model (beyond the paper).

At every turn it takes a move that maximises the exact expected final return under its belief,
assuming it keeps playing optimally — the solution of the belief-MDP (:mod:`rbt_arena.exact.belief_mdp`).
Under chosen sensing it also looks where that return is largest: it senses optimally. Ties are
broken uniformly with the bot's streams. Solved tables are cached on disk.

    >>> import bots
    >>> bot = bots.load("optimal:opponent_model=uniform")
"""

from __future__ import annotations

import numpy as np

from bots.base import uniform_over
from bots.builtin.belief_bots import BeliefBot
from rbt_arena import memo
from rbt_arena.belief import sensing
from rbt_arena.belief.exact import group_by_window
from rbt_arena.belief.layers import Beliefs
from rbt_arena.belief.nodes import tracker
from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.fully_observable.qvalues import maximisers, uniform_over_maximisers
from rbt_arena.rules.game import Game, Seat

_SOLVERS: dict[tuple, Solver] = memo.table("optimal solvers")
_SENSES: dict[tuple, np.ndarray] = memo.table("optimal senses")


def solver_for(game: Game, opponent_model: str, on_node=None) -> Solver:
    """The process's solver for a game and model, solved (from the disk cache when valid)."""
    key = (game, opponent_model)
    found = _SOLVERS.get(key)
    if found is None:
        found = Solver(game, opponent_model, tracker=tracker(opponent_model, game.blind_first), on_node=on_node)
        found.solve()
        _SOLVERS[key] = found
    return found


class OptimalBot(BeliefBot):
    """Optimal blind play against ``opponent_model`` (default ``uniform``)."""

    symmetric = True

    def __init__(self, opponent_model: str = "uniform") -> None:
        super().__init__(opponent_model)
        if self.model_error:  # it plays one blind seat only: its model is a sighted bot
            raise ValueError(self.model_error)

    def check(self, game: Game) -> None:
        game.require_classic("the optimal bot (it solves the belief-MDP of the 3x3 board, every window)", chosen=True)

    def prepare(self, game: Game) -> None:
        self.check(game)
        self.resolve_model(game)
        solver_for(game, self.opponent_model)

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        super().reset(seat, rng, game)
        self.solver = solver_for(game, self.opponent_model)
        self._key += (game,)

    def decide_node(self, node: int, allowed: np.ndarray) -> np.ndarray:
        return uniform_over(maximisers(self.solver.values(node), allowed))

    def belief_sense(self, states: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """The optimal window at a predictive belief: the largest expected optimal value after it."""
        values = np.zeros(len(self.game.placements))
        for p, cells in enumerate(self.game.placements):
            for members in group_by_window(states, cells).values():
                mass = float(weights[members].sum())
                if mass > 0:
                    values[p] += mass * float(self.solver.belief_values(states[members], weights[members] / mass).max())
        return sensing.best(values)

    def info_sense(self, state, action) -> np.ndarray:
        key = (self._key, "sense", state[0], action)
        found = _SENSES.get(key)
        if found is None:
            found = _SENSES[key] = sensing.best(self.solver.placement_values(state[0], action))
        return found

    def belief_policy(self, states: np.ndarray, probs: np.ndarray, allowed: np.ndarray) -> np.ndarray:
        return uniform_over(maximisers(self.solver.belief_values(states, probs), allowed))

    def belief_policies(self, beliefs: Beliefs, allowed: np.ndarray) -> np.ndarray:
        if type(self).belief_policy is not OptimalBot.belief_policy or not len(beliefs):
            return super().belief_policies(beliefs, allowed)
        return uniform_over_maximisers(self.solver.beliefs_values(beliefs), allowed)
