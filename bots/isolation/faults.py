"""What a bot can do wrong during a game, as exceptions the runners turn into forfeits."""

from __future__ import annotations


class BotFault(Exception):
    """A bot failed during a game: the game is its forfeit (the message is stored)."""


class MoveTimeout(BotFault):
    """The bot did not answer within its time limit."""


class BotFailed(BotFault):
    """An isolated bot raised: the message is its exception's one-line description."""


class BotCrashed(BotFault):
    """An isolated bot's process exited or died."""
