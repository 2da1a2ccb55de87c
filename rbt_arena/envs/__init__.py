"""The environments: RBT as a PettingZoo AEC env, its observations and renderings, and the ids.

- :mod:`rbt_arena.envs.aec`: the PettingZoo env (``rbt_arena.env()``); its docstring is the contract;
- :mod:`rbt_arena.envs.observation`: the observations (planes, or the whole history) as functions
  of what a seat has seen;
- :mod:`rbt_arena.envs.render`: text and RGB renderings;
- :mod:`rbt_arena.envs.registry`: the Gymnasium and PettingZoo ids.

The single-seat Gymnasium env plays the other seat with a bot, so it lives in :mod:`bots.single`.
It builds on :mod:`rbt_arena.rules` only.
"""
