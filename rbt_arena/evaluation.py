"""Exact evaluation: the outcome distribution of a blind bot against a sighted bot (SPEC §6).

Every chance outcome is enumerated — window placements, the sighted seat's moves under its
policy, and the blind bot's tie-breaks — so the numbers are exact, not sampled.

    >>> import bots
    >>> ev = evaluate(bots.load("qmix"), bots.load("random"), window=(2, 2))
    >>> round(ev.win + ev.draw + ev.loss + ev.illegal, 12)
    1.0

The evaluator walks the blind bot's information states (:class:`bots.PolicyBot`: by default the
history, for the built-in bots a belief or the board it knows). From an information state the
outcome is linear in the distribution over true boards, so the evaluator memoises one outcome
row per (information state, true board). When the blind bot declares itself ``symmetric`` and the
sighted policy is unchanged by a board symmetry that also keeps the window placements (checked at
every position), an information state and its mirror images share one memo entry.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from bots.base import Bot, GameInfo, PolicyBot
from rbt_arena.errors import UserError
from rbt_arena.belief import group_by_window
from rbt_arena.rules import (
    CHILD, DEPTH, DRAW, N_POSITIONS, ONGOING, OUTCOME, POSITIONS, SYMMETRIES, board_to_text, placements,
    position_permutation, window_symmetries, window_text,
)

WIN, DRAW_, LOSS, ILLEGAL = range(4)


class NotEvaluable(UserError):
    """The bot does not expose the move distribution that exact evaluation needs."""


@dataclass(frozen=True)
class Evaluation:
    """Exact probabilities from the blind seat's view; ``illegal`` is the blind seat's own
    illegal moves (a sighted illegal move counts as a blind win)."""

    win: float
    draw: float
    loss: float
    illegal: float
    nodes: int = 0

    @property
    def expected_return(self) -> float:
        return self.win - self.loss - self.illegal

    def to_dict(self) -> dict[str, float]:
        return {"expected_return": self.expected_return, "win": self.win, "draw": self.draw,
                "loss": self.loss, "illegal": self.illegal}


def _check(blind: Bot, sighted: Bot) -> None:
    name = lambda b: b.spec or type(b).__name__
    if "blind" not in blind.seats:
        raise UserError(f"bot {name(blind)!r} cannot sit blind; it plays {', '.join(blind.seats)}")
    if "sighted" not in sighted.seats:
        raise UserError(f"bot {name(sighted)!r} cannot sit sighted; it plays {', '.join(sighted.seats)}")
    if not isinstance(blind, PolicyBot) or type(blind).blind_policy is PolicyBot.blind_policy:
        raise NotEvaluable(
            f"bot {name(blind)!r} cannot be evaluated exactly: it does not expose its move "
            "distribution (subclass bots.PolicyBot and implement blind_policy)")
    if sighted.policy("." * 9) is None:
        raise NotEvaluable(
            f"bot {name(sighted)!r} cannot be evaluated exactly as the sighted seat: its "
            "policy(board) returns None")


class _Evaluator:
    def __init__(self, blind: PolicyBot, sighted: Bot, game: GameInfo, symmetry: bool = True) -> None:
        self.blind, self.sighted, self.game = blind, sighted, game
        self.placements = placements(game.window, game.rotate)
        self.pi = np.zeros((N_POSITIONS, 9))
        self.known = np.zeros(N_POSITIONS, dtype=bool)
        self.memo: dict[Any, dict[int, np.ndarray]] = {}  # representative state -> board -> row
        self.symmetries = self._symmetries() if symmetry else []
        self.rep: dict[Any, tuple[Any, np.ndarray | None]] = {}  # state -> (representative, board map)

    def _symmetries(self) -> list[tuple[tuple[int, ...], np.ndarray]]:
        """The non-trivial board symmetries under which the whole game is unchanged."""
        if not type(self.blind).__dict__.get("symmetric", False):
            return []
        sighted_parity = 1 if self.game.blind_first else 0
        turns = np.flatnonzero((OUTCOME == ONGOING) & (DEPTH % 2 == sighted_parity))
        pi = self.policy(turns)
        out = []
        for g in window_symmetries(self.game.window, self.game.rotate):
            perm = position_permutation(g)
            if g != SYMMETRIES[0] and np.allclose(self.policy(perm[turns])[:, list(g)], pi, rtol=0, atol=1e-12):
                out.append((g, perm))
        return out

    def representative(self, state: Any) -> tuple[Any, np.ndarray | None]:
        """The memoised state that ``state`` is a mirror image of, and the map of boards into it
        (None: ``state`` is its own representative)."""
        found = self.rep.get(state)
        if found is None:
            found = (state, None)
            for g, perm in self.symmetries:  # a group: if an image is memoised, it is found here
                image = self.blind.info_image(state, g)
                if image in self.memo:
                    found = (image, perm)
                    break
            self.rep[state] = found
        return found

    def policy(self, positions: np.ndarray) -> np.ndarray:
        """The sighted policy at ``positions`` (asked of the bot once per position)."""
        for s in positions[~self.known[positions]]:
            self.pi[s] = np.asarray(self.sighted.policy(board_to_text(*POSITIONS[s])), dtype=float)
            self.known[s] = True
        return self.pi[positions]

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
        out = np.zeros((len(states), 4))
        moves = self.blind.info_policy(state)
        for a in np.flatnonzero(moves):
            p = moves[a]
            after = CHILD[states, a]
            ok = after >= 0
            ended = OUTCOME[np.where(ok, after, 0)]
            out[~ok, ILLEGAL] += p
            out[ok & (ended != ONGOING) & (ended != DRAW), WIN] += p
            out[ok & (ended == DRAW), DRAW_] += p
            live = np.flatnonzero(ok & (ended == ONGOING))
            if live.size:
                out[live] += p * self.reply(state, int(a), after[live])
        return out

    def reply(self, state: Any, action: int | None, states: np.ndarray) -> np.ndarray:
        """Rows per board in ``states``, the sighted seat to move, then the next window."""
        pi = self.policy(states)
        replies = CHILD[states]
        out = np.zeros((len(states), 4))
        legal = (replies >= 0) & (pi > 0)
        ended = OUTCOME[np.where(legal, replies, 0)]
        out[:, WIN] = np.where((replies < 0) & (pi > 0), pi, 0).sum(axis=1)  # sighted illegal move
        out[:, DRAW_] = np.where(legal & (ended == DRAW), pi, 0).sum(axis=1)
        out[:, LOSS] = np.where(legal & (ended != ONGOING) & (ended != DRAW), pi, 0).sum(axis=1)
        rows, cols = np.nonzero(legal & (ended == ONGOING))
        if rows.size:
            nxt, inverse = np.unique(replies[rows, cols], return_inverse=True)
            values = self.sense(state, action, nxt.astype(np.int32))
            np.add.at(out, rows, pi[rows, cols, None] * values[inverse.reshape(-1)])
        return out

    def sense(self, state: Any, action: int | None, states: np.ndarray) -> np.ndarray:
        """Rows per board: a window placement is drawn, then the blind seat moves."""
        out = np.zeros((len(states), 4))
        share = 1.0 / len(self.placements)
        for cells in self.placements:
            for contents, members in group_by_window(states, cells).items():
                child = self.blind.info_next(state, action, (cells, contents))
                out[members] += share * self.node(child, states[members])
        return out

    def run(self) -> np.ndarray:
        start, board = self.blind.info_start(), np.zeros(1, dtype=np.int32)
        rows = self.sense(start, None, board) if self.game.blind_first else self.reply(start, None, board)
        return rows[0]


def evaluate(
    blind: Bot, sighted: Bot, window: tuple[int, int] = (2, 2), rotate: bool = False, blind_first: bool = True,
    symmetry: bool = True,
) -> Evaluation:
    """Exact outcome probabilities of ``blind`` against ``sighted`` (which must expose ``policy``).

    ``symmetry=False`` evaluates every information state on its own (same result, slower).
    ``nodes`` counts the information states evaluated (up to symmetry)."""
    game = GameInfo(tuple(window), rotate, blind_first)
    _check(blind, sighted)
    blind.reset("blind", np.random.default_rng(0), game)
    sighted.reset("sighted", np.random.default_rng(0), game)
    ev = _Evaluator(blind, sighted, game, symmetry)
    win, draw, loss, illegal = (float(v) for v in ev.run())
    return Evaluation(win, draw, loss, illegal, nodes=len(ev.memo))


def run_evaluate(args: argparse.Namespace) -> int:
    """``rbt evaluate BLIND SIGHTED [--window RxC] [--rotate] [--json]``."""
    from tournaments.match import load_for_seat

    blind, sighted = load_for_seat(args.blind, "blind"), load_for_seat(args.sighted, "sighted")
    result = evaluate(blind, sighted, args.window, args.rotate)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"{args.blind} (blind) vs {args.sighted} (sighted), window {window_text(args.window)}"
          f"{' rotate' if args.rotate else ''}: exact, {result.nodes:,} information states (up to symmetry)")
    print(f"expected blind return {result.expected_return:+.6f}")
    print(f"win {result.win:.6f}  draw {result.draw:.6f}  loss {result.loss:.6f}  illegal {result.illegal:.6f}")
    return 0


__all__ = ["Evaluation", "NotEvaluable", "evaluate"]
