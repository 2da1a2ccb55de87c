"""Running games: who plays whom, in which process, and on what seed.

- :mod:`tournaments.running.schedule`: the round-robin schedule and each game's seed;
- :mod:`tournaments.running.players`: each process's bots and the :class:`~tournaments.running.players.Referee`;
- :mod:`tournaments.running.runner`: worker processes that play and store the missing games,
  with :mod:`tournaments.running.probe` to blame the seat of a game that kills its worker;
- :mod:`tournaments.running.ray_backend`: the same games on a Ray cluster;
- :mod:`tournaments.running.match`: one pairing in this process (``rbt match``);
- :mod:`tournaments.running.paired`: paired games and the SPRT that runs on them (``rbt sprt``);
- :mod:`tournaments.running.playback`: a recorded game fed to a bot (``rbt playback``);
- :mod:`tournaments.running.human`: a person at the table (``rbt play``).
"""
