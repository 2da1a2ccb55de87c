"""The arena's server end to end, in process (Starlette's test client): bots authenticate, are
paired, play and are stored; bad tokens, bad frames, silent and vanished bots are handled."""

from __future__ import annotations

import json
import re
import sqlite3
import threading

import numpy as np
import pytest

from tests.helpers import skip_without  # noqa: E402

skip_without("server")

from starlette.testclient import TestClient  # noqa: E402
from starlette.websockets import WebSocketDisconnect  # noqa: E402

from rbt_arena.rules.game import Game, Seat, State  # noqa: E402
from tournaments.server.accounts import add_bot, revoke  # noqa: E402
from tournaments.server.app import create_app  # noqa: E402
from tournaments.storage.history import read_store  # noqa: E402
from tournaments.storage.store import Store, store_identity  # noqa: E402

GAME = Game((2, 2))


@pytest.fixture
def arena(tmp_path):
    """The path of a server's store and the tokens of its three accounts; :func:`_app` makes the
    app (a test that changes the clock makes its own store)."""
    return tmp_path / "arena.sqlite", {}


def _app(db, tokens=None, move_timeout=30.0, **options):
    """The app over ``db``, made for these settings with the accounts alpha, beta and gamma
    (their tokens into ``tokens``) if it is new."""
    if not db.exists():
        store = Store.open(db, store_identity(GAME, 0, move_timeout))
        for name in ("alpha", "beta", "gamma"):
            token = add_bot(store.conn, name)
            if tokens is not None:
                tokens[name] = token
        store.close()
    return TestClient(create_app(db, GAME, move_timeout=move_timeout, **options))


def _bot(client, token, games, seats=("blind", "sighted"), seed=0, results=None, errors=None):
    """A bot that plays ``games`` games with random allowed moves, then leaves; its frames."""
    rng = np.random.default_rng(seed)
    seen = []
    with client.websocket_connect("/bot") as ws:
        ws.send_text(json.dumps({"op": "auth", "token": token}))
        seen.append(json.loads(ws.receive_text()))
        ws.send_text(json.dumps({"op": "join", "seats": list(seats)}))
        started = finished = 0
        while finished < games:
            msg = json.loads(ws.receive_text())
            seen.append(msg)
            if msg["op"] == "start":
                started += 1
                if started == games:
                    ws.send_text(json.dumps({"op": "leave"}))
            elif msg["op"] == "turn":
                ws.send_text(json.dumps({"op": "move", "game": msg["game"], "ply": msg["ply"],
                                         "cell": int(rng.choice(msg["allowed"]))}))
            elif msg["op"] == "over":
                finished += 1
            elif msg["op"] == "error" and errors is not None:
                errors.append(msg)
    if results is not None:
        results.append(seen)
    return seen


