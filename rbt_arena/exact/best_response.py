"""The sighted seat's exact best response to a blind policy: the adversary that knows the bot.

The sighted seat sees the board and every move, never the windows the blind seat was shown (or,
under chosen sensing, chose: those are drawn from its sense distribution,
:meth:`bots.PolicyBot.info_sense`) nor how it broke ties. What it does not see is the blind
seat's information state, so its own decision point is (true board, distribution over the blind
seat's information states), and the best response maximises its expected return from there, knowing the blind policy:

    V(board, d) = max over empty cells c of the value of c, where after a move that goes on
                  a window is drawn, the blind seat moves by its policy in each information
                  state of d, and d is split by the move the sighted seat then sees.

The blind policy is any :class:`~rbt_arena.policies.BlindPolicy` (``info_start``/``info_next``/
``info_policy``, e.g. every :class:`bots.PolicyBot`). Decision points are memoised on the board
and the *normalised* distribution (the best move does not depend on how likely the position
was), so moves that transpose share work. For a belief bot, :meth:`SightedBestResponse.evaluation`
computes the same decision points a turn at a time (:mod:`rbt_arena.exact.layered_best_response`).

    >>> import bots
    >>> ev = exploit(bots.load("qmix"), Game(window=(2, 2)))  # against the sighted seat that knows it
    >>> round(ev.expected_return, 6)
    -0.839844
"""

from __future__ import annotations

from typing import Any

from rbt_arena.exact import layered_evaluation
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
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import CHILD, GOES_ON, ILLEGAL, POSITIONS, RESULT, WINS, board_to_text

_RESULT = RESULT.tolist()
_CHILD = CHILD.tolist()
_DIGITS = 12
"""Normalised probabilities are rounded to this many decimals to key the memo."""

Dist = dict[tuple[Any, Any], float]
"""(blind information state, the blind seat's last move or None) → probability."""


def _texts() -> list[str]:
    return [board_to_text(x, o) for x, o in POSITIONS]


