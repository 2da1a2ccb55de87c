"""Strategies on a :class:`~rbt_arena.equilibrium.sequence_form.GameTree`, and the exact best response to one.

A seat's strategy is held two ways, both arrays over its sequences: *behaviour* probabilities
(``probs[s]``: the probability of sequence ``s``'s action at its information set) and the
*realization plan* (``plan[s]``: the product of those along the sequence; ``plan[0] = 1``). The
blind seat's expected return is ``blind_plan @ A @ sighted_plan`` (:meth:`GameTree.payoff`).

    >>> from rbt_arena.rules.game import Game
    >>> tree = GameTree.build(Game(window=(3, 3)))
    >>> uniform = behaviour(tree.blind, np.ones(tree.blind.n_sequences))
    >>> round(best_response_value(tree, blind_plan=realization(tree.blind, uniform)), 6)  # random vs its best response
    -0.924868
"""

from __future__ import annotations

import numpy as np

from rbt_arena.equilibrium.sequence_form import GameTree, Player


def constraints(player: Player):  # -> scipy.sparse.csr_array
    """``E`` of the sequence form: ``E @ x = e`` (``e`` is 1 then zeros) says ``x`` is a
    realization plan of ``player``: the empty sequence has 1, and each information set's sequences
    share out their parent sequence's weight."""
    from scipy import sparse

    n = player.n_infosets
    rows = np.concatenate([[0], np.arange(1, n + 1), player.infoset + 1])
    cols = np.concatenate([[0], player.parent, np.arange(1, player.n_sequences)])
    vals = np.concatenate([[1.0], -np.ones(n), np.ones(player.n_sequences - 1)])
    return sparse.csr_array((vals, (rows, cols)), shape=(n + 1, player.n_sequences))


def behaviour(player: Player, weights: np.ndarray) -> np.ndarray:
    """Each information set's non-negative ``weights`` (a realization plan, or regrets) normalised
    to behaviour probabilities, uniform where they are all zero (a set the seat never reaches)."""
    positive = np.maximum(weights[1:], 0.0)
    total = np.add.reduceat(positive, player.first[:-1] - 1) if player.n_infosets else np.zeros(0)
    empty = total <= 0
    if empty.any():  # weight 1 on each of their sequences: uniform
        total[empty] = player.width[empty]
        positive[np.repeat(empty, player.width)] = 1.0
    return np.concatenate([[1.0], positive / np.repeat(total, player.width)])  # repeat: quicker than a gather


def realization(player: Player, probs: np.ndarray) -> np.ndarray:
    """Behaviour probabilities as a realization plan: the product along each sequence, a depth at
    a time from the root."""
    plan = np.ones(player.n_sequences)
    for _, _, s, e in player.blocks:
        plan[s:e] = plan[player.parent[player.infoset[s - 1:e - 1]]] * probs[s:e]
    return plan


def best_response_value(tree: GameTree, blind_plan: np.ndarray | None = None,
                        sighted_plan: np.ndarray | None = None) -> float:
    """The blind seat's expected return when exactly one seat's realization plan is given and the
    other seat best-responds to it, by backward induction over that other seat's sequences: a
    sequence is worth its leaves' payoff (weighted by the given plan, which carries the chance
    probabilities) plus, for each information set it leads to, that set's best sequence."""
    if (blind_plan is None) == (sighted_plan is None):
        raise ValueError("give exactly one seat's plan")
    if blind_plan is not None:
        responder, pick = tree.sighted, np.minimum.reduceat
        value = np.bincount(tree.leaf_sighted, weights=blind_plan[tree.leaf_blind] * tree.leaf_value,
                            minlength=responder.n_sequences)
    else:
        assert sighted_plan is not None
        responder, pick = tree.blind, np.maximum.reduceat
        value = np.bincount(tree.leaf_blind, weights=sighted_plan[tree.leaf_sighted] * tree.leaf_value,
                            minlength=responder.n_sequences)
    for i in range(len(responder.blocks) - 1, -1, -1):  # the deepest sets first
        lo, hi, s, e = responder.blocks[i]
        # a set's sequences are contiguous, and so are a depth's sets: one reduceat for the depth
        responder.add_to_parents(i, value, pick(value[s:e], responder.first[lo:hi] - s))
    return float(value[0])


def sighted_behaviour(tree: GameTree, table: np.ndarray) -> np.ndarray:
    """A board-based sighted policy (``table[position, cell]``, see
    :func:`rbt_arena.fully_observable.opponents.policy_table`) as behaviour probabilities per sighted sequence."""
    sighted = tree.sighted
    return np.concatenate([[1.0], table[sighted.position[sighted.infoset], sighted.action]])


__all__ = ["behaviour", "best_response_value", "constraints", "realization", "sighted_behaviour"]
