"""The public arena's server, for bots that play from anywhere (``rbt serve``, ``rbt connect``).

- :mod:`tournaments.server.protocol`: the wire protocol, JSON frames, parsed into small value
  types with one error per bad frame;
- :mod:`tournaments.server.session`: one game between two remote seats, the referee with no
  I/O: it draws the windows, applies the rules, and says what each seat may be told;
- :mod:`tournaments.server.accounts`: bot accounts, a name and a token of which only the hash
  is kept;
- :mod:`tournaments.server.ladder`: the ladder with no I/O: who plays whom next, the ratings
  and the standings;
- :mod:`tournaments.server.arena`: the live state: connections, the queue, the games in
  progress and their clocks, the finished games stored (its tables, like every SQL statement
  of the server, are :mod:`tournaments.storage.arena`'s);
- :mod:`tournaments.server.app`: the ASGI app (Starlette): the WebSocket endpoints, the pages
  and the JSON API;
- :mod:`tournaments.server.pages`: a bot's page and the play page;
- :mod:`tournaments.server.client`: ``rbt connect``, a local bot playing on a server.
"""
