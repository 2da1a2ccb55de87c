"""Exact evaluation of a belief bot one blind turn at a time, on flat arrays: the fast path of
:func:`rbt_arena.exact.evaluation.evaluate`.

A blind bot qualifies when its moves are a function of its exact belief under its opponent
model and of the cells it knows to be occupied: it has an ``opponent_model`` (a model name of
:mod:`rbt_arena.fully_observable.opponents`) and ``belief_policy(states, probs, allowed)``, its move distribution
for the belief ``(states, probs)`` with ``allowed`` the cells it does not know to be occupied
(every :class:`bots.builtin.belief_bots.BeliefBot` has both). Its information state is then, in effect,
the pair (belief, cells seen to hold the opponent's mark): a *node*.

Each layer holds the nodes of one blind turn, merged up to the board symmetries under which the
whole game is unchanged, beside the distribution of the *true* board at each node, which differs
from the belief when the sighted bot is not the bot's model. The beliefs come from
:mod:`rbt_arena.belief.layers`, for the moves the bot plays only. The bot is asked once per node.

The true board must stay inside the belief's support. When the sighted bot makes a move that the
opponent model rules out (a ``minimax`` model meeting a random player), the bot's own tracker
falls back to another belief, which this path does not follow: it raises :class:`NotLayered`,
and :func:`~rbt_arena.exact.evaluation.evaluate` walks the information states one by one instead.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeGuard

import numpy as np

from rbt_arena.belief import layers
from rbt_arena.belief.exact import initial
from rbt_arena.exact.outcomes import BLIND_ILLEGAL, BLIND_WINS, DRAW, SIGHTED_ILLEGAL, SIGHTED_WINS
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.policies import TOLERANCE, BeliefPolicy, check_distribution, name_of
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import (
    ALLOWED,
    CHILD,
    DRAWS,
    GOES_ON,
    ILLEGAL,
    N_POSITIONS,
    O_MASK,
    RESULT,
    WINS,
    X_MASK,
    O,
    X,
    mask_permutation,
    window_codes,
)


class NotLayered(Exception):
    """The layered path does not apply to this pair of bots (see the module's docstring)."""


def applies(blind: object) -> TypeGuard[BeliefPolicy]:
    """Whether ``blind`` exposes what the layered path needs."""
    return callable(getattr(blind, "belief_policy", None)) and isinstance(getattr(blind, "opponent_model", None), str)


class _Where:
    """The belief a bad move distribution came from, formatted only when an error names it."""

    def __init__(self, states: np.ndarray, probs: np.ndarray) -> None:
        self.states, self.probs = states, probs

    def __repr__(self) -> str:
        from rbt_arena.belief.exact import Belief

        return f"the belief {Belief(self.states, self.probs).as_dict()}"


class Router:
    """Sends true boards through a window into the next layer's nodes."""

    def __init__(self, game: Game, symmetries: tuple[tuple[int, ...], ...]) -> None:
        self.game, self.symmetries = game, symmetries
        self.placements = game.placements
        size = len(self.placements[0])
        self.codes = [window_codes(cells) for cells in self.placements]
        sighted = O if game.blind_first else X
        digits = np.arange(3**size)[:, None] // 3 ** np.arange(size) % 3 == sighted
        self.seen = [(digits * (1 << np.array(cells, dtype=np.int64))).sum(axis=1) for cells in self.placements]
        self.perms = layers.permutations(symmetries)
        self.mask_perms = np.array([mask_permutation(g) for g in symmetries], dtype=np.int64)

    @staticmethod
    def find(pieces: layers.Pieces, source: np.ndarray, placement: int, code: np.ndarray) -> np.ndarray:
        """The piece each board falls into (:class:`NotLayered` if a board is outside them all)."""
        k = pieces.find(source, placement, code)
        if k is None:
            raise NotLayered("a board left the support of the belief")
        return k

    def route(self, pieces: layers.Pieces, source: np.ndarray, seen: np.ndarray, boards: np.ndarray,
              mass: np.ndarray, senses: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                                            np.ndarray]:
        """The nodes (``belief * 512 + seen``, sorted) that true boards (with the source of their
        belief, the cells seen so far and their probability) reach through the next window, and
        the boards' distribution over them as ``(node, board, mass)``. The window is drawn
        uniformly, or (chosen sensing) by ``senses[source]``, a placement distribution per source."""
        n_places = len(self.placements)
        keys, placed = [], []
        for p in range(n_places):
            code = self.codes[p][boards]
            k = self.find(pieces, source, p, code)
            g = pieces.symmetry[k]
            keys.append(pieces.child[k].astype(np.int64) * 512 + self.mask_perms[g, seen | self.seen[p][code]])
            placed.append(self.perms[g, boards])
        node_keys, node = np.unique(np.concatenate(keys), return_inverse=True)
        entry, inverse = np.unique(node.reshape(-1).astype(np.int64) * N_POSITIONS + np.concatenate(placed),
                                   return_inverse=True)
        total = window_totals(inverse, mass, source, senses, n_places)
        return node_keys, entry // N_POSITIONS, (entry % N_POSITIONS).astype(np.int32), total


def node_moves(blind: BeliefPolicy, beliefs: layers.Beliefs, node_keys: np.ndarray,
               own_marks: np.ndarray) -> np.ndarray:
    """The blind bot's move distribution at each node (``belief * 512 + seen``; the bot's own
    marks are those of any board of the belief, read from ``own_marks``), checked like every
    move distribution."""
    belief, seen = node_keys // 512, node_keys % 512
    allowed = ALLOWED[own_marks[beliefs.states[beliefs.offsets[belief]]] | seen]
    nodes = beliefs.select(belief)
    offsets = nodes.offsets
    ask = getattr(blind, "belief_policies", None)
    if ask is not None:
        moves = np.asarray(ask(nodes, allowed), dtype=np.float64)
        if (moves.shape == (len(belief), 9) and np.isfinite(moves).all() and (moves >= 0).all()
                and (np.abs(moves.sum(axis=1) - 1.0) <= TOLERANCE).all()):
            return moves
    moves = np.empty((len(belief), 9))  # ask belief by belief, so that an error names the belief
    for i in range(len(belief)):
        s, p = nodes.states[offsets[i]:offsets[i + 1]], nodes.probs[offsets[i]:offsets[i + 1]]
        moves[i] = check_distribution(blind.belief_policy(s, p, allowed[i]), 9, name_of(blind), _Where(s, p))
    return moves


def window_totals(inverse: np.ndarray, mass: np.ndarray, source: np.ndarray, senses: np.ndarray | None,
                  n_places: int) -> np.ndarray:
    """The mass of each merged entry after the next window: ``inverse`` numbers the entries of
    every placement in turn (placement-major), ``mass`` is each entry's before the window, split
    uniformly over the placements or, under chosen sensing, by ``senses[source]``."""
    if senses is None:
        return np.bincount(inverse.reshape(-1), weights=np.tile(mass, n_places)) / n_places
    return np.bincount(inverse.reshape(-1), weights=(mass[:, None] * senses[source]).T.reshape(-1))


def source_senses(blind: BeliefPolicy, game: Game, source: np.ndarray, states: np.ndarray,
                  weights: np.ndarray, n_sources: int) -> np.ndarray | None:
    """Chosen sensing: the blind bot's window distribution after each (belief, move) source, from
    its predictive belief ``(states, weights)`` of that source (``source`` sorted; a row per
    source); None when the window is drawn."""
    if not game.chosen:
        return None
    n = len(game.placements)
    out = np.full((n_sources, n), 1.0 / n)
    ask = getattr(blind, "belief_sense", None)
    if ask is None:
        raise NotLayered("the bot gives no window distribution of a belief (belief_sense)")
    cuts = np.flatnonzero(np.diff(source)) + 1
    for lo, hi in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [len(source)]])):
        if hi > lo:
            out[source[lo]] = check_distribution(ask(states[lo:hi], weights[lo:hi]), n, name_of(blind),
                                                 _Where(states[lo:hi], weights[lo:hi]), "sense")
    return out


