"""The built-in bots: every bot a spec like ``qmix`` or ``random`` names.

- :mod:`bots.builtin.simple`: ``random`` and ``minimax``;
- :mod:`bots.builtin.belief_bots`: the paper's ``qmix`` and ``maxbelief``, on any belief of
  :mod:`rbt_arena.belief.trackers` (their options: :mod:`bots.builtin.belief_options`);
- :mod:`bots.builtin.fib`: ``fib``, the fast informed bound's policy (QMDP's successor), on 3x3;
- :mod:`bots.builtin.optimal`: ``optimal``, the Bayes-optimal blind bot;
- :mod:`bots.builtin.pomcp`: ``pomcp``, Monte-Carlo tree search over particles;
- :mod:`bots.builtin.best_response`: ``bestresponse``, the sighted seat that knows its opponent;
- :mod:`bots.builtin.equilibrium`: ``equilibrium``, both seats' equilibrium strategies.

:data:`bots.loading.BUILTIN` names them; each module is imported when its bot is first loaded.
"""
