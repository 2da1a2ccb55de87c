"""Watching and playing: rbt replay, rbt playback, rbt play (through a pseudo-terminal)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pexpect
import pytest

from rbt_arena.belief.exact import posterior
from tests.helpers import RBT, rbt, rbt_here, rbt_quiet
from tournaments.reports.replay import plies, text
from tournaments.storage.history import GameHistory, read
from tournaments.storage.store import Store

BOTS = "random,minimax,qmix,maxbelief:ties=sample,optimal"


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    here = tmp_path_factory.mktemp("store")
    rbt_quiet("tournament", "--bots", BOTS, "--games", "8", "--window", "2x2", "--db", "t.sqlite", "--out", "out",
              "--jobs", "2", cwd=here)
    return here / "t.sqlite"


def all_games(store: Path) -> list[dict]:
    s = Store.read(store)
    try:
        return s.games()
    finally:
        s.close()


def test_the_belief_at_every_ply_holds_the_true_board_and_is_the_exact_posterior(store):
    checked = 0
    for g in all_games(store):
        history = read(store, game_id=g["id"])
        moves, windows = [], []
        for ply in plies(history):
            if ply.belief:
                if moves:  # posterior takes the windows after each reply (the first shows an empty board)
                    windows.append((list(ply.window), ply.contents))
                exact = posterior(moves, windows)
                assert ply.board in ply.belief
                assert ply.belief.keys() == exact.keys()
                assert all(abs(ply.belief[b] - exact[b]) < 1e-12 for b in exact)
                moves.append(ply.move)
                checked += 1
    assert checked > 300


def test_replay_text_json_and_png(store, tmp_path, monkeypatch, capsys):
    def replay(*args: str) -> str:
        code, out, err = rbt_here("replay", *args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
        assert code == 0, err
        return out

    out = replay(str(store), "--pairing", "qmix,random", "--index", "2")
    assert "ply 1: blind (X), window at" in out and "belief:" in out and "Q-mixture" in out
    data = json.loads(replay(str(store), "--pairing", "qmix,random", "--index", "2", "--json"))
    assert data["format"] == "rbt-arena-game" and data["blind"] == "qmix" and data["index"] == 2
    (tmp_path / "g.json").write_text(json.dumps(data))
    assert replay("g.json") == out  # the file form replays the same
    assert GameHistory.from_dict(data).to_dict() == data
    replay("g.json", "--png", "b.png")
    assert (tmp_path / "b.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_replay_sees_the_games_of_a_store_another_process_is_writing(store, tmp_path, monkeypatch, capsys):
    """A live server's store: its latest games are in the -wal of a connection still open."""
    import shutil
    import sqlite3

    live = tmp_path / "live.sqlite"
    shutil.copy(store, live)
    writer = sqlite3.connect(live, isolation_level=None)
    try:
        writer.execute("PRAGMA journal_mode=WAL")
        writer.execute("PRAGMA wal_autocheckpoint=0")  # the new game stays in the -wal, as a server's does
        columns = "blind, sighted, game_index, seed, moves, windows, reason, winner, blind_return, error, duration"
        writer.execute(f"INSERT INTO games ({columns}) SELECT {columns.replace('game_index', 'game_index + 1000')} "
                       "FROM games WHERE id = 1")
        new_id = writer.execute("SELECT max(id) FROM games").fetchone()[0]
        main_file = live.read_bytes()
        code, out, err = rbt_here("replay", str(live), "--game", str(new_id), cwd=tmp_path, monkeypatch=monkeypatch,
                                  capsys=capsys)
        assert code == 0, err
        assert rbt_here("replay", str(live), "--game", "1", cwd=tmp_path, monkeypatch=monkeypatch,
                        capsys=capsys)[1].split("\n", 1)[1] == out.split("\n", 1)[1]  # the same game below its header
        assert live.read_bytes() == main_file  # read only
    finally:
        writer.close()


