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
from bots.isolated import LOAD_TIMEOUT, IsolatedBot
from bots.loading import is_builtin
from bots.play import call_with_timeout, timed
from rbt_arena.errors import InvalidValue
from rbt_arena.game import Game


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
