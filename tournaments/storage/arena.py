"""The arena server's tables, beside the games in its store: the bot accounts, the games in
progress and those a stopped server left. Every SQL statement of the server is here; the server
(:mod:`tournaments.server`) calls these functions on its store's connection.

A game is written to ``arena_live`` when it starts and taken out in the transaction that stores
it, so a server that is killed leaves its unfinished games there; the next start records them as
aborted (``arena_aborted``). A game is never half-written: it is in ``games`` (whole), in
``arena_live``, or in ``arena_aborted``.

    >>> import sqlite3
    >>> conn = sqlite3.connect(":memory:", isolation_level=None)
    >>> issue_token(conn, "my-bot", "hash-1"), issue_token(conn, "my-bot", "hash-2")
    (True, False)
    >>> token_owner(conn, "hash-1"), revoke_token(conn, "my-bot"), token_owner(conn, "hash-1")
    (('my-bot', 'hash-1'), 'revoked', None)
"""

from __future__ import annotations

import sqlite3
from typing import Any

from tournaments.storage.store import GAME_COLUMNS, row_of

_ACCOUNTS = """CREATE TABLE IF NOT EXISTS arena_bots (
    name TEXT PRIMARY KEY,
    token_hash TEXT NOT NULL UNIQUE,
    created TEXT NOT NULL DEFAULT (datetime('now')),
    revoked TEXT
)"""
_LIVE = """CREATE TABLE IF NOT EXISTS arena_live (
    id INTEGER PRIMARY KEY, blind TEXT NOT NULL, sighted TEXT NOT NULL, seed INTEGER NOT NULL,
    started TEXT NOT NULL DEFAULT (datetime('now')))"""
_ABORTED = """CREATE TABLE IF NOT EXISTS arena_aborted (
    id INTEGER PRIMARY KEY, blind TEXT NOT NULL, sighted TEXT NOT NULL, seed INTEGER NOT NULL,
    started TEXT NOT NULL, reason TEXT NOT NULL)"""


# --- accounts --------------------------------------------------------------------------------

def _accounts(conn: sqlite3.Connection) -> None:
    conn.execute(_ACCOUNTS)


def issue_token(conn: sqlite3.Connection, name: str, token_hash: str) -> bool:
    """Give ``name`` the token of hash ``token_hash``: a new account, or a revoked one active
    again. False (and nothing changed) if ``name`` has an active account."""
    _accounts(conn)
    with conn:
        row = conn.execute("SELECT revoked FROM arena_bots WHERE name = ?", (name,)).fetchone()
        if row is not None and row[0] is None:
            return False
        if row is None:
            conn.execute("INSERT INTO arena_bots (name, token_hash) VALUES (?, ?)", (name, token_hash))
        else:
            conn.execute("UPDATE arena_bots SET token_hash = ?, revoked = NULL, created = datetime('now') "
                         "WHERE name = ?", (token_hash, name))
    return True


def revoke_token(conn: sqlite3.Connection, name: str) -> str:
    """Revoke ``name``'s token: ``"revoked"``, or ``"already"`` (it was), or ``"unknown"`` (no such account)."""
    _accounts(conn)
    with conn:
        done = conn.execute("UPDATE arena_bots SET revoked = datetime('now') WHERE name = ? AND revoked IS NULL",
                            (name,)).rowcount
    if done:
        return "revoked"
    return "already" if has_account(conn, name) else "unknown"


def token_owner(conn: sqlite3.Connection, token_hash: str) -> tuple[str, str] | None:
    """The name and stored hash of the active account whose token has the hash ``token_hash``,
    else None."""
    _accounts(conn)
    row = conn.execute("SELECT name, token_hash FROM arena_bots WHERE token_hash = ? AND revoked IS NULL",
                       (token_hash,)).fetchone()
    return None if row is None else (str(row[0]), str(row[1]))


