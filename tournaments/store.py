"""The tournament store: one SQLite file (WAL), one row per game, committed as it finishes.

    >>> store = Store.open("results/demo.sqlite", {"window": "2x2", "seed": 0})

Opening a store with an identity (see ``TournamentConfig.identity``) different from the one it
was created with is refused, and so is a file that is not a store (it is not touched). Each
game has an id (``rbt replay STORE --game ID``) and its key (blind, sighted, game index).

Format versions: 1 (RBT Arena 0.1, whose games were seeded by numpy generators); 2 (0.2: the
project's own streams, so the games of a seed differ; game ids; move times). A store of another
version is refused, never mixed with new games.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from rbt_arena.errors import RBTError

FORMAT = "rbt-arena-store"
VERSION = 2
_HEADER = b"SQLite format 3\x00"

_SCHEMA = """
CREATE TABLE tournament (
    id INTEGER PRIMARY KEY CHECK (id = 1),
    format TEXT NOT NULL,
    version INTEGER NOT NULL,
    config TEXT NOT NULL,
    created TEXT NOT NULL DEFAULT (datetime('now'))
);
CREATE TABLE games (
    id INTEGER PRIMARY KEY,
    blind TEXT NOT NULL,
    sighted TEXT NOT NULL,
    game_index INTEGER NOT NULL,
    seed INTEGER NOT NULL,
    moves TEXT NOT NULL,
    windows TEXT NOT NULL,
    reason TEXT NOT NULL,
    winner TEXT,
    blind_return INTEGER NOT NULL,
    error TEXT,
    duration REAL NOT NULL,
    move_times TEXT,
    finished TEXT NOT NULL DEFAULT (datetime('now')),
    UNIQUE (blind, sighted, game_index)
);
"""

GAME_COLUMNS = ("blind", "sighted", "game_index", "seed", "moves", "windows", "reason", "winner",
                "blind_return", "error", "duration")


def connect(path: str | Path) -> sqlite3.Connection:
    """A connection to a store's file that waits for other writers (autocommit, WAL)."""
    conn = sqlite3.connect(path, timeout=30, isolation_level=None)
    conn.execute("PRAGMA synchronous=NORMAL")  # WAL: durable at checkpoints, never corrupt
    return conn


def insert(conn: sqlite3.Connection, records: Iterable[dict[str, Any]]) -> None:
    """Add finished games in one transaction; a game already present is left as it is. Worker
    processes call this on their own connection to the store that :meth:`Store.open` checked."""
    rows = [
        (r["blind"], r["sighted"], r["game_index"], r["seed"], _json_cells(r["moves"]),
         _json_cells(r["windows"]), r["reason"], r["winner"], r["blind_return"], r["error"], r["duration"])
        for r in records
    ]
    with conn:
        conn.execute("BEGIN")
        conn.executemany(
            f"INSERT OR IGNORE INTO games ({', '.join(GAME_COLUMNS)}) VALUES ({', '.join('?' * len(GAME_COLUMNS))})",
            rows,
        )


_CELL_LIST_CHARS = frozenset("0123456789[], ")


def _json_cells(cells: list) -> str:
    """``json.dumps`` of a list (of lists) of cells. ``str()`` writes a list of Python ints
    exactly as ``json.dumps`` does, three times quicker; anything else (a numpy int, a bool)
    shows other characters and goes through ``json.dumps``."""
    text = str(cells)
    return text if _CELL_LIST_CHARS.issuperset(text) else json.dumps(cells)


class StoreError(RBTError):
    """The file cannot be used as this tournament's store; the message says why."""


def _canonical(config: dict[str, Any]) -> str:
    return json.dumps(config, sort_keys=True, separators=(",", ":"))


class Store:
    """A tournament's games in SQLite. Use :meth:`open`."""

    def __init__(self, path: Path, conn: sqlite3.Connection, config: dict[str, Any]) -> None:
        self.path, self.conn, self.config = path, conn, config

    @classmethod
    def open(cls, path: str | Path, config: dict[str, Any]) -> Store:
        """Open (or create) the store at ``path`` for a tournament with ``config``."""
        path = Path(path)
        if path.exists() and path.is_dir():
            raise StoreError(f"{path} is a directory, not a tournament store")
        fresh = not path.exists() or path.stat().st_size == 0
        if not fresh:
            with path.open("rb") as fh:
                if fh.read(16) != _HEADER:
                    raise StoreError(f"{path} is not an RBT Arena store (not an SQLite file); refusing to touch it")
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            conn = connect(path)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open {path}: {exc}") from None
        try:
            if fresh:
                conn.execute("PRAGMA journal_mode=WAL")
                conn.executescript("BEGIN;" + _SCHEMA + "COMMIT;")
                conn.execute(
                    "INSERT INTO tournament (id, format, version, config) VALUES (1, ?, ?, ?)",
                    (FORMAT, VERSION, _canonical(config)),
                )
            else:
                cls._check(path, conn, config)
                conn.execute("PRAGMA journal_mode=WAL")
        except BaseException:
            conn.close()
            raise
        return cls(path, conn, config)

    @staticmethod
    def _check(path: Path, conn: sqlite3.Connection, config: dict[str, Any]) -> None:
        try:
            row = conn.execute("SELECT format, version, config FROM tournament WHERE id = 1").fetchone()
        except sqlite3.DatabaseError:
            row = None
        if row is None or row[0] != FORMAT:
            raise StoreError(f"{path} is an SQLite file but not an RBT Arena store; refusing to touch it")
        if row[1] != VERSION:
            raise StoreError(f"{path} is a store of format version {row[1]}"
                             f"{' (RBT Arena 0.1, whose games were seeded differently)' if row[1] == 1 else ''}; "
                             f"this rbt reads version {VERSION}: use another --db for new games")
        stored = json.loads(row[2])
        # Only the identity's keys count: stores written before bots and games left the identity
        # hold those too, and stay usable.
        if {k: stored.get(k) for k in config} != json.loads(_canonical(config)):
            diff = sorted(k for k in config if stored.get(k) != config.get(k))
            details = "; ".join(f"{k}: store has {stored.get(k)!r}, asked {config.get(k)!r}" for k in diff)
            raise StoreError(
                f"{path} holds a different tournament ({details}); use another --db or the same settings"
            )

    def done(self) -> set[tuple[str, str, int]]:
        """Keys ``(blind, sighted, game_index)`` of the games already stored."""
        return set(self.conn.execute("SELECT blind, sighted, game_index FROM games"))

    def games(self, pairs: Iterable[tuple[str, str]] | None = None,
              per_pairing: int | None = None) -> list[dict[str, Any]]:
        """The stored games, in (blind, sighted, index) order, with moves and windows decoded:
        all of them, or those of ``pairs`` with an index below ``per_pairing``."""
        cur = self.conn.execute(f"SELECT {', '.join(GAME_COLUMNS)} FROM games ORDER BY blind, sighted, game_index")
        wanted = None if pairs is None else set(pairs)
        out = []
        for row in cur:
            game = dict(zip(GAME_COLUMNS, row))
            if wanted is not None and (game["blind"], game["sighted"]) not in wanted:
                continue
            if per_pairing is not None and game["game_index"] >= per_pairing:
                continue
            game["moves"], game["windows"] = json.loads(game["moves"]), json.loads(game["windows"])
            out.append(game)
        return out

    def close(self) -> None:
        self.conn.close()