class SightedBestResponse:
    """The sighted seat's best response to ``blind`` (already reset for ``game``) in ``game``.

    :meth:`evaluation` is the blind seat's exact outcome against it; :meth:`move` the best cell
    at a decision point, which a bot reaches by :meth:`start` and :meth:`after_blind_move`."""

    def __init__(self, blind: BlindPolicy, game: Game) -> None:
        game.require_classic("the exact best response", chosen=True)
        self.blind, self.game = blind, game
        self.placements = game.placements
        self.texts = _texts()
        self.memo: dict[tuple, tuple[list[float], int]] = {}  # (board, normalised d) -> (row per unit, cell)
        self.moves: dict[Any, list[tuple[int, float]]] = {}  # information state -> [(cell, p > 0)]
        self.children: dict[tuple, list[Any]] = {}  # (state, last move, board) -> state after each placement
        self.senses: dict[tuple, list[float]] = {}  # (state, last move) -> the chance of each placement
        self._evaluation: Evaluation | None = None

    # --- the blind policy ------------------------------------------------------------------

    def blind_moves(self, state: Any) -> list[tuple[int, float]]:
        found = self.moves.get(state)
        if found is None:
            probs = check_distribution(self.blind.info_policy(state), 9, name_of(self.blind), state)
            found = self.moves[state] = [(a, p) for a, p in enumerate(probs.tolist()) if p > 0]
        return found

    def sense_weights(self, state: Any, last: Any) -> list[float]:
        """The chance of each placement after the blind seat's ``last`` move: uniform when drawn,
        its sense distribution (checked) when chosen."""
        found = self.senses.get((state, last))
        if found is None:
            found = self.senses[(state, last)] = sense_weights(self.blind, self.game, state, last).tolist()
        return found

    def sensed(self, board: int, d: Dist) -> Dist:
        """The blind seat's information states after a window is drawn (or chosen) on ``board``
        (not yet moved)."""
        out = dict[Any, float]()
        for (state, last), w in d.items():
            key = (state, last, board)
            children = self.children.get(key)
            if children is None:  # the same step recurs at many decision points: info_next is pure
                text = self.texts[board]
                children = self.children[key] = [
                    self.blind.info_next(state, last, (cells, "".join([text[c] for c in cells])))
                    for cells in self.placements]
            for child, share in zip(children, self.sense_weights(state, last)):
                if share > 0.0:
                    out[child] = out.get(child, 0.0) + w * share
        return out  # keyed by the state alone: its next move is drawn below

    def blind_turn(self, board: int, d: Dist) -> list[float]:
        """Outcome row (absolute probabilities) from the blind seat's turn: a window, a move."""
        row = [0.0] * 5
        split: dict[int, Dist] = {}
        for state, w in self.sensed(board, d).items():
            for a, p in self.blind_moves(state):
                result = _RESULT[board][a]
                if result == GOES_ON:
                    part = split.setdefault(a, {})
                    part[(state, a)] = part.get((state, a), 0.0) + w * p
                else:
                    row[BLIND_ILLEGAL if result == ILLEGAL else BLIND_WINS if result == WINS else DRAW] += w * p
        for a, part in split.items():
            sub = self.sighted_turn(_CHILD[board][a], part)
            for i in range(5):
                row[i] += sub[i]
        return row

    # --- the sighted decision --------------------------------------------------------------

    def decide(self, board: int, d: Dist, total: float | None = None) -> tuple[list[float], int]:
        """The outcome row per unit of probability at a sighted decision point, and its best cell
        (``total``: the distribution's mass, if the caller has it)."""
        total = sum(d.values()) if total is None else total
        key = (board, frozenset((k, round(w / total, _DIGITS)) for k, w in d.items()))
        found = self.memo.get(key)
        if found is None:
            unit = {k: w / total for k, w in d.items()}
            best_score, best_row, best_cell = -2.0, [0.0] * 5, -1
            for c in range(9):
                result = _RESULT[board][c]
                if result == ILLEGAL:
                    continue  # an occupied cell loses at once: never the best response
                if result == GOES_ON:
                    row = self.blind_turn(_CHILD[board][c], unit)
                else:
                    row = [0.0, 1.0, 0.0, 0.0, 0.0] if result == WINS else [0.0, 0.0, 1.0, 0.0, 0.0]
                score = row[SIGHTED_WINS] + row[BLIND_ILLEGAL] - row[BLIND_WINS] - row[SIGHTED_ILLEGAL]
                if score > best_score + 1e-12:  # ties: the lowest cell
                    best_score, best_row, best_cell = score, row, c
            found = self.memo[key] = (best_row, best_cell)
        return found

    def sighted_turn(self, board: int, d: Dist) -> list[float]:
        total = sum(d.values())
        unit, _ = self.decide(board, d, total)
        return [v * total for v in unit]

    # --- the whole game, and walking it in play --------------------------------------------

    def start(self) -> Dist:
        """The distribution before the first move."""
        return {(self.blind.info_start(), None): 1.0}

    def after_blind_move(self, board: int, d: Dist, cell: int) -> Dist:
        """The sighted seat's distribution after it saw the blind seat play ``cell`` from
        ``board`` (empty if the blind policy never plays it there)."""
        out: Dist = {}
        for state, w in self.sensed(board, d).items():
            for a, p in self.blind_moves(state):
                if a == cell:
                    out[(state, a)] = w * p
        return out

    def move(self, board: int, d: Dist) -> int:
        """The best response's cell at a decision point (``d`` non-empty)."""
        return self.decide(board, d)[1]

    def evaluation(self, layered: bool = True) -> Evaluation:
        """The blind seat's exact outcome against its best response. For a belief bot it is
        computed a blind turn at a time (:mod:`rbt_arena.exact.layered_best_response`, the same decision
        points and values); ``layered=False`` recurses over decision points instead (the
        reference), which also fills the memo that :meth:`move` plays from."""
        if self._evaluation is None and layered and layered_evaluation.applies(self.blind):
            from rbt_arena.exact.layered_best_response import LayeredBestResponse

            try:
                row, points = LayeredBestResponse(self.blind, self.game).run()
                bw, sw, dr, bi, si = (float(v) for v in row)
                self._evaluation = Evaluation(bw, sw, dr, bi, si, nodes=points)
            except layered_evaluation.NotLayered:
                pass  # the recursion below
        if self._evaluation is None or (not layered and not self.memo):
            d = self.start()
            bw, sw, dr, bi, si = self.blind_turn(0, d) if self.game.blind_first else self.sighted_turn(0, d)
            self._evaluation = Evaluation(bw, sw, dr, bi, si, nodes=len(self.memo))
        return self._evaluation


def best_response(blind: BlindPolicy, game: Game = Game()) -> SightedBestResponse:
    """The sighted best response to ``blind`` in ``game`` (``blind`` is reset for it first)."""
    game.require_classic("the exact best response", chosen=True)
    policy = as_blind_policy(blind, game)
    reset_for_engine(policy, Seat.BLIND, game)
    return SightedBestResponse(policy, game)


def exploit(blind: BlindPolicy, game: Game = Game()) -> Evaluation:
    """The blind seat's exact outcome against the sighted seat's best response to it."""
    try:
        return best_response(blind, game).evaluation()
    except NotImplementedError:
        raise distribution_missing(blind) from None


__all__ = ["SightedBestResponse", "best_response", "exploit"]
