"""``bestresponse:to=<spec>``: the sighted seat that knows the blind bot it plays.

It plays the exact best response (:mod:`rbt_arena.exact.best_response`) to the blind bot named by ``to``
(any blind :class:`bots.PolicyBot`; default ``qmix``). It sees what every sighted seat sees, the
board, and learns the blind seat's moves from how the board changed; it never sees the windows
or the blind bot's tie-breaks. Against a blind bot that plays a move its model says never happens
(another bot than ``to``), it falls back to ``minimax`` for the rest of the game.

    >>> import bots
    >>> bot = bots.load("bestresponse:to=maxbelief")

A nested spec takes one parameter (``to=maxbelief:ties=sample``): a comma would start the next
parameter of ``bestresponse``.
"""

from __future__ import annotations

import numpy as np

from bots.base import Bot, board_of, position, sample
from bots.loading import load
from rbt_arena import memo
from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.best_response import Dist, SightedBestResponse, best_response
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.positions import CHILD, changed_cell

_RESPONSES: dict[tuple[str, Game], SightedBestResponse] = memo.table("best responses")


def blind_policy_bot(spec: str) -> Bot:
    """The blind bot of ``spec``, if exact play against it can be computed (else ValueError)."""
    bot = load(spec)
    if "blind" not in bot.seats:
        raise ValueError(f"{spec!r} cannot sit the blind seat (it plays {', '.join(bot.seats)})")
    try:
        as_blind_policy(bot)
    except NotEvaluable as exc:
        raise ValueError(str(exc)) from None
    return bot


def best_response_to(spec: str, game: Game) -> SightedBestResponse:
    """The process's best response to the blind bot ``spec`` in ``game`` (solved on first use)."""
    key = (spec, game)
    found = _RESPONSES.get(key)
    if found is None:
        blind = blind_policy_bot(spec)
        blind.check(game)
        found = _RESPONSES[key] = best_response(as_blind_policy(blind), game)
    return found


class BestResponseBot(Bot):
    """The sighted best response to the blind bot ``to``."""

    seats = ("sighted",)

    def __init__(self, to: str = "qmix") -> None:
        blind_policy_bot(to)  # a bad spec fails here, when the bot is loaded
        self.to = to

    def check(self, game: Game) -> None:
        game.require_classic("the bestresponse bot (every window of the 3x3 board)", chosen=True)
        blind_policy_bot(self.to).check(game)

    def prepare(self, game: Game) -> None:
        best_response_to(self.to, game).evaluation(layered=False)  # every decision, before workers fork

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        super().reset(seat, rng, game)
        self.response = best_response_to(self.to, game)
        self.belief: Dist | None = self.response.start()
        self.after = 0  # the position after this bot's last move (the empty board first)

    def act(self, observation: dict, info: dict) -> int:
        board = position(board_of(observation, self.game))
        if self.belief is not None and board != self.after:  # the blind seat moved in between
            cell = changed_cell(self.after, board)
            self.belief = self.response.after_blind_move(self.after, self.belief, cell) or None
        if self.belief is None:  # off the model's tree: a blind bot other than ``to``
            cell = sample(policy_table("minimax")[board], self.rng)
        else:
            cell = self.response.move(board, self.belief)
        self.after = int(CHILD[board, cell])
        return cell
