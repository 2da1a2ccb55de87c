"""The compiled passes of the equilibrium solver (:mod:`rbt_arena.equilibrium.solver`): one loop over
the terminal entries, and one over a seat's information sets in each direction.

A seat's information sets are numbered a depth at a time, so a set's children (the sets its
sequences lead to) come after it: a loop from the last set to the first meets every sequence's
whole subtree before the sequence, and one from the first to the last meets every parent first.
"""

from __future__ import annotations

import numpy as np

from rbt_arena.jit import njit


@njit
def leaf_values(mine: np.ndarray, theirs: np.ndarray, value: np.ndarray, plan: np.ndarray, out: np.ndarray,
                start: int, stop: int, sign: float) -> None:
    """``out[mine[i]] += sign * value[i] * plan[theirs[i]]`` for the entries ``start:stop``: each
    sequence's counterfactual value from the terminal histories right below it."""
    for i in range(start, stop):
        out[mine[i]] += sign * value[i] * plan[theirs[i]]


@njit
def regrets(first: np.ndarray, parent: np.ndarray, probs: np.ndarray, value: np.ndarray, regret: np.ndarray,
            last: np.ndarray, positive: float, negative: float, floor: bool) -> None:
    """Deepest set first: each set's expected value under ``probs`` goes to its parent sequence
    (so ``value[s]`` becomes the sequence's whole counterfactual value before its set is met), and
    each sequence's regret grows by its value minus the set's. Before it does, the accumulated
    regrets are discounted (positive ones times ``positive``, negative ones times ``negative``:
    DCFR) and floored at 0 if ``floor`` (CFR+). ``last`` keeps this iteration's instantaneous
    regrets (the prediction of predictive CFR+)."""
    for i in range(len(parent) - 1, -1, -1):
        lo, hi = first[i], first[i + 1]
        expected = 0.0
        for s in range(lo, hi):
            expected += probs[s] * value[s]
        for s in range(lo, hi):
            r = regret[s]
            r = r * positive if r > 0 else r * negative
            now = value[s] - expected
            r += now
            regret[s] = max(r, 0.0) if floor else r
            last[s] = now
        value[parent[i]] += expected


@njit
def strategy(first: np.ndarray, parent: np.ndarray, regret: np.ndarray, prediction: np.ndarray, predict: bool,
             probs: np.ndarray, plan: np.ndarray) -> None:
    """Regret matching, parent first: each set's behaviour probabilities proportional to its
    sequences' positive regrets (plus the prediction, if ``predict``), uniform where none is
    positive; and the realization plan, the product along each sequence."""
    plan[0] = 1.0
    for i in range(len(parent)):
        lo, hi = first[i], first[i + 1]
        total = 0.0
        for s in range(lo, hi):
            r = regret[s] + prediction[s] if predict else regret[s]
            total += max(r, 0.0)
        reach = plan[parent[i]]
        for s in range(lo, hi):
            if total > 0:
                r = regret[s] + prediction[s] if predict else regret[s]
                p = max(r, 0.0) / total
            else:
                p = 1.0 / (hi - lo)
            probs[s] = p
            plan[s] = reach * p


@njit
def accumulate(average: np.ndarray, plan: np.ndarray, decay: float, weight: float) -> None:
    """``average = decay * average + weight * plan``: the weighted sum of the plans so far."""
    for s in range(len(plan)):
        average[s] = decay * average[s] + weight * plan[s]
