"""The tournament store: one SQLite file (WAL), one row per game, committed as it finishes.

    >>> store = Store.open("results/demo.sqlite", {"window": "2x2", "seed": 0})
    >>> store.missing("qmix", "random", 100)
    [range(0, 100)]

A store is for one identity (``TournamentConfig.identity``: the game and what else decides
every result); opening it with another is refused. A file that is not a store, or a store of
another format version, is refused **without being touched**: it is looked at through SQLite's
read-only mode, so nothing is recovered, checkpointed or created beside it. A new store is built
in a temporary file beside the target and linked into place, so two commands creating the same
store at once make one, which both then use. A damaged file or a row that does not make sense
(hand-edited, say) is an error that names it, never a traceback or a wrong table. Each game has
an id (``rbt replay STORE --game ID``) and its key (blind, sighted, game index).

Format versions: 1 (RBT Arena 0.1, whose games were seeded by numpy generators); 2 (0.2: the
project's own streams, so the games of a seed differ; game ids; move times). A store of another
version is refused, never mixed with new games.
"""

from __future__ import annotations

import json
import os
import sqlite3
import stat
import tempfile
import urllib.parse
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from functools import lru_cache
from pathlib import Path
from typing import Any

from bots.batch import Played
from bots.play import STORED
from rbt_arena.errors import InvalidGame, RBTError
from rbt_arena.rules.batch import OUTCOMES
from rbt_arena.rules.game import SETTINGS, Game, Outcome
from tournaments.storage.paths import check_writable_dir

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
                "blind_return", "error", "duration", "move_times")


class StoreError(RBTError):
    """The file cannot be used as this tournament's store; the message says why."""


def connect(path: str | Path) -> sqlite3.Connection:
    """A connection to a store's file that waits for other writers (autocommit, WAL)."""
    conn = sqlite3.connect(path, timeout=30, isolation_level=None)
    conn.execute("PRAGMA synchronous=NORMAL")  # WAL: durable at checkpoints, never corrupt
    return conn


def row_of(r: dict[str, Any]) -> tuple:
    """A game row (the shape of :meth:`bots.GameRecord.to_dict` plus ``game_index``) as the
    store's columns, :data:`GAME_COLUMNS`."""
    return (r["blind"], r["sighted"], r["game_index"], r["seed"], _json_cells(r["moves"]),
            _json_cells(r["windows"]), r["reason"], r["winner"], r["blind_return"], r["error"], r["duration"],
            None if r.get("move_times") is None else json.dumps([round(t, 6) for t in r["move_times"]]))


def insert(conn: sqlite3.Connection, records: Iterable[dict[str, Any]]) -> None:
    """Add finished games in one transaction; a game already present is left as it is. Worker
    processes call this on their own connection to the store that :meth:`Store.open` checked."""
    insert_rows(conn, [row_of(r) for r in records])


def insert_rows(conn: sqlite3.Connection, rows: list[tuple]) -> None:
    """:func:`insert` of rows already in the store's columns (:func:`row_of`, :func:`batch_rows`)."""
    with conn:
        conn.execute("BEGIN")
        # The rows finish together: SQLite's datetime('now') once, not once a row (a fifth of the
        # insert); and 64 rows a statement (768 parameters: within SQLite's oldest limit of 999),
        # a quarter quicker than a statement a row.
        (now,) = conn.execute("SELECT datetime('now')").fetchone()
        for start in range(0, len(rows), _ROWS_PER_INSERT):
            part = rows[start:start + _ROWS_PER_INSERT]
            conn.execute(_insert(len(part), now), [value for row in part for value in row])


_ROWS_PER_INSERT = 64


@lru_cache(maxsize=8)
def _insert(rows: int, finished: str) -> str:
    """The statement that inserts ``rows`` games that finished at ``finished`` (SQLite's text)."""
    one = f"({', '.join('?' * len(GAME_COLUMNS))}, '{finished}')"
    return f"INSERT OR IGNORE INTO games ({', '.join(GAME_COLUMNS)}, finished) VALUES {', '.join([one] * rows)}"