def _ladder(client, tokens, games, names=("alpha", "beta"), **options):
    """The bots ``names`` play ``games`` games each at once (:func:`_bot`, seeds 0, 1, ...)."""
    threads = [threading.Thread(target=_bot, args=(client, tokens[n], games), kwargs={"seed": i, **options})
               for i, n in enumerate(names)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def test_two_bots_play_a_ladder_and_every_game_is_stored_once(arena):
    db, tokens = arena
    results: list = []
    with _app(db, tokens, concurrency=1) as client:
        _ladder(client, tokens, 6, results=results)
        listed = client.get("/api/games").json()
        one = client.get(f"/api/games/{listed[0]['id']}").json()
        mine = client.get("/api/games", params={"bot": "alpha"}).json()
        ladder = client.get("/api/standings").json()
        board = client.get("/")
    assert board.status_code == 200 and "alpha" in board.text and "beta" in board.text
    since = sqlite3.connect(db).execute("SELECT min(finished) FROM games").fetchone()[0][:16]
    title = re.search(r"<title>(.*?)</title>", board.text).group(1)
    assert title == f"ladder: window 2x2, 6 games since {since} UTC"  # no games per pairing, no seed
    assert "Ranked by Elo, not by win rate: each game counts against the seat it was played in" in board.text
    assert "default-src 'none'" in board.headers["content-security-policy"]
    assert "src=\"http" not in board.text and "href=\"http" not in board.text  # self-contained
    rows = {r["bot"]: r for r in ladder["standings"]}
    assert set(rows) == {"alpha", "beta"} and all(r["games"] == 6 for r in rows.values())
    assert all(r["wins"] + r["draws"] + r["losses"] == 6 and "elo" in r and "elo_se" in r for r in rows.values())
    assert rows["alpha"]["wins"] == rows["beta"]["losses"] and "elo" in ladder["blind_advantage"]
    assert len(listed) == 6 and len({g["id"] for g in listed}) == 6 and len(mine) == 6
    assert {(g["blind"], g["sighted"]) for g in listed} == {("alpha", "beta"), ("beta", "alpha")}  # both seats
    assert one["format"] == "rbt-arena-game" and one["id"] == listed[0]["id"]
    for g in listed:  # each stored game replays by the rules to its stored result
        history = read_store(db, game_id=g["id"])
        State.replay(history.game, history.moves, history.windows)
    for seen in results:
        assert seen[0]["op"] == "welcome" and sum(m["op"] == "over" for m in seen) == 6


@pytest.mark.parametrize("first", [
    '{"op": "auth", "token": "not-a-token"}', '{"op": "join", "seats": ["blind"]}', "not json", "revoked"])
def test_a_connection_without_a_good_token_is_refused_and_served_nothing(arena, first):
    db, tokens = arena
    app = _app(db, tokens)
    if first == "revoked":
        conn = sqlite3.connect(db)
        revoke(conn, "gamma")
        conn.close()
        first = json.dumps({"op": "auth", "token": tokens["gamma"]})
    with app as client, client.websocket_connect("/bot") as ws:
        ws.send_text(first)
        msg = json.loads(ws.receive_text())
        assert msg == {"op": "error", "code": "unauthorized",
                       "message": "the first frame must be auth with a valid token"}
        with pytest.raises(WebSocketDisconnect) as closed:
            ws.receive_text()
        assert closed.value.code == 4401


def test_one_connection_a_bot(arena):
    db, tokens = arena
    with _app(db, tokens) as client, client.websocket_connect("/bot") as first:
        first.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
        assert json.loads(first.receive_text())["op"] == "welcome"
        with client.websocket_connect("/bot") as second:
            second.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
            assert json.loads(second.receive_text())["code"] == "already-connected"
            with pytest.raises(WebSocketDisconnect):
                second.receive_text()
        first.send_text(json.dumps({"op": "ping"}))
        assert json.loads(first.receive_text())["op"] == "pong"  # the first is unaffected


def test_bad_frames_cost_one_error_each_and_the_game_goes_on(arena):
    db, tokens = arena
    errors: list = []
    with _app(db, tokens, concurrency=1) as client:
        other = threading.Thread(target=_bot, args=(client, tokens["beta"], 1), kwargs={"seats": ("sighted",)})
        other.start()
        with client.websocket_connect("/bot") as ws:
            ws.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
            ws.receive_text()
            for bad in ["{", "x" * 5000, '{"op": "teleport"}', json.dumps({"op": "auth", "token": tokens["alpha"]}),
                        json.dumps({"op": "move", "game": 1, "ply": 0, "cell": 0})]:
                ws.send_text(bad)
                errors.append(json.loads(ws.receive_text()))
            ws.send_bytes(b"\x00\x01")
            errors.append(json.loads(ws.receive_text()))
            ws.send_text(json.dumps({"op": "join", "seats": ["blind"]}))
            while True:
                msg = json.loads(ws.receive_text())
                if msg["op"] == "turn":
                    break
            for cell in (99, None):
                ws.send_text(json.dumps({"op": "move", "game": msg["game"], "ply": msg["ply"] + 1 if cell is None
                                         else msg["ply"], "cell": 0 if cell is None else cell}))
                errors.append(json.loads(ws.receive_text()))
            ws.send_text(json.dumps({"op": "leave"}))
            while msg["op"] != "over":  # the game goes on: play it out
                if msg["op"] == "turn":
                    ws.send_text(json.dumps({"op": "move", "game": msg["game"], "ply": msg["ply"],
                                             "cell": msg["allowed"][0]}))
                msg = json.loads(ws.receive_text())
        other.join()
    assert [e["code"] for e in errors] == ["bad-json", "too-large", "unknown-op", "already-authenticated",
                                           "not-in-game", "bad-json", "bad-cell", "stale"]
    assert len(sqlite3.connect(db).execute("SELECT id FROM games").fetchall()) == 1


@pytest.mark.slow  # 1 s: it waits on the clock
def test_a_silent_bot_forfeits_on_the_clock_and_a_vanished_one_after_the_grace(arena):
    db, tokens = arena
    with _app(db, tokens, concurrency=1, move_timeout=1.0, grace=0.05) as client:
        with client.websocket_connect("/bot") as silent:
            silent.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
            silent.receive_text()
            silent.send_text(json.dumps({"op": "join", "seats": ["blind"]}))
            seen = _bot(client, tokens["beta"], 1, seats=("sighted",))
            assert seen[-1]["op"] == "over" and seen[-1]["result"] == "win" and "move timeout" in seen[-1]["error"]
        with client.websocket_connect("/bot") as gone:
            gone.send_text(json.dumps({"op": "auth", "token": tokens["gamma"]}))
            gone.receive_text()
            gone.send_text(json.dumps({"op": "join", "seats": ["blind"]}))
            done = threading.Thread(target=_bot, args=(client, tokens["beta"], 1), kwargs={"seats": ("sighted",)})
            done.start()
            while json.loads(gone.receive_text())["op"] != "turn":
                pass
        done.join()  # gamma dropped at its turn: beta's game ends when the grace period is over
    games = sqlite3.connect(db).execute("SELECT blind, reason, winner, error FROM games ORDER BY id").fetchall()
    assert [g[:3] for g in games] == [("alpha", "forfeit", "sighted"), ("gamma", "forfeit", "sighted")]
    assert "move timeout" in games[0][3] and "disconnected" in games[1][3]


def test_the_api_refuses_a_bad_name_and_an_unknown_game(arena):
    db, _ = arena
    with _app(db) as client:
        assert client.get("/api/games", params={"bot": "../x"}).status_code == 400
        assert client.get("/api/games/12345").status_code == 404
        assert client.get("/api/games/..%2F..%2Fetc").status_code == 404


def test_a_flood_of_frames_is_cut_to_the_rate_and_the_server_serves_on(arena):
    db, tokens = arena
    with _app(db, tokens, rate=0.01, burst=5) as client:  # a token a hundred seconds: none comes back here
        with client.websocket_connect("/bot") as ws:
            ws.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
            ws.receive_text()
            for _ in range(50):
                ws.send_text('{"op": "ping"}')
            replies = [json.loads(ws.receive_text()) for _ in range(6)]
        assert [r["op"] for r in replies] == ["pong"] * 5 + ["error"] and replies[-1]["code"] == "rate-limited"
        with client.websocket_connect("/bot") as ws:  # another bot is served as before
            ws.send_text(json.dumps({"op": "auth", "token": tokens["beta"]}))
            assert json.loads(ws.receive_text())["op"] == "welcome"
            ws.send_text('{"op": "ping"}')
            assert json.loads(ws.receive_text())["op"] == "pong"


def test_a_bots_page_lists_its_games_and_a_game_page_opens_the_viewer_on_that_game(arena):
    db, tokens = arena
    with _app(db, tokens, concurrency=1) as client:
        _ladder(client, tokens, 3)
        ids = [g["id"] for g in client.get("/api/games?bot=alpha").json()]
        page = client.get("/bots/alpha")
        assert page.status_code == 200 and "default-src 'none'" in page.headers["content-security-policy"]
        assert [int(i) for i in re.findall(r'<a href="/games/(\d+)">', page.text)] == ids
        assert "<td>alpha</td>" in page.text.split('id="standing"')[1]  # its row of the standings
        assert "Not on the ladder yet" in client.get("/bots/gamma").text  # an account with no game
        assert client.get("/bots/nobody").status_code == 404
        assert client.get("/bots/a%20b").status_code == 400
        game = client.get(f"/games/{ids[0]}")
        data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>', game.text).group(1))
        assert data["open"] == ids[0] and [g["id"] for g in data["games"]] == [ids[0]]
        assert data["games"][0]["moves"] == client.get(f"/api/games/{ids[0]}").json()["moves"]
        assert client.get("/games/999").status_code == 404
        play = client.get("/play")
        assert play.status_code == 200 and "connect-src 'self'" in play.headers["content-security-policy"]


def test_a_game_is_on_the_api_when_its_over_frame_arrives(arena):
    db, tokens = arena
    with _app(db, tokens, concurrency=1) as client:
        found = []

        def bot(token):
            for msg in _bot(client, token, 2):
                if msg["op"] == "over":
                    found.append(client.get(f"/api/games/{msg['game']}").status_code)

        threads = [threading.Thread(target=bot, args=(tokens[n],)) for n in ("alpha", "beta")]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    assert found == [200] * 4


def _forfeited_games(store, pairs):
    """Store one game per (blind, sighted) of ``pairs``, each won by the blind seat (the sighted
    one forfeits at once)."""
    from rbt_arena.rules.game import Seat
    from tournaments.server.arena import Arena
    from tournaments.server.session import Session

    arena = Arena(store, GAME)
    for k, (blind, sighted) in enumerate(pairs):
        session = Session(k + 1, GAME, k, {Seat.BLIND: blind, Seat.SIGHTED: sighted})
        session.start()
        session.forfeit(Seat.SIGHTED, "gone")
        arena.store_game(session, 0.0, [])


def test_the_ladder_pairs_the_longest_waiting_bot_with_the_nearest_in_rating(tmp_path):
    """Ratings are the standings' Elo; the first bot in the queue plays the waiting bot nearest to
    it in rating, not the next in the queue."""
    import asyncio

    from tournaments.reports.tables import summarize
    from tournaments.server.arena import Arena
    from tournaments.server.protocol import Join

    store = Store.open(tmp_path / "a.sqlite", store_identity(GAME, 0, 10.0))
    # a beats b beats c beats d, each pairing in both seatings, a few times
    ladder = [("a", "b"), ("b", "c"), ("c", "d")]
    _forfeited_games(store, [p for p in ladder for _ in range(3)] + [(s, b) for b, s in ladder])
    pairs = [(b, s) for b, s, _ in store.conn.execute("SELECT blind, sighted, 1 FROM games GROUP BY 1, 2")]
    elo = {r["bot"]: r["elo"] for r in summarize(store.tallies(pairs, 2**62), pairs, dict(store.config))["standings"]}

    async def first_game(order):
        """The bots of the first game that starts once the bots of ``order`` all wait (they join
        while a game between two others takes the only place, which then ends)."""
        arena = Arena(store, GAME, concurrency=1, grace=0.0)
        if order[0] == "d":  # the first call, on the games above only
            assert arena.ratings == pytest.approx(elo, abs=1e-6)
        starts: list[str] = []
        two = asyncio.Event()
        clients = {}
        for name in ["x", "y", *order]:
            async def send(text, name=name):
                if json.loads(text)["op"] == "start" and name in order:
                    starts.append(name)
                    if len(starts) == 2:
                        two.set()
            clients[name] = await arena.connected(name, send)
            await arena.received(clients[name], Join(("blind", "sighted")))
        assert starts == [] and len(arena.sessions) == 1  # x and y play; the others wait
        await arena.disconnected(clients["x"])  # x forfeits after a grace of 0 s: the place is free
        await asyncio.wait_for(two.wait(), 10)
        for session in arena.sessions.values():  # leave no game live in the store
            session.forfeit(Seat.BLIND, "test over")
            arena.store_game(session, 0.0, [])
        return set(starts)

    assert elo["a"] > elo["b"] > elo["c"] > elo["d"]
    assert asyncio.run(first_game(["d", "a", "c", "b"])) == {"d", "c"}
    assert asyncio.run(first_game(["a", "d", "c", "b"])) == {"a", "b"}
    store.close()


def test_ratings_follow_the_games_as_they_finish(arena):
    db, tokens = arena
    with _app(db, tokens, concurrency=1, refit=0.0) as client:
        _ladder(client, tokens, 4, ("alpha", "beta", "gamma"))
        standings = client.get("/api/standings").json()["standings"]
        ratings = client.app.state.arena.ratings
        assert ratings == pytest.approx({s["bot"]: s["elo"] for s in standings}, abs=1e-6)


def test_a_flood_of_connections_is_refused_beyond_the_limits_and_a_bot_is_served_after(arena):
    """Idle sockets beyond ``unauthenticated`` are refused at once; a token that connects more
    often than its limit is refused (4429), other tokens are not."""
    from contextlib import ExitStack

    db, tokens = arena
    with _app(db, tokens, unauthenticated=5, connects=(0.01, 3)) as client:
        with ExitStack() as idle:
            for _ in range(5):  # five connections that never authenticate
                idle.enter_context(client.websocket_connect("/bot"))
            with pytest.raises(WebSocketDisconnect):
                with client.websocket_connect("/bot") as ws:
                    ws.receive_text()
        for k in range(4):  # alpha connects three times, then is refused
            with client.websocket_connect("/bot") as ws:
                ws.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
                reply = json.loads(ws.receive_text())
                if k < 3:
                    assert reply["op"] == "welcome"
                else:
                    assert reply["code"] == "too-many-connections"
                    with pytest.raises(WebSocketDisconnect) as closed:
                        ws.receive_text()
                    assert closed.value.code == 4429
        with client.websocket_connect("/bot") as ws:  # beta, and a flood that has gone
            ws.send_text(json.dumps({"op": "auth", "token": tokens["beta"]}))
            assert json.loads(ws.receive_text())["op"] == "welcome"


@pytest.mark.slow  # a real server on a socket, and a few megabytes of pongs
def test_a_client_that_never_reads_is_dropped_and_the_other_games_go_on(tmp_path):
    """A bot floods pings and never reads a reply: once the server cannot hand it a frame within
    ``send_timeout`` it is dropped, while two other bots play their games as usual."""
    import base64
    import os
    import socket

    import uvicorn
    from websockets.sync.client import connect

    db, tokens = tmp_path / "arena.sqlite", {}
    _app(db, tokens)  # the store and its accounts
    app = create_app(db, GAME, move_timeout=30.0, rate=1e9, burst=10**9, send_timeout=1.0)
    listening = socket.socket()  # small buffers (the accepted sockets inherit them): a few pongs fill them
    listening.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8192)
    listening.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 8192)
    listening.bind(("127.0.0.1", 0))
    listening.listen()
    port = listening.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [listening]})
    thread.start()
    try:
        slow = socket.socket()
        slow.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        slow.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        slow.sendall(f"GET /bot HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                     f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n".encode())
        head = b""
        while b"\r\n\r\n" not in head:
            head += slow.recv(1)
        assert b" 101 " in head

        def text_frame(text):  # a masked client text frame (RFC 6455), short payloads only
            data, mask = text.encode(), os.urandom(4)
            return bytes([0x81, 0x80 | len(data)]) + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data))

        slow.sendall(text_frame(json.dumps({"op": "auth", "token": tokens["gamma"]})))
        slow.settimeout(5.0)  # well past the send timeout: the server has dropped it when this expires
        ping = text_frame('{"op":"ping"}') * 1000
        try:
            for _ in range(2000):  # until the server stops reading it: stuck sending it pongs, then dropping it
                slow.sendall(ping)
        except (TimeoutError, OSError):
            pass
        results: list = []

        def bot(token, seed):
            with connect(f"ws://127.0.0.1:{port}/bot") as ws:
                ws.send(json.dumps({"op": "auth", "token": token}))
                ws.recv()
                ws.send(json.dumps({"op": "join", "seats": ["blind", "sighted"]}))
                rng, done = np.random.default_rng(seed), 0
                while done < 3:
                    msg = json.loads(ws.recv(timeout=30))
                    if msg["op"] == "start" and done == 2:
                        ws.send('{"op": "leave"}')
                    elif msg["op"] == "turn":
                        ws.send(json.dumps({"op": "move", "game": msg["game"], "ply": msg["ply"],
                                            "cell": int(rng.choice(msg["allowed"]))}))
                    elif msg["op"] == "over":
                        done += 1
                results.append(done)

        threads = [threading.Thread(target=bot, args=(tokens[n], i)) for i, n in enumerate(("alpha", "beta"))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert results == [3, 3]
        with connect(f"ws://127.0.0.1:{port}/bot") as ws:  # gamma was dropped: it may connect again
            ws.send(json.dumps({"op": "auth", "token": tokens["gamma"]}))
            reply = ws.recv(timeout=30)
            assert json.loads(reply)["op"] == "welcome", reply
        assert app.state.arena.dropped == 1
        slow.close()
    finally:
        server.should_exit = True
        thread.join()


def test_answers_to_turns_are_not_rate_limited_however_fast_the_bots_play(arena):
    """Under a limit of five frames, two bots play 8 games (far more moves than five): the
    answers to their turns are paced by the server, so none is dropped and no game times out."""
    db, tokens = arena
    errors: list = []
    with _app(db, tokens, rate=0.01, burst=5, concurrency=1) as client:
        _ladder(client, tokens, 8, errors=errors)
        games = client.get("/api/games").json()
    assert errors == [] and len(games) == 8 and all(g["reason"] != "forfeit" for g in games)


def test_a_bot_resigns_its_own_game_only(arena):
    db, tokens = arena
    with _app(db, tokens) as client:
        with client.websocket_connect("/bot") as a, client.websocket_connect("/bot") as b:
            for ws, name in ((a, "alpha"), (b, "beta")):
                ws.send_text(json.dumps({"op": "auth", "token": tokens[name]}))
                assert json.loads(ws.receive_text())["move_timeout"] == 30.0
                ws.send_text(json.dumps({"op": "join", "seats": ["blind"] if name == "alpha" else ["sighted"]}))
            game = json.loads(a.receive_text())["game"]
            a.send_text(json.dumps({"op": "resign", "game": game + 1, "reason": "not mine"}))
            frames = [json.loads(a.receive_text()) for _ in range(2)]
            assert [f["op"] for f in frames] == ["turn", "error"] and frames[1]["code"] == "wrong-game"
            a.send_text(json.dumps({"op": "resign", "game": game, "reason": "my process died"}))
            over = json.loads(a.receive_text())
            assert (over["op"], over["result"]) == ("over", "loss")
            assert over["error"] == "blind bot resigned: my process died"
        stored = client.get(f"/api/games/{game}").json()
        assert (stored["reason"], stored["winner"], stored["moves"]) == ("forfeit", "sighted", [])


def test_the_play_pages_socket_takes_this_servers_pages_only(arena):
    db, tokens = arena
    with _app(db, tokens) as client:
        for headers in ({"origin": "http://evil.example"}, {}):
            with pytest.raises(WebSocketDisconnect) as refused:
                with client.websocket_connect("/play/ws", headers=headers) as ws:
                    ws.receive_text()
            assert refused.value.code == 4403
        with client.websocket_connect("/play/ws", headers={"origin": "http://testserver"}) as ws:
            ws.send_text(json.dumps({"op": "auth", "token": tokens["alpha"]}))
            assert json.loads(ws.receive_text())["op"] == "welcome"


def test_a_rating_left_stale_by_the_refit_interval_is_refitted_when_it_is_up(tmp_path):
    import asyncio

    from tournaments.server.arena import Arena
    from tournaments.server.session import Session

    store = Store.open(tmp_path / "a.sqlite", store_identity(GAME, 0, 10.0))

    async def scenario():
        arena = Arena(store, GAME, refit=0.05)
        for k in range(2):  # two games within the interval of the fit made when the arena started
            session = Session(k + 1, GAME, k, {Seat.BLIND: "a", Seat.SIGHTED: "b"})
            session.start()
            session.forfeit(Seat.SIGHTED, "gone")
            arena.store_game(session, 0.0, [])
        before = dict(arena.ratings)
        await asyncio.sleep(0.1)  # the loop's own timer for the refit (0.05 s) fires first
        return before, arena.ratings

    before, after = asyncio.run(scenario())
    assert before == {}  # not refitted within the interval
    assert after == pytest.approx(Arena(store, GAME).ratings) and after["a"] > after["b"]  # both games count
    store.close()
