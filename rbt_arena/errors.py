"""The errors RBT Arena raises on purpose.

Every one of them derives from :class:`RBTError`; the ``rbt`` command prints such an error as one
line and exits with status 2. Errors about a bad value also derive from ``ValueError``, so code
that already catches ``ValueError`` keeps working.

    >>> from rbt_arena import Game
    >>> Game(window=(4, 1))
    Traceback (most recent call last):
    ...
    rbt_arena.errors.InvalidGame: window 4x1 does not fit the 3x3 board (at most 3x3)
"""

from __future__ import annotations


class RBTError(Exception):
    """Base class of the errors RBT Arena raises on purpose (bad input, unusable files)."""


class InvalidValue(RBTError, ValueError):
    """A value that is not one of those allowed (an opponent model name, a seat, a count)."""


class InvalidGame(InvalidValue):
    """Game settings that do not describe a game: a window that does not fit, a bad k, ..."""


class UnsupportedGame(InvalidValue):
    """A valid game that this engine or bot does not handle (exact engines are 3x3 only)."""


class IllegalAction(InvalidValue):
    """An action that is not a cell of the board, or a step the game is not ready for."""


class ImpossibleObservation(InvalidValue):
    """A window shows contents that no board of the belief has: the history has probability 0."""


class NotEvaluable(InvalidValue):
    """A bot that does not expose the move distribution that exact evaluation needs."""


class BadPolicy(InvalidValue):
    """A move distribution that is not one: negative, not finite, or not summing to 1."""


class CacheError(RBTError):
    """The solver cache directory cannot be used (not a directory, not writable)."""
