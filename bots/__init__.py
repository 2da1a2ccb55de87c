"""Bots for RBT Arena: one small interface, the built-in bots, and loading by spec string.

    >>> import bots
    >>> bot = bots.load("maxbelief:ties=sample")

See :mod:`bots.base` for the interface and README "Write your own bot" for a complete example.
"""

from bots.base import Bot, GameInfo, PolicyBot, sample, uniform_over
from bots.belief_bots import MaxBeliefBot, QMixBot
from bots.loading import BUILTIN, BotLoadError, available, load, seats_of
from bots.optimal import OptimalBot
from bots.simple import MinimaxBot, RandomBot

__all__ = [
    "BUILTIN",
    "Bot",
    "BotLoadError",
    "GameInfo",
    "MaxBeliefBot",
    "MinimaxBot",
    "OptimalBot",
    "PolicyBot",
    "QMixBot",
    "RandomBot",
    "available",
    "load",
    "sample",
    "seats_of",
    "uniform_over",
]
