"""``rbt tournament --backend ray``: the same results on a real local Ray cluster, faults, Ctrl-C, bad input."""

from __future__ import annotations

import os
import select
import signal
import socket
import sqlite3
import sys
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.helpers import skip_without  # noqa: E402

skip_without("ray")

from tests.helpers import clean_run, examples, rbt, start_gated  # noqa: E402
from tournaments import config as config_mod  # noqa: E402
from tournaments.running.ray_backend import (  # noqa: E402
    FLOOR,
    MAX_GAMES,
    TARGET,
    MissingBotFile,
    RayError,
    RaySession,
    _play,
    task_size,
)
from tournaments.tournament import run_tournament  # noqa: E402

pytestmark = pytest.mark.xdist_group("ray")  # one worker runs them all, on one cluster

SLOW = '''
import os, time
from bots import RandomBot


class Slow(RandomBot):
    """``random`` that thinks for 2 ms a move (a busy wait: it costs CPU, as a search would).
    Each one made says so in made.log, in the tournament's directory."""

    def __init__(self):
        with open("made.log", "a") as log:
            log.write(f"{os.getpid()}\\n")

    def act(self, observation, info):
        end = time.perf_counter() + 0.002
        while time.perf_counter() < end:
            pass
        return super().act(observation, info)
'''


FAULTY = '''
import os
from bots import RandomBot


class Faulty(RandomBot):
    """``random`` that raises in about one game in ten (the same games wherever they are played)."""

    def act(self, observation, info):
        if self.rng.random() < 0.03:
            raise RuntimeError("deliberate failure")
        return super().act(observation, info)


class Killer(RandomBot):
    """``random`` that ends its own process in the games whose seed is divisible by 7 (only
    its first move there), as a crashing extension would."""

    def reset(self, seat, rng, game):
        super().reset(seat, rng, game)
        self.doomed = int(rng.integers(7)) == 0

    def act(self, observation, info):
        if self.doomed:
            os._exit(3)
        return super().act(observation, info)
'''


@pytest.fixture(scope="module")
def cluster():
    """A local Ray cluster of one head node with 2 CPUs, shared by this module's tests."""
    import ray
    from ray.cluster_utils import Cluster

    made = Cluster(initialize_head=True, head_node_args={"num_cpus": 2, "include_dashboard": False})
    ray.init(address=made.address, log_to_driver=False, logging_level="ERROR")
    yield made
    ray.shutdown()
    made.shutdown()


def _config(tmp_path: Path, name: str, backend: str, **extra) -> config_mod.TournamentConfig:
    settings = {"bots": ["qmix", "random", "minimax", "maxbelief:ties=sample"], "games": 60, "seed": 3,
                "window": "2x2", "jobs": 2, "db": str(tmp_path / f"{name}.sqlite"), "out": str(tmp_path / name),
                "backend": backend, **extra}
    return config_mod.load(None, settings)


def tables_of(results: dict) -> tuple:
    return results["pairings"], results["standings"]


@pytest.mark.slow  # a Ray cluster takes 4 s to start and its tasks as long again: CI runs it
def test_the_ray_backend_gives_the_local_backends_results(cluster, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "slow.py").write_text(SLOW)
    (tmp_path / "faulty.py").write_text(FAULTY)
    extra = {"bots": ["qmix", "random", "slow.py", "faulty.py:Faulty"], "games": 12}
    local = run_tournament(_config(tmp_path, "local", "local", **extra))
    (tmp_path / "made.log").unlink()
    on_ray = run_tournament(_config(tmp_path, "ray", "ray", **extra))
    assert on_ray.played == local.played > 0
    # made once per process that plays it (each Ray worker's isolated bot, per seat), not per
    # task: its games went out in more tasks than that
    made = (tmp_path / "made.log").read_text().split()
    assert len(made) == len(set(made)) <= 1 + 2 * 2 * 3
    forfeits = sum(p["forfeits"] for p in on_ray.results["pairings"])
    assert forfeits > 0  # the faulty bot's, game by game the local backend's
    assert tables_of(on_ray.results) == tables_of(local.results)
    conn = sqlite3.connect(tmp_path / "ray.sqlite")
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    # resuming on the other backend plays nothing and changes nothing
    again = run_tournament(_config(tmp_path, "ray", "local", **extra))
    assert again.played == 0 and tables_of(again.results) == tables_of(local.results)


@pytest.mark.slow  # 18 s
def test_a_node_removed_mid_tournament_loses_nothing_and_counts_nothing_twice(cluster, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "slow.py").write_text(SLOW)
    extra = {"bots": ["slow.py", "random"], "games": 150}
    node = cluster.add_node(num_cpus=2)
    cluster.wait_for_nodes()
    removed = []

    def on_played(n: int) -> None:
        if not removed:  # the first batch is in: take the second node away while it plays
            cluster.remove_node(node, allow_graceful=False)
            removed.append(n)

    on_ray = run_tournament(_config(tmp_path, "faulty", "ray", **extra), on_played=on_played)
    assert removed
    local = run_tournament(_config(tmp_path, "clean", "local", **extra))
    assert tables_of(on_ray.results) == tables_of(local.results)
    conn = sqlite3.connect(tmp_path / "faulty.sqlite")
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    assert conn.execute("SELECT count(*), count(DISTINCT blind || '|' || sighted || '|' || game_index) FROM games"
                        ).fetchone() == (600, 600)  # four pairings (self-play included) of 150


