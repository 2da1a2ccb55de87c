"""The paper's experiments and the studies beyond it, each one command.

- :mod:`tournaments.studies.experiments`: Monte Carlo episodes and the paper's per-step metrics;
- :mod:`tournaments.studies.reproduce`: the paper's table and figures (``rbt reproduce``);
- :mod:`tournaments.studies.samples`: how many particles the Q-mixture needs (``rbt samples``);
- :mod:`tournaments.studies.value`: the game's value bracketed (``rbt value``);
- :mod:`tournaments.studies.settings`: the studies' default settings (light: the command line shows them).
"""
