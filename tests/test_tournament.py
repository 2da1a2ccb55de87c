"""The tournament manager end to end: resume, kill -9, determinism, faults, user errors."""

from __future__ import annotations

import json
import multiprocessing
import os
import re
import signal
import sqlite3
import subprocess
from operator import attrgetter
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from rbt_arena.rules.game import Game
from tests.helpers import (
    RBT,
    ROOT,
    clean_run,
    count_games,
    rbt,
    rbt_here,
    rbt_quiet,
    run_here,
    start_gated,
    tables_of,
)
from tournaments.running.schedule import game_seed, pairings
from tournaments.statistics.stats import fit_elo, mean_ci, wilson


def small_config(tmp_path: Path, **extra) -> Path:
    body = {"bots": '["qmix", "random", "minimax"]', "window": '"2x2"', "games": "10", "seed": "7", **extra}
    path = tmp_path / "small.toml"
    path.write_text("".join(f"{k} = {v}\n" for k, v in body.items()))
    return path


def test_rerun_plays_nothing_and_prints_the_same_tables(tmp_path):
    cfg = small_config(tmp_path)
    _, first_out, first_err = rbt_quiet("tournament", str(cfg), "--jobs", "2", cwd=tmp_path)
    assert "60 to play" in first_err
    _, second_out, second_err = rbt_quiet("tournament", str(cfg), "--jobs", "2", cwd=tmp_path)
    assert "60 of 60 games stored, 0 to play" in second_err
    assert "played" not in second_err
    assert first_out == second_out
    assert "Crosstable" in first_out and "Standings" in first_out
    out = tmp_path / "results" / "small"
    readme = (ROOT / "README.md").read_text()
    listed = re.search(r"writes `results/default/` \(([^)]*)\)", readme.replace("\n", " ")).group(1)
    names = re.findall(r"`([^`]+)`", listed)  # the files the Quick start says a tournament writes
    assert {"results.json", "report.html", "crosstable.png"} <= set(names)
    assert sorted(p.name for p in out.iterdir() if p.is_file()) == sorted(names)
    for name in names:
        assert (out / name).stat().st_size > 0
    results = json.loads((out / "results.json").read_text())
    assert {(p["blind"], p["sighted"]) for p in results["pairings"]} == {
        (b, s) for b in ("qmix", "random", "minimax") for s in ("random", "minimax")}
    for p in results["pairings"]:
        assert p["games"] == 10 == p["blind_wins"] + p["draws"] + p["sighted_wins"]
    keys = {"bot", "games", "wins", "draws", "losses", "win_rate", "win_rate_ci95", "score", "elo", "elo_se"}
    assert all(keys <= set(s) for s in results["standings"])


def test_same_results_with_one_or_two_jobs(tmp_path):
    one = run_here(tmp_path, "one", games=30, seed=7, jobs=1)
    two = run_here(tmp_path, "two", games=30, seed=7, jobs=2)
    assert tables_of(one) == tables_of(two) and one.played == two.played == 180
    def rows(db):
        return sqlite3.connect(tmp_path / db).execute(
            "SELECT blind, sighted, game_index, seed, moves, windows, reason, winner FROM games ORDER BY 1, 2, 3"
        ).fetchall()
    assert rows("one.sqlite") == rows("two.sqlite")


@pytest.mark.slow
@pytest.mark.parametrize("after", [1, 300, 1500])
def test_kill_minus_nine_then_resume_gives_the_uninterrupted_result(tmp_path, after):
    proc, group = start_gated(tmp_path, after, "killed")
    os.killpg(group, signal.SIGKILL)  # the tournament and its workers, mid-game
    proc.wait()
    stored = count_games(tmp_path / "killed.sqlite")
    assert stored < 1600
    rbt("tournament", "--bots", "gate.py,random", "--games", "400", "--seed", "7", "--jobs", "2",
        "--db", "killed.sqlite", "--out", "killed", cwd=tmp_path)
    assert (tmp_path / "killed/results.json").read_text() == clean_run(tmp_path)
    conn = sqlite3.connect(tmp_path / "killed.sqlite")
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert conn.execute("SELECT count(*), count(DISTINCT blind || '|' || sighted || '|' || game_index) FROM games"
                        ).fetchone() == (1600, 1600)


