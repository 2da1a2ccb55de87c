"""The fully observable game: what the sighted seat's policies and the Q-values of QMDP are made of.

- :mod:`rbt_arena.fully_observable.minimax`: perfect play on the 3x3 board, every position at once;
- :mod:`rbt_arena.fully_observable.opponents`: opponent models, the sighted seat's move
  distribution given the full board (``uniform``, ``minimax``, ``epsilon:<e>``, any sighted bot);
- :mod:`rbt_arena.fully_observable.qvalues`: Q(s, a) for the blind seat when it sees the board,
  the values the Q-mixture mixes.

It builds on :mod:`rbt_arena.rules` only.
"""
