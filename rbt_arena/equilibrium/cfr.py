"""CFR+ on the sequence form: the equilibrium solver for trees too large for the LP's memory.

Counterfactual regret minimisation (Zinkevich et al. 2007) in its CFR+ form (Tammelin 2014):
regret matching with regrets floored at 0, alternating updates, and the average strategy
weighted by the iteration number. Every pass is on the arrays of a
:class:`~rbt_arena.equilibrium.sequence_form.GameTree`, a seat's depth at a time: an information set's sequences
are contiguous, and so are all the sets of one depth. A seat's counterfactual value of a sequence
is the payoff of the leaves below it weighted by the other seat's realization plan (which carries
the chance probabilities), so a pass costs two weighted ``bincount``\\ s over the leaves.

The averages' exploitability is checked every ``check_every`` iterations by the exact best
responses of :func:`rbt_arena.equilibrium.plans.best_response_value`, and the run stops once it is at
most ``target``: the result is certified the same way as the LP's.

    >>> from rbt_arena.rules.game import Game
    >>> from rbt_arena.equilibrium.sequence_form import GameTree
    >>> run = cfr_plus(GameTree.build(Game(window=(3, 3))), target=1e-2)
    >>> run.lower <= 0.0 <= run.upper and run.upper - run.lower <= 1e-2   # tic-tac-toe is worth 0
    True
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from rbt_arena.equilibrium.plans import behaviour, best_response_value, realization
from rbt_arena.equilibrium.sequence_form import GameTree, Player


@dataclass(frozen=True)
class Run:
    """The average realization plans, their certified bounds, and the iterations and seconds taken."""

    blind_plan: np.ndarray
    sighted_plan: np.ndarray
    lower: float
    upper: float
    iterations: int
    seconds: float


class _Seat:
    """One seat's regrets and its average plan (the sum of its plans, each weighted by its iteration)."""

    def __init__(self, player: Player) -> None:
        self.player = player
        self.regret = np.zeros(player.n_sequences)
        self.average = np.zeros(player.n_sequences)
        self.probs = behaviour(player, self.regret)  # regret matching: uniform at first

    def update(self, leaf_values: np.ndarray) -> np.ndarray:
        """Add this iteration's regrets, given each sequence's counterfactual value from the leaves
        right below it, and return the new strategy's realization plan."""
        player, probs, value = self.player, self.probs, leaf_values
        for i in range(len(player.blocks) - 1, -1, -1):  # the deepest sets first
            lo, hi, s, e = player.blocks[i]
            expected = np.add.reduceat(probs[s:e] * value[s:e], player.first[lo:hi] - s)
            regret = self.regret[s:e] + value[s:e] - expected[player.infoset[s - 1:e - 1] - lo]
            self.regret[s:e] = np.maximum(regret, 0.0)  # CFR+: regrets never go below 0
            player.add_to_parents(i, value, expected)
        self.probs = behaviour(player, self.regret)  # regret matching: positive regrets, normalised
        return realization(player, self.probs)


def cfr_plus(tree: GameTree, target: float = 1e-3, check_every: int = 25, max_iterations: int = 100_000,
             max_seconds: float | None = None, on_check: Callable[[int, float, float], None] | None = None) -> Run:
    """Run CFR+ on ``tree`` until the average strategies' exploitability is at most ``target``
    (or ``max_iterations`` or ``max_seconds`` pass); ``on_check(iterations, lower, upper)`` after
    each check."""
    start = time.perf_counter()
    blind, sighted = _Seat(tree.blind), _Seat(tree.sighted)
    lb, ls, value = tree.leaf_blind, tree.leaf_sighted, tree.leaf_value
    sighted_plan = realization(tree.sighted, sighted.probs)
    lower, upper, t = -np.inf, np.inf, 0
    while t < max_iterations:  # alternating updates: the sighted seat answers the blind seat's new plan
        t += 1
        blind_plan = blind.update(np.bincount(lb, weights=value * sighted_plan[ls], minlength=len(blind.regret)))
        blind.average += t * blind_plan
        sighted_plan = sighted.update(np.bincount(ls, weights=-value * blind_plan[lb], minlength=len(sighted.regret)))
        sighted.average += t * sighted_plan
        if t % check_every == 0 or t == max_iterations:
            weight = t * (t + 1) / 2
            lower = best_response_value(tree, blind_plan=blind.average / weight)
            upper = best_response_value(tree, sighted_plan=sighted.average / weight)
            if on_check:
                on_check(t, lower, upper)
            if upper - lower <= target or (max_seconds is not None and time.perf_counter() - start > max_seconds):
                break
    weight = t * (t + 1) / 2
    return Run(blind.average / weight, sighted.average / weight, lower, upper, t, time.perf_counter() - start)


__all__ = ["Run", "cfr_plus"]
