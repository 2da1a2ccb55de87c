"""Bots in processes of their own, with the clock kept from outside (see ``docs/protocol.md``).

    >>> bot = IsolatedBot("random", logs=None)   # any spec; built-in ones usually run in-process
    >>> bot.load(Game()); bot.seats
    ('blind', 'sighted')
    >>> bot.close()

:class:`IsolatedBot` is a :class:`~bots.base.Bot` whose calls are requests to a ``bots.isolation.host``
process. A request that is not answered in time kills the process (and everything it started)
and raises :class:`MoveTimeout`; a process that dies raises :class:`BotCrashed`; an exception in
the bot raises :class:`BotFailed` with its one-line description. The next call starts a new
process.
"""

from __future__ import annotations

import json
import os
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from bots.base import Bot
from bots.isolation.faults import BotCrashed, BotFailed, MoveTimeout
from bots.loading import BotLoadError
from rbt_arena.errors import InvalidGame, UnsupportedGame
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import Rng, Stream

LOAD_TIMEOUT = 60.0
"""Seconds a bot process may take to start and load its bot (construct, check, prepare)."""
_ERRORS: dict[str, type[Exception]] = {"BotLoadError: ": BotLoadError, "UnsupportedGame: ": UnsupportedGame,
                                       "InvalidGame: ": InvalidGame}
"""The bot process's own clear errors, raised here as they are."""


def log_name(spec: str, seat: str) -> str:
    """A file name for a bot's log: its spec with everything but letters, digits, ``.`` and ``-``
    made ``_``, never starting with a dot (``../bot.py`` would make a hidden file).

        >>> log_name("../bots/mine.py:Mine", "blind").startswith("bots_mine.py_Mine.blind.")
        True
    """
    name = re.sub(r"[^A-Za-z0-9.-]+", "_", spec).lstrip("._").rstrip("_")
    return f"{name[:80] or 'bot'}.{seat}.{os.getpid()}.log"