@pytest.mark.slow
def test_ctrl_c_stops_the_workers_says_so_and_resume_gives_the_uninterrupted_result(tmp_path):
    proc, group = start_gated(tmp_path, 200, "stopped")
    os.killpg(group, signal.SIGINT)  # Ctrl-C reaches the whole foreground process group
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "rbt tournament: interrupted" in err
    assert "Traceback" not in err
    with pytest.raises(ProcessLookupError):  # the tournament waited for its workers: none is left
        os.killpg(group, 0)
    assert count_games(tmp_path / "stopped.sqlite") < 1600
    rbt("tournament", "--bots", "gate.py,random", "--games", "400", "--seed", "7", "--jobs", "2",
        "--db", "stopped.sqlite", "--out", "stopped", cwd=tmp_path)
    assert (tmp_path / "stopped/results.json").read_text() == clean_run(tmp_path)


FAULTY = '''
import os, time
from bots import Bot

class Raises(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        raise RuntimeError("deliberate failure")

class FortyTwo(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        return 42

class Letter(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        return "a"

class Sleeper(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        time.sleep(3)
        return 0

class Crasher(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        os._exit(3)
'''


@pytest.mark.slow  # 5 s of isolated processes; the quick tier has tests/test_bots.py's faulty bots
def test_faulty_bots_forfeit_and_the_rest_finish(tmp_path):
    (tmp_path / "faulty.py").write_text(FAULTY)
    specs = [f"faulty.py:{c}" for c in ("Raises", "FortyTwo", "Letter", "Sleeper", "Crasher")] + ["qmix", "random"]
    proc = rbt("tournament", "--bots", ",".join(specs), "--games", "2", "--move-timeout", "0.3", "--jobs", "2",
               "--out", "out", cwd=tmp_path, timeout=300)
    results = json.loads((tmp_path / "out/results.json").read_text())
    by_pair = {(p["blind"], p["sighted"]): p for p in results["pairings"]}
    for spec in specs[:5]:
        p = by_pair[(spec, "random")]
        assert p["games"] == 2 and p["forfeits"] == 2 and p["sighted_wins"] == 2, p
    assert by_pair[("qmix", "random")]["forfeits"] == 0 and by_pair[("qmix", "random")]["games"] == 2
    errors = dict(sqlite3.connect(tmp_path / "results/timeout0.3.sqlite").execute(  # named for its timeout
        "SELECT blind, error FROM games WHERE sighted = 'random' AND game_index = 0"))
    assert "RuntimeError: deliberate failure" in errors["faulty.py:Raises"]
    assert "got 42" in errors["faulty.py:FortyTwo"]
    assert "'a'" in errors["faulty.py:Letter"]
    assert "time limit of 0.3 s" in errors["faulty.py:Sleeper"]
    assert "exited with status 3" in errors["faulty.py:Crasher"]  # isolated: its own process died
    assert errors["qmix"] is None
    assert "Traceback" not in proc.stderr


def _pending(counts: dict) -> tuple[list, dict]:
    """Games of each pairing (seed = index), and the same as plain task lists to compare with."""
    from tournaments.running.schedule import Games, GameTask

    pending = [Games(b, s, [range(n)], seed_of=lambda i: i) for (b, s), n in counts.items()]
    return pending, {(b, s): [GameTask(b, s, i, i) for i in range(n)] for (b, s), n in counts.items()}


