"""The statistics a tournament's tables and tests are made of.

- :mod:`tournaments.statistics.stats`: Wilson intervals, mean CIs and the seat-aware Elo fit;
- :mod:`tournaments.statistics.sprt`: the SPRT on pentanomial pair counts, as fastchess runs it.
"""
