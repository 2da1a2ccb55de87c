"""SPRT on paired games: the statistics, calibration, resume, bad input, gauntlets."""

from __future__ import annotations

import json
import math
import os
import signal
import sqlite3
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from rbt_arena.rules.game import Game, Seat
from tests.helpers import RBT, examples, rbt, rbt_here, rbt_quiet
from tournaments.running.paired import PairPlan, SprtState, play_pairs
from tournaments.statistics.sprt import SCORES, Sprt, estimate, most_likely

counts = st.lists(st.integers(0, 400), min_size=5, max_size=5).filter(lambda c: sum(c) > 0)


def t_of(p):
    mu = sum(a * q for a, q in zip(SCORES, p))
    return (mu - 0.5) / math.sqrt(sum(q * (a - mu) ** 2 for a, q in zip(SCORES, p)))


def loglik(observed, p):
    return sum(q * math.log(x) for q, x in zip(observed, p))


@examples(60)
@given(c=counts, t=st.floats(-0.3, 0.3), seed=st.integers(0, 2**32 - 1))
def test_the_most_likely_distribution_meets_the_constraint_and_beats_every_other_that_does(c, t, seed):
    observed = [max(x, 1e-3) for x in c]
    observed = [x / sum(observed) for x in observed]
    p = most_likely(observed, t)
    assert p is not None and abs(sum(p) - 1) < 1e-9 and min(p) > 0
    assert t_of(p) == pytest.approx(t, abs=1e-7)
    # Other distributions with the same t: mix a random one with a point mass until t matches.
    rng = np.random.default_rng(seed)
    for _ in range(20):
        q = rng.dirichlet(np.ones(5))
        for corner in (0, 4):
            e = np.eye(5)[corner]
            f = lambda lam, q=q, e=e: t_of((1 - lam) * q + lam * e + 1e-12) - t  # noqa: E731
            lo, hi = 0.0, 0.999999
            if f(lo) * f(hi) > 0:
                continue
            for _ in range(80):
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
            r = (1 - lo) * q + lo * e + 1e-12
            assert loglik(observed, r / r.sum()) <= loglik(observed, p) + 1e-9


@given(c=counts, k=st.integers(2, 5))
def test_the_llr_grows_with_the_evidence(c, k):
    s = Sprt(0, 5)
    assert s.llr([k * x for x in c]) == pytest.approx(k * s.llr(c), rel=1e-6, abs=1e-9) or 0 in c


def test_the_llr_sign_follows_the_data():
    s = Sprt(0, 5)
    assert s.llr([5, 20, 300, 60, 15]) > 0 > s.llr([15, 60, 300, 20, 5])
    assert s.decision(3.0) == "H1" and s.decision(-3.0) == "H0" and s.decision(0.0) == "inconclusive"
    assert round(s.lower, 3) == -2.944 and round(s.upper, 3) == 2.944


def test_the_estimate_of_a_known_pentanomial():
    e = estimate([0, 0, 50, 0, 50])  # NEW scores 0.75 a game, half its pairs won, half drawn
    assert e.score_difference == pytest.approx(0.5)
    assert e.elo == pytest.approx(-400 * math.log10(1 / 0.75 - 1))
    assert e.elo_ci95[0] < e.elo < e.elo_ci95[1] and e.los > 0.999


def sequential(plan, game, seed, sprt, max_pairs, streams):
    state = SprtState(sprt)
    for b in play_pairs(plan, game, seed, range(max_pairs), streams):
        state.add(b)
        if state.decision != "inconclusive":
            break
    return state


@pytest.mark.slow
def test_a_bot_against_itself_rarely_accepts_h1():
    """The same bot under two spellings, each with its own draws (paired draws would make the
    two games identical): H1 in at most α of 200 runs."""
    plan = PairPlan("random", "random:", Seat.BLIND, ("random",))
    sprt = Sprt(0, 40, 0.05, 0.05)  # wide bounds, so that 120 pairs often decide
    decisions = [sequential(plan, Game(window=(2, 2)), seed, sprt, 120, None).decision for seed in range(200)]
    assert decisions.count("inconclusive") < 200  # the test does decide, and for H0
    assert decisions.count("H1") <= 0.05 * 200, decisions.count("H1")


@pytest.mark.slow  # 0.8 s of paired games
def test_a_clearly_better_bot_is_accepted_quickly(tmp_path):
    data = json.loads(rbt_quiet("sprt", "qmix", "maxbelief:ties=sample", "--window", "2x2", "--json", "--jobs", "1",
                                cwd=tmp_path)[1])
    assert data["decision"] == "H1" and data["pairs"] < 1000, data
    assert set(data) >= {"decision", "llr", "lower", "upper", "pairs", "penta", "elo", "elo_ci95", "los"}
    assert data["exact_score_difference"] == pytest.approx(0.1534, abs=1e-4)  # (0.803 − 0.496) / 2
    assert abs(data["score_difference"] - data["exact_score_difference"]) < data["score_difference_ci95"]
    assert data["llr"] >= data["upper"] and sum(data["penta"]) == data["pairs"]


def test_pairs_stored_by_the_command_are_the_pairs_played_here(tmp_path):
    data = json.loads(rbt_quiet("sprt", "qmix", "maxbelief", "--window", "3x2", "--max-pairs", "100", "--json",
                                "--jobs", "2", cwd=tmp_path)[1])
    plan = PairPlan("qmix", "maxbelief", Seat.BLIND, ("random",))
    bins = play_pairs(plan, Game(window=(3, 2)), 0, range(data["pairs"]))
    assert [bins.count(k) for k in range(5)] == data["penta"]