def test_workers_keep_to_a_pairing_then_its_cache_group_then_take_what_nobody_plays():
    from tournaments.running.runner import _Work

    pending, games = _pending({("a1", "x"): 4, ("b", "x"): 2, ("a2", "x"): 3, ("a1", "y"): 2, ("c", "x"): 1})
    work = _Work(pending, size=1, groups={"a1": "A", "a2": "A"})  # a1 and a2 share their caches
    one, two = ("a1", "x"), ("b", "x")
    assert work.take(None, set()) == games[one][:1]  # the group with the most games, from its front
    assert work.take(None, {one}) == games[two][:1]  # a group nobody plays
    assert work.take(two, {one}) == games[two][1:]  # keeps to its pairing
    assert work.take(two, {one}) == games["c", "x"]  # then another group nobody plays
    assert work.take(("c", "x"), {one}) == games["a1", "y"][:1]  # then the far end of the largest group
    for i in (1, 2, 3):
        assert work.take(one, {("a1", "y")}) == [games[one][i]]
    assert work.take(one, {("a1", "y")}) == games["a2", "x"][:1]  # its group's pairing nearest to it
    assert work.take(("a1", "y"), {("a2", "x")}) == games["a1", "y"][1:]
    assert work.take(("a1", "y"), {("a2", "x")}) == games["a2", "x"][2:]  # none free: the back of the largest
    work.put_back(games["c", "x"], alone=True)
    assert work.take(None, {("a2", "x")}) == games["c", "x"]  # a game put back after a crash
    assert work.take(("a2", "x"), set()) == games["a2", "x"][1:2]
    assert work.take(("a2", "x"), set()) is None
    unsent = _Work(_pending({one: 4})[0], size=2)
    chunk = unsent.take(None, set())
    unsent.put_back(chunk)  # its worker had died before it got the chunk
    assert unsent.take(None, set()) == chunk  # back whole, not game by game


def test_bots_that_share_a_belief_tracker_are_one_cache_group(tmp_path, monkeypatch):
    from tournaments.running.runner import _prepare

    monkeypatch.chdir(tmp_path)
    Path("odd.py").write_text("from bots import Bot\n\nclass Odd(Bot):\n"
                              "    def cache_group(self):\n        return []\n")
    specs = {"qmix", "maxbelief:ties=sample", "qmix:opponent_model=minimax", "random", "minimax", "no-such-bot",
             "odd.py:Odd"}
    from tournaments.running.players import Referee

    groups = _prepare(specs, Game(), Referee())
    assert groups["qmix"] == groups["maxbelief:ties=sample"]
    assert groups["odd.py:Odd"] == "odd.py:Odd" and groups["no-such-bot"] == "no-such-bot"  # isolated: its own
    assert len({groups[s] for s in specs}) == 6  # another opponent model is another tracker


def test_chunks_get_smaller_toward_the_end_and_every_game_is_taken_once():
    from tournaments.running.runner import _Work

    pending, games = _pending({("a", "x"): 7000, ("b", "x"): 3000})
    work = _Work(pending, size=2048, workers=2)
    first = work.take(None, set())
    assert first == games["a", "x"][:1250]  # 10,000 games left: a quarter of them per worker
    taken, sizes, current = list(first), [], ("a", "x")
    while (chunk := work.take(current, {("b", "x")} if current == ("a", "x") else set())) is not None:
        taken += chunk
        sizes.append(len(chunk))
        current = chunk[0].blind, chunk[0].sighted
    assert sorted(taken, key=lambda t: (t.blind, t.index)) == games["a", "x"] + games["b", "x"]
    assert max(sizes[-6:]) < 2 * _Work.MIN_CHUNK < max(sizes)  # the last ones are small
    assert min(sizes) >= _Work.MIN_CHUNK  # and no sliver is left at a pairing's end
    alone = _Work(_pending({("a", "x"): 7000})[0], size=2048, workers=1)
    assert alone.take(None, set()) == games["a", "x"][:2048]  # one worker: nothing to balance


@given(st.lists(st.tuples(st.sampled_from("abcd"), st.sampled_from("xyz"), st.integers(1, 80)), min_size=1, max_size=8),
       st.integers(1, 40), st.integers(1, 3), st.dictionaries(st.sampled_from("abcd"), st.sampled_from("GH")),
       st.lists(st.booleans(), max_size=40))
