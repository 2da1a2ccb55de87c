"""The game's equilibrium: the sequence form, both seats' plans, the LP and CFR+.

- :mod:`rbt_arena.equilibrium.sequence_form`: the full game tree as sequences and a payoff per
  terminal history;
- :mod:`rbt_arena.equilibrium.plans`: behaviour strategies, realization plans and exact best
  responses to a plan (the certificates);
- :mod:`rbt_arena.equilibrium.solve`: the sequence-form LP (HiGHS), CFR+ where only it fits, and
  the cached, certified :class:`~rbt_arena.equilibrium.solve.Equilibrium`;
- :mod:`rbt_arena.equilibrium.cfr`: CFR+ on the sequence form's arrays.

It builds on :mod:`rbt_arena.rules` only (the tree is made from the position tables).
"""
