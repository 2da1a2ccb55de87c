"""Who plays: each process's bots, made once per (spec, seat) and reset before each game, in this
process or isolated in one of their own (``docs/protocol.md``).

    >>> players = Players(Referee(isolate=Isolation.NONE))
    >>> players.get("qmix", "blind").spec
    'qmix'

A bot is constructed once per worker process and reset before every game it plays there, so a
bot that loads a model in ``__init__`` loads it once per process. A bot whose play depends on
the games it played before (one that learns in ``game_over``) makes a tournament's results
depend on which worker played which games: give such runs ``--jobs 1``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any

import bots
from bots.isolation.isolated import LOAD_TIMEOUT, IsolatedBot
from bots.loading import is_builtin
from bots.play import call_with_timeout, timed
from rbt_arena.errors import InvalidValue
from rbt_arena.rules.game import Game


class Isolation(str, Enum):
    """Which bots run in processes of their own."""

    ALL = "all"
    EXTERNAL = "external"
    """Bots given by file path, module or entry point; the built-in bots stay in-process."""
    NONE = "none"

    @classmethod
    def parse(cls, value: Any) -> Isolation:
        try:
            return cls(value)
        except ValueError:
            raise InvalidValue(f"isolate must be one of all, external, none; got {value!r}") from None


@dataclass(frozen=True)
class Referee:
    """How games are refereed: the move clock, the clock for loading a bot, which bots run
    isolated, and where isolated bots' output goes (None: nowhere)."""

    move_timeout: float | None = 5.0
    load_timeout: float = LOAD_TIMEOUT
    isolate: Isolation = Isolation.EXTERNAL
    logs: str | None = None
    streams: str | None = None
    """The name every bot's draws are keyed by, with its seat (None: its own spec); see
    :func:`bots.play.play_game`. ``rbt sprt`` gives the two bots of a pair the same draws."""

    def isolates(self, spec: str) -> bool:
        return self.isolate is Isolation.ALL or self.isolate is Isolation.EXTERNAL and not is_builtin(spec)

    def to_dict(self) -> dict[str, Any]:
        """The referee as JSON-ready values (see :meth:`from_dict`).

            >>> Referee.from_dict(Referee(move_timeout=2.0).to_dict()) == Referee(move_timeout=2.0)
            True
        """
        return {"move_timeout": self.move_timeout, "load_timeout": self.load_timeout,
                "isolate": self.isolate.value, "logs": self.logs, "streams": self.streams}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Referee:
        """The referee of a :meth:`to_dict` mapping; an unknown or missing key is an error."""
        fields = ("move_timeout", "load_timeout", "isolate", "logs", "streams")
        if set(data) != set(fields):
            raise InvalidValue(f"a referee has exactly the keys {', '.join(fields)}; got {', '.join(sorted(data))}")
        timeouts = [data["move_timeout"], data["load_timeout"]]
        if any(t is not None and (isinstance(t, bool) or not isinstance(t, (int, float))) for t in timeouts) \
                or data["load_timeout"] is None:
            raise InvalidValue(f"a referee's timeouts are numbers of seconds, got {timeouts}")
        for key in ("logs", "streams"):
            if data[key] is not None and not isinstance(data[key], str):
                raise InvalidValue(f"a referee's {key} is a string or null, got {data[key]!r}")
        move = data["move_timeout"]
        return cls(None if move is None else float(move), float(data["load_timeout"]),
                   Isolation.parse(data["isolate"]), data["logs"], data["streams"])


class Players:
    """One process's bots: ``get(spec, seat)`` makes a bot the first time and returns it after."""

    def __init__(self, referee: Referee) -> None:
        self.referee = referee
        self.made: dict[tuple[str, str], Any] = {}

    def get(self, spec: str, seat: str) -> Any:
        """The bot of ``spec`` for ``seat`` in this process (an error if it cannot be made)."""
        key = (spec, seat)
        if key not in self.made:
            self.made[key] = self._make(spec, seat)
        return self.made[key]

    def _make(self, spec: str, seat: str) -> Any:
        referee = self.referee
        if referee.isolates(spec):
            return IsolatedBot(spec, referee.logs, referee.move_timeout, referee.load_timeout, seat)
        if is_builtin(spec):
            return bots.load(spec)
        # A bot in this process: its constructor is timed like its moves (an alarm it can defeat).
        return call_with_timeout(bots.load, referee.load_timeout, None, spec)

    def prepared(self, spec: str, seat: str, game: Game) -> Any:
        """The bot, checked and prepared for ``game`` (an isolated one loads in its process)."""
        bot = self.get(spec, seat)
        if timed(bot):
            call_with_timeout(bot.check, self.referee.load_timeout, None, game)
            call_with_timeout(bot.prepare, self.referee.load_timeout, None, game)
        else:
            bot.check(game)
            bot.prepare(game)
        return bot

    def close(self) -> None:
        """End every bot process this process started."""
        for bot in self.made.values():
            try:
                bot.close()
            except Exception:
                pass
        self.made.clear()