def batch_rows(blind: str, sighted: str, indices: list[int], played: Played) -> list[tuple]:
    """The rows of a batch of games played on the batched engine (:class:`bots.batch.Played`,
    game ``i`` of it being game ``indices[i]`` of the pairing): the rows :func:`row_of` makes of
    their records, written from the engine's arrays without the records (a test compares the two)."""
    games = played.games
    places = [str(list(p)) for p in games.game.placements]
    moves, windows = games.moves.tolist(), games.windows.tolist()
    plies, turns, seeds = games.plies.tolist(), games.turns.tolist(), played.seeds
    stored = [None if o is None else STORED[o] for o in OUTCOMES]
    returns = [0 if o is None else o.blind_return for o in OUTCOMES]
    errors, each = played.errors, played.seconds / max(games.n, 1)
    rows = []
    for i, code in enumerate(games.outcome.tolist()):
        reason, winner = stored[code] or ("", None)
        shown = "[" + ", ".join([places[p] for p in windows[i][:turns[i]]]) + "]"
        rows.append((blind, sighted, indices[i], seeds[i], str(moves[i][:plies[i]]), shown, reason, winner,
                     returns[code], errors.get(i), each, None))
    return rows


_CELL_LIST_CHARS = frozenset("0123456789[], ")


def _json_cells(cells: list) -> str:
    """``json.dumps`` of a list (of lists) of cells. ``str()`` writes a list of Python ints
    exactly as ``json.dumps`` does, three times quicker; anything else (a numpy int, a bool)
    shows other characters and goes through ``json.dumps``."""
    text = str(cells)
    return text if _CELL_LIST_CHARS.issuperset(text) else json.dumps(cells)


def _shown(value: Any) -> str:
    """A setting's value as the user writes it: ``true``, ``2x2``, ``5``."""
    return json.dumps(value) if isinstance(value, bool) or value is None else str(value)


def _in_full(config: dict[str, Any]) -> dict[str, Any]:
    """Settings with their game's settings in full (``Game.to_dict`` leaves out the paper's
    ``sensing`` and ``both_blind``), so that a setting left out compares as the paper's value."""
    game = {k: config[k] for k in SETTINGS if k in config}
    if not game:
        return config
    try:
        return {**config, **Game.from_dict(game).to_dict(full=True)}
    except InvalidGame:  # not a game's settings: compared as they are
        return config


def _canonical(config: dict[str, Any]) -> str:
    return json.dumps(config, sort_keys=True, separators=(",", ":"))


def _read_only(path: Path) -> sqlite3.Connection:
    """A connection that reads the file alone: it cannot change it, and it does not look at, lock
    or create the -wal and -shm files beside it (SQLite's immutable mode). A store's identity is
    in its main file from the moment it exists (it is built, checkpointed and linked into place)
    and never changes after, so this is enough to tell a store and its tournament."""
    uri = f"file:{urllib.parse.quote(str(path.resolve()))}?mode=ro&immutable=1"
    return sqlite3.connect(uri, uri=True, timeout=30)


def _check_kind(path: Path) -> None:
    """Refuse a directory, a device or a pipe where a store should be (no file is fine)."""
    if path.exists():
        kind = path.stat().st_mode
        if stat.S_ISDIR(kind):
            raise StoreError(f"{path} is a directory, not a tournament store")
        if not stat.S_ISREG(kind):
            raise StoreError(f"{path} is not a regular file (a device or a pipe?), not a tournament store")


def _reader(path: Path) -> sqlite3.Connection:
    """A connection that reads every committed game, those still in a writer's -wal file too (a
    live server's, or a killed program's): read-only, it cannot change the store. Where SQLite
    cannot read the -wal so (a directory it may not write its index in), the main file alone."""
    if not Path(f"{path}-wal").exists():
        return _read_only(path)
    uri = f"file:{urllib.parse.quote(str(path.resolve()))}?mode=ro"
    try:
        conn = sqlite3.connect(uri, uri=True, timeout=30)
        conn.execute("SELECT 1 FROM games LIMIT 1").fetchone()  # reading the -wal works here
        return conn
    except sqlite3.Error:
        return _read_only(path)