def test_every_game_is_handed_out_until_played_once_whatever_the_workers_do(pairings, size, workers, groups, deaths):
    from tournaments.running.runner import _Work

    pending, games = _pending({(b, s): n for b, s, n in pairings})
    work = _Work(pending, size, workers, groups)
    current, running = [None] * workers, [[] for _ in range(workers)]
    out, played, deaths = set(), [], iter(deaths)  # out: handed out and not lost since
    while True:
        for w in range(workers):
            while len(running[w]) < 2:  # as the runner keeps each worker fed
                chunk = work.take(current[w], {c for i, c in enumerate(current) if i != w})
                if chunk is None:
                    break
                assert chunk and len({(t.blind, t.sighted) for t in chunk}) == 1
                assert len(chunk) <= max(size, 2 * _Work.MIN_CHUNK) and not out & set(chunk)
                out |= set(chunk)
                current[w] = chunk[0].blind, chunk[0].sighted
                running[w].append(chunk)
        if not any(running):
            break
        for w in range(workers):
            if running[w] and next(deaths, False):  # the worker dies: its games go back, one by one
                for chunk in running[w]:
                    for task in reversed(chunk):
                        out.discard(task)
                        work.put_back([task], alone=True)
                running[w] = []
            elif running[w]:
                played += running[w].pop(0)
    key = attrgetter("blind", "sighted", "index")
    assert sorted(played, key=key) == sorted((t for ts in games.values() for t in ts), key=key)


def test_workers_play_chunks_as_they_play_single_games(tmp_path, monkeypatch):
    """A chunk mixes fast pairings (one play_games call, bots kept by the worker) with bots that
    are played game by game; its rows are those of the games played one at a time."""
    from tournaments.running import runner
    from tournaments.running.schedule import GameTask

    monkeypatch.chdir(tmp_path)
    (tmp_path / "faulty.py").write_text(FAULTY)
    pairs = [("qmix", "random"), ("faulty.py:Raises", "random"), ("random", "minimax"), ("nobody", "random"),
             ("maxbelief", "minimax"), ("qmix", "random")]
    chunk = [GameTask(b, s, i, game_seed(5, i)) for b, s in pairs for i in range(25)]
    from tournaments.running.players import Isolation, Referee

    # In-process (isolation has tests of its own): a chunk and single games must agree.
    for game, referee in ((Game(), Referee(None, isolate=Isolation.NONE)),
                          (Game((3, 1), True, False), Referee(1.0, isolate=Isolation.NONE))):
        rows = runner.play_chunk(chunk, game, referee)
        alone = [runner.play_task(task, game, referee) for task in chunk]
        assert [{**r, "duration": 0, "move_times": None} for r in rows] == [
            {**r, "duration": 0, "move_times": None} for r in alone]
        assert {r["reason"] for r in rows} >= {"win", "forfeit"}


@pytest.mark.parametrize(
    "args, message",
    [
        (["--bots", "qmix,nobody"], "unknown bot 'nobody'"),
        (["--window", "4x4"], "window 4x4 does not fit the 3x3 board"),
        (["--window", "-1x2"], "window must look like 'RxC'"),
        (["--move-timeout", "nan"], "positive, finite number of seconds"),
        (["--move-timeout", "inf"], "positive, finite number of seconds"),
        (["--move-timeout", "1e12"], "at most 86400"),
        (["--bots", ""], "must not be empty"),
        (["--db", ""], "must not be empty"),
        (["--out", ""], "must not be empty"),
        (["--bots", "optimal,random", "--board", "4x4"], "supports only the 3x3 board"),
        (["missing.toml"], "config file not found: missing.toml"),
        (["bad.toml"], "is not valid TOML"),
        (["typo.toml"], "unknown key(s) gmaes"),
        (["--db", "foreign.sqlite"], "not an RBT Arena store"),
        (["--bots", "qmix,maxbelief"], "no pairing"),
        (["--games", "0"], "at least 1"),
    ],
)
def test_user_errors_exit_2_with_one_line(tmp_path, args, message, monkeypatch, capsys):
    (tmp_path / "bad.toml").write_text("bots = [qmix\n")
    (tmp_path / "typo.toml").write_text("gmaes = 3\n")
    (tmp_path / "foreign.sqlite").write_bytes(b"my precious data\n")
    code, _, err = rbt_here("tournament", *args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2
    assert message in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert (tmp_path / "foreign.sqlite").read_bytes() == b"my precious data\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "foreign.sqlite", "typo.toml"]  # nothing written


def test_a_user_error_is_one_line_from_the_real_command_too(tmp_path):
    proc = rbt("tournament", "--bots", "qmix,nobody", cwd=tmp_path, check=False)
    assert proc.returncode == 2 and proc.stderr.strip().count("\n") == 0 and "unknown bot 'nobody'" in proc.stderr


def test_a_store_from_another_tournament_is_refused_untouched(tmp_path, monkeypatch, capsys):
    def here(*args):
        return rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)

    assert here("tournament", "--bots", "random", "--games", "2", "--db", "t.sqlite", "--jobs", "1")[0] == 0
    code, _, err = here("tournament", "--bots", "random", "--games", "2", "--seed", "5", "--db", "t.sqlite")
    assert code == 2 and "holds a different tournament (seed: store has 0, asked 5)" in err
    other = tmp_path / "other.sqlite"
    sqlite3.connect(other).execute("CREATE TABLE x (y)")
    code, _, err = here("tournament", "--db", "other.sqlite")
    assert code == 2 and "not an RBT Arena store" in err
    assert sqlite3.connect(tmp_path / "t.sqlite").execute("SELECT count(*) FROM games").fetchone()[0] == 2


