"""Adversaries: the sighted best response, the blind best response to any sighted bot, the bracket."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given
from hypothesis import strategies as st

import bots
from rbt_arena.exact.best_response import best_response, exploit
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game
from rbt_arena.rules.streams import Rng
from tests.brute import won
from tests.helpers import examples, rbt_here, rbt_quiet

BLIND = ("random", "minimax", "qmix", "maxbelief:ties=sample", "optimal")
FULL = Game(window=(3, 3))


def brute_exploit(spec: str) -> float:
    """The 3x3 window shows the whole board: the sighted seat minimises the blind bot's return over
    the plain game tree, the blind bot moving by ``blind_policy(history)`` (text boards, no tables,
    no information states)."""
    blind = bots.load(spec)
    blind.reset("blind", Rng(0), FULL)
    cells = tuple(range(9))

    @cache
    def blind_turn(board: str, history: tuple) -> float:
        history += ((cells, board),)
        total = 0.0
        for a, p in enumerate(blind.blind_policy(history)):  # type: ignore[attr-defined]
            if p == 0:
                continue
            if board[a] != ".":
                total -= p
                continue
            after = board[:a] + "X" + board[a + 1:]
            if won(after, "X"):
                total += p
            elif "." in after:
                total += p * sighted_turn(after, history + (a,))
        return total

    def sighted_turn(board: str, history: tuple) -> float:
        values = []
        for b in (i for i, ch in enumerate(board) if ch == "."):
            reply = board[:b] + "O" + board[b + 1:]
            values.append(-1.0 if won(reply, "O") else 0.0 if "." not in reply else blind_turn(reply, history))
        return min(values)

    return blind_turn("." * 9, ())


# random's history tree is the slow one; two in the quick tier
@pytest.mark.parametrize("spec", [b if b in ("minimax", "qmix") else pytest.param(b, marks=pytest.mark.slow)
                                  for b in BLIND if b != "random"])
@pytest.mark.slow  # 1.7 s: a 3x3-window best response per bot
def test_with_the_whole_board_in_view_the_best_response_is_minimax_over_the_game_tree(spec):
    assert exploit(bots.load(spec), FULL).expected_return == pytest.approx(brute_exploit(spec), abs=1e-12)


SKEWED = '''
import hashlib

import numpy as np

import bots


class Skewed(bots.PolicyBot):
    """A sighted bot whose policy is an arbitrary (hashed) distribution over the empty cells."""

    seats = ("sighted",)

    def __init__(self, salt: int = 0) -> None:
        self.salt = salt

    def policy(self, board):
        digest = hashlib.sha256(f"{self.salt}:{board}".encode()).digest()
        weights = np.array([digest[c] % 4 if ch == "." else 0 for c, ch in enumerate(board)], dtype=float)
        if weights.sum() == 0:
            weights = np.array([ch == "." for ch in board], dtype=float)
        return weights / weights.sum()
'''
_NAMESPACE: dict = {}
exec(SKEWED, _NAMESPACE)
Skewed = _NAMESPACE["Skewed"]


@pytest.mark.slow  # 30 s: the recursion on bots the layered engine does not take
@examples(4, suppress_health_check=[HealthCheck.too_slow])
@given(salt=st.integers(0, 10**6), spec=st.sampled_from(BLIND), window=st.sampled_from(["3x2", "3x1"]))
def test_no_sighted_policy_does_better_than_the_best_response(salt, spec, window):
    game = Game.make(window=window)
    worst = exploit(bots.load(spec), game).expected_return
    for sighted in (Skewed(salt), bots.load("random"), bots.load("minimax")):
        assert worst <= evaluate(bots.load(spec), sighted, game).expected_return + 1e-12


@pytest.mark.parametrize("window", ["3x1", "2x2", "1x1"])
def test_the_best_response_is_at_least_as_strong_as_every_built_in_sighted_bot(window):
    game = Game.make(window=window)
    worst = exploit(bots.load("qmix"), game).expected_return
    assert worst <= evaluate(bots.load("qmix"), bots.load("minimax"), game).expected_return + 1e-12
    assert worst < evaluate(bots.load("qmix"), bots.load("random"), game).expected_return


@pytest.mark.slow  # 1.2 s of played games
def test_the_bestresponse_bot_plays_what_the_exact_value_says(tmp_path):
    exact = exploit(bots.load("maxbelief:ties=sample"), Game(window=(3, 2))).expected_return
    out = json.loads(rbt_quiet("match", "maxbelief:ties=sample", "bestresponse:to=maxbelief:ties=sample",
                               "--window", "3x2", "--games", "400", "--json", cwd=tmp_path)[1])
    assert abs(out["expected_return"] - exact) < 1.2 * out["ci95"] + 1e-9, (out, exact)


def test_the_bestresponse_bot_falls_back_against_a_bot_it_does_not_know(tmp_path):
    out = json.loads(rbt_quiet("match", "random", "bestresponse:to=qmix", "--window", "3x2", "--games", "100",
                               "--json", cwd=tmp_path)[1])
    assert out["forfeit"] == 0 and out["expected_return"] < 0


def skewed_file(tmp_path: Path) -> str:
    path = tmp_path / "skewed.py"
    path.write_text(SKEWED)
    return str(path)


def test_optimal_against_a_bot_model_is_the_named_model_when_they_agree():
    game = Game(window=(2, 2))
    named = evaluate(bots.load("optimal:opponent_model=minimax"), bots.load("minimax"), game)
    as_bot = evaluate(bots.load("optimal:opponent_model=bot:minimax"), bots.load("minimax"), game)
    assert as_bot.row == named.row


@pytest.mark.slow  # 3 s at 3x3, 4 s at 3x2: the solver's own tests keep bot models in the quick tier
@pytest.mark.parametrize("window", ["3x3", "3x2"])
def test_optimal_is_the_blind_best_response_to_any_sighted_policy_bot(tmp_path, window):
    """An asymmetric user bot as the model: the solver must not merge mirror images, so its value is
    what its policy really scores, and no built-in blind bot scores more."""
    game, path = Game.make(window=window), skewed_file(tmp_path)
    sighted = bots.load(path)
    optimal = bots.load(f"optimal:opponent_model=bot:{path}")
    best = evaluate(optimal, sighted, game).expected_return
    from bots.builtin.belief_options import model_for
    from bots.builtin.optimal import solver_for

    assert solver_for(game, model_for(bots.load(path), game)).value() == pytest.approx(best, abs=1e-12)
    for spec in BLIND:
        assert evaluate(bots.load(spec), bots.load(path), game).expected_return <= best + 1e-12


@pytest.mark.slow
def test_the_bracket_is_consistent():
    from tournaments.studies.value import bracket

    blind = ("random", "qmix", "maxbelief:ties=sample", "optimal:opponent_model=minimax")
    b = bracket(Game(window=(3, 2)), blind=blind)
    assert b.lower <= b.upper
    for row in b.blind:
        assert row.best_response <= min(row.random, row.minimax) + 1e-12
        for col in b.sighted:
            assert row.best_response <= col.blind_best_response + 1e-12
    assert bracket(FULL).lower == bracket(FULL).upper == pytest.approx(0.0, abs=1e-12)  # tic-tac-toe is a draw


def test_at_3x2_the_bracket_closes_the_game_is_worth_0():
    """optimal against a nearly perfect opponent model concedes nothing to the sighted seat that
    knows it, and minimax concedes nothing to the blind seat's best response: V = 0 exactly."""
    from tournaments.studies.value import bracket

    b = bracket(Game(window=(3, 2)), blind=("optimal:opponent_model=epsilon:0.01",), sighted=("minimax",),
                equilibrium=False)  # the bots alone
    assert b.lower == pytest.approx(0.0, abs=1e-12) and b.upper == pytest.approx(0.0, abs=1e-12)


