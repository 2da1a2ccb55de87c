"""``rbt serve`` and ``rbt connect`` as a person runs them: accounts, a server on a free port, two
bots connected from their own processes, and the games on the server's API."""

from __future__ import annotations

import json
import signal
import subprocess
import urllib.request

import pytest

from tests.helpers import RBT, rbt, serving_port, skip_without

skip_without("server")


def _token(tmp_path, name):
    proc = rbt("serve", "--db", "ladder.sqlite", "--add-bot", name, cwd=tmp_path)
    assert "shown only now" in proc.stderr
    return proc.stdout.strip()


@pytest.mark.slow  # 3 s: a server and three clients
def test_serve_and_two_connected_bots_play_and_the_api_shows_their_games(tmp_path):
    alpha, beta = _token(tmp_path, "alpha"), _token(tmp_path, "beta")
    assert rbt("serve", "--db", "ladder.sqlite", "--add-bot", "alpha", cwd=tmp_path, check=False).returncode == 2
    server = subprocess.Popen([*RBT, "serve", "--db", "ladder.sqlite", "--port", "0"], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)
    try:
        port = serving_port(server)
        url = f"ws://127.0.0.1:{port}"
        refused = rbt("connect", "qmix", "--server", url, "--token", alpha, "--seats", "sighted", "--games", "1",
                      cwd=tmp_path, check=False, timeout=60)
        assert refused.returncode == 2 and "cannot sit sighted; it plays blind" in refused.stderr
        clients = [subprocess.Popen([*RBT, "connect", spec, "--server", url, "--token", token, "--seats", seats,
                                     "--games", "3"], cwd=tmp_path, stderr=subprocess.PIPE, text=True)
                   for spec, token, seats in (("qmix", alpha, "blind"), ("random", beta, "sighted"))]
        logs = [c.communicate(timeout=120)[1] for c in clients]
        assert [c.returncode for c in clients] == [0, 0], logs
        assert all("played 3 games" in log for log in logs)
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/games") as reply:
            games = json.loads(reply.read())
        assert len(games) == 3 and {(g["blind"], g["sighted"]) for g in games} == {("alpha", "beta")}
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/games/{games[0]['id']}") as reply:
            assert json.loads(reply.read())["blind"] == "alpha"
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)
    assert server.returncode == 0
    replay = rbt("replay", "ladder.sqlite", "--game", str(games[0]["id"]), cwd=tmp_path)
    assert replay.stdout.strip()


@pytest.mark.slow  # 1.4 s: a server and a client
def test_a_bad_token_ends_the_client_with_one_line(tmp_path):
    _token(tmp_path, "alpha")
    server = subprocess.Popen([*RBT, "serve", "--db", "ladder.sqlite", "--port", "0"], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)
    try:
        port = serving_port(server)  # the http:// address of the pages, as rbt serve prints it, is taken too
        proc = rbt("connect", "random", "--server", f"http://127.0.0.1:{port}/", "--token", "wrong", "--games", "1",
                   cwd=tmp_path, check=False, timeout=60)
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)
    assert proc.returncode == 2 and "the server refused the bot" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _serving(tmp_path, port):
    server = subprocess.Popen([*RBT, "serve", "--db", "ladder.sqlite", "--port", str(port)], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)
    assert serving_port(server) == port
    return server