@pytest.mark.slow
def test_a_bot_that_kills_its_ray_worker_forfeits_those_games_only(cluster, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "faulty.py").write_text(FAULTY)
    extra = {"bots": ["faulty.py:Killer", "random"], "games": 12, "isolate": "none"}  # in the worker itself
    on_ray = run_tournament(_config(tmp_path, "killed", "ray", **extra))
    local = run_tournament(_config(tmp_path, "local", "local", **extra))
    assert tables_of(on_ray.results) == tables_of(local.results)
    assert sum(p["forfeits"] for p in on_ray.results["pairings"]) > 0


@examples(300)
@given(per_game=st.floats(1e-7, 30.0), left=st.integers(1, 10**9), cpus=st.integers(1, 512))
def test_tasks_hold_at_least_ten_milliseconds_of_play_and_keep_every_cpu_busy(per_game, left, cpus):
    n = task_size(per_game, left, cpus)
    assert 1 <= n <= MAX_GAMES
    assert n * per_game >= FLOOR or n == MAX_GAMES  # never a task too short to pay for itself
    assert n * per_game < TARGET + per_game  # no longer than aimed at
    assert n <= max(-(-left // (2 * cpus)), -(-FLOOR // per_game))  # the end is shared out


def test_a_bot_file_missing_on_a_node_is_named():
    with pytest.raises(MissingBotFile, match="must exist at the same path on every node"):
        _play("/nowhere/bot.py", "random", [0], [1], config_mod.TournamentConfig().game, None, ["/nowhere/bot.py"],
              os.getcwd())


def test_the_backend_is_a_config_key_and_an_address_needs_it(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('bots = ["qmix", "random"]\nbackend = "ray"\naddress = "auto"\n')
    cfg = config_mod.load(str(path), {})
    assert (cfg.backend, cfg.address) == ("ray", "auto")
    path.write_text('backend = "spark"\n')
    with pytest.raises(config_mod.ConfigError, match="'backend' must be one of local, ray, got 'spark'"):
        config_mod.load(str(path), {})
    with pytest.raises(config_mod.ConfigError, match="an address is for the ray backend"):
        config_mod.load(None, {"address": "auto"})


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_address_is_one_line_and_exit_2(tmp_path):
    port = _free_port()  # nothing listens there
    proc = rbt("tournament", "--backend", "ray", "--address", f"127.0.0.1:{port}", "--games", "2", cwd=tmp_path,
               timeout=60, check=False)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        f"rbt tournament: error: cannot reach the Ray cluster at 127.0.0.1:{port}: Connection refused"]
    assert not (tmp_path / "results").exists() or not any((tmp_path / "results").glob("*/results.json"))


def test_a_missing_extra_says_which_pip_line_adds_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(RayError, match=r'the ray backend needs Ray: pip install -e "\.\[ray\]"'):
        RaySession(None, 1)


def _processes_with(text: str) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and int(entry.name) != os.getpid():
            try:
                if text.encode() in (entry / "cmdline").read_bytes():
                    found.append(int(entry.name))
            except OSError:
                pass
    return found


@pytest.mark.slow
def test_ctrl_c_exits_130_leaves_no_ray_process_and_resume_completes(tmp_path):
    ray_dir = tempfile.mkdtemp(prefix="rbt-ray-", dir="/tmp")  # short: Ray's sockets live under it
    proc, group = start_gated(tmp_path, 50, "stopped", ("--backend", "ray"), {"RAY_TMPDIR": ray_dir})
    ray_processes = _processes_with(ray_dir)
    assert ray_processes, "the Ray instance runs no process under its temporary directory"
    watches = [os.pidfd_open(pid) for pid in ray_processes if Path(f"/proc/{pid}").exists()]
    os.killpg(group, signal.SIGINT)  # Ctrl-C reaches the foreground process group
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "rbt tournament: interrupted" in err, err
    for watch in watches:  # a pidfd reads ready once its process has ended
        gone, _, _ = select.select([watch], [], [], 60)
        assert gone, "a Ray process this command started outlived it"
        os.close(watch)
    rbt("tournament", "--bots", "gate.py,random", "--games", "400", "--seed", "7", "--jobs", "2",
        "--db", "stopped.sqlite", "--out", "stopped", cwd=tmp_path)  # resumed on the local backend
    assert (tmp_path / "stopped/results.json").read_text() == clean_run(tmp_path)
