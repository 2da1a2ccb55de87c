"""Where games are kept: the SQLite store, game-history files, and checks on paths.

- :mod:`tournaments.storage.store`: the store, one row per game, committed as it finishes;
- :mod:`tournaments.storage.history`: one recorded game, from a store or its JSON file;
- :mod:`tournaments.storage.paths`: checks on what a command will write, before it starts;
- :mod:`tournaments.storage.arena`: the arena server's tables beside a store's games (accounts,
  games in progress, games a stopped server left).
"""
