"""The blind seat's belief: the distribution over true boards given what it has seen.

- :mod:`rbt_arena.belief.exact`: the exact belief update (the paper's Eq. 2), one history at a
  time, and the :class:`~rbt_arena.belief.exact.Tracker` of interned belief nodes;
- :mod:`rbt_arena.belief.layers`: every belief of a game, a blind turn at a time, as flat arrays
  (the exact engines' forward pass);
- :mod:`rbt_arena.belief.particles`: a sampled belief that never depletes.

It builds on :mod:`rbt_arena.rules` and :mod:`rbt_arena.fully_observable` (the opponent models).
"""
