"""The tournament manager end to end: resume, kill -9, determinism, faults, user errors."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import sqlite3
import subprocess
import sys
import time
from operator import attrgetter
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tournaments.schedule import game_seed, pairings
from tournaments.stats import fit_elo, mean_ci, wilson

ROOT = Path(__file__).resolve().parents[1]


def rbt(*args, cwd, timeout=300, check=True):
    proc = subprocess.run([sys.executable, "-m", "rbt_arena.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def small_config(tmp_path: Path, **extra) -> Path:
    body = {"bots": '["qmix", "random", "minimax"]', "window": '"2x2"', "games": "30", "seed": "7", **extra}
    path = tmp_path / "small.toml"
    path.write_text("".join(f"{k} = {v}\n" for k, v in body.items()))
    return path


def test_rerun_plays_nothing_and_prints_the_same_tables(tmp_path):
    cfg = small_config(tmp_path)
    first = rbt("tournament", str(cfg), "--jobs", "2", cwd=tmp_path)
    assert "180 to play" in first.stderr
    second = rbt("tournament", str(cfg), "--jobs", "2", cwd=tmp_path)
    assert "180 of 180 games stored, 0 to play" in second.stderr
    assert "played" not in second.stderr
    assert first.stdout == second.stdout
    assert "Crosstable" in first.stdout and "Standings" in first.stdout
    out = tmp_path / "results" / "small"
    for name in ("results.json", "standings.csv", "crosstable.csv", "report.md", "crosstable.png"):
        assert (out / name).stat().st_size > 0
    results = json.loads((out / "results.json").read_text())
    assert {(p["blind"], p["sighted"]) for p in results["pairings"]} == {
        (b, s) for b in ("qmix", "random", "minimax") for s in ("random", "minimax")}
    for p in results["pairings"]:
        assert p["games"] == 30 == p["blind_wins"] + p["draws"] + p["sighted_wins"]
    keys = {"bot", "games", "wins", "draws", "losses", "win_rate", "win_rate_ci95", "score", "elo", "elo_se"}
    assert all(keys <= set(s) for s in results["standings"])


def test_same_results_with_one_or_two_jobs(tmp_path):
    cfg = small_config(tmp_path)
    rbt("tournament", str(cfg), "--jobs", "1", "--db", "one.sqlite", "--out", "one", cwd=tmp_path)
    rbt("tournament", str(cfg), "--jobs", "2", "--db", "two.sqlite", "--out", "two", cwd=tmp_path)
    assert (tmp_path / "one/results.json").read_text() == (tmp_path / "two/results.json").read_text()
    rows = lambda db: sqlite3.connect(tmp_path / db).execute(
        "SELECT blind, sighted, game_index, seed, moves, windows, reason, winner FROM games ORDER BY 1, 2, 3").fetchall()
    assert rows("one.sqlite") == rows("two.sqlite")


def _count(db: Path) -> int:
    try:
        return sqlite3.connect(db, timeout=5).execute("SELECT count(*) FROM games").fetchone()[0]
    except sqlite3.Error:
        return 0


@pytest.mark.parametrize("kill_after", [1, 2000, 4500])
def test_kill_minus_nine_then_resume_gives_the_uninterrupted_result(tmp_path, kill_after):
    cfg = small_config(tmp_path, bots='["qmix", "random"]', games="3000")
    args = [sys.executable, "-m", "rbt_arena.cli", "tournament", str(cfg), "--jobs", "2"]
    proc = subprocess.Popen([*args, "--db", "killed.sqlite", "--out", "killed"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    db = tmp_path / "killed.sqlite"
    deadline = time.time() + 120
    while _count(db) < kill_after and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)  # the tournament and its workers, mid-game
    proc.wait()
    stored = _count(db)
    assert stored < 6000, "the run finished before it could be killed"
    rbt("tournament", str(cfg), "--jobs", "2", "--db", "killed.sqlite", "--out", "killed", cwd=tmp_path)
    rbt("tournament", str(cfg), "--jobs", "2", "--db", "clean.sqlite", "--out", "clean", cwd=tmp_path)
    assert (tmp_path / "killed/results.json").read_text() == (tmp_path / "clean/results.json").read_text()
    conn = sqlite3.connect(db)
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert conn.execute("SELECT count(*), count(DISTINCT blind || '|' || sighted || '|' || game_index) FROM games").fetchone() == (6000, 6000)



def test_ctrl_c_stops_the_workers_says_so_and_resume_gives_the_uninterrupted_result(tmp_path):
    cfg = small_config(tmp_path, bots='["qmix", "random"]', games="20000")
    args = [sys.executable, "-m", "rbt_arena.cli", "tournament", str(cfg), "--jobs", "2"]
    # Ctrl-C reaches the whole foreground process group (pytest may run with SIGINT ignored).
    proc = subprocess.Popen([*args, "--db", "stopped.sqlite", "--out", "stopped"], cwd=tmp_path,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    db = tmp_path / "stopped.sqlite"
    deadline = time.time() + 120
    while _count(db) < 2000 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "rbt tournament: interrupted" in err
    assert "Traceback" not in err
    time.sleep(0.5)
    with pytest.raises(ProcessLookupError):  # no worker left behind
        os.killpg(proc.pid, 0)
    assert _count(db) < 40000, "the run finished before it could be interrupted"
    rbt("tournament", str(cfg), "--jobs", "2", "--db", "stopped.sqlite", "--out", "stopped", cwd=tmp_path)
    rbt("tournament", str(cfg), "--jobs", "2", "--db", "clean.sqlite", "--out", "clean", cwd=tmp_path)
    assert (tmp_path / "stopped/results.json").read_text() == (tmp_path / "clean/results.json").read_text()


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


def test_faulty_bots_forfeit_and_the_rest_finish(tmp_path):
    (tmp_path / "faulty.py").write_text(FAULTY)
    specs = [f"faulty.py:{c}" for c in ("Raises", "FortyTwo", "Letter", "Sleeper", "Crasher")] + ["qmix", "random"]
    proc = rbt("tournament", "--bots", ",".join(specs), "--games", "3", "--move-timeout", "0.3", "--jobs", "2",
               "--out", "out", cwd=tmp_path, timeout=300)
    results = json.loads((tmp_path / "out/results.json").read_text())
    by_pair = {(p["blind"], p["sighted"]): p for p in results["pairings"]}
    for spec in specs[:5]:
        p = by_pair[(spec, "random")]
        assert p["games"] == 3 and p["forfeits"] == 3 and p["sighted_wins"] == 3, p
    assert by_pair[("qmix", "random")]["forfeits"] == 0 and by_pair[("qmix", "random")]["games"] == 3
    errors = dict(sqlite3.connect(tmp_path / "results/default.sqlite").execute(
        "SELECT blind, error FROM games WHERE sighted = 'random' AND game_index = 0"))
    assert "RuntimeError: deliberate failure" in errors["faulty.py:Raises"]
    assert "got 42" in errors["faulty.py:FortyTwo"]
    assert "'a'" in errors["faulty.py:Letter"]
    assert "time limit of 0.3 s" in errors["faulty.py:Sleeper"]
    assert "crashed its worker" in errors["faulty.py:Crasher"]
    assert errors["qmix"] is None
    assert "Traceback" not in proc.stderr


def test_workers_keep_to_a_pairing_then_its_cache_group_then_take_what_nobody_plays():
    from tournaments.runner import _Work
    from tournaments.schedule import GameTask

    games = {p: [GameTask(*p, i, i) for i in range(n)]
             for p, n in ((("a1", "x"), 4), (("b", "x"), 2), (("a2", "x"), 3), (("a1", "y"), 2), (("c", "x"), 1))}
    work = _Work(games, size=1, groups={"a1": "A", "a2": "A"})  # a1 and a2 share their caches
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
    unsent = _Work({one: games[one]}, size=2)
    chunk = unsent.take(None, set())
    unsent.put_back(chunk)  # its worker had died before it got the chunk
    assert unsent.take(None, set()) == chunk  # back whole, not game by game


def test_bots_that_share_a_belief_tracker_are_one_cache_group(tmp_path, monkeypatch):
    from tournaments.runner import Settings, _prepare

    monkeypatch.chdir(tmp_path)
    Path("odd.py").write_text("from bots import Bot\n\nclass Odd(Bot):\n    def cache_group(self):\n        return []\n")
    specs = {"qmix", "maxbelief:ties=sample", "qmix:opponent_model=minimax", "random", "minimax", "no-such-bot",
             "odd.py:Odd"}
    groups = _prepare(specs, Settings((2, 2), False, True, None))
    assert groups["qmix"] == groups["maxbelief:ties=sample"]
    assert groups["odd.py:Odd"] == "odd.py:Odd" and groups["no-such-bot"] == "no-such-bot"  # unusable: its own
    assert len({groups[s] for s in specs}) == 6  # another opponent model is another tracker


def test_chunks_get_smaller_toward_the_end_and_every_game_is_taken_once():
    from tournaments.runner import _Work
    from tournaments.schedule import GameTask

    games = {p: [GameTask(*p, i, i) for i in range(n)] for p, n in ((("a", "x"), 700), (("b", "x"), 300))}
    work = _Work(games, size=256, workers=2)
    first = work.take(None, set())
    assert first == games["a", "x"][:125]  # 1,000 games left: a quarter of them per worker
    taken, sizes, current = list(first), [], ("a", "x")
    while (chunk := work.take(current, {("b", "x")} if current == ("a", "x") else set())) is not None:
        taken += chunk
        sizes.append(len(chunk))
        current = chunk[0].blind, chunk[0].sighted
    assert sorted(taken, key=lambda t: (t.blind, t.index)) == games["a", "x"] + games["b", "x"]
    assert max(sizes[-6:]) < 2 * _Work.MIN_CHUNK < max(sizes)  # the last ones are small
    assert min(sizes) >= _Work.MIN_CHUNK  # and no sliver is left at a pairing's end
    alone = _Work({("a", "x"): games["a", "x"]}, size=256, workers=1)
    assert alone.take(None, set()) == games["a", "x"][:256]  # one worker: nothing to balance


@given(st.lists(st.tuples(st.sampled_from("abcd"), st.sampled_from("xyz"), st.integers(1, 80)), min_size=1, max_size=8),
       st.integers(1, 40), st.integers(1, 3), st.dictionaries(st.sampled_from("abcd"), st.sampled_from("GH")),
       st.lists(st.booleans(), max_size=40))
def test_every_game_is_handed_out_until_played_once_whatever_the_workers_do(pairings, size, workers, groups, deaths):
    from tournaments.runner import _Work
    from tournaments.schedule import GameTask

    games = {(b, s): [GameTask(b, s, i, i) for i in range(n)] for b, s, n in pairings}
    work = _Work(games, size, workers, groups)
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
    from tournaments import runner
    from tournaments.schedule import GameTask

    monkeypatch.chdir(tmp_path)
    (tmp_path / "faulty.py").write_text(FAULTY)
    pairs = [("qmix", "random"), ("faulty.py:Raises", "random"), ("random", "minimax"), ("nobody", "random"),
             ("maxbelief", "minimax"), ("qmix", "random")]
    chunk = [GameTask(b, s, i, game_seed(5, b, s, i)) for b, s in pairs for i in range(25)]
    for settings in (runner.Settings((2, 2), False, True, None), runner.Settings((3, 1), True, False, 1.0)):
        rows = runner.play_chunk(chunk, settings)
        alone = [runner.play_task(task, settings) for task in chunk]
        assert [{**r, "duration": 0} for r in rows] == [{**r, "duration": 0} for r in alone]
        assert {r["reason"] for r in rows} >= {"win", "forfeit"}


@pytest.mark.parametrize(
    "args, message",
    [
        (["--bots", "qmix,nobody"], "unknown bot 'nobody'"),
        (["--window", "4x4"], "window rows and cols must each be 0..3"),
        (["missing.toml"], "config file not found: missing.toml"),
        (["bad.toml"], "is not valid TOML"),
        (["typo.toml"], "unknown key(s) gmaes"),
        (["--db", "foreign.sqlite"], "not an RBT Arena store"),
        (["--bots", "qmix,maxbelief"], "no pairing"),
        (["--games", "0"], "at least 1"),
    ],
)
def test_user_errors_exit_2_with_one_line(tmp_path, args, message):
    (tmp_path / "bad.toml").write_text("bots = [qmix\n")
    (tmp_path / "typo.toml").write_text("gmaes = 3\n")
    (tmp_path / "foreign.sqlite").write_bytes(b"my precious data\n")
    proc = rbt("tournament", *args, cwd=tmp_path, check=False)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert (tmp_path / "foreign.sqlite").read_bytes() == b"my precious data\n"


def test_a_store_from_another_tournament_is_refused_untouched(tmp_path):
    rbt("tournament", "--bots", "random", "--games", "2", "--db", "t.sqlite", cwd=tmp_path)
    proc = rbt("tournament", "--bots", "random", "--games", "2", "--seed", "5", "--db", "t.sqlite", cwd=tmp_path,
               check=False)
    assert proc.returncode == 2 and "holds a different tournament (seed: store has 0, asked 5)" in proc.stderr
    other = tmp_path / "other.sqlite"
    sqlite3.connect(other).execute("CREATE TABLE x (y)")
    proc = rbt("tournament", "--db", "other.sqlite", cwd=tmp_path, check=False)
    assert proc.returncode == 2 and "not an RBT Arena store" in proc.stderr
    assert sqlite3.connect(tmp_path / "t.sqlite").execute("SELECT count(*) FROM games").fetchone()[0] == 2


@pytest.mark.parametrize("before, after, played", [
    (["--games", "4"], ["--games", "10"], "8 of 20 games stored, 12 to play"),  # more games
    (["--games", "10"], ["--games", "4"], "8 of 8 games stored, 0 to play"),  # fewer: the first 4
    (["--bots", "random"], ["--bots", "random,minimax"], "6 of 24 games stored, 18 to play"),  # a new bot
])
def test_a_store_grows_with_more_games_or_bots_and_gives_the_fresh_result(tmp_path, before, after, played):
    """Seeds depend only on (seed, pairing, index), so growing a store plays only the new games
    and ends with exactly the tables of a fresh run."""
    base = ["tournament", "--bots", "random,qmix", "--games", "6", "--jobs", "2"]
    rbt(*base, *before, "--db", "grown.sqlite", "--out", "before", cwd=tmp_path)
    grown = rbt(*base, *after, "--db", "grown.sqlite", "--out", "grown", cwd=tmp_path)
    assert played in grown.stderr
    fresh = rbt(*base, *after, "--db", "fresh.sqlite", "--out", "fresh", cwd=tmp_path)
    assert (tmp_path / "grown/results.json").read_text() == (tmp_path / "fresh/results.json").read_text()
    assert grown.stdout == fresh.stdout


# --- schedule and statistics ---------------------------------------------------------------


def test_pairings_and_seeds():
    seats = {"qmix": ("blind",), "random": ("blind", "sighted"), "minimax": ("blind", "sighted")}
    assert pairings(["qmix", "random", "minimax"], seats) == [
        ("qmix", "random"), ("qmix", "minimax"), ("random", "random"), ("random", "minimax"),
        ("minimax", "random"), ("minimax", "minimax")]
    assert game_seed(0, "qmix", "random", 3) == game_seed(0, "qmix", "random", 3)
    assert len({game_seed(0, "qmix", "random", i) for i in range(1000)}) == 1000
    assert game_seed(0, "qmix", "random", 0) != game_seed(1, "qmix", "random", 0)
    assert 0 <= game_seed(5, "a", "b", 9) < 2**63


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


def test_readme_shows_the_real_output_of_the_default_tournament(tmp_path):
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    shown = readme.split("`rbt tournament` prints (tables on stdout; progress and file names on stderr):\n\n```\n")[1]
    proc = rbt("tournament", cwd=tmp_path)
    assert proc.stdout == shown.split("```")[0]
    assert (tmp_path / "results/default.sqlite").exists() and (tmp_path / "results/default/results.json").exists()


def test_workers_exit_when_a_run_ends_and_an_error_in_one_is_raised_in_the_parent(tmp_path):
    from tournaments import runner, schedule
    from tournaments.store import Store

    def no_worker_left():
        for worker in multiprocessing.active_children():
            worker.join(timeout=10)  # let go: it exits once its pipe closes
            assert not worker.is_alive()

    tasks = list(schedule.tasks(["random"], {"random": ("blind", "sighted")}, 40, 0))
    settings = runner.Settings((2, 2), False, True, None)
    store = Store.open(tmp_path / "ok.sqlite", {"seed": 0})
    runner.run(tasks, settings, 2, lambda keys: None, store=store.path)
    assert len(store.done()) == 40
    no_worker_left()
    with pytest.raises(sqlite3.OperationalError) as info:
        runner.run(tasks, settings, 2, lambda keys: None, store=tmp_path / "missing" / "x.sqlite")
    assert "raised in a worker process" in info.value.__notes__[0]
    no_worker_left()


@given(st.lists(st.one_of(st.integers(-2, 10**6), st.lists(st.integers(0, 8), max_size=9), st.booleans()), max_size=12))
def test_moves_and_windows_are_stored_as_json_dumps_writes_them(cells):
    from tournaments.store import _json_cells

    assert _json_cells(cells) == json.dumps(cells)


def test_a_reader_that_goes_away_stops_rbt_quietly(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "rbt_arena.cli", "match", "random", "random", "--games", "10"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # like `rbt match ... | head -0`
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 141
    assert "Traceback" not in err


def _serve_with_ctrl_c(conn, inherited):
    from tournaments.runner import _serve

    signal.signal(signal.SIGINT, signal.default_int_handler)  # pytest may run with SIGINT ignored
    _serve(conn, inherited)


def test_a_worker_waiting_for_work_ends_quietly_on_ctrl_c():
    ctx = multiprocessing.get_context("fork")
    ours, theirs = ctx.Pipe()
    worker = ctx.Process(target=_serve_with_ctrl_c, args=(theirs, [ours]))
    worker.start()
    time.sleep(0.5)  # waiting in recv
    os.kill(worker.pid, signal.SIGINT)
    worker.join(10)
    ours.close(), theirs.close()
    assert worker.exitcode == 0  # 1, and a traceback on stderr, if KeyboardInterrupt escaped
