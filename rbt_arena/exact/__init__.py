"""Exact engines on a blind policy: what it is worth, what beats it, and what is optimal.

- :mod:`rbt_arena.exact.evaluation`: the exact outcome distribution of a blind policy against a
  sighted one (walking information states), with its layered fast path
  :mod:`rbt_arena.exact.layered_evaluation`;
- :mod:`rbt_arena.exact.best_response`: the sighted seat's exact best response to a blind policy,
  with its layered fast path :mod:`rbt_arena.exact.layered_best_response`;
- :mod:`rbt_arena.exact.belief_mdp`: the Bayes-optimal blind policy, the belief-MDP solved exactly.

Each fast path is tested against its reference twin. The players are any objects with the
methods of :mod:`rbt_arena.policies`. It builds on :mod:`rbt_arena.belief` and below.
"""
