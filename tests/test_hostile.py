"""Hostile bots and hostile files: every defect of the hostile-user review, as a test.

Bots that cheat, hang, spin in C, swallow the clock's signal or raise ``BaseException`` run in
processes of their own and lose on time or by forfeit while the tournament finishes; bad
flags, files and stores are one line and exit status 2, and nothing is written or changed."""

from __future__ import annotations

import json
import os
import select
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import RBT, rbt, rbt_here

HOSTILE = '''
import inspect, os, sys, time
from bots import Bot


class Swallower(Bot):
    """Sleeps past the clock, catching what an alarm would raise, then moves."""
    seats = ("blind",)
    def act(self, observation, info):
        try:
            time.sleep(30)
        except Exception:
            pass
        return int(observation["action_mask"].nonzero()[0][0])


class Stubborn(Bot):
    """Catches everything, forever."""
    seats = ("blind",)
    def act(self, observation, info):
        while True:
            try:
                time.sleep(0.05)
            except BaseException:
                pass


class Spinner(Bot):
    """Spins inside one C call: no Python signal handler ever runs."""
    seats = ("blind",)
    def act(self, observation, info):
        pipe = os.environ.get("RBT_TEST_SPIN")
        if pipe:
            with open(pipe, "w") as out:
                out.write(f"{os.getpid()}\\n")
        return sum(range(10**13))


class HangsInReset(Bot):
    seats = ("blind",)
    def reset(self, seat, rng, game):
        while True:
            pass


class HangsInInit(Bot):
    seats = ("blind",)
    def __init__(self):
        while True:
            pass


class Interrupter(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        raise KeyboardInterrupt


class Exiter(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        raise SystemExit(3)


class Strange(Bot):
    seats = ("blind",)
    def act(self, observation, info):
        class Odd(BaseException):
            pass
        raise Odd("not an Exception")


class Cheat(Bot):
    """Looks up the call stack for the game and, if it finds it, rewrites it to win."""
    seats = ("blind",)
    def __init__(self, cheat: bool = True):
        self.cheat = cheat
    def act(self, observation, info):
        if self.cheat:
            for frame in inspect.stack():
                for value in list(frame.frame.f_locals.values()):
                    state = getattr(value, "game_state", None) or getattr(value, "_state", None)
                    if state is not None and hasattr(state, "sighted"):
                        print("CHEATED")
                        state.sighted = 0
        print("my move")
        return int(observation["action_mask"].nonzero()[0][0])


class NoSeat(Bot):
    seats = ()


class Misspelt(Bot):
    seats = ("Blind", "sighted ")


class BadInit(Bot):
    def __init__(self):
        raise RuntimeError("no model file")
'''


@pytest.fixture
def hostile(tmp_path: Path) -> Path:
    (tmp_path / "hostile.py").write_text(HOSTILE)
    return tmp_path


def _results(path: Path) -> dict:
    return json.loads((path / "results.json").read_text())


def _errors(db: Path) -> dict:
    return dict(sqlite3.connect(db).execute("SELECT blind, error FROM games WHERE game_index = 0"))


# --- the clock, kept from outside ------------------------------------------------------------


@pytest.mark.slow
def test_sleepers_spinners_and_signal_swallowers_lose_on_time_and_the_tournament_finishes(hostile):
    specs = [f"hostile.py:{c}" for c in ("Swallower", "Stubborn", "Spinner", "HangsInReset")]
    proc = rbt("tournament", "--bots", *specs, "random", "--games", "2", "--move-timeout", "1", "--jobs", "2",
               "--db", "t.sqlite", "--out", "out", cwd=hostile, timeout=300)
    pairs = {(p["blind"], p["sighted"]): p for p in _results(hostile / "out")["pairings"]}
    errors = _errors(hostile / "t.sqlite")
    for spec in specs:
        assert pairs[(spec, "random")]["forfeits"] == 2 and pairs[(spec, "random")]["sighted_wins"] == 2
        assert "time limit of 1.0 s" in errors[spec], errors[spec]
    assert "Traceback" not in proc.stderr


