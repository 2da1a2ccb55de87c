"""The rules of RBT, in one place: every engine, env and bot plays by these modules.

- :mod:`rbt_arena.rules.game`: the settings (:class:`~rbt_arena.rules.game.Game`), a game in
  progress (:class:`~rbt_arena.rules.game.State`), the move rule on bit masks (``Geometry``);
- :mod:`rbt_arena.rules.positions`: the 3x3 board's positions as numbered tables (what the exact
  engines compute on), window codes and the board's symmetries;
- :mod:`rbt_arena.rules.streams`: where every random number of a game comes from.

Nothing here imports from the other rooms of :mod:`rbt_arena`.
"""
