"""Exact evaluation: the outcome distribution of a blind policy against a sighted policy.

Every chance outcome is enumerated (window placements, the sighted seat's moves under its
policy, and the blind player's tie-breaks; under chosen sensing its windows by their
probabilities, :meth:`bots.PolicyBot.info_sense`), so the numbers are exact, not sampled.

    >>> import bots
    >>> ev = evaluate(bots.load("qmix"), bots.load("random"), Game(window=(2, 2)))
    >>> round(ev.expected_return, 6)
    0.802862

A belief bot (one that decides from its exact belief) is evaluated a blind turn at a time on flat
arrays (:mod:`rbt_arena.exact.layered_evaluation`). Any other blind player, or a belief bot whose
opponent model the sighted bot leaves, is evaluated by walking its information states
(:mod:`rbt_arena.policies`), the reference implementation. From an
information state the outcome is linear in the distribution over true boards, so it memoises
one outcome row per (information state, true board). When the blind player declares itself
``symmetric`` and the sighted policy is unchanged by a board symmetry that also keeps the window
placements (checked at every position, unless the sighted bot's class declares itself
``symmetric`` too), an information state and its mirror images share one memo entry.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np

from rbt_arena.belief.exact import group_by_window
from rbt_arena.exact import layered_evaluation
from rbt_arena.exact.outcomes import (
    BLIND_ILLEGAL,
    BLIND_WINS,
    COLUMNS,
    DRAW,
    SIGHTED_ILLEGAL,
    SIGHTED_WINS,
    Evaluation,
)
from rbt_arena.policies import (
    BlindPolicy,
    SightedPolicy,
    SymmetricBlindPolicy,
    as_blind_policy,
    as_sighted_policy,
    check_distribution,
    distribution_missing,
    name_of,
    reset_for_engine,
    sense_weights,
)
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import (
    CHILD,
    DEPTH,
    DRAWS,
    GOES_ON,
    ILLEGAL,
    N_POSITIONS,
    ONGOING,
    OUTCOME,
    POSITIONS,
    RESULT,
    SYMMETRIES,
    WINS,
    board_to_text,
    position_permutation,
    window_symmetries,
)


class _Evaluator:
    def __init__(self, blind: BlindPolicy, sighted: SightedPolicy, game: Game, symmetry: bool = True) -> None:
        self.blind, self.sighted, self.game = blind, sighted, game
        self.placements = game.placements
        self.pi = np.zeros((N_POSITIONS, 9))
        self.known = np.zeros(N_POSITIONS, dtype=bool)
        self.memo: dict[Any, dict[int, np.ndarray]] = {}  # representative state -> board -> row
        self.moves: dict[Any, np.ndarray] = {}  # information state -> checked distribution
        self.symmetries = self._symmetries() if symmetry else []
        self.rep: dict[Any, tuple[Any, np.ndarray | None]] = {}  # state -> (representative, board map)
        self.senses: dict[Any, np.ndarray] = {}  # (information state, last move) -> checked sense distribution

    def _symmetries(self) -> list[tuple[tuple[int, ...], np.ndarray]]:
        """The non-trivial board symmetries under which the whole game is unchanged. A sighted
        bot whose class declares itself ``symmetric`` is trusted (the built-in ones); any other
        is checked at every position where it moves."""
        if not type(self.blind).__dict__.get("symmetric", False):
            return []
        checked = not type(self.sighted).__dict__.get("symmetric", False)
        sighted_parity = 1 if self.game.blind_first else 0
        turns = np.flatnonzero((OUTCOME == ONGOING) & (DEPTH % 2 == sighted_parity))
        pi = self.policy(turns) if checked else None
        out = []
        for g in window_symmetries(self.game):
            perm = position_permutation(g)
            if g == SYMMETRIES[0] or not getattr(self.blind, "invariant", lambda g: True)(g):
                continue  # the identity, or a symmetry that the blind bot's own model breaks
            if pi is None or np.allclose(self.policy(perm[turns])[:, list(g)], pi, rtol=0, atol=1e-12):
                out.append((g, perm))
        return out

    def representative(self, state: Any) -> tuple[Any, np.ndarray | None]:
        """The memoised state that ``state`` is a mirror image of, and the map of boards into it
        (None: ``state`` is its own representative)."""
        found = self.rep.get(state)
        if found is None:
            found = (state, None)
            for g, perm in self.symmetries:  # a group: if an image is memoised, it is found here
                image = cast(SymmetricBlindPolicy, self.blind).info_image(state, g)
                if image in self.memo:
                    found = (image, perm)
                    break
            self.rep[state] = found
        return found

    def policy(self, positions: np.ndarray) -> np.ndarray:
        """The sighted policy at ``positions`` (asked of the player once per position)."""
        for s in positions[~self.known[positions]].tolist():
            if not self.known[s]:  # positions may repeat
                board = board_to_text(*POSITIONS[s])
                self.pi[s] = check_distribution(self.sighted.policy(board), 9, name_of(self.sighted), board)
                self.known[s] = True
        return self.pi[positions]

    def blind_moves(self, state: Any) -> np.ndarray:
        found = self.moves.get(state)
        if found is None:
            found = self.moves[state] = check_distribution(self.blind.info_policy(state), 9, name_of(self.blind), state)
        return found

    def node(self, state: Any, states: np.ndarray) -> np.ndarray:
        """Outcome probabilities (one row per true board in ``states``) from a blind turn in
        information state ``state``. The outcome is linear in the distribution over true boards,
        so values are memoised per (information state, board)."""
        state, perm = self.representative(state)
        if perm is not None:
            states = perm[states]
        table = self.memo.get(state)
        if table is None:
            table = self.memo[state] = {}
        keys = states.tolist()
        missing = [s for s in keys if s not in table]
        if missing:
            for s, row in zip(missing, self.expand(state, np.array(missing, dtype=np.int32))):
                table[s] = row
        return np.array([table[s] for s in keys])

    def expand(self, state: Any, states: np.ndarray) -> np.ndarray:
        out = np.zeros((len(states), 5))
        moves = self.blind_moves(state)
        for a in np.flatnonzero(moves):
            p = moves[a]
            result = RESULT[states, a]
            out[result == ILLEGAL, BLIND_ILLEGAL] += p
            out[result == WINS, BLIND_WINS] += p
            out[result == DRAWS, DRAW] += p
            live = np.flatnonzero(result == GOES_ON)
            if live.size:
                out[live] += p * self.reply(state, int(a), CHILD[states[live], a])
        return out

    def reply(self, state: Any, action: int | None, states: np.ndarray) -> np.ndarray:
        """Rows per board in ``states``, the sighted seat to move, then the next window."""
        pi = self.policy(states)
        result = RESULT[states]
        out = np.zeros((len(states), 5))
        played = pi > 0
        out[:, SIGHTED_ILLEGAL] = np.where(played & (result == ILLEGAL), pi, 0).sum(axis=1)
        out[:, DRAW] = np.where(played & (result == DRAWS), pi, 0).sum(axis=1)
        out[:, SIGHTED_WINS] = np.where(played & (result == WINS), pi, 0).sum(axis=1)
        rows, cols = np.nonzero(played & (result == GOES_ON))
        if rows.size:
            nxt, inverse = np.unique(CHILD[states][rows, cols], return_inverse=True)
            values = self.sense(state, action, nxt.astype(np.int32))
            np.add.at(out, rows, pi[rows, cols, None] * values[inverse.reshape(-1)])
        return out

    def sense_weights(self, state: Any, action: int | None) -> np.ndarray:
        """The chance of each window placement after the blind seat's ``action``: uniform when
        drawn, the blind policy's sense distribution (checked) when chosen."""
        key = (state, action)
        found = self.senses.get(key)
        if found is None:
            found = self.senses[key] = sense_weights(self.blind, self.game, state, action)
        return found

    def sense(self, state: Any, action: int | None, states: np.ndarray) -> np.ndarray:
        """Rows per board: a window placement is drawn (or chosen), then the blind seat moves."""
        out = np.zeros((len(states), 5))
        for cells, share in zip(self.placements, self.sense_weights(state, action).tolist()):
            if share == 0.0:
                continue
            for contents, members in group_by_window(states, cells).items():
                child = self.blind.info_next(state, action, (cells, contents))
                out[members] += share * self.node(child, states[members])
        return out

    def run(self) -> np.ndarray:
        start, board = self.blind.info_start(), np.zeros(1, dtype=np.int32)
        rows = self.sense(start, None, board) if self.game.blind_first else self.reply(start, None, board)
        return rows[0]