@pytest.mark.slow  # a server killed and started again, and the clients' backoff (seconds)
def test_a_killed_server_loses_no_stored_game_records_the_live_one_as_aborted_and_clients_go_on(tmp_path):
    import sqlite3

    from websockets.sync.client import connect

    alpha, beta = _token(tmp_path, "alpha"), _token(tmp_path, "beta")
    port = _free_port()
    url = f"ws://127.0.0.1:{port}"
    server = _serving(tmp_path, port)
    sighted = subprocess.Popen([*RBT, "connect", "random", "--server", url, "--token", beta, "--seats", "sighted",
                                "--games", "2"], cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    try:
        with connect(f"{url}/bot") as ws:  # alpha joins and then never moves: its game stays live
            ws.send(json.dumps({"op": "auth", "token": alpha}))
            ws.recv()
            ws.send(json.dumps({"op": "join", "seats": ["blind"]}))
            while json.loads(ws.recv())["op"] != "turn":
                pass
            server.kill()  # SIGKILL, mid-game
            server.wait(timeout=30)
        server = _serving(tmp_path, port)  # the same store and port: the client finds it again
        blind = subprocess.Popen([*RBT, "connect", "qmix", "--server", url, "--token", alpha, "--games", "2"],
                                 cwd=tmp_path, stderr=subprocess.PIPE, text=True)
        logs = [p.communicate(timeout=120)[1] for p in (sighted, blind)]
        assert [sighted.returncode, blind.returncode] == [0, 0], logs
        assert "connection lost" in logs[0] and "played 2 games" in logs[0]
    finally:
        for p in (server, sighted):
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                p.communicate(timeout=30)
    db = sqlite3.connect(tmp_path / "ladder.sqlite")
    aborted = db.execute("SELECT blind, sighted, reason FROM arena_aborted").fetchall()
    games = db.execute("SELECT id, blind, sighted, reason FROM games ORDER BY id").fetchall()
    assert aborted == [("alpha", "beta", "the server stopped during the game")]
    assert len(games) == 2 and all(g[1:3] == ("alpha", "beta") and g[3] for g in games)
    assert db.execute("SELECT count(*) FROM arena_live").fetchone()[0] == 0


def _serve(tmp_path, *options):
    """``rbt serve`` on a free port, with ``options``: the process and its port (once it listens)."""
    server = subprocess.Popen([*RBT, "serve", "--db", "ladder.sqlite", "--port", "0", *options], cwd=tmp_path,
                              stderr=subprocess.PIPE, text=True)
    return server, serving_port(server)


def _node_websocket() -> list[str] | None:
    """The node command that has a WebSocket client (Node 22+, or 20-21 with a flag), or None."""
    import shutil

    node = shutil.which("node")
    if node is None:
        return None
    for command in ([node], [node, "--experimental-websocket"]):
        probe = subprocess.run([*command, "-e", "process.stdout.write(typeof WebSocket)"], capture_output=True,
                               text=True, timeout=30)
        if probe.returncode == 0 and probe.stdout == "function":
            return command
    return None


@pytest.mark.slow  # a server, Node.js and a Python client (5 s)
def test_the_javascript_client_plays_a_python_one(tmp_path):
    """examples/arena_client.js, a bot in another language, plays ``rbt connect random``."""
    node = _node_websocket()
    if node is None:
        pytest.skip("no Node.js with a WebSocket client (Node 22+, or 20+ with --experimental-websocket)")
    from pathlib import Path

    script = Path(__file__).resolve().parent.parent / "examples" / "arena_client.js"
    js, py = _token(tmp_path, "js"), _token(tmp_path, "py")
    server, port = _serve(tmp_path)
    try:
        url = f"ws://127.0.0.1:{port}"
        refused = subprocess.run([*node, str(script), url, "not-a-token"], capture_output=True, text=True, timeout=60)
        assert refused.returncode == 2 and "unauthorized" in refused.stderr
        client = subprocess.Popen([*node, str(script), url, js, "4"], stdout=subprocess.PIPE, text=True)
        python = rbt("connect", "random", "--server", url, "--token", py, "--games", "4", cwd=tmp_path, timeout=120)
        out, _ = client.communicate(timeout=60)
        assert client.returncode == 0 and "played 4 games" in python.stderr
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/games?bot=js") as reply:
            games = json.loads(reply.read())
        assert len(games) == 4
        results = {"win": 1, "draw": 0, "loss": -1}
        told = {int(line.split()[1].rstrip(":")): results[line.split()[2]] for line in out.splitlines()}
        assert told == {g["id"]: g["blind_return"] if g["blind"] == "js" else -g["blind_return"] for g in games}
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)


@pytest.mark.slow  # a server, a killed client, the grace (5 s)
def test_a_client_killed_mid_game_forfeits_it_after_the_grace(tmp_path):
    """SIGKILL an ``rbt connect`` process while its game waits for the opponent: once its turn
    comes and the grace is over, it forfeits, and the game is stored so."""
    from websockets.sync.client import connect

    alpha, beta = _token(tmp_path, "alpha"), _token(tmp_path, "beta")
    server, port = _serve(tmp_path, "--grace", "1")
    try:
        url = f"ws://127.0.0.1:{port}"
        with connect(f"{url}/bot") as ws:  # beta, the sighted seat, played by the test
            ws.send(json.dumps({"op": "auth", "token": beta}))
            assert json.loads(ws.recv())["op"] == "welcome"
            ws.send(json.dumps({"op": "join", "seats": ["sighted"]}))
            victim = subprocess.Popen([*RBT, "connect", "random", "--server", url, "--token", alpha, "--seats",
                                       "blind"], cwd=tmp_path, stderr=subprocess.DEVNULL)
            msg = json.loads(ws.recv(timeout=60))
            while msg["op"] != "turn":  # start, then the turn after alpha's first move: alpha is in the game
                msg = json.loads(ws.recv(timeout=60))
            victim.kill()
            victim.wait(timeout=30)
            ws.send(json.dumps({"op": "move", "game": msg["game"], "ply": msg["ply"], "cell": msg["allowed"][0]}))
            over = json.loads(ws.recv(timeout=30))
            while over["op"] != "over":
                over = json.loads(ws.recv(timeout=30))
        assert (over["result"], over["reason"], over["error"]) == ("win", "forfeit", "blind bot disconnected")
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/games/{over['game']}") as reply:
            stored = json.loads(reply.read())
        assert (stored["reason"], stored["winner"], len(stored["moves"])) == ("forfeit", "sighted", 2)
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)


