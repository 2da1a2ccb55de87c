"""Bots that play a policy made elsewhere.

- :mod:`bots.adapters.observed`: :class:`~bots.adapters.observed.ObservationBot`, a policy of the
  env's observations (a trained network, say) as an exactly evaluable bot;
- :mod:`bots.adapters.ppo`: ``ppo``, a saved MaskablePPO model;
- :mod:`bots.adapters.openspiel`: ``openspiel``, OpenSpiel's bots (IS-MCTS and random).
"""