class IsolatedBot(Bot):
    """The bot of ``spec`` in its own process; its output goes to a file in ``logs`` (or nowhere)."""

    def __init__(self, spec: str, logs: str | Path | None = None, move_timeout: float | None = 5.0,
                 load_timeout: float = LOAD_TIMEOUT, seat_hint: str = "any") -> None:
        self.spec, self.logs, self.move_timeout, self.load_timeout = spec, logs, move_timeout, load_timeout
        self.seat_hint = seat_hint
        self.seats: tuple[str, ...] = ()  # known once loaded
        self.name = spec
        self._proc: subprocess.Popen | None = None
        self._requests: int | None = None
        self._replies: int | None = None
        self._buffer = b""
        self._loaded_for: Game | None = None
        self.last_time = 0.0  # seconds the last request took

    # --- the bot interface ---------------------------------------------------------------

    def load(self, game: Game) -> None:
        """Start the process (if need be) and load the bot for ``game``: the seats are known after."""
        if self._proc is not None and self._loaded_for == game:
            return
        self.close()
        self._start()
        self._loaded_for = None
        try:
            reply = self._ask({"op": "load", "spec": self.spec, "game": game.to_dict()}, self.load_timeout, "loading")
        except BotFailed as exc:
            self.close()
            message = str(exc)
            for kind in ("BotLoadError: ", "UnsupportedGame: ", "InvalidGame: "):
                if message.startswith(kind):  # the bot process's own clear error: say it as it is
                    raise _ERRORS[kind](message[len(kind):]) from None
            raise BotLoadError(f"bot {self.spec!r} failed to load: {message}") from None
        self.seats = tuple(Seat.parse(s).value for s in reply["seats"])
        self.name = reply.get("name", self.spec)
        self._loaded_for = game

    def check(self, game: Game) -> None:
        self.load(game)  # the bot process calls the bot's own check (and prepare) as it loads

    def prepare(self, game: Game) -> None:
        self.load(game)

    def reset(self, seat: Seat | str, rng: Any, game: Game) -> None:
        self.load(game)
        self.seat, self.rng, self.game = Seat.parse(seat), rng, game
        key = rng.stream.key if isinstance(rng, Rng) else Stream(int(rng.integers(2**63))).key
        self._ask({"op": "reset", "seat": self.seat.value, "key": key}, self.move_timeout, "reset")

    def act(self, observation: dict, info: dict) -> Any:
        request = {"op": "act", "observation": observation["observation"].tolist(),
                   "action_mask": observation["action_mask"].tolist(), "info": _plain(info)}
        return self._ask(request, self.move_timeout, "its move")["move"]

    def sense(self, observation: dict, info: dict) -> Any:
        request = {"op": "sense", "observation": observation["observation"].tolist(),
                   "action_mask": observation["action_mask"].tolist(), "info": _plain(info)}
        return self._ask(request, self.move_timeout, "its sense")["placement"]

    def game_over(self, outcome: Any, record: Any) -> None:
        if self._proc is None:
            return
        request = {"op": "end", "outcome": outcome.name.lower(), "reason": outcome.reason.value,
                   "winner": None if outcome.winner is None else outcome.winner.value,
                   "record": {"blind": record.blind, "sighted": record.sighted, "seed": record.seed,
                              "moves": list(record.moves), "windows": [list(w) for w in record.windows]}}
        self._ask(request, self.move_timeout, "game_over")

    def close(self) -> None:
        """Ask the process to quit and wait for it (kill it if it does not go)."""
        proc = self._proc
        if proc is None:
            return
        try:
            os.write(self._requests, b'{"op": "quit"}\n')  # type: ignore[arg-type]
        except OSError:
            pass
        try:
            proc.wait(timeout=2)
        except subprocess.TimeoutExpired:
            self._kill()
        self._drop()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    # --- the process ---------------------------------------------------------------------

    def _start(self) -> None:
        req_read, req_write = os.pipe()
        rep_read, rep_write = os.pipe()
        log: Any = subprocess.DEVNULL
        if self.logs is not None:
            Path(self.logs).mkdir(parents=True, exist_ok=True)
            log = open(Path(self.logs) / log_name(self.spec, self.seat_hint), "ab")  # noqa: SIM115
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "bots.isolation.host", str(os.getpid()), str(req_read), str(rep_write)],
                stdin=subprocess.DEVNULL, stdout=log, stderr=log, pass_fds=(req_read, rep_write),
                start_new_session=True)  # its own process group: killed as one, deaf to our Ctrl-C
        finally:
            os.close(req_read)
            os.close(rep_write)
            if log is not subprocess.DEVNULL:
                log.close()
        self._requests, self._replies, self._buffer = req_write, rep_read, b""

    def _ask(self, request: dict[str, Any], timeout: float | None, what: str) -> dict[str, Any]:
        if self._proc is None:  # killed or dead: a new process, loaded as the last one was
            if self._loaded_for is None:
                raise BotFailed("the bot is not loaded")
            game, self._loaded_for = self._loaded_for, None
            self.load(game)
        start = time.perf_counter()
        try:
            os.write(self._requests, (json.dumps(request) + "\n").encode())  # type: ignore[arg-type]
        except OSError:
            raise self._crashed(what) from None
        line = self._read_line(None if timeout is None else start + timeout, what)
        self.last_time = time.perf_counter() - start
        reply = json.loads(line)
        if not reply.get("ok"):
            raise BotFailed(reply.get("error", "the bot failed"))
        return reply

    def _read_line(self, deadline: float | None, what: str) -> bytes:
        assert self._replies is not None
        while b"\n" not in self._buffer:
            wait = None if deadline is None else deadline - time.perf_counter()
            if wait is not None and wait <= 0:
                self._kill()
                raise MoveTimeout(f"no answer to {what} within the time limit")
            ready, _, _ = select.select([self._replies], [], [], wait)
            if not ready:
                continue
            chunk = os.read(self._replies, 65536)
            if not chunk:
                raise self._crashed(what)
            self._buffer += chunk
        line, _, self._buffer = self._buffer.partition(b"\n")
        return line

    def _crashed(self, what: str) -> BotCrashed:
        proc = self._proc
        code = None
        if proc is not None:
            try:
                code = proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._kill()
                code = proc.returncode
        self._drop()
        if code is None:
            how = "was killed"
        else:
            how = f"was killed by signal {-code}" if code < 0 else f"exited with status {code}"
        return BotCrashed(f"the bot process {how} during {what}")

    def _kill(self) -> None:
        proc = self._proc
        if proc is not None:
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the bot and anything it started
            except (ProcessLookupError, PermissionError):
                pass
            proc.wait()
        self._drop()

    def _drop(self) -> None:
        for fd in (self._requests, self._replies):
            if fd is not None:
                try:
                    os.close(fd)
                except OSError:
                    pass
        self._proc, self._requests, self._replies, self._buffer = None, None, None, b""


def _plain(info: dict) -> dict:
    """Infos as JSON carries them (cells as ints)."""
    return {k: [int(c) for c in v] if k == "window" else v for k, v in info.items()}
