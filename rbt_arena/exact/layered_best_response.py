"""The sighted seat's exact best response to a belief bot, one blind turn at a time on flat
arrays: the fast path of :meth:`rbt_arena.exact.best_response.SightedBestResponse.evaluation`.

The best response is the one of :mod:`rbt_arena.exact.best_response`, computed differently. A sighted
decision point is the board, the blind seat's last move and the distribution over the blind
bot's nodes (belief and cells seen to hold the sighted mark, as in
:mod:`rbt_arena.exact.layered_evaluation`), normalised and rounded to 12 decimals as the recursion keys
its memo. The forward pass builds every decision point of every sighted turn, merging equal
ones (by a hash, then entry by entry); the backward pass takes each point's best cell with the
recursion's rule (the lowest cell unless a later one is better by more than 1e-12). So both give
the same decision points and the same values.

It applies to the bots :func:`rbt_arena.exact.layered_evaluation.applies` accepts, as long as every
board the best response leads to stays inside the bot's belief (else
:class:`~rbt_arena.exact.layered_evaluation.NotLayered`, and the recursion runs instead).
"""

from __future__ import annotations

import numpy as np

from rbt_arena.belief import layers
from rbt_arena.belief.exact import initial
from rbt_arena.exact.layered_evaluation import Router, node_moves, source_senses, window_totals
from rbt_arena.exact.outcomes import BLIND_ILLEGAL, BLIND_WINS, DRAW, SIGHTED_ILLEGAL, SIGHTED_WINS
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.policies import BeliefPolicy
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import CHILD, DRAWS, GOES_ON, ILLEGAL, O_MASK, RESULT, SYMMETRIES, WINS, X_MASK

_IDENTITY = (SYMMETRIES[0],)


class _Turns:
    """One blind turn: its *points* (a board and a distribution over the blind bot's nodes, the
    blind seat to move after a window) and the sighted decision points its moves lead to."""

    def __init__(self) -> None:
        self.point_rows: np.ndarray = np.zeros((0, 5))  # per point: the outcomes that end the game at once
        self.cand_point: np.ndarray = np.zeros(0, dtype=np.int64)  # per (point, blind move) going on: its point ...
        self.cand_dp: np.ndarray = np.zeros(0, dtype=np.int64)  # ... its decision point ...
        self.cand_mass: np.ndarray = np.zeros(0)  # ... and its probability
        self.dp_board: np.ndarray = np.zeros(0, dtype=np.int64)
        self.dp_move: np.ndarray = np.zeros(0, dtype=np.int64)
        self.dp_offsets: np.ndarray = np.zeros(1, dtype=np.int64)
        self.dp_node: np.ndarray = np.zeros(0, dtype=np.int64)
        self.dp_weight: np.ndarray = np.zeros(0)
        # per (decision point, sighted cell): the next turn's point (−1: the game ends or the cell is taken)
        self.next_point: np.ndarray = np.zeros((0, 9), dtype=np.int64)