def test_rbt_exploit_prints_the_evaluate_format(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("exploit", "qmix", "--window", "3x2", "--json", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    data = json.loads(out)
    assert code == 0 and set(data) == {"expected_return", "win", "draw", "loss", "illegal", "seconds",
                                       "exploitability"}
    assert data["expected_return"] == pytest.approx(exploit(bots.load("qmix"), Game(window=(3, 2))).expected_return)


@pytest.mark.parametrize("args, message", [
    (["exploit", "bestresponse"], "cannot sit blind"),
    (["exploit", "minimax", "--window", "4x4"], "does not fit"),
    (["exploit", "qmix:belief=particles"], "cannot be evaluated exactly"),
    (["exploit", "nobody"], "unknown bot 'nobody'"),
    (["evaluate", "optimal:opponent_model=bot:qmix", "random"], "needs a sighted bot with a policy"),
    (["match", "random", "bestresponse:to=minimax:x=1"], "has no parameter 'x'"),
])
def test_bad_adversary_input_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys, args, message):
    code, out, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err


def test_a_blind_bot_without_a_move_distribution_is_refused(tmp_path, monkeypatch, capsys):
    path = tmp_path / "plain.py"
    path.write_text("import bots\n\nclass Plain(bots.Bot):\n    seats = ('blind',)\n\n"
                    "    def act(self, observation, info):\n        return 4\n")
    code, _, err = rbt_here("exploit", str(path), cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "does not expose its move distribution" in err


@pytest.mark.slow  # 1 s of best responses
def test_the_best_response_needs_no_reset_by_the_caller():
    blind = bots.load("minimax")
    assert best_response(blind, Game(window=(3, 1))).evaluation().expected_return == pytest.approx(
        exploit(bots.load("minimax"), Game(window=(3, 1))).expected_return)


@pytest.mark.slow  # 1.5 s: rbt exploit end to end; the exact values are checked quicker above
def test_rbt_exploit_counts_the_decision_points_it_solved(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("exploit", "qmix", "--window", "2x2", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    points = best_response(bots.load("qmix"), Game(window=(2, 2))).evaluation(layered=False).nodes
    assert code == 0 and f"exact, {points:,} sighted decision points" in out