def test_paired_games_measure_a_difference_more_precisely_than_independent_ones():
    game, n = Game(window=(2, 2)), 1500
    plan = PairPlan("qmix", "maxbelief", Seat.BLIND, ("random",))
    paired = np.array(play_pairs(plan, game, 0, range(n))) / 2 - 1  # score difference of each pair
    from bots import load
    from bots.batch import play_games
    from rbt_arena.rules.streams import game_seed

    def scores(spec, seed):
        records = play_games(load(spec), load("random"), game, [game_seed(seed, i) for i in range(n)])
        return np.array([(r.blind_return + 1) / 2 for r in records])

    unpaired = scores("qmix", 0) - scores("maxbelief", 1)  # the same bots on independent seeds
    assert paired.std() < 0.7 * unpaired.std()


@pytest.mark.slow  # 3 s: a real sprt process, killed
def test_a_killed_test_resumes_to_the_same_decision_and_stored_pairs(tmp_path):
    args = ["sprt", "qmix", "maxbelief", "--window", "2x2", "--elo1", "10", "--max-pairs", "700", "--json",
            "--jobs", "1"]
    whole = tmp_path / "whole"
    whole.mkdir()
    expected = json.loads(rbt(*args, cwd=whole).stdout)
    part = tmp_path / "part"
    part.mkdir()
    proc = subprocess.Popen([*RBT, *args], cwd=part, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    line = proc.stderr.readline()  # the first batch is stored: kill it in the middle of the next
    assert line.startswith("Pairs 64"), line
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    resumed = json.loads(rbt(*args, cwd=part).stdout)
    assert {k: resumed[k] for k in ("decision", "llr", "pairs", "penta")} == \
        {k: expected[k] for k in ("decision", "llr", "pairs", "penta")}

    def rows(directory: Path):
        with sqlite3.connect(directory / "results" / "sprt.sqlite") as conn:
            return sorted(conn.execute("SELECT blind, sighted, game_index, seed, moves, windows, blind_return "
                                       "FROM games").fetchall())

    assert rows(part) == rows(whole)


@pytest.mark.parametrize("args, message", [
    (["--elo0", "5", "--elo1", "5"], "elo0 must be below elo1"),
    (["--alpha", "0"], "alpha must be between 0 and 1"),
    (["--beta", "1.5"], "beta must be between 0 and 1"),
    (["--alpha", "0.6", "--beta", "0.5"], "alpha + beta must be below 1"),
    (["--elo1", "nan"], "expected a finite number"),
])
def test_bad_sprt_bounds_are_one_line_and_leave_the_store_alone(tmp_path, monkeypatch, capsys, args, message):
    code, _, err = rbt_here("sprt", "qmix", "maxbelief", *args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "results").exists()


@pytest.fixture(scope="module")
def a_store(tmp_path_factory) -> Path:
    """A store written by the real command (copied by each test that must leave one alone)."""
    where = tmp_path_factory.mktemp("store")
    rbt_quiet("tournament", "--bots", "random", "--games", "3", "--db", "kept.sqlite", "--out", "o", cwd=where)
    return where / "kept.sqlite"


@pytest.mark.parametrize("bots_, message", [
    (["bestresponse", "qmix"], "cannot sit blind"),
    (["nobody", "qmix"], "unknown bot 'nobody'"),
    (["qmix", "maxbelief", "--against", "qmix"], "cannot sit sighted"),
    (["qmix", "maxbelief", "--head-to-head"], "cannot sit sighted"),
    (["qmix", "qmix"], "the same spec"),
])
@pytest.mark.slow  # 1.4 s
def test_bad_sprt_bots_are_one_line_and_leave_the_store_alone(tmp_path, monkeypatch, capsys, bots_, message,
                                                              a_store):
    db = tmp_path / "kept.sqlite"
    db.write_bytes(a_store.read_bytes())
    before = db.read_bytes()
    code, _, err = rbt_here("sprt", *bots_, "--db", str(db), cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert db.read_bytes() == before


def test_head_to_head_pairs_swap_the_seats():
    plan = PairPlan("minimax", "random", head_to_head=True)
    assert plan.games(0) == (("minimax", "random"), ("random", "minimax"))
    bins = play_pairs(plan, Game(window=(3, 3)), 0, range(50))
    assert sum(bins) / len(bins) > 3  # minimax, seeing everything, wins almost every game of both seats


def test_a_gauntlet_plays_only_the_new_bot_s_games(tmp_path):
    rbt_quiet("tournament", "--gauntlet", "minimax", "--bots", "random,qmix", "--games", "10", "--db", "g.sqlite",
              "--out", "g", cwd=tmp_path)
    results = json.loads((tmp_path / "g" / "results.json").read_text())
    pairs = {(p["blind"], p["sighted"]) for p in results["pairings"]}
    assert pairs == {("minimax", "random"), ("random", "minimax"), ("qmix", "minimax")}
    assert results["config"]["gauntlet"] == "minimax"
    assert {s["bot"] for s in results["standings"]} == {"minimax", "random", "qmix"}


def test_sighted_bots_are_tested_in_the_sighted_seat(tmp_path):
    data = json.loads(rbt_quiet("sprt", "minimax", "random", "--seat", "sighted", "--window", "2x2", "--json",
                                "--jobs", "1", cwd=tmp_path)[1])
    assert data["decision"] == "H1" and data["pairs"] < 300, data
    # qmix (blind) scores +0.803 against random and −0.840 against minimax: minimax is ahead by 1.643/2 a game
    assert data["exact_score_difference"] == pytest.approx((0.802862 + 0.839844) / 2, abs=1e-5)
