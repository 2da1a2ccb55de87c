"""The blind seat's belief: the distribution over true boards given what it has seen.

- :mod:`rbt_arena.belief.exact`: the exact belief update (the paper's Eq. 2), one history at a
  time;
- :mod:`rbt_arena.belief.nodes`: the :class:`~rbt_arena.belief.nodes.Tracker` of interned belief
  nodes (every history's exact belief on 3x3, computed once);
- :mod:`rbt_arena.belief.layers`: every belief of a game, a blind turn at a time, as flat arrays
  (the exact engines' forward pass);
- :mod:`rbt_arena.belief.sets`: the exact belief on any board, as arrays of board sets;
- :mod:`rbt_arena.belief.blind_opponent`: the exact belief about a blind opponent (both seats blind);
- :mod:`rbt_arena.belief.sensing`: where to look, the sense rules as functions of a belief;
- :mod:`rbt_arena.belief.particles`: a sampled belief that never depletes, filtered for one game
  or a batch of games at once (the same particles, game by game);
- :mod:`rbt_arena.belief.trackers`: one interface to all of them, the one the belief bots use;
- :mod:`rbt_arena.belief.regeneration`: its particles drawn afresh from a history, its inner
  loops compiled in :mod:`rbt_arena.belief.particle_kernels`.

It builds on :mod:`rbt_arena.rules` and :mod:`rbt_arena.fully_observable` (the opponent models).
"""