class LayeredBestResponse:
    """The blind bot's exact outcome against the sighted best response to it."""

    def __init__(self, blind: BeliefPolicy, game: Game) -> None:
        self.blind, self.game = blind, game
        self.pi = policy_table(blind.opponent_model)
        self.own_marks = X_MASK if game.blind_first else O_MASK
        self.router = Router(game, _IDENTITY)
        self.n_places = len(game.placements)
        self.decision_points = 0

    def _window(self, pieces: layers.Pieces, senses: np.ndarray | None, point: np.ndarray, board: np.ndarray,
                source: np.ndarray, seen: np.ndarray,
                weight: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Entries ``(point, source belief*9+move, seen, weight)`` through the next window (drawn,
        or chosen by ``senses[source]``), on each point's ``board``: the node keys of the next turn
        (sorted) and its entries ``(point, node, weight)`` sorted by point and node."""
        r, n_places = self.router, self.n_places
        keys = []
        for p in range(n_places):
            code = r.codes[p][board[point]]
            k = r.find(pieces, source, p, code)
            keys.append(pieces.child[k].astype(np.int64) * 512 + (seen | r.seen[p][code]))
        # One sort merges equal (point, node) pairs; a smaller one numbers the nodes.
        pair, inverse = np.unique(np.tile(point, n_places) << 32 | np.concatenate(keys), return_inverse=True)
        total = window_totals(inverse, weight, source, senses, n_places)
        node_keys, node = np.unique(pair & 0xFFFFFFFF, return_inverse=True)
        return node_keys, pair >> 32, node.reshape(-1), total

    def _blind_moves(self, turn: _Turns, point_board: np.ndarray, point: np.ndarray, node: np.ndarray,
                     weight: np.ndarray, moves: np.ndarray) -> None:
        """The blind seat's moves at its points: the rows of the games they end, and the sighted
        decision points of the rest (merged)."""
        n_points = len(point_board)
        w = weight[:, None] * moves[node]
        e, a = np.nonzero(w > 0)
        w, owner = w[e, a], point[e]
        result = RESULT[point_board[owner], a]
        rows = np.zeros((n_points, 5))
        for column, code in ((BLIND_ILLEGAL, ILLEGAL), (BLIND_WINS, WINS), (DRAW, DRAWS)):
            rows[:, column] = np.bincount(owner, weights=np.where(result == code, w, 0.0), minlength=n_points)
        turn.point_rows = rows
        live = result == GOES_ON
        owner, a, w, node_of = owner[live], a[live], w[live], node[e[live]]
        cand = owner * 9 + a
        order = np.lexsort((node_of, cand))
        cand, node_of, w = cand[order], node_of[order], w[order]
        new = np.ones(len(cand), dtype=bool)
        new[1:] = cand[1:] != cand[:-1]
        starts = np.flatnonzero(new)
        seg = np.cumsum(new) - 1
        mass = np.bincount(seg, weights=w)
        unit = w / mass[seg]
        cand_point, cand_move = cand[starts] // 9, cand[starts] % 9
        board_after = CHILD[point_board[cand_point], cand_move].astype(np.int64)
        # A decision point is (board, last move, normalised distribution): one pseudo-entry keys the
        # first two, so equal points are found like equal beliefs.
        lengths = np.diff(np.append(starts, len(cand))) + 1
        offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
        head = offsets[:-1]
        states = np.empty(offsets[-1], dtype=np.int64)
        probs = np.zeros(offsets[-1])
        body = np.ones(offsets[-1], dtype=bool)
        body[head] = False
        states[head] = -1 - (board_after * 9 + cand_move)
        states[body], probs[body] = node_of, unit
        points = layers.Beliefs(offsets, states, probs)
        distinct, which = layers.merge(points, layers.hashes(points))
        turn.cand_point, turn.cand_dp, turn.cand_mass = cand_point, which, mass
        first = distinct.offsets[:-1]
        key = -1 - distinct.states[first]
        turn.dp_board, turn.dp_move = key // 9, key % 9
        keep = np.ones(len(distinct.states), dtype=bool)
        keep[first] = False
        turn.dp_offsets = distinct.offsets - np.arange(len(distinct) + 1)
        turn.dp_node, turn.dp_weight = distinct.states[keep], distinct.probs[keep]
        self.decision_points += len(distinct)

    def _sighted_moves(self, turn: _Turns, node_belief: np.ndarray | None,
                       node_seen: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                                               np.ndarray]:
        """Every cell the sighted seat may play at each decision point: the next turn's points
        (their boards) and their entries ``(point, source, seen, weight)`` before the window."""
        n_dp = len(turn.dp_board)
        result = RESULT[turn.dp_board]  # (dp, 9)
        turn.next_point = np.full((n_dp, 9), -1, dtype=np.int64)
        dp, c = np.nonzero(result == GOES_ON)
        turn.next_point[dp, c] = np.arange(len(dp))
        point_board = CHILD[turn.dp_board[dp], c].astype(np.int64)
        point_offsets, take = layers.gather(turn.dp_offsets, dp)
        point = np.repeat(np.arange(len(dp)), np.diff(point_offsets))
        node, weight = turn.dp_node[take], turn.dp_weight[take]
        if node_belief is None or node_seen is None:  # the opening: the start belief, nothing seen
            source, seen = np.zeros(len(node), dtype=np.int64), np.zeros(len(node), dtype=np.int64)
        else:
            source = node_belief[node] * 9 + turn.dp_move[dp][point]
            seen = node_seen[node]
        return point_board, point, source, seen, weight

    def run(self) -> tuple[np.ndarray, int]:
        """The blind seat's outcome row against the best response, and the decision points."""
        game, start = self.game, initial(self.blind.opponent_model, self.game.blind_first)
        origin = np.zeros(len(start.states), dtype=np.int64)
        pieces = layers.split(origin, start.states, start.probs, game, _IDENTITY)
        senses = source_senses(self.blind, game, origin, start.states, start.probs, 1)
        opening: _Turns | None = None
        if game.blind_first:
            point_board = np.zeros(1, dtype=np.int64)
            entries = (np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64),
                       np.ones(1))
        else:  # the sighted seat's opening move is a decision point of its own
            opening = _Turns()
            opening.dp_board, opening.dp_move = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
            opening.dp_offsets, opening.dp_node = np.array([0, 1]), np.zeros(1, dtype=np.int64)
            opening.dp_weight = np.ones(1)
            self.decision_points += 1
            point_board, *rest = self._sighted_moves(opening, None, None)
            entries = tuple(rest)  # type: ignore[assignment]
        turns: list[_Turns] = []
        while len(point_board):
            node_keys, point, node, weight = self._window(pieces, senses, entries[0], point_board, *entries[1:])
            beliefs = pieces.beliefs
            node_belief, node_seen = node_keys // 512, node_keys % 512
            moves = node_moves(self.blind, beliefs, node_keys, self.own_marks)
            turn = _Turns()
            self._blind_moves(turn, point_board, point, node, weight, moves)
            turns.append(turn)
            if not len(turn.dp_board):
                break
            # The beliefs after the moves that some decision point follows, for the next windows.
            played = np.zeros(9 * len(beliefs), dtype=bool)
            dp_of = np.repeat(np.arange(len(turn.dp_board)), np.diff(turn.dp_offsets))
            played[node_belief[turn.dp_node] * 9 + turn.dp_move[dp_of]] = True
            _, _, source, states, weights = layers.expand(beliefs, self.pi, played)
            pieces = layers.split(source, states, weights, game, _IDENTITY)
            senses = source_senses(self.blind, game, source, states, weights, 9 * len(beliefs))
            point_board, *rest = self._sighted_moves(turn, node_belief, node_seen)
            entries = tuple(rest)  # type: ignore[assignment]
        # Backward: a decision point's row is its best cell's; a point's row adds its moves' rows.
        following = np.zeros((0, 5))
        for turn in reversed(turns):
            dp_rows = self._decide(turn, following)
            point_rows = turn.point_rows.copy()
            np.add.at(point_rows, turn.cand_point, turn.cand_mass[:, None] * dp_rows[turn.cand_dp])
            following = point_rows
        if opening is not None:
            return self._decide(opening, following)[0], self.decision_points
        return following[0], self.decision_points

    @staticmethod
    def _decide(turn: _Turns, following: np.ndarray) -> np.ndarray:
        """Each decision point's outcome row under its best cell (the recursion's tie rule)."""
        n_dp = len(turn.dp_board)
        result = RESULT[turn.dp_board]
        best_score, best = np.full(n_dp, -2.0), np.zeros((n_dp, 5))
        for c in range(9):
            row = np.zeros((n_dp, 5))
            row[result[:, c] == WINS, SIGHTED_WINS] = 1.0
            row[result[:, c] == DRAWS, DRAW] = 1.0
            going = turn.next_point[:, c] >= 0
            row[going] = following[turn.next_point[going, c]]
            score = row[:, SIGHTED_WINS] + row[:, BLIND_ILLEGAL] - row[:, BLIND_WINS] - row[:, SIGHTED_ILLEGAL]
            better = (result[:, c] != ILLEGAL) & (score > best_score + 1e-12)
            best_score = np.where(better, score, best_score)
            best[better] = row[better]
        return best

