"""NashConv of a pair of bots: how far the pair is from an equilibrium, exactly.

For a blind bot B and a sighted bot S, each seat's best-response gain is what it would win by
switching to its best response while the other keeps its bot: the blind seat's is the value of
``optimal`` against S (the belief-MDP with S as its opponent model) minus the pair's value, the
sighted seat's is the pair's value minus B's value against its best response
(:mod:`rbt_arena.exact.best_response`). NashConv is their sum (the figure equilibrium-learning
papers report, as OpenSpiel's ``nash_conv``); it is 0 exactly at an equilibrium. Every number is
an exact expectation over the whole game, no game is sampled.

    >>> from rbt_arena.rules.game import Game
    >>> nc = nashconv("minimax", "minimax", Game(window=(3, 3)))
    >>> nc.value, nc.nashconv                  # perfect play in view of the whole board: an equilibrium
    (0.0, 0.0)
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import bots
from bots.builtin.belief_options import model_for
from bots.builtin.optimal import solver_for
from rbt_arena.errors import UnsupportedGame
from rbt_arena.exact.best_response import best_response
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import as_blind_policy, reset_for_engine
from rbt_arena.rules.game import Game, Seat


@dataclass(frozen=True)
class NashConv:
    """The pair's value, each seat's best-response value and gain, and their sum."""

    blind: str
    sighted: str
    value: float
    blind_best_response: float
    sighted_best_response: float
    blind_gain: float
    sighted_gain: float
    nashconv: float

    def to_dict(self) -> dict:
        return asdict(self)


def nashconv(blind_spec: str, sighted_spec: str, game: Game) -> NashConv:
    """The exact NashConv of ``blind_spec`` (a blind PolicyBot) and ``sighted_spec`` (a sighted bot
    with a board policy) in ``game`` (the paper's observation model, on 3x3)."""
    game.require_classic("NashConv (exact best responses)")
    sighted = bots.load(sighted_spec)
    try:
        reset_for_engine(sighted, Seat.SIGHTED, game)
        model = model_for(sighted, game)
    except (TypeError, ValueError, NotImplementedError, AttributeError) as exc:
        raise UnsupportedGame(f"NashConv needs a sighted bot with a board policy (policy(board)); {sighted_spec!r} "
                              f"has none here: {exc}") from None
    value = evaluate(as_blind_policy(bots.load(blind_spec)), bots.load(sighted_spec), game).expected_return
    blind_best = solver_for(game, model).value()
    sighted_best = best_response(as_blind_policy(bots.load(blind_spec)), game).evaluation().expected_return
    blind_gain, sighted_gain = max(0.0, blind_best - value), max(0.0, value - sighted_best)
    return NashConv(blind_spec, sighted_spec, value, blind_best, sighted_best, blind_gain, sighted_gain,
                    blind_gain + sighted_gain)


__all__ = ["NashConv", "nashconv"]
