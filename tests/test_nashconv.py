"""NashConv of a pair of bots and a bot's exploitability (rbt nashconv, rbt exploit, rbt value's
column): each against its parts, computed independently."""

from __future__ import annotations

import json

import pytest

import bots
from bots.builtin.belief_options import model_for
from bots.builtin.optimal import solver_for
from rbt_arena.exact.best_response import exploit
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import reset_for_engine
from rbt_arena.rules.game import Game, Seat
from tests.helpers import rbt_here
from tournaments.studies.nashconv import nashconv


@pytest.mark.parametrize("blind, sighted", [
    ("qmix", "minimax"),
    pytest.param("random", "random", marks=pytest.mark.slow),  # 2-6 s each: random's best responses are wide
    pytest.param("maxbelief", "random", marks=pytest.mark.slow),
])
def test_nashconv_is_the_two_best_response_gains(blind, sighted):
    game = Game(window=(3, 2))
    nc = nashconv(blind, sighted, game)
    value = evaluate(bots.load(blind), bots.load(sighted), game).expected_return
    model = bots.load(sighted)
    reset_for_engine(model, Seat.SIGHTED, game)
    optimal = solver_for(game, model_for(model, game)).value()
    worst = exploit(bots.load(blind), game).expected_return
    assert nc.value == pytest.approx(value, abs=1e-12)
    assert nc.blind_gain == pytest.approx(optimal - value, abs=1e-12) and nc.blind_gain >= 0
    assert nc.sighted_gain == pytest.approx(value - worst, abs=1e-12) and nc.sighted_gain >= 0
    assert nc.nashconv == pytest.approx(optimal - worst, abs=1e-12)


def test_an_equilibrium_pair_has_no_gain():
    nc = nashconv("minimax", "minimax", Game(window=(3, 3)))  # tic-tac-toe: perfect play is an equilibrium
    assert nc.nashconv == 0.0 and nc.value == 0.0


@pytest.mark.slow  # 4 s: the 2x2 window's exact engines
def test_rbt_nashconv_prints_both_gains(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("nashconv", "qmix", "minimax", "--window", "2x2", "--json", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    data = json.loads(out)
    assert code == 0 and data["nashconv"] == pytest.approx(data["blind_gain"] + data["sighted_gain"], abs=1e-12)
    assert data["value"] == pytest.approx(-0.839844, abs=1e-6) and data["sighted_gain"] == 0.0  # minimax is its BR


@pytest.mark.slow  # 4 s: the equilibrium's LP at 3x3, before the refusal
def test_rbt_nashconv_refuses_a_sighted_bot_without_a_board_policy(tmp_path, monkeypatch, capsys):
    code, _, err = rbt_here("nashconv", "qmix", "equilibrium", "--window", "3x3", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "NashConv needs a sighted bot with a board policy" in err


def test_rbt_nashconv_refuses_a_bot_in_the_wrong_seat(tmp_path, monkeypatch, capsys):
    code, _, err = rbt_here("nashconv", "minimax", "qmix", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "qmix" in err and "sighted" in err


def test_rbt_exploit_gives_the_distance_to_the_certified_value(tmp_path, monkeypatch, capsys):
    """At 2x2 the shipped strategies' bracket of V is known without solving: qmix's
    exploitability is V minus its value against its best response."""
    from rbt_arena.equilibrium.solve import known_value

    lower, upper, by = known_value(Game(window=(2, 2)))
    code, out, _ = rbt_here("exploit", "qmix", "--window", "2x2", "--json", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    data = json.loads(out)
    worst = data["expected_return"]
    assert code == 0 and data["exploitability"]["lower"] == pytest.approx(lower - worst, abs=1e-12)
    assert data["exploitability"]["upper"] == pytest.approx(upper - worst, abs=1e-12)
    assert 0.74 < data["exploitability"]["lower"] <= data["exploitability"]["upper"] < 0.75 and "shipped" in by
    code, out, _ = rbt_here("exploit", "qmix", "--window", "2x1", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and "exploitability (V minus its worst case): 0.6321 to 0.6331" in out  # every paper window
    code, out, _ = rbt_here("exploit", "qmix", "--window", "3x1", "--rotate", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 0 and "exploitability: the game's value is not known here (rbt value computes it)" in out


@pytest.mark.slow  # 7 s: the LP and the bots' best responses on 3x3
def test_rbt_values_rows_get_each_bots_exploitability():
    pytest.importorskip("scipy")
    from tournaments.studies.value import bracket

    found = bracket(Game(window=(3, 3)), blind=("random", "qmix"), sighted=("minimax",))
    assert found.equilibrium is not None
    for row in found.blind:
        assert row.exploitability == (pytest.approx(found.lower - row.best_response, abs=1e-12),
                                      pytest.approx(found.upper - row.best_response, abs=1e-12))
    assert found.blind[0].exploitability[0] == pytest.approx(0.9248677, abs=1e-6)  # random loses 0.92 to its BR
