"""RBT Arena: Reconnaissance Blind TicTacToe for PettingZoo, with exact beliefs and bots.

    >>> import rbt_arena
    >>> env = rbt_arena.env(window="2x2")

See ``SPEC.md`` §1–§3 for the rules. Heavy pieces (beliefs, Q-values) load on first use.
"""

from __future__ import annotations

from typing import Any

from rbt_arena.env import BLIND, SIGHTED, env, raw_env

__version__ = "0.1.0"
__all__ = ["BLIND", "SIGHTED", "SingleAgentEnv", "env", "raw_env"]


def __getattr__(name: str) -> Any:
    if name == "SingleAgentEnv":
        from rbt_arena.single import SingleAgentEnv

        return SingleAgentEnv
    raise AttributeError(f"module 'rbt_arena' has no attribute {name!r}")
