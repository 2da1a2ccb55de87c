"""The studies' default settings, in a module of their own: ``rbt --help`` shows them, and the
command line starts without loading the studies.

    >>> BOARDS.split(",")[0]
    '3x3:3'
"""

from __future__ import annotations

BOARDS = "3x3:3,4x4:3,4x4:4,5x5:4,6x6:5"
"""``rbt scale``'s boards, ``RxC:k``."""
WINDOWS = "2x2,3x3"
"""``rbt scale``'s windows."""
BOTS = "qmix,maxbelief,maxbelief:ties=sample,pomcp,minimax,random"
"""``rbt scale``'s blind bots."""
AGAINST = "random,minimax"
"""``rbt scale``'s sighted opponents."""
NS = (4, 16, 64, 256)
"""``rbt scale``'s particle counts."""

__all__ = ["AGAINST", "BOARDS", "BOTS", "NS", "WINDOWS"]
