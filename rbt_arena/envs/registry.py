"""RBT's ids in Gymnasium's and PettingZoo's registries.

    >>> import gymnasium, rbt_arena                          # gymnasium first, or call register_envs()
    >>> env = gymnasium.make("rbt_arena/RBT-v0", seat="blind", opponent="random", window="2x2")

| id | registry | builds |
|---|---|---|
| ``rbt_arena/RBT-v0`` | ``gymnasium.make`` | :class:`bots.SingleAgentEnv` (one seat; ``opponent`` plays the other) |
| ``rbt_arena/RBT-v0`` | ``gymnasium.make_vec`` | :class:`bots.vector.VectorEnv` (``num_envs`` games of one seat) |
| ``rbt_arena/rbt-v0`` | ``pettingzoo.make("aec", ...)`` | :func:`rbt_arena.env` (both seats) |

Keyword arguments are those of the class they build. The version goes up whenever a change
alters what an env of the same arguments does. ``import rbt_arena`` registers both ids if
Gymnasium or PettingZoo is already imported (it does not import them itself: commands that need
no env start faster); importing :mod:`rbt_arena.envs.aec` or calling :func:`register_envs`
always does.
"""

from __future__ import annotations

GYMNASIUM_ID = "rbt_arena/RBT-v0"
PETTINGZOO_ID = "rbt_arena/rbt-v0"


def register_envs() -> None:
    """Register both ids (once; calling it again changes nothing)."""
    import gymnasium

    if GYMNASIUM_ID not in gymnasium.registry:
        # A string entry point: the single-seat env lives in ``bots`` (it plays the other seat
        # with a bot), which loads only when an env is made.
        gymnasium.register(GYMNASIUM_ID, entry_point="bots.single:SingleAgentEnv",
                           vector_entry_point="bots.vector:VectorEnv")
    try:
        from pettingzoo.env_registry.registration import aec_registry, register
    except ImportError:  # a PettingZoo without a registry (before 1.28)
        return
    if PETTINGZOO_ID not in aec_registry:
        register("aec", PETTINGZOO_ID, entry_point="rbt_arena.envs.aec:env")


__all__ = ["GYMNASIUM_ID", "PETTINGZOO_ID", "register_envs"]