@contextmanager
def _reading(path: Path, what: str) -> Iterator[None]:
    """SQLite's errors while reading a store, as one line that names the file."""
    try:
        yield
    except sqlite3.DatabaseError as exc:
        raise StoreError(f"{path} cannot be read as a store ({exc}) while {what}; it may be damaged") from None


def _outcome(path: Path, reason: Any, winner: Any, blind_return: Any, example: int) -> Outcome:
    """The outcome a stored row names, or :class:`StoreError` naming the row."""
    try:
        outcome = Outcome.of(reason, winner)
    except ValueError:
        raise StoreError(f"{path} is damaged: game id {example} ends with reason {reason!r} and winner "
                         f"{winner!r}, which is no outcome") from None
    if blind_return != outcome.blind_return:
        raise StoreError(f"{path} is damaged: game id {example} has blind_return {blind_return!r}, but its "
                         f"outcome ({reason}, {winner}) gives {outcome.blind_return}")
    return outcome


def store_identity(game: Game, seed: int, move_timeout: float | None) -> dict[str, Any]:
    """The identity of a store (:class:`tournaments.storage.store.Store`): what decides every game's result
    besides its bots and index (``rbt sprt`` adds how its bots draw, see :mod:`tournaments.running.paired`)."""
    return {**game.to_dict(), "seed": seed, "move_timeout": move_timeout}