def evaluate(blind: BlindPolicy, sighted: SightedPolicy, game: Game = Game(), symmetry: bool = True,
             layered: bool = True, progress: Callable[[int], None] | None = None) -> Evaluation:
    """Exact outcome probabilities of ``blind`` against ``sighted`` (see :mod:`rbt_arena.policies`).

    Both are reset for ``game`` first (``reset(seat, rng, game)``, if they have it).
    ``symmetry=False`` evaluates every information state on its own (same result, slower). A
    belief bot is evaluated a blind turn at a time (:mod:`rbt_arena.exact.layered_evaluation`) where
    that applies; ``layered=False`` walks its information states one by one instead (the
    reference, slower). In a both-blind game ``sighted`` is the second blind seat's policy
    (:func:`rbt_arena.exact.both_blind.evaluate_pair`, on any board where it fits; its walk, which
    can take minutes, reports the nodes it holds to ``progress``)."""
    if game.both_blind:
        from rbt_arena.exact.both_blind import evaluate_pair

        return evaluate_pair(blind, cast(BlindPolicy, sighted), game, progress=progress)
    game.require_classic("exact evaluation", chosen=True)
    blind, sighted = as_blind_policy(blind, game), as_sighted_policy(sighted)
    reset_for_engine(blind, Seat.BLIND, game)
    reset_for_engine(sighted, Seat.SIGHTED, game)
    ev = _Evaluator(blind, sighted, game, symmetry)
    try:
        row, nodes = _run(ev, layered)
    except NotImplementedError:
        raise distribution_missing(blind) from None
    blind_wins, sighted_wins, draw, blind_illegal, sighted_illegal = (float(v) for v in row)
    return Evaluation(blind_wins, sighted_wins, draw, blind_illegal, sighted_illegal, nodes=nodes)


def _run(ev: _Evaluator, layered: bool) -> tuple[np.ndarray, int]:
    """The outcome row and the number of nodes: a turn at a time where that applies, else by the walk."""
    if layered and layered_evaluation.applies(ev.blind):
        symmetries = (SYMMETRIES[0], *(g for g, _ in ev.symmetries))
        try:
            return layered_evaluation.evaluate_layered(ev.blind, ev.policy, ev.game, symmetries)
        except layered_evaluation.NotLayered:
            pass  # walk the information states instead
    row = ev.run()
    return row, len(ev.memo)

__all__ = ["COLUMNS", "Evaluation", "evaluate"]
