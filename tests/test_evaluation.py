"""Exact evaluation against Monte Carlo and independent computations ."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import bots
from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game
from tests.brute import brute_v
from tournaments.statistics.stats import mean_ci
from tournaments.studies.experiments import blind_histories, monte_carlo

PAPER_WINDOWS = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]


def _inside_ci(spec, sighted, window, episodes=4000, seed=1, rotate=False):
    """The exact value must lie in the Monte Carlo run's 95 % interval.

    Seeded, so deterministic. A 95 % interval misses 1 time in 20 by chance: over seeds 1-7,
    seeds 2, 4 and 5 each put one of the ten paper cases just outside (by under 0.006), and
    20,000-episode runs of qmix at 1x1 and 3x1 agree with the exact values to 0.004, so the
    evaluator is unbiased; a real bias larger than the interval fails for any seed."""
    exact = evaluate(bots.load(spec), bots.load(sighted), Game(window, rotate))
    total = exact.win + exact.draw + exact.loss + exact.illegal
    assert total == pytest.approx(1.0, abs=1e-9)
    rows = monte_carlo(spec, sighted, Game(window, rotate), episodes, seed, jobs=2)
    mean, half = mean_ci([r["blind_return"] for r in rows])
    assert abs(mean - exact.expected_return) <= half, (spec, window, mean, half, exact)
    illegal = np.mean([r["reason"] == "illegal" and r["winner"] == "sighted" for r in rows])
    se = np.sqrt(exact.illegal * (1 - exact.illegal) / episodes)
    assert abs(illegal - exact.illegal) <= 4 * se + 1e-9
    return exact


@pytest.mark.slow
@pytest.mark.parametrize("window", PAPER_WINDOWS, ids=lambda w: f"{w[0]}x{w[1]}")
@pytest.mark.parametrize("spec", ["qmix", "maxbelief"])
def test_exact_value_lies_in_the_monte_carlo_interval(spec, window):
    _inside_ci(spec, "random", window)


@pytest.mark.slow
@pytest.mark.parametrize("spec, sighted, window, rotate", [
    ("random", "random", (2, 2), False),
    ("minimax", "random", (2, 1), True),
    ("maxbelief:ties=sample", "random", (3, 1), False),
    ("qmix:opponent_model=minimax", "minimax", (2, 2), False),
    ("qmix", "minimax", (1, 1), False),
])
def test_other_bots_and_options_agree_with_monte_carlo(spec, sighted, window, rotate):
    _inside_ci(spec, sighted, window, episodes=2000, seed=7, rotate=rotate)


def test_full_window_gives_qmix_the_fully_observable_optimum():
    exact = evaluate(bots.load("qmix"), bots.load("random"), Game((3, 3)))
    assert exact.expected_return == pytest.approx(brute_v("." * 9, "X"), abs=1e-12)
    assert exact.illegal == 0.0


def test_sighted_first_and_perfect_play():
    ev = evaluate(bots.load("minimax"), bots.load("minimax"), Game((3, 3), blind_first=False))
    assert ev.win == 0.0 and ev.illegal == 0.0 and ev.draw == pytest.approx(1.0)
    ev = evaluate(bots.load("minimax"), bots.load("minimax"), Game((3, 3)))
    assert ev.draw == pytest.approx(1.0)


class LowestCell(bots.PolicyBot):
    """Sighted: always the lowest empty cell — not symmetric, so no state may be merged."""

    seats = ("sighted",)

    def policy(self, board):
        probs = np.zeros(9)
        probs[board.index(".")] = 1.0
        return probs


class CornerQMix(bots.QMixBot):
    """A subclass that breaks ties towards cell 0 and does not declare itself symmetric."""

    def decide(self, states, probs, allowed):
        out = super().decide(states, probs, allowed)
        best = np.flatnonzero(out == out.max())
        return np.eye(9)[best[0]]


@pytest.mark.parametrize("blind, sighted, window, rotate, blind_first", [
    pytest.param("maxbelief:ties=sample", "random", (3, 2), True, True, marks=pytest.mark.slow),
    ("qmix:opponent_model=minimax", "minimax", (3, 2), False, True),
    pytest.param("minimax", "random", (2, 2), False, True, marks=pytest.mark.slow),
    ("qmix", "random", (3, 2), False, False),
])
def test_merging_mirror_images_changes_no_number(blind, sighted, window, rotate, blind_first):
    game = Game(window, rotate, blind_first)
    merged = evaluate(bots.load(blind), bots.load(sighted), game)
    alone = evaluate(bots.load(blind), bots.load(sighted), game, symmetry=False)
    assert merged.nodes < alone.nodes
    for key, value in alone.to_dict().items():
        assert merged.to_dict()[key] == pytest.approx(value, abs=1e-12), key


@pytest.mark.parametrize("blind, sighted", [(CornerQMix(), bots.load("random")), (bots.load("qmix"), LowestCell())])
def test_a_bot_that_is_not_symmetric_is_evaluated_state_by_state(blind, sighted):
    merged = evaluate(blind, sighted, Game((2, 2)))
    alone = evaluate(blind, sighted, Game((2, 2)), symmetry=False)
    assert merged == alone


class Opaque(bots.Bot):
    def act(self, observation, info):
        return 0


def test_bots_that_cannot_be_evaluated_say_why():
    with pytest.raises(NotEvaluable, match="does not expose its move distribution"):
        evaluate(Opaque(), bots.load("random"))
    with pytest.raises(NotEvaluable, match="policy\\(board\\) returns None"):
        evaluate(bots.load("qmix"), Opaque())


def test_replayed_histories_match_the_game():
    rows = monte_carlo("qmix", "random", Game((2, 2)), 20, seed=1)
    for row in rows:
        turns = list(blind_histories(row))
        assert len(turns) == len(row["windows"])
        for history, board in turns:
            cells, contents = history[-1]
            assert "".join(board[c] for c in cells) == contents


def rbt(*args):
    return subprocess.run([sys.executable, "-m", "tournaments.cli", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.slow  # 1.2 s: the real command twice
def test_rbt_evaluate_json_and_text():
    proc = rbt("evaluate", "qmix", "random", "--window", "3x2", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data) == {"expected_return", "win", "draw", "loss", "illegal"}
    assert data["expected_return"] == pytest.approx(data["win"] - data["loss"] - data["illegal"])
    text = rbt("evaluate", "random", "minimax", "--window", "1x1")
    assert text.returncode == 0 and "expected blind return" in text.stdout


@pytest.mark.parametrize("args, message", [
    (["nobody", "random"], "unknown bot 'nobody'"),
    (["random", "qmix"], "bot 'qmix' cannot sit sighted"),
    (["qmix", "random", "--window", "2y2"], "window must look like 'RxC'"),
    (["qmix", "random", "--board", "4x4"], "supports only the 3x3 board with k=3"),
    (["random", "random", "--board", "4x4"], "exact evaluation supports only the 3x3 board"),
])
def test_rbt_evaluate_bad_input(args, message, capsys):
    from tournaments.cli import main

    try:
        code = main(["evaluate", *args])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2 and message in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_rbt_reproduce_writes_every_file(tmp_path):
    import csv

    out = tmp_path / "rep"
    proc = subprocess.run([sys.executable, "-m", "tournaments.cli", "reproduce", "--episodes", "200", "--out", str(out),
                           "--jobs", "2"], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    for name in ("table.csv", "table.md", "returns.png", "metrics.png", "belief.png"):
        assert (out / name).stat().st_size > 0, name
    rows = list(csv.DictReader((out / "table.csv").open()))
    policies = ("qmix", "maxbelief", "maxbelief:ties=sample", "optimal")
    assert len(rows) == 5 * len(policies)
    assert {(r["window"], r["policy"]) for r in rows} == {
        (w, p) for w in ("1x1", "2x1", "2x2", "3x1", "3x2") for p in policies}
    for r in rows:
        assert all(v != "" for v in r.values()), r
        assert int(r["episodes"]) == 200
        total = sum(float(r[k]) for k in ("exact_win", "exact_draw", "exact_loss", "exact_illegal"))
        assert abs(total - 1) < 1e-9
    for w in ("1x1", "2x1", "2x2", "3x1", "3x2"):
        exact = {r["policy"]: float(r["exact"]) for r in rows if r["window"] == w}
        assert exact["optimal"] >= max(exact.values()) - 1e-12, (w, exact)
    cell = {(r["window"], r["policy"]): r for r in rows}
    assert float(cell[("2x2", "qmix")]["paper"]) == 0.532
    assert float(cell[("1x1", "maxbelief:ties=sample")]["paper"]) == -0.197
    assert "Average blind return" in proc.stdout and "IoU" in proc.stdout


@pytest.mark.slow
def test_rbt_reproduce_no_optimal_leaves_out_the_optimal_rows(tmp_path, monkeypatch, capsys):
    from tests.helpers import rbt_here

    # In this process: the exact evaluations reuse the beliefs that earlier tests interned.
    code, out, err = rbt_here("reproduce", "--episodes", "10", "--no-optimal", "--out", "rep", "--jobs", "1",
                              cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0, err
    assert "optimal" not in (tmp_path / "rep" / "table.csv").read_text()
    assert "optimal" not in out


class HistoryRandom(bots.PolicyBot):
    """``random`` for the blind seat, written the way README suggests: from the whole history."""

    seats = ("blind",)

    def blind_policy(self, history):
        own = set(history[1::2])
        seen = {c for cells, contents in history[0::2] for c, ch in zip(cells, contents) if ch == "O"}
        free = [c for c in range(9) if c not in own | seen]
        return np.bincount(free, minlength=9) / len(free)


@pytest.mark.slow  # 1.3 s: the walk without tables
def test_a_user_bot_with_only_a_history_policy_is_evaluated_exactly():
    mine = evaluate(HistoryRandom(), bots.load("minimax"), Game((3, 3)))
    builtin = evaluate(bots.load("random"), bots.load("minimax"), Game((3, 3)))
    assert mine.nodes > builtin.nodes  # every history is its own state, and nothing is merged
    for key, value in builtin.to_dict().items():
        assert mine.to_dict()[key] == pytest.approx(value, abs=1e-12), key
