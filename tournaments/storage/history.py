"""One recorded game, from a store or from its game-history file: the game-history format.

A game comes from a store (by id, or by pairing and index) or from a game-history file, the JSON
form of one game (``rbt replay STORE --game ID --json``):

    {"format": "rbt-arena-game", "version": 1,
     "game": {"window": "2x2", "rotate": false, "blind_first": true, "board": "3x3", "k": 3},
     "blind": "qmix", "sighted": "random", "seed": 123, "index": 7, "id": 8, "streams": null,
     "moves": [4, 0, 2], "windows": [[0, 1, 3, 4], [1, 2, 4, 5]],
     "reason": "win", "winner": "blind", "blind_return": 1, "error": null}

``moves`` are the cells in play order, ``windows[i]`` the cells shown before the blind seat's
i-th move; ``reason``/``winner`` as stored (:class:`rbt_arena.rules.game.Outcome`); ``streams`` is the
name the bots' draws were keyed by (null: each its own spec; see :mod:`tournaments.running.paired`).
Reading a history checks every field and replays every move and window by the rules.

    >>> g = GameHistory.from_dict({"format": "rbt-arena-game", "version": 1, "game": Game().to_dict(),
    ...     "blind": "qmix", "sighted": "random", "seed": 0, "moves": [4, 0], "windows": [[0, 1, 3, 4]],
    ...     "reason": "", "winner": None, "blind_return": 0})
    >>> GameHistory.from_dict(g.to_dict()) == g
    True
"""

from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rbt_arena.errors import RBTError
from rbt_arena.rules.game import SETTINGS, Game, Outcome, State
from tournaments.storage.store import Store, StoreError

FORMAT, VERSION = "rbt-arena-game", 1


class ReplayError(RBTError):
    """A game that cannot be found or read; the message says which and why."""


@dataclass(frozen=True)
class GameHistory:
    """One recorded game (the game-history format of the module's docstring)."""

    game: Game
    blind: str
    sighted: str
    seed: int
    moves: list[int]
    windows: list[list[int]]
    outcome: Outcome | None
    error: str | None = None
    index: int | None = None
    id: int | None = None
    streams: str | None = None

    def to_dict(self) -> dict[str, Any]:
        reason, winner = ("", None) if self.outcome is None else (
            self.outcome.reason.value, None if self.outcome.winner is None else self.outcome.winner.value)
        return {"format": FORMAT, "version": VERSION, "game": self.game.to_dict(), "blind": self.blind,
                "sighted": self.sighted, "seed": self.seed, "index": self.index, "id": self.id,
                "streams": self.streams, "moves": list(self.moves), "windows": [list(w) for w in self.windows],
                "reason": reason, "winner": winner,
                "blind_return": 0 if self.outcome is None else self.outcome.blind_return, "error": self.error}

    @classmethod
    def from_dict(cls, data: Any, where: str = "the game") -> GameHistory:
        """Read and check a game history: every field, and every move and window by the rules."""
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            raise ReplayError(f"{where} is not an RBT Arena game history (no \"format\": \"{FORMAT}\")")
        if data.get("version") != VERSION:
            raise ReplayError(f"{where} is a game history of version {data.get('version')!r}; this rbt reads {VERSION}")
        try:
            game = Game.from_dict(data["game"])
            moves = [int(m) for m in data["moves"]]
            windows = [[int(c) for c in w] for w in data["windows"]]
            outcome = Outcome.of(data["reason"], data["winner"]) if data.get("reason") else None
            history = cls(game, str(data["blind"]), str(data["sighted"]), int(data["seed"]), moves, windows, outcome,
                          data.get("error"), data.get("index"), data.get("id"), data.get("streams"))
        except (KeyError, TypeError, ValueError) as exc:
            raise ReplayError(f"{where} is not a readable game history: {type(exc).__name__}: {exc}") from None
        try:
            State.replay(game, moves, windows)
        except (RBTError, ValueError) as exc:
            raise ReplayError(f"{where} does not follow the rules: {exc}") from None
        return history


def read_json(path: str | Path) -> GameHistory:
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ReplayError(f"game file not found: {path}") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ReplayError(f"cannot read {path} as a game history: {exc}") from None
    return GameHistory.from_dict(data, str(path))


def read_store(path: str | Path, game_id: int | None = None, pairing: tuple[str, str] | None = None,
               index: int | None = None) -> GameHistory:
    """A game of a store, by id or by ``(blind, sighted)`` and index; the store is only read."""
    store = Store.read(path)
    try:
        return from_store(store, game_id, pairing, index)
    finally:
        store.close()


def from_store(store: Store, game_id: int | None = None, pairing: tuple[str, str] | None = None,
               index: int | None = None) -> GameHistory:
    """:func:`read_store` on a store already open (a server reads its own games this way)."""
    path = store.path
    args: tuple[Any, ...]
    if game_id is not None:
        where, args, what = "id = ?", (game_id,), f"id {game_id}"
    elif pairing is not None and index is not None:
        where, args = "blind = ? AND sighted = ? AND game_index = ?", (*pairing, index)
        what = f"{pairing[0]} (blind) vs {pairing[1]} (sighted) with index {index}"
    else:
        raise ReplayError("name a game: --game ID, or --pairing BLIND,SIGHTED with --index I")
    try:
        row = store.conn.execute(f"SELECT id, blind, sighted, game_index, seed, moves, windows, reason, winner, "
                                 f"blind_return, error FROM games WHERE {where}", args).fetchone()
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path} cannot be read as a store ({exc}); it may be damaged") from None
    if row is None:
        raise ReplayError(f"{path} has no game {what}")
    gid, blind, sighted, idx, seed, moves, windows, reason, winner, blind_return, error = row
    config = store.config
    data = {"format": FORMAT, "version": VERSION, "game": {k: config[k] for k in SETTINGS if k in config},
            "blind": blind, "sighted": sighted, "seed": seed, "index": idx, "id": gid,
            "streams": config.get("streams"), "reason": reason, "winner": winner, "blind_return": blind_return,
            "error": error}
    try:
        data["moves"], data["windows"] = json.loads(moves), json.loads(windows)
    except (TypeError, ValueError):
        raise StoreError(f"{path} is damaged: game id {gid} has unreadable moves or windows") from None
    return GameHistory.from_dict(data, f"game id {gid} of {path}")


def read(source: str | Path, game_id: int | None = None, pairing: tuple[str, str] | None = None,
         index: int | None = None) -> GameHistory:
    """A game from a store or a game-history file (told apart by their first bytes)."""
    path = Path(source)
    if not path.exists():
        raise ReplayError(f"no such store or game file: {path}")
    try:
        with path.open("rb") as fh:  # a store may be large: look at its first bytes only
            head = fh.read(16)
    except OSError as exc:
        raise ReplayError(f"cannot read {path}: {exc.strerror or exc}") from None
    if head.lstrip().startswith(b"{"):
        return read_json(path)
    return read_store(path, game_id, pairing, index)


__all__ = ["FORMAT", "VERSION", "GameHistory", "ReplayError", "read", "read_json", "read_store"]