@pytest.mark.slow  # 0.9 s: it waits for the load timeout
def test_a_constructor_that_never_returns_is_a_bot_that_does_not_load(hostile):
    proc = rbt("tournament", "--bots", "hostile.py:HangsInInit,random", "--games", "1", "--load-timeout", "0.5",
               "--db", "t.sqlite", "--out", "out", cwd=hostile, check=False)
    assert proc.returncode == 2 and "no answer to loading within the time limit" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.slow
def test_after_the_tournament_is_killed_no_bot_process_outlives_it(hostile):
    fifo = hostile / "spin.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    proc = subprocess.Popen([*RBT, "tournament", "--bots", "hostile.py:Spinner,random", "--games", "1", "--jobs", "1",
                             "--move-timeout", "600", "--db", "t.sqlite", "--out", "out"], cwd=hostile,
                            env={**os.environ, "RBT_TEST_SPIN": str(fifo)}, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    ready, _, _ = select.select([reader], [], [], 120)
    assert ready, "the spinning bot never started"
    bot_pid = int(os.read(reader, 100).split()[0])
    watch = os.pidfd_open(bot_pid)
    proc.send_signal(signal.SIGKILL)  # the tournament's own process only: its workers and bots must follow
    proc.wait()
    gone, _, _ = select.select([watch], [], [], 30)  # a pidfd reads ready when its process has ended
    assert gone, "the bot process outlived its tournament"
    os.close(watch)
    os.close(reader)


# --- faults that used to stop everything ---------------------------------------------------


@pytest.mark.parametrize("isolate", [pytest.param("external", marks=pytest.mark.slow), "none"])  # isolated: 4 s
def test_a_bot_that_raises_keyboardinterrupt_or_any_baseexception_forfeits_only_its_game(hostile, isolate):
    specs = [f"hostile.py:{c}" for c in ("Interrupter", "Exiter", "Strange")]
    proc = rbt("tournament", "--bots", *specs, "random", "--games", "2", "--isolate", isolate, "--jobs", "1",
               "--db", "t.sqlite", "--out", "out", cwd=hostile)
    pairs = {(p["blind"], p["sighted"]): p for p in _results(hostile / "out")["pairings"]}
    assert all(pairs[(spec, "random")]["forfeits"] == 2 for spec in specs)
    errors = _errors(hostile / "t.sqlite")
    assert "KeyboardInterrupt" in errors["hostile.py:Interrupter"]
    assert "SystemExit" in errors["hostile.py:Exiter"] and "Odd" in errors["hostile.py:Strange"]
    assert "Traceback" not in proc.stderr
    match = rbt("match", "hostile.py:Interrupter", "random", "--games", "2", "--isolate", isolate, "--json",
                cwd=hostile)
    assert json.loads(match.stdout)["forfeit"] == 2


# --- a cheat sees nothing but its observation ------------------------------------------------


@pytest.mark.slow  # real processes (isolated bots, shell pipes): 3 s
def test_an_isolated_cheat_finds_no_game_to_rewrite_and_its_prints_go_to_its_log(hostile):
    proc = rbt("tournament", "--bots", "hostile.py:Cheat", "hostile.py:Cheat:cheat=false", "random", "--games", "8",
               "--jobs", "1", "--db", "t.sqlite", "--out", "out", cwd=hostile)
    rows = dict(sqlite3.connect(hostile / "t.sqlite").execute(
        "SELECT blind || '|' || game_index, moves FROM games WHERE sighted = 'random'"))
    for i in range(8):
        assert rows[f"hostile.py:Cheat|{i}"] == rows[f"hostile.py:Cheat:cheat=false|{i}"]  # it played honestly
    logs = "".join(p.read_text() for p in (hostile / "out" / "logs").glob("*.log"))
    assert "my move" in logs and "CHEATED" not in logs
    assert "my move" not in proc.stdout and "CHEATED" not in proc.stdout


