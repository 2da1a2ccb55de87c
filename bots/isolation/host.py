"""The process an isolated bot runs in: ``python -m bots.isolation.host PARENT_PID REQUESTS_FD REPLIES_FD``
(see ``docs/protocol.md``).

It reads one JSON request per line from the file descriptor REQUESTS_FD and writes one JSON reply
per line to REPLIES_FD; whatever the bot prints goes to this process's stdout and stderr, which the
referee points at the bot's log. It sees only what the requests carry: the game's settings, its
seat, its stream key, and on each turn its agent's observation and infos.
"""

from __future__ import annotations

import json
import os
import sys
import traceback
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from bots.base import Bot


def die_with_parent(parent: int) -> None:
    """Ask Linux to kill this process when its parent dies (so no bot outlives its referee), and
    exit now if the parent is already gone."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, 9)  # PR_SET_PDEATHSIG, SIGKILL
    except (OSError, AttributeError):  # not Linux: the closed request pipe ends this process instead
        pass
    if os.getppid() != parent:
        os._exit(0)


def _error(exc: BaseException) -> dict[str, Any]:
    return {"ok": False, "error": f"{type(exc).__name__}: {exc}".splitlines()[0][:500]}


def _move(value: Any) -> Any:
    """A bot's answer as JSON can carry it: integers (numpy's too) as numbers, anything else as
    its repr, which the referee then refuses as it refuses any non-cell."""
    if isinstance(value, bool):
        return repr(value)
    if isinstance(value, int):
        return value
    if hasattr(value, "dtype") and getattr(value, "shape", None) == () and value.dtype.kind in "iu":
        return int(value)
    return repr(value)


class Host:
    """One bot, driven by requests."""

    def __init__(self) -> None:
        self.bot: Bot | None = None
        self.game: Any = None

    def handle(self, request: dict[str, Any]) -> dict[str, Any]:
        op = request.get("op")
        if op == "load":
            return self.load(request["spec"], request["game"])
        if self.bot is None:
            return {"ok": False, "error": "the bot is not loaded"}
        if op == "reset":
            from rbt_arena.rules.streams import Rng

            self.bot.reset(request["seat"], Rng(int(request["key"])), self.game)
            return {"ok": True}
        if op in ("act", "sense"):
            import numpy as np

            observation = {"observation": np.array(request["observation"], dtype=np.int8),
                           "action_mask": np.array(request["action_mask"], dtype=np.int8)}
            if op == "sense":
                return {"ok": True, "placement": _move(self.bot.sense(observation, dict(request["info"])))}
            return {"ok": True, "move": _move(self.bot.act(observation, dict(request["info"])))}
        if op == "end":
            from rbt_arena.rules.game import Outcome

            self.bot.game_over(Outcome[request["outcome"].upper()], request["record"])
            return {"ok": True}
        return {"ok": False, "error": f"unknown request {op!r}"}

    def load(self, spec: str, game: dict[str, Any]) -> dict[str, Any]:
        import bots
        from rbt_arena.rules.game import Game

        self.game = Game.from_dict(game)
        bot = bots.load(spec)
        bot.check(self.game)
        bot.prepare(self.game)
        self.bot = bot
        return {"ok": True, "seats": [str(s) for s in bot.seats], "name": type(bot).__name__}


def main() -> None:
    parent, request_fd, reply_fd = (int(a) for a in sys.argv[1:4])
    die_with_parent(parent)
    requests = os.fdopen(request_fd, "r", encoding="utf-8")
    replies = os.fdopen(reply_fd, "w", encoding="utf-8")
    host = Host()
    for line in requests:
        request = json.loads(line)
        if request.get("op") == "quit":
            break
        try:
            reply = host.handle(request)
        except BaseException as exc:  # whatever the bot raises (KeyboardInterrupt, SystemExit too) is its error
            traceback.print_exc()  # into the bot's log
            reply = _error(exc)
        replies.write(json.dumps(reply) + "\n")
        replies.flush()


if __name__ == "__main__":
    main()
