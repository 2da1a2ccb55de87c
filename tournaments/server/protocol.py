"""The arena's wire protocol: JSON text frames between a bot (or a browser) and the server.

A frame is one JSON object of at most :data:`MAX_FRAME` bytes with an ``op``. What a client may
send is parsed into one of the small value types below; anything else is a
:class:`ProtocolError` that names the problem (its ``code`` is what the error frame carries),
so a malformed frame costs its sender one error frame and nothing else.

    >>> parse('{"op": "move", "game": 7, "ply": 2, "cell": 4}')
    Move(game=7, ply=2, cell=4)
    >>> try:
    ...     parse('{"op": "move", "game": 7, "ply": 2, "cell": "4"}')
    ... except ProtocolError as exc:
    ...     print(exc.code, "|", exc.message)
    bad-field | 'cell' must be a whole number, got '4'

Client frames, in the order a bot sends them: ``auth`` (first, and only first), ``join`` (the
seats it will play), then ``sense`` (under chosen sensing) and ``move`` for each of its turns;
``resign`` to forfeit a game (a bot that failed says so at once rather than on the clock),
``leave`` to be given no more games, and ``ping`` at any time. Every ``sense`` and ``move``
names its game and the ply it answers (the number of moves made in that game so far), so a
frame sent twice or late is refused as stale, never applied twice. The server's frames are
built by :func:`frame`; their ops are :class:`ServerOp`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from enum import Enum
from typing import Any

from rbt_arena.rules.game import Seat

MAX_FRAME = 4096
"""The largest frame, in bytes, either side accepts."""


class ProtocolError(ValueError):
    """A frame that breaks the protocol: ``code`` (the error frame's) and a message naming why."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(f"{code}: {message}")
        self.code, self.message = code, message


class ServerOp(str, Enum):
    """What the server sends."""

    WELCOME = "welcome"  # the token was good: the bot's name and the server's game settings
    START = "start"  # a game begins: its id, the seat, the opponent
    TURN = "turn"  # it is the bot's turn: what its seat observes, and what to send
    OVER = "over"  # a game ended: its result and reason (the record is on the server's API)
    LEFT = "left"  # the bot left the queue (it finishes the game it is in, if any)
    ERROR = "error"  # a frame was refused: code and message; nothing else changed
    PONG = "pong"


@dataclass(frozen=True)
class Auth:
    token: str


@dataclass(frozen=True)
class Join:
    seats: tuple[Seat, ...]


@dataclass(frozen=True)
class Sense:
    game: int
    ply: int
    placement: int


@dataclass(frozen=True)
class Move:
    game: int
    ply: int
    cell: int


@dataclass(frozen=True)
class Resign:
    """Forfeit the game now, saying why (a bot that failed: its process died, say)."""

    game: int
    reason: str


@dataclass(frozen=True)
class Leave:
    """Leave the queue: the bot finishes the game it is in and is given no other."""


@dataclass(frozen=True)
class Ping:
    pass


Message = Auth | Join | Leave | Sense | Move | Resign | Ping

_FIELDS: dict[str, tuple[type, dict[str, str]]] = {
    "auth": (Auth, {"token": "str"}),
    "join": (Join, {"seats": "seats"}),
    "sense": (Sense, {"game": "int", "ply": "int", "placement": "int"}),
    "move": (Move, {"game": "int", "ply": "int", "cell": "int"}),
    "resign": (Resign, {"game": "int", "reason": "str"}),
    "leave": (Leave, {}),
    "ping": (Ping, {}),
}
SEATS = ("blind", "sighted")


def parse(frame: str | bytes) -> Message:
    """The message of a client frame, or :class:`ProtocolError`."""
    size = len(frame.encode() if isinstance(frame, str) else frame)
    if size > MAX_FRAME:
        raise ProtocolError("too-large", f"a frame is at most {MAX_FRAME} bytes, got {size}")
    try:
        data = json.loads(frame)
    except (ValueError, UnicodeDecodeError) as exc:
        raise ProtocolError("bad-json", f"not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ProtocolError("bad-json", f"a frame is a JSON object, got {type(data).__name__}")
    op = data.get("op")
    if not isinstance(op, str) or op not in _FIELDS:
        raise ProtocolError("unknown-op", f"op must be one of {', '.join(_FIELDS)}, got {op!r}")
    cls, fields = _FIELDS[op]
    extra = sorted(set(data) - set(fields) - {"op"})
    if extra:
        raise ProtocolError("bad-field", f"{op} takes {', '.join(fields) or 'no fields'}; unknown: {', '.join(extra)}")
    values = {}
    for name, kind in fields.items():
        if name not in data:
            raise ProtocolError("bad-field", f"{op} needs {name!r}")
        values[name] = _checked(name, kind, data[name])
    return cls(**values)


def _checked(name: str, kind: str, value: Any) -> Any:
    if kind == "int":
        if type(value) is not int:
            raise ProtocolError("bad-field", f"{name!r} must be a whole number, got {value!r}")
        if not 0 <= value < 2**53:
            raise ProtocolError("bad-field", f"{name!r} must be 0 or more (and below 2**53), got {value!r}")
        return value
    if kind == "str":
        if not isinstance(value, str) or not value:
            raise ProtocolError("bad-field", f"{name!r} must be a non-empty string")
        return value
    if not isinstance(value, list) or not value or any(s not in SEATS for s in value) or len(set(value)) < len(value):
        raise ProtocolError("bad-field", f"{name!r} must list one or both of {', '.join(SEATS)}, got {value!r}")
    return tuple(Seat(s) for s in value)


def frame(op: ServerOp, **fields: Any) -> str:
    """A server frame: ``op`` and its fields, as compact JSON."""
    return json.dumps({"op": op.value, **fields}, separators=(",", ":"))


def error(code: str, message: str) -> str:
    """The error frame of a refusal."""
    return frame(ServerOp.ERROR, code=code, message=message)


__all__ = ["MAX_FRAME", "SEATS", "Auth", "Join", "Leave", "Message", "Move", "Ping", "ProtocolError", "Resign",
           "Sense",
           "ServerOp", "error", "frame", "parse"]
