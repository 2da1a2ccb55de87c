"""Exact evaluation of two blind policies: both seats blind (``Game(both_blind=True)``).

Each seat is a :class:`~rbt_arena.policies.BlindPolicy` (every :class:`bots.PolicyBot`), reset
for its own seat. The walk enumerates every chance outcome — each seat's window before each of
its moves, drawn uniformly or, under chosen sensing, from the seat's sense distribution
(``info_sense``) — and every move of each seat's distribution, so the outcome is exact.

A node is the true board and both seats' information states (and last moves). Nodes that recur
are evaluated once, so the walk fits where the *joint* information states are few: bots whose
state is the board they know (``random``, ``minimax``: four bit masks in all) fit on every 3x3
window, in a second or so; bots whose state is their whole history do not. The walk stops with
:class:`~rbt_arena.errors.NotEvaluable` once it holds ``limit`` nodes (default 2,000,000, a few GB
at most) rather than run out of memory; play such bots (``rbt match``) for a Monte Carlo
estimate. A long walk reports how far it is through ``progress(nodes)``, called every
:data:`PROGRESS_EVERY` nodes (``rbt evaluate`` shows it, with the memory it holds).

The outcome row's columns keep their names (:mod:`rbt_arena.exact.outcomes`): "blind" is the first
seat's (``blind_0``), "sighted" the second's (``blind_1``).

    >>> import bots
    >>> ev = evaluate_pair(bots.load("random"), bots.load("random"), Game(window=(3, 3), both_blind=True))
    >>> round(ev.expected_return, 6)        # the whole board in view: random tic-tac-toe
    0.296825
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.outcomes import BLIND_ILLEGAL, BLIND_WINS, DRAW, SIGHTED_ILLEGAL, SIGHTED_WINS, Evaluation
from rbt_arena.policies import (
    BlindPolicy,
    as_blind_policy,
    check_distribution,
    distribution_missing,
    name_of,
    reset_for_engine,
    sense_weights,
)
from rbt_arena.rules.game import Game, Reason, Seat

LIMIT = 2_000_000
"""The most nodes the walk holds before it gives up."""
PROGRESS_EVERY = 4096
"""How many new nodes between two calls of the walk's ``progress``."""

# The column a move that ends the game adds to, by mover (0: the first seat) and reason.
_ENDS = {(0, Reason.WIN): BLIND_WINS, (1, Reason.WIN): SIGHTED_WINS, (0, Reason.ILLEGAL): BLIND_ILLEGAL,
         (1, Reason.ILLEGAL): SIGHTED_ILLEGAL, (0, Reason.DRAW): DRAW, (1, Reason.DRAW): DRAW}


class _Walk:
    def __init__(self, seats: tuple[BlindPolicy, BlindPolicy], game: Game, limit: int,
                 progress: Callable[[int], None] | None = None) -> None:
        self.seats, self.game, self.limit, self.progress = seats, game, limit, progress
        self.cells = game.geometry.cells
        self.place = game.geometry.place
        self.placements = game.placements
        self.memo: dict[tuple, np.ndarray] = {}
        self.moves: list[dict[Any, list[tuple[int, float]]]] = [{}, {}]
        self.senses: list[dict[tuple, list[float]]] = [{}, {}]
        # (state, last move, window) -> the next state: one seat's step recurs under many of the other's
        self.children: list[dict[tuple, Any]] = [{}, {}]

    def _moves(self, s: int, state: Any) -> list[tuple[int, float]]:
        found = self.moves[s].get(state)
        if found is None:
            policy = self.seats[s]
            probs = check_distribution(policy.info_policy(state), self.cells, name_of(policy), state)
            found = self.moves[s][state] = [(a, p) for a, p in enumerate(probs.tolist()) if p > 0]
        return found

    def _senses(self, s: int, state: Any, last: int | None) -> list[float]:
        key = (state, last)
        found = self.senses[s].get(key)
        if found is None:
            found = self.senses[s][key] = sense_weights(self.seats[s], self.game, state, last).tolist()
        return found

    def node(self, marks: tuple[int, int], s: int, states: tuple[Any, Any], lasts: tuple[Any, Any]) -> np.ndarray:
        """The outcome row from seat ``s``'s turn, before its window."""
        key = (marks, s, states, lasts)
        found = self.memo.get(key)
        if found is not None:
            return found
        if len(self.memo) >= self.limit:
            raise NotEvaluable(f"the two bots' joint information states exceed {self.limit:,} in "
                               f"{self.game.describe()}; play them (rbt match) for a Monte Carlo estimate")
        row = np.zeros(5)
        own, other = marks[s], marks[1 - s]
        for cells, share in zip(self.placements, self._senses(s, states[s], lasts[s])):
            if share == 0.0:
                continue
            contents = self.game.shown(marks[0], marks[1], cells)
            step = (states[s], lasts[s], cells, contents)
            child = self.children[s].get(step)
            if child is None:
                child = self.children[s][step] = self.seats[s].info_next(states[s], lasts[s], (cells, contents))
            for a, p in self._moves(s, child):
                placed, reason = self.place(own, other, a)
                w = share * p
                if reason is not None:
                    row[_ENDS[s, reason]] += w
                    continue
                new_marks = (placed, other) if s == 0 else (other, placed)
                new_states = (child, states[1]) if s == 0 else (states[0], child)
                new_lasts = (a, lasts[1]) if s == 0 else (lasts[0], a)
                row += w * self.node(new_marks, 1 - s, new_states, new_lasts)
        self.memo[key] = row
        if self.progress is not None and len(self.memo) % PROGRESS_EVERY == 0:
            self.progress(len(self.memo))
        return row


def evaluate_pair(first: BlindPolicy, second: BlindPolicy, game: Game, limit: int = LIMIT,
                  progress: Callable[[int], None] | None = None) -> Evaluation:
    """Exact outcome probabilities of two blind policies in a both-blind ``game`` (the first seat,
    ``blind_0``, is "blind" in the row's names; ``second``, ``blind_1``, is "sighted"). Both are
    reset for their seats first; ``progress(nodes)`` hears how many nodes the walk holds."""
    if not game.both_blind:
        raise ValueError("evaluate_pair plays both-blind games: Game(..., both_blind=True)")
    seats = as_blind_policy(first, game), as_blind_policy(second, game)
    reset_for_engine(seats[0], Seat.BLIND, game)
    reset_for_engine(seats[1], Seat.SIGHTED, game)
    walk = _Walk(seats, game, limit, progress)
    s = 0 if game.first is Seat.BLIND else 1
    try:
        row = walk.node((0, 0), s, (seats[0].info_start(), seats[1].info_start()), (None, None))
    except NotImplementedError:
        raise distribution_missing(seats[0]) from None
    bw, sw, dr, bi, si = (float(v) for v in row)
    return Evaluation(bw, sw, dr, bi, si, nodes=len(walk.memo))


__all__ = ["LIMIT", "PROGRESS_EVERY", "evaluate_pair"]
