"""The arena's server under load: many bots at once, every game stored once, and the latency
the server adds to a move.

    python benchmarks/server_load.py [--clients 50] [--games 2000] [--concurrency 25]

The server (``rbt serve``) runs in a process of its own; ``--clients`` bots, each a thread of
this process with the ``websockets`` library's
blocking client, join both seats and play random allowed moves until ``--games`` games are over,
then leave (finishing the game they are in). Printed: games/s, the stored games (each once:
distinct ids and distinct (blind, sighted, index) keys, equal to the games the bots saw end),
and the median and 99th percentile of the time the server took over each move, from the frame's
arrival to the next frames sent, as the server reports it (``/api/arena``; the target is a p99
of at most 20 ms).
"""

from __future__ import annotations

import argparse
import json
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np


def load(clients: int = 50, games: int = 2000, concurrency: int = 25, db: Path | None = None,
         timeout: float = 300.0) -> dict[str, Any]:
    from websockets.sync.client import connect

    from rbt_arena.rules.game import Game
    from tournaments.cli.server import STARTED
    from tournaments.server.accounts import add_bot
    from tournaments.server.protocol import MAX_FRAME
    from tournaments.storage.store import Store, store_identity

    db = db or Path(tempfile.mkdtemp()) / "load.sqlite"
    store = Store.open(db, store_identity(Game((2, 2)), 0, 30.0))
    tokens = [add_bot(store.conn, f"bot{i:03d}") for i in range(clients)]
    probe_token = add_bot(store.conn, "probe")
    store.close()
    # The server in its own process (as it runs), so the bots' threads here do not slow it.
    server = subprocess.Popen([sys.executable, "-m", "tournaments.cli", "serve", "--db", str(db), "--port", "0",
                               "--move-timeout", "30", "--concurrency", str(concurrency)],
                              stderr=subprocess.PIPE, text=True)
    assert server.stderr is not None
    port = None
    for line in server.stderr:  # the start line gives the port; uvicorn's next line, that it serves
        found = STARTED.search(line)
        port = int(found.group(1)) if found else port
        if "Application startup complete" in line:
            break
    if port is None:
        raise RuntimeError(f"rbt serve did not start: exit status {server.wait()}")
    threading.Thread(target=server.stderr.read, daemon=True).start()  # drain its log

    lock, over, enough = threading.Lock(), [0], threading.Event()
    failures: list[str] = []

    def bot(token: str, seed: int) -> None:
        rng = np.random.default_rng(seed)
        try:
            with connect(f"ws://127.0.0.1:{port}/bot", max_size=MAX_FRAME, open_timeout=60) as ws:
                ws.send(json.dumps({"op": "auth", "token": token}))
                ws.recv()
                ws.send(json.dumps({"op": "join", "seats": ["blind", "sighted"]}))
                leaving = left = playing = owed = False
                deadline = time.monotonic() + timeout
                while not (left and not playing and not owed):
                    if time.monotonic() > deadline:  # a bot that waits for ever is a failure, not a hang
                        failures.append(f"stuck: leaving={leaving} left={left} playing={playing} owed={owed}")
                        return
                    if enough.is_set() and not leaving:
                        ws.send(json.dumps({"op": "leave"}))
                        leaving = True
                    try:
                        msg = json.loads(ws.recv(timeout=0.2))
                    except TimeoutError:
                        continue
                    if msg["op"] == "start":
                        playing, owed = True, False
                    elif msg["op"] == "turn":
                        ws.send(json.dumps({"op": "move", "game": msg["game"], "ply": msg["ply"],
                                            "cell": int(rng.choice(msg["allowed"]))}))
                    elif msg["op"] == "over":
                        playing = False
                        with lock:
                            over[0] += 1
                            if over[0] >= 2 * games:
                                enough.set()
                    elif msg["op"] == "left":
                        left = True
                        owed = msg["playing"] and not playing  # its start frame is on the way
                    elif msg["op"] == "error":
                        failures.append(str(msg))
        except Exception as exc:  # a bot that failed is reported, not hidden
            failures.append(f"{type(exc).__name__}: {exc}")

    # The probe: a process of its own that pings the server throughout (its round trips are what a
    # bot on the same machine waits for, the server's queue included).
    probe = subprocess.Popen([sys.executable, __file__, "--probe", f"ws://127.0.0.1:{port}", probe_token],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert probe.stdout is not None and probe.stdin is not None
    assert probe.stdout.readline().strip() == "pinging"
    start = time.perf_counter()
    bots = [threading.Thread(target=bot, args=(t, i)) for i, t in enumerate(tokens)]
    for b in bots:
        b.start()
    for b in bots:
        b.join()
    seconds = time.perf_counter() - start
    rtt = json.loads(probe.communicate("", timeout=60)[0])  # closing its stdin stops it
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/arena") as reply:
        arena = json.loads(reply.read())
    server.send_signal(signal.SIGINT)
    server.wait(timeout=30)
    conn = sqlite3.connect(db)
    stored = conn.execute("SELECT count(*), count(DISTINCT id), count(DISTINCT blind || ' ' || sighted || ' ' || "
                          "game_index) FROM games").fetchone()
    conn.close()
    latency = arena["latency_ms"] or {"p50": float("nan"), "p99": float("nan")}
    return {"clients": clients, "seconds": seconds, "ended": over[0] / 2, "stored": stored[0],
            "distinct_ids": stored[1], "distinct_keys": stored[2], "failures": failures,
            "p50_ms": latency["p50"], "p99_ms": latency["p99"], "moves": arena["moves"], "dropped": arena["dropped"],
            "rtt": rtt}


def probe(url: str, token: str) -> None:
    """Ping ``url`` every 25 ms (below the rate limit): 80 times on the idle server (the baseline),
    then, after printing ``pinging``, until stdin closes; print both phases' round trips (the
    median and 99th percentile, ms) as JSON."""
    from websockets.sync.client import connect

    stop = threading.Event()
    phases: dict[str, list[float]] = {"idle": [], "load": []}

    def stats(times: list[float]) -> dict[str, float]:
        times = sorted(times)
        return {"pings": len(times), "p50": 1000 * times[len(times) // 2],
                "p99": 1000 * times[int(0.99 * (len(times) - 1))]}

    with connect(f"{url}/bot") as ws:
        ws.send(json.dumps({"op": "auth", "token": token}))
        ws.recv()
        def wait_for_stdin() -> None:
            sys.stdin.read()
            stop.set()

        for phase in ("idle", "load"):
            if phase == "load":
                threading.Thread(target=wait_for_stdin, daemon=True).start()
                print("pinging", flush=True)
            while not stop.wait(0.025) and (phase == "load" or len(phases["idle"]) < 80):
                sent = time.perf_counter()
                ws.send('{"op": "ping"}')
                ws.recv()
                phases[phase].append(time.perf_counter() - sent)
    print(json.dumps({phase: stats(times) for phase, times in phases.items()}))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=50)
    parser.add_argument("--games", type=int, default=2000)
    parser.add_argument("--concurrency", type=int, default=25)
    parser.add_argument("--probe", nargs=2, metavar=("URL", "TOKEN"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.probe:
        return probe(*args.probe)
    r = load(args.clients, args.games, args.concurrency)
    rate = r["ended"] / r["seconds"]
    print(f"{r['clients']} bots, {r['ended']:.0f} games in {r['seconds']:.1f} s ({rate:,.0f} games/s)")
    print(f"stored {r['stored']} games: {r['distinct_ids']} distinct ids, {r['distinct_keys']} distinct keys; "
          f"failures: {len(r['failures'])}")
    print(f"server latency per move over {r['moves']:,} moves: p50 {r['p50_ms']:.2f} ms, p99 {r['p99_ms']:.2f} ms "
          "(target: p99 at most 20 ms)")
    idle, busy = r["rtt"]["idle"], r["rtt"]["load"]
    print(f"a ping's round trip from a process of its own: idle server p50 {idle['p50']:.2f} ms, p99 "
          f"{idle['p99']:.2f} ms; under the load p50 {busy['p50']:.2f} ms, p99 {busy['p99']:.2f} ms "
          f"(x{busy['p50'] / idle['p50']:.1f}, x{busy['p99'] / idle['p99']:.1f}; {busy['pings']} pings)")


if __name__ == "__main__":
    main()
