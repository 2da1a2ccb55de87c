"""Bots in processes of their own, with the clock kept from outside (``docs/protocol.md``).

- :mod:`bots.isolation.isolated`: :class:`~bots.isolation.isolated.IsolatedBot`, the tournament's
  side of the pipe;
- :mod:`bots.isolation.host`: the bot process's side (``python -m bots.isolation.host``);
- :mod:`bots.isolation.faults`: the faults a bot can commit, as exceptions.
"""
