"""``openspiel:NAME``: an OpenSpiel bot in RBT Arena's matches and tournaments.

    >>> bot = bots.load("openspiel:ismcts:simulations=1000")       # doctest: +SKIP
    >>> bots.play_game(bot, bots.load("random"), seed=1)            # doctest: +SKIP

NAME is ``ismcts`` (OpenSpiel's information-set MCTS with random rollouts; parameters
``simulations``, ``uct_c``, ``rollouts``, ``world_samples`` (-1: a new world every simulation))
or ``random`` (OpenSpiel's uniform random bot). Before each move the bot builds a
``python_rbt`` state (:mod:`rbt_arena.integrations.openspiel`) that agrees with all its seat knows, drawn as
``ResampleFromInfostate`` draws one, and asks the OpenSpiel bot to step from it. The OpenSpiel
bot is seeded from the bot's own stream of each game, so games replay. For another OpenSpiel
bot, subclass :class:`OpenSpielBot` and override :meth:`OpenSpielBot.make_bot`.

This uses OpenSpiel's Python ISMCTSBot: in open_spiel 2.0.2 the C++ ``pyspiel.ISMCTSBot``
crashes on any Python game's state (OpenSpiel's own ``python_kuhn_poker`` too). Needs ``pip install -e ".[openspiel]"``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bots.base import Bot, board_of, window_of
from rbt_arena.belief.exact import History
from rbt_arena.extras import require
from rbt_arena.rules.game import Game, Seat

NAMES = ("ismcts", "random")


def _pyspiel() -> Any:
    pyspiel = require("pyspiel", "openspiel", "the openspiel bot")
    import rbt_arena.integrations.openspiel  # noqa: F401  (registers python_rbt)

    return pyspiel


class OpenSpielBot(Bot):
    """An OpenSpiel bot (``bot=ismcts`` or ``bot=random``; ``openspiel:ismcts`` says the same)."""

    seats = ("blind", "sighted")
    positional = "bot"
    """The spec ``openspiel:ismcts:simulations=10`` reads as ``openspiel:bot=ismcts,simulations=10``."""

    def __init__(self, bot: str = "ismcts", simulations: int = 1000, uct_c: float = 2.0, rollouts: int = 1,
                 world_samples: int = -1) -> None:
        if bot not in NAMES:
            raise ValueError(f"unknown OpenSpiel bot {bot!r}; choose one of: {', '.join(NAMES)}")
        if simulations < 1 or rollouts < 1:
            raise ValueError("simulations and rollouts must be at least 1")
        self.name, self.simulations, self.uct_c = bot, simulations, uct_c
        self.rollouts, self.world_samples = rollouts, world_samples
        _pyspiel()  # fails here, with the install line, if open_spiel is missing

    def check(self, game: Game) -> None:
        game.require_observation("the openspiel bot", chosen=True)

    def make_bot(self, game: Any, player: int, seed: int) -> Any:
        """The OpenSpiel bot for ``player`` of the pyspiel ``game``, seeded with ``seed``."""
        if self.name == "random":
            return _pyspiel().make_uniform_random_bot(player, seed)
        from open_spiel.python.algorithms import ismcts, mcts

        rng = np.random.RandomState(seed)
        evaluator = mcts.RandomRolloutEvaluator(self.rollouts, rng)
        bot = ismcts.ISMCTSBot(game, evaluator, self.uct_c, self.simulations, max_world_samples=self.world_samples,
                               random_state=rng)
        # Its own resampler draws from an unseeded sampler: resample from the seeded generator.
        bot.set_resampler(lambda state, p: state.resample_from_infostate(p, rng.random_sample))
        return bot

    def reset(self, seat: Seat | str, rng: np.random.Generator, game: Game) -> None:
        super().reset(seat, rng, game)
        from rbt_arena.integrations.openspiel import spiel_params

        # Under chosen sensing the bot looks at random (Bot.sense) and plans as if windows were drawn.
        self.os_game = _pyspiel().load_game("python_rbt", {**spiel_params(game), "sensing": "random"})
        self.player = 0 if self.seat is Seat.BLIND else 1
        self.os_bot = self.make_bot(self.os_game, self.player, int(rng.integers(2**31 - 1)))
        self.draws = np.random.default_rng(int(rng.integers(2**63 - 1)))  # for the states it builds
        self.history: History = ()
        self.moves: list[int] = []  # the game's moves in order, as the sighted seat sees them

    def _state(self, observation: dict, info: dict) -> Any:
        """A python_rbt state that agrees with all this seat knows now."""
        from rbt_arena.integrations.openspiel import draw_sighted, draw_windows

        draw = self.draws.random
        game = self.game
        if self.seat is Seat.BLIND:
            self.history += (window_of(observation, info, game),)
            moves, windows = draw_sighted(game, self.history, False, draw)
        else:
            board = board_of(observation, game)
            other = game.mark(Seat.BLIND)
            known = set(self.moves)
            self.moves += [c for c, ch in enumerate(board) if ch == other and c not in known]  # one new mark at most
            blind_moves = len(self.moves[0 if game.blind_first else 1::2])  # each came after its window
            moves, windows = draw_windows(game, self.moves, blind_moves, draw)
        return self.os_game.replay(moves, windows)

    def act(self, observation: dict, info: dict) -> int:
        state = self._state(observation, info)
        cell = int(self.os_bot.step(state))
        if self.seat is Seat.BLIND:
            self.history += (cell,)
        else:
            self.moves.append(cell)
        return cell


__all__ = ["OpenSpielBot"]
