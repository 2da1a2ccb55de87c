"""Bots for RBT Arena: one small interface, the built-in bots, and loading by spec string.

    >>> import bots
    >>> bot = bots.load("maxbelief:ties=sample")

See :mod:`bots.base` for the interface and ``docs/writing-a-bot.md`` for the tutorial.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import TYPE_CHECKING, Any

# Each name loads its module on first use (PEP 562): ``import bots.loading`` or the CLI's start
# does not load every bot, and the env's Gymnasium loads only with the env.
WHERE = {
    "ObservationBot": "bots.adapters.observed",
    "Bot": "bots.base", "PolicyBot": "bots.base", "sample": "bots.base", "uniform_over": "bots.base",
    "play_games": "bots.batch",
    "MaxBeliefBot": "bots.builtin.belief_bots", "QMixBot": "bots.builtin.belief_bots",
    "OptimalBot": "bots.builtin.optimal",
    "MinimaxBot": "bots.builtin.simple", "RandomBot": "bots.builtin.simple",
    "BUILTIN": "bots.loading", "BotLoadError": "bots.loading", "available": "bots.loading", "load": "bots.loading",
    "seats_of": "bots.loading",
    "GameRecord": "bots.play", "play_game": "bots.play",
    "SingleAgentEnv": "bots.single",
    "VectorEnv": "bots.vector",
}
"""The module that defines each public name."""

if TYPE_CHECKING:
    from bots.adapters.observed import ObservationBot
    from bots.base import Bot, PolicyBot, sample, uniform_over
    from bots.batch import play_games
    from bots.builtin.belief_bots import MaxBeliefBot, QMixBot
    from bots.builtin.optimal import OptimalBot
    from bots.builtin.simple import MinimaxBot, RandomBot
    from bots.loading import BUILTIN, BotLoadError, available, load, seats_of
    from bots.play import GameRecord, play_game
    from bots.single import SingleAgentEnv
    from bots.vector import VectorEnv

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
    if name not in WHERE:
        if importlib.util.find_spec(f"bots.{name}") is not None:  # a subpackage: bots.builtin.simple
            return importlib.import_module(f"bots.{name}")
        raise AttributeError(f"module 'bots' has no attribute {name!r}")
    value = getattr(importlib.import_module(WHERE[name]), name)
    globals()[name] = value  # the next look-up is a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(WHERE))