class Store:
    """A tournament's games in SQLite. Use :meth:`open`."""

    def __init__(self, path: Path, conn: sqlite3.Connection, config: dict[str, Any]) -> None:
        self.path, self.conn, self.config = path, conn, config

    @classmethod
    def open(cls, path: str | Path, config: dict[str, Any]) -> Store:
        """Open (or create) the store at ``path`` for a tournament with ``config``."""
        path = Path(path)
        _check_kind(path)
        if not path.exists() or path.stat().st_size == 0:
            cls._create(path, config)
        cls._identify(path, config)
        try:  # opened for appending, nothing written: what the file system allows (root included)
            with path.open("ab"):
                pass
        except OSError as exc:
            raise StoreError(f"{path} is this tournament's store but cannot be written: "
                             f"{exc.strerror or exc}") from None
        check_writable_dir(path.parent, "the store's")  # SQLite writes its -wal and -shm beside it
        try:
            conn = connect(path)
            conn.execute("PRAGMA journal_mode=WAL")
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open {path}: {exc}") from None
        store = cls(path, conn, config)
        try:
            store._validate()
        except BaseException:
            conn.close()
            raise
        return store

    @classmethod
    def read(cls, path: str | Path) -> Store:
        """Open an existing store only to read it, whatever its tournament: nothing in it is
        written, created or recovered. It sees every committed game, those of a store that
        another process is writing (a live server's) included."""
        path = Path(path)
        if not path.is_file():
            raise StoreError(f"no store at {path}" if not path.exists() else f"{path} is not a tournament store")
        config = cls._identify(path, {})
        try:
            conn = _reader(path)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open {path}: {exc}") from None
        return cls(path, conn, config)

    def _validate(self) -> None:
        """Every stored outcome makes sense (one pass over the games, grouped): a hand-edited or
        damaged store is refused before anything is played into it."""
        with _reading(self.path, "checking its games"):
            rows = self.conn.execute("SELECT reason, winner, blind_return, min(id) FROM games "
                                     "GROUP BY reason, winner, blind_return").fetchall()
        for reason, winner, blind_return, example in rows:
            _outcome(self.path, reason, winner, blind_return, example)

    @staticmethod
    def _create(path: Path, config: dict[str, Any]) -> None:
        """Build a new store in a temporary file beside ``path`` and link it into place (if
        another command made ``path`` meanwhile, it is left as it is and checked as usual)."""
        check_writable_dir(path.parent, "the store's")
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StoreError(f"cannot create the store's directory {path.parent}: {exc.strerror or exc}") from None
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".new")
        os.close(fd)
        try:
            conn = sqlite3.connect(tmp, isolation_level=None)
            try:
                conn.execute("PRAGMA journal_mode=WAL")
                conn.executescript("BEGIN;" + _SCHEMA + "COMMIT;")
                conn.execute("INSERT INTO tournament (id, format, version, config) VALUES (1, ?, ?, ?)",
                             (FORMAT, VERSION, _canonical(config)))
            finally:
                conn.close()  # the last connection: SQLite checkpoints the WAL into the file
            if path.exists():
                # Only an empty file is replaced. A store that another command linked into place
                # since this one looked (they race to create it) is whole and may hold games already.
                if path.stat().st_size == 0:
                    os.replace(tmp, path)
            else:
                try:
                    os.link(tmp, path)  # atomic, and never over a store another command just made
                except FileExistsError:
                    pass
        except sqlite3.Error as exc:
            raise StoreError(f"cannot create the store {path}: {exc}") from None
        except OSError as exc:
            raise StoreError(f"cannot create the store {path}: {exc.strerror or exc}") from None
        finally:
            for leftover in (tmp, f"{tmp}-wal", f"{tmp}-shm"):
                Path(leftover).unlink(missing_ok=True)

    @staticmethod
    def _identify(path: Path, config: dict[str, Any]) -> dict[str, Any]:
        """Check, without changing anything, that ``path`` is a store for ``config``; its settings."""
        with path.open("rb") as fh:
            if fh.read(16) != _HEADER:
                raise StoreError(f"{path} is not an RBT Arena store (not an SQLite file); refusing to touch it")
        try:
            conn = _read_only(path)
            try:
                row = conn.execute("SELECT format, version, config FROM tournament WHERE id = 1").fetchone()
            finally:
                conn.close()
        except sqlite3.DatabaseError:
            row = None
        if row is None or row[0] != FORMAT:
            raise StoreError(f"{path} is an SQLite file but not an RBT Arena store; refusing to touch it")
        if row[1] != VERSION:
            old = " (RBT Arena 0.1, whose games were seeded differently)" if row[1] == 1 else ""
            raise StoreError(f"{path} is a store of format version {row[1]}{old}; this rbt reads version "
                             f"{VERSION}: use another --db for new games")
        try:
            stored = json.loads(row[2])
            if not isinstance(stored, dict):
                raise ValueError
        except (TypeError, ValueError):
            raise StoreError(f"{path} is damaged: its tournament settings are not readable ({row[2]!r:.60})") from None
        asked, held = _in_full(json.loads(_canonical(config))), _in_full(stored)
        diff = sorted(k for k in asked if held.get(k) != asked[k])
        if diff:
            details = "; ".join(f"{k}: store has {_shown(held.get(k))}, asked {_shown(asked[k])}" for k in diff)
            raise StoreError(f"{path} holds a different tournament ({details}); use another --db or the same settings")
        return stored

    @classmethod
    def check(cls, path: str | Path, config: dict[str, Any]) -> None:
        """Refuse, without writing anything, a file at ``path`` that :meth:`open` would refuse
        for ``config`` (no file is fine: :meth:`open` creates it). A run checks this before it
        loads a bot, so that a wrong store costs nothing."""
        path = Path(path)
        _check_kind(path)
        if path.exists() and path.stat().st_size > 0:
            cls._identify(path, config)

    # --- reading -------------------------------------------------------------------------

    def missing(self, blind: str, sighted: str, games: int) -> list[range]:
        """The game indices below ``games`` that the store has no game for, as ranges in order
        (read as a stream: constant memory, whatever the number of games)."""
        out, expected = [], 0
        with _reading(self.path, "looking for missing games"):
            cur = self.conn.execute("SELECT game_index FROM games WHERE blind = ? AND sighted = ? AND game_index < ? "
                                    "ORDER BY game_index", (blind, sighted, games))
            for (index,) in cur:
                if index > expected:
                    out.append(range(expected, index))
                expected = index + 1
        if expected < games:
            out.append(range(expected, games))
        return out

    def tallies(self, pairs: Iterable[tuple[str, str]], per_pairing: int) -> dict[tuple[str, str], dict[Outcome, int]]:
        """How many of each pairing's first ``per_pairing`` games ended in each outcome (every
        stored value is checked: a row that makes no sense is an error naming it)."""
        wanted = set(pairs)
        out: dict[tuple[str, str], dict[Outcome, int]] = {p: {} for p in wanted}
        with _reading(self.path, "counting results"):
            rows = self.conn.execute(
                "SELECT blind, sighted, reason, winner, blind_return, count(*), min(id) FROM games "
                "WHERE game_index < ? GROUP BY blind, sighted, reason, winner, blind_return", (per_pairing,))
            for blind, sighted, reason, winner, blind_return, n, example in rows:
                if (blind, sighted) not in wanted:
                    continue
                outcome = _outcome(self.path, reason, winner, blind_return, example)
                counts = out[(blind, sighted)]
                counts[outcome] = counts.get(outcome, 0) + n
        return out

    def games(self, pairs: Iterable[tuple[str, str]] | None = None,
              per_pairing: int | None = None) -> list[dict[str, Any]]:
        """The stored games, in (blind, sighted, index) order, with moves and windows decoded:
        all of them, or those of ``pairs`` with an index below ``per_pairing``."""
        wanted = None if pairs is None else set(pairs)
        out = []
        with _reading(self.path, "reading games"):
            columns = ", ".join(GAME_COLUMNS)
            limit = "" if per_pairing is None else f"WHERE game_index < {int(per_pairing)} "
            cur = self.conn.execute(f"SELECT id, {columns} FROM games {limit}ORDER BY blind, sighted, game_index")
            for row in cur:
                game = dict(zip(("id", *GAME_COLUMNS), row))
                if wanted is not None and (game["blind"], game["sighted"]) not in wanted:
                    continue
                if per_pairing is not None and game["game_index"] >= per_pairing:
                    continue
                out.append(self._decoded(game))
        return out

    def game(self, game_id: int) -> dict[str, Any] | None:
        """The stored game of id ``game_id`` (as :meth:`games` gives it), or None."""
        with _reading(self.path, "reading a game"):
            row = self.conn.execute(f"SELECT id, {', '.join(GAME_COLUMNS)} FROM games WHERE id = ?",
                                    (game_id,)).fetchone()
        return None if row is None else self._decoded(dict(zip(("id", *GAME_COLUMNS), row)))

    def _decoded(self, game: dict[str, Any]) -> dict[str, Any]:
        """A game's row with its moves, windows and move times decoded."""
        try:
            game["moves"], game["windows"] = json.loads(game["moves"]), json.loads(game["windows"])
            game["move_times"] = None if game["move_times"] is None else json.loads(game["move_times"])
        except (TypeError, ValueError):
            raise StoreError(f"{self.path} is damaged: game id {game['id']} has unreadable moves or "
                             "windows") from None
        return game

    def returns(self, blind: str, sighted: str, lo: int, hi: int) -> dict[int, int]:
        """The blind seat's return of each stored game of a pairing with ``lo <= index < hi``."""
        out = {}
        with _reading(self.path, "reading results"):
            cur = self.conn.execute("SELECT game_index, blind_return, id FROM games WHERE blind = ? AND sighted = ? "
                                    "AND game_index >= ? AND game_index < ?", (blind, sighted, lo, hi))
            for index, blind_return, game_id in cur:
                if blind_return not in (-1, 0, 1):
                    raise StoreError(f"{self.path} is damaged: game id {game_id} has blind_return {blind_return!r}")
                out[index] = blind_return
        return out

    def count(self) -> int:
        with _reading(self.path, "counting games"):
            return int(self.conn.execute("SELECT count(*) FROM games").fetchone()[0])

    def close(self) -> None:
        self.conn.close()