CRASHING = '''import os
from bots import Bot


class CrashBot(Bot):
    seats = ("blind", "sighted")

    def act(self, observation, info):
        os._exit(3)  # the bot's process dies at its first move
'''


@pytest.mark.slow  # a server and two clients, one a bot process that dies (6 s)
def test_a_bot_whose_process_dies_resigns_the_game_and_plays_the_next(tmp_path):
    """A bot given by file runs in a process of its own, as in tournaments: when it dies, the
    client resigns that game at once (not on the clock), starts it again for the next game, and
    exits 0 after its games."""
    (tmp_path / "crash.py").write_text(CRASHING)
    alpha, beta = _token(tmp_path, "alpha"), _token(tmp_path, "beta")
    server, port = _serve(tmp_path)
    try:
        url = f"ws://127.0.0.1:{port}"
        crashing = subprocess.Popen([*RBT, "connect", "crash.py", "--server", url, "--token", alpha, "--games", "2"],
                                    cwd=tmp_path, stderr=subprocess.PIPE, text=True)
        rbt("connect", "random", "--server", url, "--token", beta, "--games", "2", cwd=tmp_path, timeout=60)
        log = crashing.communicate(timeout=60)[1]
        assert crashing.returncode == 0 and log.count("resigning") == 2 and "played 2 games" in log, log
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/games") as reply:
            games = json.loads(reply.read())
        for g in games:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/games/{g['id']}") as reply:
                stored = json.loads(reply.read())
            seat = "blind" if g["blind"] == "alpha" else "sighted"
            assert stored["reason"] == "forfeit" and stored["winner"] != seat
            assert stored["error"].startswith(f"{seat} bot resigned: BotCrashed: the bot process exited with status 3")
    finally:
        server.send_signal(signal.SIGINT)
        server.communicate(timeout=30)


def _listing(path):
    return sorted(p.name for p in path.iterdir())


@pytest.mark.slow  # 1.4 s: four server starts
def test_serve_refuses_a_store_a_port_or_a_port_in_use_in_one_line_and_writes_nothing(tmp_path):
    import socket

    (tmp_path / "notes.txt").write_text("my notes\n")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        in_use = taken.getsockname()[1]
        for args, message in ((["--db", "notes.txt", "--port", "0"], "notes.txt is not an RBT Arena store"),
                              (["--port", "99999"], "argument --port: a port is 0 to 65535"),
                              (["--port", str(in_use)], f"cannot listen on 127.0.0.1:{in_use}: Address already in use"),
                              (["--host", "no.such.host.invalid", "--port", "0"], "cannot listen on no.such.host")):
            proc = rbt("serve", *args, cwd=tmp_path, check=False, timeout=60)
            assert proc.returncode == 2 and message in proc.stderr, (args, proc.stderr)
            assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
            assert _listing(tmp_path) == ["notes.txt"]
    assert (tmp_path / "notes.txt").read_text() == "my notes\n"


@pytest.mark.slow  # 2 s: six client starts
def test_connect_refuses_a_bad_url_or_bot_before_connecting(tmp_path):
    for args, message in ((["random", "--server", "127.0.0.1:8000"], "--server must look like ws://HOST:PORT"),
                          (["random", "--server", "ftp://127.0.0.1:8000"], "--server must look like ws://HOST:PORT"),
                          (["random", "--server", "ws://127.0.0.1:80000"], "Port out of range"),
                          (["nobody", "--server", "ws://127.0.0.1:1"], "unknown bot 'nobody'"),
                          (["gone.py", "--server", "ws://127.0.0.1:1"], "bot file not found: 'gone.py'"),
                          (["qmix", "--seats", "sighted", "--server", "ws://127.0.0.1:1"], "cannot sit sighted")):
        proc = rbt("connect", *args, "--token", "t", cwd=tmp_path, check=False, timeout=60)  # port 1: none listens
        assert proc.returncode == 2 and message in proc.stderr, (args, proc.stderr)
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


@pytest.mark.slow  # 1.4 s: it waits a retry
def test_connect_says_each_retry_and_its_wait(tmp_path):
    import socket

    with socket.socket() as bound:  # bound but not listening: every connection is refused
        bound.bind(("127.0.0.1", 0))
        port = bound.getsockname()[1]
        client = subprocess.Popen([*RBT, "connect", "random", "--server", f"http://127.0.0.1:{port}", "--token", "t"],
                                  cwd=tmp_path, stderr=subprocess.PIPE, text=True)
        try:
            assert client.stderr is not None
            lines = [client.stderr.readline() for _ in range(2)]
        finally:
            client.kill()
            client.wait(timeout=30)
    assert lines[0].startswith(f"cannot reach ws://127.0.0.1:{port} (ConnectionRefusedError")
    assert lines[0].rstrip().endswith("trying again in 1 s (attempt 1)")
    assert lines[1].rstrip().endswith("trying again in 2 s (attempt 2)")