@pytest.mark.parametrize("before, after, played", [
    ({"games": 4}, {"games": 10}, (8, 12)),  # more games
    ({"games": 10}, {"games": 4}, (8, 0)),  # fewer: the first 4
    ({"bots": ["random"]}, {"bots": ["random", "minimax"]}, (6, 18)),  # a new bot
])
def test_a_store_grows_with_more_games_or_bots_and_gives_the_fresh_result(tmp_path, before, after, played):
    """Seeds depend only on the tournament seed and the game index, so growing a store plays
    only the new games and ends with exactly the tables of a fresh run."""
    base = {"bots": ["random", "qmix"], "games": 6, "jobs": 2}
    run_here(tmp_path, "grown", **{**base, **before})
    grown = run_here(tmp_path, "grown", **{**base, **after})
    assert (grown.stored, grown.played) == played
    fresh = run_here(tmp_path, "fresh", **{**base, **after})
    assert tables_of(grown) == tables_of(fresh)


# --- schedule and statistics ---------------------------------------------------------------


def test_pairings_and_seeds():
    seats = {"qmix": ("blind",), "random": ("blind", "sighted"), "minimax": ("blind", "sighted")}
    assert pairings(["qmix", "random", "minimax"], seats) == [
        ("qmix", "random"), ("qmix", "minimax"), ("random", "random"), ("random", "minimax"),
        ("minimax", "random"), ("minimax", "minimax")]
    assert game_seed(0, 3) == game_seed(0, 3)
    assert len({game_seed(0, i) for i in range(1000)}) == 1000
    assert game_seed(0, 0) != game_seed(1, 0)
    assert 0 <= game_seed(5, 9) < 2**63


def test_wilson_interval_by_hand():
    # p = 0.8, n = 10, z = 1.96: centre (0.8 + 0.19208) / 1.38416, half-width 0.26...
    lo, hi = wilson(8, 10)
    assert lo == pytest.approx(0.4901625, abs=1e-6) and hi == pytest.approx(0.9433178, abs=1e-6)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0
    assert wilson(0, 0) == (0.0, 1.0)
    mean, half = mean_ci([1, -1, 1, 1])
    assert mean == 0.5 and half == pytest.approx(1.959964 * 1.0 / 2, abs=1e-6)


def test_elo_fit_by_hand():
    import math

    # A scores 75 % against B from both seats: a 400·log10(3) gap, no seat advantage.
    fit = fit_elo([("A", "B", 100, 75), ("B", "A", 100, 25)], prior_sd=None)
    assert fit.elo["A"] - fit.elo["B"] == pytest.approx(400 * math.log10(3), abs=1e-6)
    assert fit.blind_advantage == pytest.approx(0, abs=1e-6)
    k = math.log(10) / 400
    se_gap = 1 / math.sqrt(k * k * 2 * 100 * 0.75 * 0.25)
    assert fit.elo_se["A"] == pytest.approx(se_gap / 2, rel=1e-6)
    # 90 % as blind, 50 % as sighted: gap d and seat term h with d + h = logit(.9), h - d = 0.
    fit = fit_elo([("A", "B", 100, 90), ("B", "A", 100, 50)], prior_sd=None)
    assert fit.elo["A"] - fit.elo["B"] == pytest.approx(200 * math.log10(9), abs=1e-6)
    assert fit.blind_advantage == pytest.approx(200 * math.log10(9), abs=1e-6)
    assert fit.elo["A"] + fit.elo["B"] == pytest.approx(3000)


