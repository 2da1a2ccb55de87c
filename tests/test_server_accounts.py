"""The arena's accounts: a token opens only its own active account, and only its hash is kept."""

from __future__ import annotations

import sqlite3

import pytest

from tournaments.server.accounts import AccountError, accounts, add_bot, authenticate, revoke


@pytest.fixture
def conn(tmp_path):
    c = sqlite3.connect(tmp_path / "arena.sqlite")
    yield c
    c.close()


def test_a_token_opens_its_account_until_it_is_revoked(conn):
    a, b = add_bot(conn, "alpha"), add_bot(conn, "beta")
    assert a != b and len(a) >= 43
    assert (authenticate(conn, a), authenticate(conn, b)) == ("alpha", "beta")
    assert authenticate(conn, a + "x") is None and authenticate(conn, "") is None
    revoke(conn, "alpha")
    assert authenticate(conn, a) is None and authenticate(conn, b) == "beta"
    again = add_bot(conn, "alpha")  # a revoked name gets a new token; the old one stays dead
    assert authenticate(conn, again) == "alpha" and authenticate(conn, a) is None
    assert [(x.name, x.active) for x in accounts(conn)] == [("alpha", True), ("beta", True)]


def test_only_the_tokens_hash_is_stored(tmp_path, conn):
    token = add_bot(conn, "gamma")
    conn.close()
    assert token.encode() not in (tmp_path / "arena.sqlite").read_bytes()


@pytest.mark.parametrize("name", ["", " x", "a b", "../etc", "x" * 41, "é", "-lead", "a/b", None])
def test_a_bad_name_is_refused_and_says_what_a_name_is(conn, name):
    with pytest.raises(AccountError, match="a bot name is 1 to 40 letters"):
        add_bot(conn, name)
    assert accounts(conn) == []


def test_taken_unknown_and_twice_revoked_names_are_clear_errors(conn):
    add_bot(conn, "delta")
    with pytest.raises(AccountError, match="already has an account"):
        add_bot(conn, "delta")
    with pytest.raises(AccountError, match="no bot 'nobody' has an account"):
        revoke(conn, "nobody")
    revoke(conn, "delta")
    with pytest.raises(AccountError, match="already revoked"):
        revoke(conn, "delta")


def test_a_token_never_reads_as_a_command_line_option():
    """``rbt connect --token T`` takes any token: none begins with ``-`` (one in 64 random
    url-safe tokens would)."""
    conn = sqlite3.connect(":memory:")
    tokens = [add_bot(conn, f"bot{i}") for i in range(500)]
    assert not [t for t in tokens if t.startswith("-")] and len(set(tokens)) == 500