@pytest.mark.slow
def test_playback_with_the_bot_that_played_finds_no_difference(store, tmp_path, monkeypatch, capsys):
    for g in all_games(store):
        for seat, spec in (("blind", g["blind"]), ("sighted", g["sighted"])):
            code, out, err = rbt_here("playback", str(store), "--game", str(g["id"]), "--bot", spec, "--seat", seat,
                                      cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
            assert code == 0 and "no ply differs" in out, (g, seat, out, err)


@pytest.mark.slow  # 0.8 s
def test_playback_of_a_paired_store_uses_its_streams(tmp_path, monkeypatch, capsys):
    rbt_quiet("sprt", "maxbelief:ties=sample", "maxbelief", "--max-pairs", "64", "--db", "s.sqlite", cwd=tmp_path)
    for game_id in range(1, 40):
        history = read(tmp_path / "s.sqlite", game_id=game_id)
        code, out, _ = rbt_here("playback", "s.sqlite", "--game", str(game_id), "--bot", history.blind,
                                cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
        assert code == 0, out


def test_playback_reports_where_a_changed_bot_plays_otherwise(store, tmp_path, monkeypatch, capsys):
    (tmp_path / "changed.py").write_text(
        "from bots.builtin.simple import MinimaxBot\n\n"
        "class Changed(MinimaxBot):\n"
        "    def act(self, observation, info):\n"
        "        cell = super().act(observation, info)\n"
        "        return cell if len(self.history) < 4 else (cell + 1) % 9  # from its second move on\n")
    game = next(g for g in all_games(store) if g["blind"] == "minimax" and len(g["moves"]) >= 5)
    code, out, _ = rbt_here("playback", str(store), "--game", str(game["id"]), "--bot", "changed.py",
                            cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 1 and "ply(s) differ" in out
    first = out.splitlines()[1]
    assert first.startswith("  ply 3: recorded ")  # the blind seat's second move


def test_a_belief_bot_played_back_on_another_bot_s_game_follows_the_recorded_moves(store, tmp_path, monkeypatch,
                                                                                    capsys):
    """Its answers differ from the first ply on, but its belief is of the moves that were played:
    no later ply raises (it used to believe its own answers, and found the windows impossible)."""
    games = [g for g in all_games(store) if g["blind"] == "random" and len(g["moves"]) >= 7][:6]
    for g in games:
        code, out, _ = rbt_here("playback", str(store), "--game", str(g["id"]), "--bot", "qmix",
                                cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
        assert code in (0, 1) and "raises" not in out, out


def test_playback_under_chosen_sensing_compares_the_windows_too(tmp_path, monkeypatch, capsys):
    (tmp_path / "looks.py").write_text(
        "from bots.builtin.simple import RandomBot\n\n"
        "class Looks(RandomBot):\n"
        "    def sense(self, observation, info):\n"
        "        return 0  # always the top-left window\n")
    rbt_quiet("tournament", "--bots", "random", "--games", "4", "--sensing", "chosen", "--db", "c.sqlite",
              "--out", "out", cwd=tmp_path)
    code, out, _ = rbt_here("playback", "c.sqlite", "--game", "1", "--bot", "random", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and "no ply differs" in out
    code, out, _ = rbt_here("playback", "c.sqlite", "--game", "1", "--bot", "looks.py", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    history = read(tmp_path / "c.sqlite", game_id=1)
    expected = sum(w != [0, 1, 3, 4] for w in history.windows)  # every window is the blind seat's
    assert out.count("recorded window placement") == expected and (code == 1) == (expected > 0)


@pytest.mark.parametrize("args, message", [
    (["replay", "STORE", "--game", "100000"], "has no game id 100000"),
    (["replay", "STORE"], "name a game"),
    (["replay", "NOTSTORE", "--game", "1"], "not an RBT Arena store"),
    (["replay", "missing.sqlite", "--game", "1"], "no such store"),
    (["playback", "STORE", "--game", "1", "--bot", "qmix", "--seat", "sighted"], "cannot sit sighted"),
    (["playback", "STORE", "--game", "1", "--bot", "nobody"], "unknown bot 'nobody'"),
    (["replay", "STORE", "--game", "1", "--png", "x.png", "--ply", "2"], "not a blind ply"),
    (["replay", "BADJSON"], "not an RBT Arena game history"),
])
def test_bad_replay_input_is_one_line_and_never_writes_the_store(store, tmp_path, monkeypatch, capsys, args, message):
    (tmp_path / "not.sqlite").write_text("hello")
    (tmp_path / "bad.json").write_text('{"format": "something else"}')
    before = store.read_bytes()
    names = {"STORE": str(store), "NOTSTORE": "not.sqlite", "BADJSON": "bad.json"}
    code, _, err = rbt_here(*[names.get(a, a) for a in args], cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert store.read_bytes() == before
    assert not Path(f"{store}-wal").exists() and not Path(f"{store}-shm").exists()


def spawn(*args, cwd) -> pexpect.spawn:
    return pexpect.spawn(RBT[0], [*RBT[1:], *args], cwd=str(cwd), encoding="utf-8", timeout=60)


@pytest.mark.slow  # 0.8 s: a terminal session
def test_a_person_plays_with_bad_input_and_the_game_is_stored(tmp_path):
    child = spawn("play", "--seat", "blind", "--vs", "random", "--db", "h.sqlite", "--seed", "3", cwd=tmp_path)
    child.expect("your move")
    child.sendline("hello")
    child.expect("not a cell: 'hello'; type 0-8 or row,col")
    child.sendline("3,3")
    child.expect("no row,col 3,3 on the 3x3 board")
    for cell in ["1,1", "0", "8", "2", "6", "1", "3", "5", "7"]:
        if child.expect(["your move", "result: "]) == 1:
            break
        child.sendline(cell)
    else:
        child.expect("result: ")
    child.expect("stored in h.sqlite as game 1")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
    history = read(tmp_path / "h.sqlite", game_id=1)
    assert history.blind == "human" and history.sighted == "random" and history.moves[0] == 4


@pytest.mark.parametrize("quit_with", ["q", pytest.param("EOF", marks=pytest.mark.slow)])
def test_a_person_can_quit_cleanly(tmp_path, quit_with):
    child = spawn("play", "--seat", "sighted", "--vs", "qmix", "--db", "h.sqlite", cwd=tmp_path)
    child.expect("qmix played")
    child.expect("your move")
    if quit_with == "q":
        child.sendline("q")
    else:
        child.sendeof()
    child.expect("game abandoned")
    child.expect(pexpect.EOF)
    child.close()
    assert child.exitstatus == 0
    s = Store.read(tmp_path / "h.sqlite")
    assert s.count() == 0  # nothing stored
    s.close()


def test_rbt_play_refuses_a_bot_that_cannot_sit_the_other_seat(tmp_path):
    proc = rbt("play", "--seat", "blind", "--vs", "qmix", cwd=tmp_path, check=False)
    assert proc.returncode == 2 and "cannot sit sighted" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("board", ["4x4", "6x5", "8x8"])
def test_a_replay_s_column_labels_start_where_their_grids_do(tmp_path, board):
    from rbt_arena.rules.game import Game
    from tests.helpers import run_here

    run_here(tmp_path, "big", bots=["random"], game=Game.make("2x2", board=board), games=1, jobs=1)
    lines = text(read(tmp_path / "big.sqlite", game_id=1)).splitlines()
    header = next(i for i, line in enumerate(lines) if line.lstrip().startswith("board"))
    grid = lines[header + 1]
    starts = [2] + [m.end() for m in re.finditer("   ", grid)]
    assert [lines[header].index(label) for label in ("board", "window", "knows")] == starts[:3]
