"""Bots for RBT Arena: one small interface, the built-in bots, and loading by spec string.

    >>> import bots
    >>> bot = bots.load("maxbelief:ties=sample")

See :mod:`bots.base` for the interface and README "Write your own bot" for a complete example.
"""

from typing import Any

from bots.adapters.observed import ObservationBot
from bots.base import Bot, PolicyBot, sample, uniform_over
from bots.batch import play_games
from bots.builtin.belief_bots import MaxBeliefBot, QMixBot
from bots.builtin.optimal import OptimalBot
from bots.builtin.simple import MinimaxBot, RandomBot
from bots.loading import BUILTIN, BotLoadError, available, load, seats_of
from bots.play import GameRecord, play_game

__all__ = [
    "BUILTIN",
    "Bot",
    "BotLoadError",
    "GameRecord",
    "MaxBeliefBot",
    "MinimaxBot",
    "ObservationBot",
    "OptimalBot",
    "PolicyBot",
    "QMixBot",
    "RandomBot",
    "SingleAgentEnv",
    "VectorEnv",
    "available",
    "load",
    "play_game",
    "play_games",
    "sample",
    "seats_of",
    "uniform_over",
]


def __getattr__(name: str) -> Any:
    if name == "SingleAgentEnv":  # Gymnasium loads on first use
        from bots.single import SingleAgentEnv

        return SingleAgentEnv
    if name == "VectorEnv":
        from bots.vector import VectorEnv

        return VectorEnv
    raise AttributeError(f"module 'bots' has no attribute {name!r}")
