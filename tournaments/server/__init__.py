"""The public arena's server, for bots that play from anywhere (begun: the protocol and the referee).

- :mod:`tournaments.server.protocol`: the wire protocol, JSON frames, parsed into small value
  types with one error per bad frame;
- :mod:`tournaments.server.session`: one game between two remote seats, the referee with no
  I/O: it draws the windows, applies the rules, and says what each seat may be told;
- :mod:`tournaments.server.accounts`: bot accounts, a name and a token of which only the hash
  is kept.

The transport (an ASGI app with WebSocket endpoints), the ladder, the client and the pages are
to come on top of these (issue #30).
"""
