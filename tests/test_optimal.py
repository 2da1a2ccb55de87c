"""The Bayes-optimal blind bot and its solver (issue: beyond the paper)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import bots
from rbt_arena import cache
from rbt_arena.belief.exact import Belief
from rbt_arena.belief.nodes import tracker
from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import INDEX, board_from_text
from tests.brute import brute_v


def test_full_window_optimum_is_the_fully_observable_optimum():
    assert Solver(Game((3, 3))).solve(use_cache=False) == pytest.approx(brute_v("." * 9, "X"), abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("window", [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)], ids=lambda w: f"{w[0]}x{w[1]}")
def test_optimal_is_at_least_qmix_and_maxbelief_and_its_evaluation_is_its_value(window):
    game = Game(window)
    value = Solver(game).solve()
    for spec in ("qmix", "maxbelief"):
        assert value >= evaluate(bots.load(spec), bots.load("random"), game).expected_return - 1e-12
    assert evaluate(bots.load("optimal"), bots.load("random"), game).expected_return == pytest.approx(value, abs=1e-12)


def test_a_two_state_belief_checked_by_hand():
    """X to move; O at 2 and 3 were seen, O's third mark is at 4 or 5 (equally likely). From the
    next turn on a 3x3 window shows everything, so only this move is made in the dark:

        A = XXO/OO./X..   (O threatens 5)      B = XXO/O.O/X..   (O threatens 4 and 8)

    X at 5: A draws, B illegal -> -1/2.   X at 4: A illegal, B: O wins at 8 or X wins at 8 -> -1/2.
    X at 7: A: O wins at 5 or draws -> -1/2; B: O wins either way -> -1; total -3/4.
    X at 8: A: O wins at 5 or draws -> -1/2; B: O wins at 4 or X wins at 4 -> 0; total -1/4.
    Every other cell is occupied in both: -1. So 8 is the unique optimal move, worth -1/4."""
    a, b = INDEX[board_from_text("XXOOO.X..")], INDEX[board_from_text("XXOO.OX..")]
    solver = Solver(Game((3, 3)), tracker=tracker("uniform", True))
    node = solver.tracker.intern(Belief(np.array(sorted([a, b]), dtype=np.int32), np.array([0.5, 0.5])))
    q = solver.values(node)
    assert list(q) == [-1, -1, -1, -1, -0.5, -0.5, -1, -0.75, -0.25]


def test_the_optimal_bot_plays_games_quickly_after_the_solve():
    from bots.play import play_game

    game = Game((3, 2))
    bot = bots.load("optimal")
    bot.prepare(game)
    for i in range(300):
        assert play_game(bot, bots.load("random"), game, seed=i).error is None


def test_corrupt_or_truncated_cache_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("RBT_CACHE_DIR", str(tmp_path))
    solver = Solver(Game((3, 3)))
    value = solver.solve()
    path = tmp_path / solver.cache_name
    good = path.read_bytes()
    assert cache.load(solver.cache_name, solver.cache_meta) is not None
    for broken in (good[: len(good) // 2], b"garbage", good[:-40] + b"x" * 40):
        path.write_bytes(broken)
        assert cache.load(solver.cache_name, solver.cache_meta) is None
        again = Solver(Game((3, 3)))
        assert again.solve() == value and not again.loaded  # solved afresh, not trusted
        assert cache.load(solver.cache_name, solver.cache_meta) is not None  # and rewritten
    assert cache.load(solver.cache_name, "some other table") is None  # stale: not for this


@pytest.mark.slow  # 1.1 s: two solver processes
def test_two_processes_solving_at_once_leave_a_valid_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("RBT_CACHE_DIR", str(tmp_path))
    env = dict(os.environ)
    cmd = [sys.executable, "-m", "tournaments.cli", "solve", "--window", "3x3"]
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    outs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), outs
    assert all("+0.994792" in out for out, _ in outs)
    solver = Solver(Game((3, 3)))
    assert cache.load(solver.cache_name, solver.cache_meta) is not None
    assert [f.name for f in tmp_path.iterdir()] == [solver.cache_name]  # no temporary files left
    third = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert "from the cache" in third.stdout


def test_paper_policy_names_for_the_optimal_row():
    from tournaments.studies.reproduce import paper_value

    assert paper_value("2x2", "optimal") == ("n/a", "n/a")
    assert paper_value("2x2", "qmix") == (0.532, 0.06)


def test_rbt_solve_bad_model():
    proc = subprocess.run([sys.executable, "-m", "tournaments.cli", "solve", "--opponent-model", "smart"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "unknown opponent model 'smart'" in proc.stderr