def test_elo_ranks_the_stronger_bot_higher_even_when_it_never_loses():
    fit = fit_elo([("A", "B", 50, 50), ("B", "A", 50, 0), ("A", "C", 50, 40), ("C", "A", 50, 5),
                   ("B", "C", 50, 20), ("C", "B", 50, 25)])
    assert fit.elo["A"] > fit.elo["C"] > fit.elo["B"]
    assert all(math_finite(v) for v in fit.elo.values())


def math_finite(x: float) -> bool:
    return x == x and abs(x) < 1e6


@pytest.mark.slow  # 1.7 s: the real default tournament
def test_readme_shows_the_real_output_of_the_default_tournament(tmp_path):
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    shown = readme.split("`rbt tournament` prints (tables on stdout; progress and file names on stderr):\n\n```\n")[1]
    proc = rbt("tournament", cwd=tmp_path)
    assert proc.stdout == shown.split("```")[0]
    assert (tmp_path / "results/default.sqlite").exists() and (tmp_path / "results/default/results.json").exists()


def test_workers_exit_when_a_run_ends_and_an_error_in_one_is_raised_in_the_parent(tmp_path):
    from tournaments.running import runner, schedule
    from tournaments.storage.store import Store

    def no_worker_left():
        for worker in multiprocessing.active_children():
            worker.join(timeout=10)  # let go: it exits once its pipe closes
            assert not worker.is_alive()

    from tournaments.running.players import Referee

    pending = lambda: [schedule.Games("random", "random", [range(40)], 0)]  # noqa: E731
    store = Store.open(tmp_path / "ok.sqlite", {"seed": 0})
    runner.run(pending(), Game(), Referee(), 2, lambda keys: None, store=store.path)
    assert store.count() == 40
    no_worker_left()
    with pytest.raises(sqlite3.OperationalError) as info:
        runner.run(pending(), Game(), Referee(), 2, lambda keys: None, store=tmp_path / "missing" / "x.sqlite")
    assert "raised in a worker process" in info.value.__notes__[0]
    no_worker_left()


@given(st.lists(st.one_of(st.integers(-2, 10**6), st.lists(st.integers(0, 8), max_size=9), st.booleans()), max_size=12))
def test_moves_and_windows_are_stored_as_json_dumps_writes_them(cells):
    from tournaments.storage.store import _json_cells

    assert _json_cells(cells) == json.dumps(cells)