def has_account(conn: sqlite3.Connection, name: str) -> bool:
    """Whether ``name`` has an account (active or revoked)."""
    _accounts(conn)
    return conn.execute("SELECT 1 FROM arena_bots WHERE name = ?", (name,)).fetchone() is not None


def account_rows(conn: sqlite3.Connection) -> list[tuple[str, str, str | None]]:
    """Every account as ``(name, created, revoked)``, by name."""
    _accounts(conn)
    return list(conn.execute("SELECT name, created, revoked FROM arena_bots ORDER BY name"))


# --- games in progress -----------------------------------------------------------------------

def open_tables(conn: sqlite3.Connection) -> tuple[int, int]:
    """Make the arena's tables, record the games a previous run of the server left unfinished as
    aborted, and return how many it left and the next game's id."""
    with conn:
        conn.execute(_LIVE)
        conn.execute(_ABORTED)
    with conn:
        conn.execute("BEGIN")
        aborted = conn.execute("INSERT INTO arena_aborted (id, blind, sighted, seed, started, reason) "
                               "SELECT id, blind, sighted, seed, started, 'the server stopped during the game' "
                               "FROM arena_live").rowcount
        conn.execute("DELETE FROM arena_live")
    known = [conn.execute(f"SELECT coalesce(max(id), 0) FROM {t}").fetchone()[0] for t in ("games", "arena_aborted")]
    return aborted, 1 + max(known)


def start_game(conn: sqlite3.Connection, game_id: int, blind: str, sighted: str, seed: int) -> None:
    """A game begins: it is live until :func:`finish_game` stores it."""
    with conn:
        conn.execute("INSERT INTO arena_live (id, blind, sighted, seed) VALUES (?, ?, ?, ?)",
                     (game_id, blind, sighted, seed))


def finish_game(conn: sqlite3.Connection, game_id: int, record: dict[str, Any]) -> None:
    """Store a finished game under its id (``record``: :meth:`bots.GameRecord.to_dict`'s form),
    the pairing's next ``game_index``, and take it out of the live games, in one transaction."""
    with conn:
        conn.execute("BEGIN")
        index = conn.execute("SELECT count(*) FROM games WHERE blind = ? AND sighted = ?",
                             (record["blind"], record["sighted"])).fetchone()[0]
        conn.execute(f"INSERT INTO games (id, {', '.join(GAME_COLUMNS)}) VALUES "
                     f"({', '.join('?' * (len(GAME_COLUMNS) + 1))})",
                     (game_id, *row_of({**record, "game_index": index})))
        conn.execute("DELETE FROM arena_live WHERE id = ?", (game_id,))


# --- finished games --------------------------------------------------------------------------

def pairings(conn: sqlite3.Connection) -> list[tuple[str, str]]:
    """Every (blind, sighted) pairing with a finished game, in order."""
    return [(b, s) for b, s in conn.execute("SELECT DISTINCT blind, sighted FROM games ORDER BY 1, 2")]


def first_finished(conn: sqlite3.Connection) -> str | None:
    """When the first finished game ended (SQLite's ``datetime('now')`` text), None before it."""
    return conn.execute("SELECT min(finished) FROM games").fetchone()[0]


def finished_games(conn: sqlite3.Connection, bot: str | None = None, limit: int = 1000) -> list[dict[str, Any]]:
    """The finished games (of ``bot``), newest first, at most ``limit``: id, bots, reason, winner,
    the blind seat's return."""
    where, args = ("WHERE blind = ? OR sighted = ?", (bot, bot)) if bot else ("", ())
    rows = conn.execute(f"SELECT id, blind, sighted, reason, winner, blind_return FROM games {where} "
                        "ORDER BY id DESC LIMIT ?", (*args, limit)).fetchall()
    return [{"id": i, "blind": b, "sighted": s, "reason": r, "winner": w, "blind_return": br}
            for i, b, s, r, w, br in rows]


__all__ = ["account_rows", "finish_game", "finished_games", "first_finished", "has_account", "issue_token",
           "open_tables", "pairings", "revoke_token", "start_game", "token_owner"]
