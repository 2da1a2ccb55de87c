"""RBT Arena: Reconnaissance Blind TicTacToe for PettingZoo, with exact beliefs and exact engines.

    >>> import rbt_arena
    >>> env = rbt_arena.env(window="2x2")

:mod:`rbt_arena.rules.game` holds the rules (``docs/rules.md`` explains them); :mod:`rbt_arena.envs.aec` is
the PettingZoo environment. Beliefs, Q-values, the solver and exact evaluation are in their own
modules; the env (and PettingZoo with it) loads on first use, so commands that do not need it
start quickly.
"""

from __future__ import annotations

import sys
from typing import Any

from rbt_arena.envs.registry import register_envs
from rbt_arena.errors import RBTError
from rbt_arena.rules.game import AGENTS, SEATS, Game, Outcome, Reason, Seat, State

__version__ = "0.3.0.dev0"
__all__ = ["AGENTS", "SEATS", "Game", "Outcome", "RBTError", "Reason", "Seat", "State", "env", "raw_env",
           "register_envs"]

if "gymnasium" in sys.modules or "pettingzoo" in sys.modules:  # an RL program: make the ids available
    register_envs()


def __getattr__(name: str) -> Any:
    if name in ("env", "raw_env"):
        from rbt_arena.envs import aec as module

        return getattr(module, name)
    raise AttributeError(f"module 'rbt_arena' has no attribute {name!r}")