def test_a_reader_that_goes_away_stops_rbt_quietly(tmp_path):
    proc = subprocess.Popen([*RBT, "match", "random", "random", "--games", "10"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # like `rbt match ... | head -0`
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 141
    assert "Traceback" not in err


def _serve_with_ctrl_c(conn, inherited):
    from tournaments.running.runner import _serve

    signal.signal(signal.SIGINT, signal.default_int_handler)  # pytest may run with SIGINT ignored
    _serve(conn, inherited)


def test_a_worker_waiting_for_work_ends_quietly_on_ctrl_c():
    ctx = multiprocessing.get_context("fork")
    ours, theirs = ctx.Pipe()
    worker = ctx.Process(target=_serve_with_ctrl_c, args=(theirs, [ours]))
    worker.start()
    from tournaments.running.players import Referee

    ours.send(("random", "random", [0], [1], Game(), Referee(), None))
    assert ours.recv()[0] == "ok"  # it has served a chunk: it now waits in recv for the next
    os.kill(worker.pid, signal.SIGINT)
    worker.join(60)  # it returns as soon as the worker ends
    ours.close(), theirs.close()
    assert worker.exitcode == 0  # 1, and a traceback on stderr, if KeyboardInterrupt escaped


def test_a_store_written_by_version_0_1_is_refused_and_left_as_it_was(tmp_path, monkeypatch, capsys):
    old = tmp_path / "old.sqlite"
    conn = sqlite3.connect(old)
    conn.executescript("CREATE TABLE tournament (id INTEGER PRIMARY KEY, format TEXT, version INTEGER, config TEXT);"
                       "INSERT INTO tournament VALUES (1, 'rbt-arena-store', 1, '{}');")
    conn.close()
    before = old.read_bytes()
    code, _, err = rbt_here("tournament", "--bots", "random", "--games", "2", "--db", str(old), cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "format version 1 (RBT Arena 0.1, whose games were seeded differently)" in err
    assert old.read_bytes() == before


def test_random_plays_a_tournament_on_a_bigger_board_and_the_refusals_are_one_line(tmp_path, monkeypatch, capsys):
    run = run_here(tmp_path, "big", bots=["random"], game=Game.make("2x2", board="4x4", k=3), games=20, jobs=1)
    assert run.played == 20 and run.results["config"]["board"] == "4x4"
    rows = sqlite3.connect(tmp_path / "big.sqlite").execute("SELECT moves FROM games").fetchall()
    assert any(max(json.loads(m)) > 8 for (m,) in rows)  # cells beyond the 3x3 board are played
    code, _, err = rbt_here("tournament", "--bots", "optimal,random,bestresponse", "--board", "4x4",
                            "--db", "x.sqlite", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1  # every refusal at once, in one line
    assert "2 of 3 bots cannot play window 2x2, board 4x4 k=3: optimal (" in err and "; bestresponse (" in err


def test_a_referee_round_trips_through_its_dict_and_bad_ones_are_refused():
    from tournaments.running.players import Isolation, Referee

    for referee in (Referee(), Referee(None, 3.0, Isolation.NONE, "logs", "paired")):
        assert Referee.from_dict(json.loads(json.dumps(referee.to_dict()))) == referee
    good = Referee().to_dict()
    for bad, message in (({**good, "clock": 1}, "exactly the keys"), ({**good, "move_timeout": "5"}, "timeouts"),
                         ({**good, "isolate": "some"}, "isolate must be one of"), ({**good, "logs": 3}, "logs")):
        with pytest.raises(ValueError, match=message):
            Referee.from_dict(bad)


@pytest.mark.slow  # 0.8 s of processes
def test_the_crash_probe_replays_a_game_in_its_own_process_and_blames_the_seat(tmp_path, monkeypatch):
    """A game that kills its worker is replayed by ``python -m tournaments.running.probe``, which reads
    the referee from JSON: the seat that took the process down forfeits, and a game that does
    not crash comes back as its row."""
    from tournaments.running import runner
    from tournaments.running.players import Isolation, Referee
    from tournaments.running.schedule import GameTask

    monkeypatch.chdir(tmp_path)
    (tmp_path / "faulty.py").write_text(FAULTY)
    referee = Referee(None, isolate=Isolation.NONE)
    row = runner.probe(GameTask("faulty.py:Crasher", "random", 0, 7), Game(), referee)
    assert row["reason"] == "forfeit" and row["winner"] == "sighted"
    assert row["error"] == "blind bot crashed its worker process (exit status 3)"
    calm = runner.probe(GameTask("qmix", "random", 0, 7), Game(), referee)
    assert calm == {**runner.play_task(GameTask("qmix", "random", 0, 7), Game(), referee),
                    "duration": calm["duration"], "move_times": calm["move_times"]}


def test_every_option_of_every_command_says_what_it_does_and_its_default():
    import argparse

    from tournaments.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    missing = []
    for name, parser in sub.choices.items():
        for action in parser._actions:
            if not action.option_strings or isinstance(action, argparse._HelpAction):
                continue
            shown = action.default not in (None, False, argparse.SUPPRESS)
            if not action.help or (shown and "default" not in action.help):
                missing.append(f"rbt {name} {action.option_strings[0]}")
    assert missing == []


def test_rbt_match_leaves_no_log_directory_and_names_logs_plainly(tmp_path, monkeypatch, capsys):
    """Isolated bots' output goes under results/, in files whose names do not start with a dot
    (a bot given as ../bot.py), and nothing is made for built-in bots."""
    here = tmp_path / "here"
    here.mkdir()
    (tmp_path / "noisy.py").write_text("from bots import RandomBot\n\nclass Noisy(RandomBot):\n"
                                       "    def act(self, observation, info):\n"
                                       "        print('thinking')\n        return super().act(observation, info)\n")
    assert rbt_here("match", "random", "random", "--games", "2", cwd=here, monkeypatch=monkeypatch,
                    capsys=capsys)[0] == 0
    assert list(here.iterdir()) == []
    assert rbt_here("match", "../noisy.py", "random", "--games", "2", cwd=here, monkeypatch=monkeypatch,
                    capsys=capsys)[0] == 0
    logs = list((here / "results" / "logs").iterdir())
    assert [p.name.split(".")[0] for p in logs] == ["noisy"] and "thinking" in logs[0].read_text()
    assert [p.name for p in here.iterdir()] == ["results"]


def test_rbt_match_says_why_games_were_forfeited(tmp_path, monkeypatch, capsys):
    (tmp_path / "faulty.py").write_text("from bots import RandomBot\n\nclass Faulty(RandomBot):\n"
                                        "    def act(self, observation, info):\n"
                                        "        raise ValueError('no idea')\n")
    code, out, _ = rbt_here("match", "faulty.py", "random", "--games", "3", "--isolate", "none", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and "forfeit 3" in out
    assert "forfeited 3 games: blind bot failed: ValueError: no idea" in out


@pytest.mark.parametrize("blind, sighted, game", [("qmix", "minimax", Game((2, 2))), ("random", "random", Game((1, 1))),
                                                  ("minimax", "random", Game((3, 1), blind_first=False))])
def test_batch_rows_are_the_rows_of_the_records(blind, sighted, game):
    """The store rows written from the engine's arrays equal those made of the same games' records."""
    from bots.batch import play_tables, records, table_seats
    from tournaments.storage.store import batch_rows, row_of

    seeds = list(range(300))
    seats = table_seats(bots.load(blind), bots.load(sighted), game)
    (played,) = list(play_tables(seats, game, seeds))
    indices = [7 * i for i in range(300)]
    from_records = [row_of({**r.to_dict(), "game_index": i})
                    for i, r in zip(indices, records(played, (blind, sighted), seeds))]
    assert batch_rows(blind, sighted, indices, played) == from_records


@pytest.mark.parametrize("first, then", [(150, 70), (64, 64), (1, 0), (0, 5)])
def test_rows_are_stored_as_given_in_statements_of_many_and_a_game_stored_twice_keeps_its_first_row(
        tmp_path, first, then):
    """insert_rows writes 64 rows a statement: every row as given, in order of their ids, and a
    row whose key is stored already is left as it was (a replay after a crash)."""
    from tournaments.storage.store import GAME_COLUMNS, Store, connect, insert_rows

    store = Store.open(tmp_path / "t.sqlite", {"window": "2x2", "seed": 0})
    rows = [("qmix", "random", i, 1000 + i, f"[{i % 9}]", "[[0, 1, 3, 4]]", "win", "blind", 1, None, 0.5, None)
            for i in range(first + then)]
    conn = connect(store.path)
    insert_rows(conn, rows[:first])
    again = [(*row[:3], 0, "[]", "[]", "draw", None, 0, "replayed", 0.0, None) for row in rows[:first]]
    insert_rows(conn, again[::-1] + rows[first:])
    stored = conn.execute(f"SELECT {', '.join(GAME_COLUMNS)} FROM games ORDER BY id").fetchall()
    assert stored == rows
    finished = [f for (f,) in conn.execute("SELECT finished FROM games")]
    assert all(re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d", f) for f in finished)  # datetime('now')
    conn.close()
    store.close()


@pytest.mark.slow
def test_readme_shows_the_real_output_of_a_million_game_match(tmp_path):
    from tests.helpers import page

    shown = page("docs/rl.md").split("rbt match random random --games 1000000\n```\n```text\n")[1].split("```")[0]
    proc = rbt("match", "random", "random", "--games", "1000000", cwd=tmp_path)
    assert proc.returncode == 0 and proc.stdout == shown