def evaluate_layered(blind: BeliefPolicy, policy: Callable[[np.ndarray], np.ndarray], game: Game,
                     symmetries: tuple[tuple[int, ...], ...]) -> tuple[np.ndarray, int]:
    """The outcome row (the columns of :data:`rbt_arena.exact.outcomes.COLUMNS`) of ``blind``
    against the sighted policy ``policy(positions) -> rows`` in ``game``, and the number of
    nodes; ``symmetries`` (the identity first) are those under which the whole game is
    unchanged."""
    model = blind.opponent_model
    pi = policy_table(model)
    own_marks = X_MASK if game.blind_first else O_MASK
    router = Router(game, symmetries)
    totals = np.zeros(5)
    start = initial(model, game.blind_first)
    if game.blind_first:
        boards, mass = np.zeros(1, dtype=np.int32), np.ones(1)
    else:  # the sighted seat opens on the empty board
        first = policy(np.zeros(1, dtype=np.int32))[0]
        cells = np.flatnonzero(first > 0)
        if (pi[0, cells] <= 0).any():
            raise NotLayered("the sighted bot opens with a move the opponent model rules out")
        boards, mass = CHILD[0, cells], first[cells]
    opening = np.zeros(len(start.states), dtype=np.int64)
    pieces = layers.split(opening, start.states, start.probs, game, symmetries)
    senses = source_senses(blind, game, opening, start.states, start.probs, 1)
    nodes, e_node, e_board, e_mass = router.route(pieces, np.zeros(len(boards), dtype=np.int64),
                                                  np.zeros(len(boards), dtype=np.int64), boards, mass, senses)
    beliefs, count = pieces.beliefs, 0
    while len(nodes):
        count += len(nodes)
        belief, seen = nodes // 512, nodes % 512
        moves = node_moves(blind, beliefs, nodes, own_marks)
        # The beliefs after the (belief, move) pairs that some node plays, under the model.
        node_of, move = np.nonzero(moves > 0)
        played = np.zeros(9 * len(beliefs), dtype=bool)
        played[belief[node_of] * 9 + move] = True
        _, _, source, states, weights = layers.expand(beliefs, pi, played)
        pieces = layers.split(source, states, weights, game, symmetries)
        senses = source_senses(blind, game, source, states, weights, 9 * len(beliefs))
        # The true boards: the bot's move, then the sighted bot's reply.
        w = e_mass[:, None] * moves[e_node]
        e, a = np.nonzero(w > 0)
        result, w = RESULT[e_board[e], a], w[e, a]
        totals[BLIND_ILLEGAL] += w[result == ILLEGAL].sum()
        totals[BLIND_WINS] += w[result == WINS].sum()
        totals[DRAW] += w[result == DRAWS].sum()
        live = result == GOES_ON
        e, a, w = e[live], a[live], w[live]
        after = CHILD[e_board[e], a]
        reply = policy(after) * w[:, None]
        reply_result = RESULT[after]
        totals[SIGHTED_ILLEGAL] += reply[(reply_result == ILLEGAL) & (reply > 0)].sum()
        totals[SIGHTED_WINS] += reply[(reply_result == WINS) & (reply > 0)].sum()
        totals[DRAW] += reply[(reply_result == DRAWS) & (reply > 0)].sum()
        k, c = np.nonzero((reply_result == GOES_ON) & (reply > 0))
        if (pi[after[k], c] <= 0).any():
            raise NotLayered("the sighted bot made a move the opponent model rules out")
        parent = e_node[e[k]]
        nodes, e_node, e_board, e_mass = router.route(pieces, belief[parent] * 9 + a[k], seen[parent],
                                                      CHILD[after[k], c], reply[k, c], senses)
        beliefs = pieces.beliefs
    return totals, count
