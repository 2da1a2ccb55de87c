"""The arena's bot accounts: a name and a secret token, of which the server keeps only a hash.

    >>> import sqlite3
    >>> conn = sqlite3.connect(":memory:")
    >>> token = add_bot(conn, "my-bot")
    >>> authenticate(conn, token), authenticate(conn, "guess")
    ('my-bot', None)
    >>> revoke(conn, "my-bot"); authenticate(conn, token) is None
    True

A token is ``rbt_`` and 32 random bytes (``secrets.token_urlsafe``; the prefix keeps a token
that begins with ``-`` from reading as an option on a command line, and says what it is), shown
once when the account is made. The table (``arena_bots``, in the server's SQLite file beside its
games: :mod:`tournaments.storage.arena`) holds its SHA-256: a token
is random and long, so a fast hash suffices, as for API tokens elsewhere, and a stolen file
gives no token. A token is looked up by its hash, so how long that takes says nothing about the
token, and the hashes are compared in constant time. A revoked account keeps
its row (its games still name it) and its token no longer opens a connection; adding the name
again issues a new token.
"""

from __future__ import annotations

import hashlib
import hmac
import re
import secrets
import sqlite3
from dataclasses import dataclass

from rbt_arena.errors import RBTError
from tournaments.storage import arena as tables

NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,39}")
"""A bot's name: 1 to 40 letters, digits, ``_``, ``.`` or ``-``, starting with a letter or digit
(it appears in pages, URLs and the store's rows)."""


class AccountError(RBTError):
    """A bad account request: the name is taken, unknown or malformed."""


@dataclass(frozen=True)
class Account:
    name: str
    created: str
    revoked: str | None

    @property
    def active(self) -> bool:
        return self.revoked is None


def _hash(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


def check_name(name: str) -> str:
    """``name`` if it is a valid bot name, else :class:`AccountError` saying what a name is."""
    if not isinstance(name, str) or not NAME.fullmatch(name):
        raise AccountError(f"a bot name is 1 to 40 letters, digits, '_', '.' or '-', starting with a letter or "
                           f"digit; got {name!r}")
    return name


TOKEN_PREFIX = "rbt_"


def add_bot(conn: sqlite3.Connection, name: str) -> str:
    """Make the account ``name`` (or give a revoked one a new token) and return its token, the
    only time it is ever shown."""
    check_name(name)
    token = TOKEN_PREFIX + secrets.token_urlsafe(32)
    if not tables.issue_token(conn, name, _hash(token)):
        raise AccountError(f"bot {name!r} already has an account; revoke it first to issue a new token")
    return token


def revoke(conn: sqlite3.Connection, name: str) -> None:
    """Revoke ``name``'s token (its games stay)."""
    done = tables.revoke_token(conn, name)
    if done != "revoked":
        raise AccountError(f"bot {name!r} is already revoked" if done == "already"
                           else f"no bot {name!r} has an account")


def authenticate(conn: sqlite3.Connection, token: str) -> str | None:
    """The name of the active account whose token is ``token``, else None."""
    if not isinstance(token, str) or not token:
        return None
    wanted = _hash(token)
    found = tables.token_owner(conn, wanted)
    return found[0] if found is not None and hmac.compare_digest(found[1], wanted) else None


def exists(conn: sqlite3.Connection, name: str) -> bool:
    """Whether ``name`` has an account (active or revoked: a revoked bot's games still name it)."""
    return tables.has_account(conn, name)


def accounts(conn: sqlite3.Connection) -> list[Account]:
    """Every account, by name."""
    return [Account(*row) for row in tables.account_rows(conn)]


__all__ = ["NAME", "Account", "AccountError", "accounts", "add_bot", "authenticate", "check_name", "exists", "revoke"]