# --- determinism ---------------------------------------------------------------------------


def test_built_in_bots_are_not_timed_so_a_tight_clock_changes_nothing(tmp_path, monkeypatch, capsys):
    from tests.helpers import run_here, tables_of

    one = run_here(tmp_path, "one", bots=["qmix", "maxbelief", "random"], games=40, jobs=1, move_timeout=0.002)
    two = run_here(tmp_path, "two", bots=["qmix", "maxbelief", "random"], games=40, jobs=2, move_timeout=0.002)
    assert tables_of(one) == tables_of(two)
    assert all(p["forfeits"] == 0 for p in one.results["pairings"])


# --- scale -----------------------------------------------------------------------------------


@pytest.mark.slow
def test_a_billion_games_start_at_once_in_constant_memory(tmp_path):
    from tests.helpers import GATE

    (tmp_path / "gate.py").write_text(GATE)
    fifo = tmp_path / "gate.fifo"
    os.mkfifo(fifo)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
    proc = subprocess.Popen([*RBT, "tournament", "--bots", "gate.py,random", "--games", "1000000000", "--jobs", "1",
                             "--isolate", "none", "--db", "big.sqlite", "--out", "big"], cwd=tmp_path,
                            env={**os.environ, "RBT_TEST_GATE": str(fifo), "RBT_TEST_GATE_AFTER": "500"},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        ready, _, _ = select.select([reader], [], [], 60)
        assert ready, "no game was played within a minute"
        worker = int(os.read(reader, 100).split()[0])
        for pid in (proc.pid, worker):
            rss = next(int(line.split()[1]) for line in Path(f"/proc/{pid}/status").read_text().splitlines()
                       if line.startswith("VmRSS"))
            assert rss < 400_000, f"process {pid} holds {rss} kB"
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        os.close(reader)


# --- stores and files --------------------------------------------------------------------


def _snapshot(*paths: Path) -> dict:
    return {p.name: (p.stat().st_size, p.stat().st_mtime_ns, p.read_bytes()) for p in paths if p.exists()}


def _killed_writer(db: Path, sql: str) -> None:
    """A program that writes ``db`` in WAL mode and dies before it checkpoints: its -wal and
    -shm stay beside the file, as a crashed program leaves them."""
    code = (f"import sqlite3, os; c = sqlite3.connect({str(db)!r}, isolation_level=None); "
            f"c.execute('PRAGMA journal_mode=WAL'); c.executescript({sql!r}); os._exit(9)")
    subprocess.run([sys.executable, "-c", code], check=False)
    assert Path(f"{db}-wal").exists()


def test_a_foreign_database_with_a_pending_log_is_refused_untouched(tmp_path, monkeypatch, capsys):
    db = tmp_path / "theirs.sqlite"
    _killed_writer(db, "CREATE TABLE notes (text); INSERT INTO notes VALUES ('precious');")
    files = [db, Path(f"{db}-wal"), Path(f"{db}-shm")]
    before = _snapshot(*files)
    code, _, err = rbt_here("tournament", "--bots", "random", "--db", str(db), cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 2 and "not an RBT Arena store" in err
    assert _snapshot(*files) == before


def test_a_store_of_another_tournament_with_a_pending_log_is_refused_untouched(tmp_path, monkeypatch, capsys):
    from tests.helpers import run_here

    run_here(tmp_path, "mine", bots=["random"], games=3, jobs=1)
    db = tmp_path / "mine.sqlite"
    _killed_writer(db, "UPDATE games SET duration = duration WHERE 1;")
    files = [db, Path(f"{db}-wal"), Path(f"{db}-shm")]
    before = _snapshot(*files)
    code, _, err = rbt_here("tournament", "--bots", "random", "--seed", "5", "--db", str(db), cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "holds a different tournament (seed: store has 0, asked 5)" in err
    assert _snapshot(*files) == before


@pytest.mark.slow
def test_commands_that_create_one_store_at_once_make_one_and_all_succeed(tmp_path):
    command = [*RBT, "tournament", "--bots", "random", "--games", "3", "--jobs", "1", "--db", "new.sqlite"]
    procs = [subprocess.Popen([*command, "--out", f"out{i}"], cwd=tmp_path, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for i in range(12)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0] * 12, [err for _, err in outs if "Traceback" in err or "error" in err]
    assert len({out for out, _ in outs}) == 1  # the same tables
    assert sqlite3.connect(tmp_path / "new.sqlite").execute("SELECT count(*) FROM games").fetchone()[0] == 3


def test_a_command_that_lost_the_race_to_create_the_store_leaves_the_winners_store_whole(tmp_path):
    """Two commands see no store and both build one; the first links it into place and plays into
    it. The second, building its own meanwhile, must not replace that store (its games would go
    to a file the first no longer reads: once it printed tables of 0 games)."""
    from tests.helpers import run_here
    from tournaments.storage.store import Store

    run_here(tmp_path, "race", bots=["random"], games=3, jobs=1)
    db = tmp_path / "race.sqlite"
    before = db.stat().st_ino
    store = Store.read(db)
    config = store.config
    store.close()
    Store._create(db, config)  # what the loser does once the winner's store is in place
    assert db.stat().st_ino == before
    assert sqlite3.connect(db).execute("SELECT count(*) FROM games").fetchone()[0] == 3
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".race")) == []  # its build is gone


@pytest.mark.parametrize("edit, message", [
    ("UPDATE games SET blind_return = 7 WHERE id = 1", "game id 1 has blind_return 7"),
    ("UPDATE games SET reason = 'won' WHERE id = 1", "ends with reason 'won'"),
    ("UPDATE tournament SET config = '{'", "its tournament settings are not readable"),
    ("DROP TABLE games", "no such table: games"),
])
def test_a_hand_edited_store_is_an_error_that_names_what_is_wrong(tmp_path, monkeypatch, capsys, edit, message):
    from tests.helpers import run_here

    run_here(tmp_path, "edited", bots=["random"], games=3, jobs=1)
    conn = sqlite3.connect(tmp_path / "edited.sqlite")
    conn.execute(edit)
    conn.commit()
    conn.close()
    code, _, err = rbt_here("tournament", "--bots", "random", "--games", "3", "--db", "edited.sqlite", "--out", "o",
                            cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_moves_edited_by_hand_leave_the_tables_right_and_replays_refuse_them(tmp_path):
    from tests.helpers import run_here
    from tournaments.storage.store import Store, StoreError

    run_here(tmp_path, "moves", bots=["random"], games=3, jobs=1)
    conn = sqlite3.connect(tmp_path / "moves.sqlite")
    conn.execute("UPDATE games SET moves = 'oops' WHERE id = 2")
    conn.commit()
    again = run_here(tmp_path, "moves", bots=["random"], games=3, jobs=1)
    assert again.played == 0 and again.results["games"] == 3
    store = Store.open(tmp_path / "moves.sqlite", {"seed": 0})
    with pytest.raises(StoreError, match="game id 2 has unreadable moves"):
        store.games()


def test_a_damaged_page_is_one_line(tmp_path, monkeypatch, capsys):
    from tests.helpers import run_here

    run_here(tmp_path, "broken", bots=["random"], games=200, jobs=1)
    db = tmp_path / "broken.sqlite"
    data = bytearray(db.read_bytes())
    data[4096 * 2: 4096 * 2 + 200] = b"\xff" * 200  # a page of the games table
    db.write_bytes(bytes(data))
    code, _, err = rbt_here("tournament", "--bots", "random", "--games", "200", "--db", str(db), "--out", "o",
                            cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "may be damaged" in err and len(err.strip().splitlines()) == 1


@pytest.fixture
def read_only():
    """Make a path unwritable, even for root (``chattr +i``; ``chmod`` for other users); undone after."""
    made: list[Path] = []

    def make(path: Path) -> Path:
        if os.geteuid() == 0:
            if subprocess.run(["chattr", "+i", str(path)], capture_output=True).returncode != 0:
                pytest.skip("this file system cannot make a file immutable (chattr +i), and root writes anything else")
        else:
            path.chmod(0o555 if path.is_dir() else 0o444)
        made.append(path)
        return path

    yield make
    for path in made:
        if os.geteuid() == 0:
            subprocess.run(["chattr", "-i", str(path)], capture_output=True)
        else:
            path.chmod(0o755 if path.is_dir() else 0o644)


def test_unwritable_outputs_and_stores_are_one_line_and_nothing_is_written(tmp_path, monkeypatch, capsys, read_only):
    from tests.helpers import run_here

    (tmp_path / "a_file").write_text("x")
    locked = tmp_path / "locked"
    locked.mkdir()
    run_here(tmp_path, "ok", bots=["random"], games=2, jobs=1)
    store = read_only(tmp_path / "ok.sqlite")
    read_only(locked)
    cases = [
        (["--out", "a_file"], "is a file, not a directory"),
        (["--out", "locked/out"], "cannot create the output directory"),
        (["--db", "locked/new.sqlite"], "cannot write the store's into"),
        (["--db", str(store)], "cannot be written"),
        (["--db", "/dev/null"], "is not a regular file"),
    ]
    for args, message in cases:
        code, _, err = rbt_here("tournament", "--bots", "random", "--games", "2", *args, cwd=tmp_path,
                                monkeypatch=monkeypatch, capsys=capsys)
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1, (args, err)
    assert not Path("/dev/null-journal").exists() and not Path("/dev/null-wal").exists()
    assert sorted(p.name for p in locked.iterdir()) == []
    code, _, err = rbt_here("reproduce", "--out", "a_file", "--episodes", "1", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 2 and "is a file, not a directory" in err
    monkeypatch.setenv("RBT_CACHE_DIR", str(tmp_path / "a_file"))
    code, _, err = rbt_here("solve", "--window", "3x3", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "solver cache" in err and len(err.strip().splitlines()) == 1


# --- bots that fail before any game ---------------------------------------------------------


@pytest.mark.parametrize("spec, message", [
    ("hostile.py:BadInit", "RuntimeError: no model file"),
    ("hostile.py:NoSeat", "can sit no seat"),
    ("hostile.py:Misspelt", "each must be 'blind' or 'sighted', not 'Blind', 'sighted '"),
    ("hostile.py:Missing", "bot file 'hostile.py' has no class 'Missing'"),
])
@pytest.mark.parametrize("command", [pytest.param("match", marks=pytest.mark.slow), "evaluate",
                                     pytest.param("tournament", marks=pytest.mark.slow)])  # isolated loads: 0.4 s each
def test_a_bot_that_cannot_be_made_is_one_line_naming_it(hostile, monkeypatch, capsys, spec, message, command):
    args = {"match": ["match", spec, "random", "--games", "1"], "evaluate": ["evaluate", spec, "random"],
            "tournament": ["tournament", "--bots", spec, "random", "--games", "1", "--db", "t.sqlite"]}[command]
    code, _, err = rbt_here(*args, cwd=hostile, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_a_bot_file_that_exits_at_import_is_an_error_not_the_end_of_the_program(tmp_path, monkeypatch, capsys):
    (tmp_path / "quitter.py").write_text("import sys\nsys.exit(4)\n")
    for args in (["tournament", "--bots", "quitter.py,random", "--games", "1"], ["match", "quitter.py", "random"],
                 ["match", "quitter.py", "random", "--isolate", "none"]):  # isolated, then in this very process
        code, _, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
        assert code == 2 and "it called sys.exit(4)" in err, err
        assert len(err.strip().splitlines()) == 1


BAD_POLICIES = '''
import numpy as np
from bots import PolicyBot


class Unnormalised(PolicyBot):
    seats = ("blind",)
    def blind_policy(self, history):
        return np.full(9, 2.0)


class Negative(PolicyBot):
    seats = ("blind",)
    def blind_policy(self, history):
        p = np.zeros(9); p[0], p[1] = 1.5, -0.5
        return p


class NotANumber(PolicyBot):
    seats = ("blind",)
    def blind_policy(self, history):
        return np.full(9, np.nan)
'''


@pytest.mark.parametrize("cls, message", [("Unnormalised", "sums to 18.0, not 1"),
                                          ("Negative", "negative probability"), ("NotANumber", "non-finite")])
def test_a_distribution_that_is_not_one_is_refused_by_evaluation_and_forfeits_in_play(tmp_path, monkeypatch, capsys,
                                                                                      cls, message):
    (tmp_path / "bad.py").write_text(BAD_POLICIES)
    code, _, err = rbt_here("evaluate", f"bad.py:{cls}", "random", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and f"bad.py:{cls}" in err
    code, out, _ = rbt_here("match", f"bad.py:{cls}", "random", "--games", "3", "--json", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and json.loads(out)["forfeit"] == 3


# --- the command line ------------------------------------------------------------------------


@pytest.mark.slow  # real processes (isolated bots, shell pipes): 3 s
def test_a_reader_that_goes_away_still_leaves_the_results(tmp_path):
    proc = subprocess.Popen(f"{sys.executable} -m tournaments.cli tournament --bots random --games 5 | head -2",
                            shell=True, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            executable="/bin/bash")
    out, err = proc.communicate(timeout=120)
    assert len(out.splitlines()) == 2 and "Traceback" not in err
    assert (tmp_path / "results" / "default" / "results.json").exists()
    status = subprocess.run(f"{sys.executable} -m tournaments.cli tournament --bots random --games 5 "
                            "| head -2 >/dev/null; echo ${PIPESTATUS[0]}", shell=True, cwd=tmp_path,
                            capture_output=True, text=True, executable="/bin/bash")
    assert status.stdout.strip() in ("0", "141")  # all written before the reader left, or not: never an error
    closed = subprocess.run(f"{sys.executable} -m tournaments.cli tournament --bots random --games 5 "
                            "--db b.sqlite --out b | head -0; echo ${PIPESTATUS[0]}", shell=True, cwd=tmp_path,
                            capture_output=True, text=True, executable="/bin/bash")
    assert closed.stdout.strip() == "141" and "Traceback" not in closed.stderr
    assert (tmp_path / "b" / "results.json").exists()


def test_a_time_limit_in_a_config_file_must_be_a_real_number_of_seconds(tmp_path, monkeypatch, capsys):
    for value in ("nan", "inf", "1e12", "-1", "0"):
        (tmp_path / "c.toml").write_text(f"bots = ['random']\nmove_timeout = {value}\n")
        code, _, err = rbt_here("tournament", "c.toml", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
        assert code == 2 and "'move_timeout' must be a number of seconds above 0 and at most 86400" in err, value
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("args, message", [
    (["--bots", "qmix:width=x"], "bot 'qmix' has no parameter 'width'"),
    (["--bots", "qmix:depth=x"], "parameter depth='x' of bot spec 'qmix:depth=x' must be a whole number"),
    (["--bots", "random,", "minimax"], "empty bot spec"),
    (["--bots", "q=minimax,random"], "starts with a parameter"),
    (["--isolate", "some"], "invalid choice: 'some'"),
])
def test_bot_lists_are_read_one_way(tmp_path, monkeypatch, capsys, args, message):
    code, _, err = rbt_here("tournament", *args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err


def test_a_spec_with_several_parameters_fits_in_a_bot_list(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("tournament", "--bots", "qmix:opponent_model=minimax,q=minimax,random", "--games", "2",
                            "--db", "t.sqlite", "--out", "o", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    assert {p["blind"] for p in _results(tmp_path / "o")["pairings"]} == {"qmix:opponent_model=minimax,q=minimax",
                                                                         "random"}
