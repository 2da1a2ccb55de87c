"""What a person reads: tables, files, the HTML page and ply-by-ply replays.

- :mod:`tournaments.reports.tables`: ``results.json``'s structure and the tables' rows;
- :mod:`tournaments.reports.report`: the files a tournament writes;
- :mod:`tournaments.reports.html`: ``report.html``, one self-contained page with a replay viewer;
- :mod:`tournaments.reports.replay`: a recorded game ply by ply, with the exact belief;
- :mod:`tournaments.reports.figures`: the Fig. 1-style belief strip.
"""
