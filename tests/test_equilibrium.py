"""The sequence-form game tree and the equilibrium solver, against the engines that share no code
with them: exact evaluation, the sighted best response, and the optimal solver."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from bots.builtin.optimal import solver_for
from rbt_arena.equilibrium.cfr import cfr_plus
from rbt_arena.equilibrium.plans import behaviour, best_response_value, constraints, realization, sighted_behaviour
from rbt_arena.equilibrium.sequence_form import GameTree, size
from rbt_arena.equilibrium.solve import equilibrium_for
from rbt_arena.errors import NotEvaluable, UnsupportedGame
from rbt_arena.exact.best_response import exploit
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game
from tests.helpers import (
    examples,
    rbt_here,
    rbt_quiet,
    skip_without,  # noqa: E402
)
from tournaments.studies.value import Bracket, bracket, tightened

skip_without("equilibrium")
pytestmark = pytest.mark.xdist_group("equilibrium")  # one worker: the 3x3 LP is solved once per run

GAMES = [Game((3, 3)), Game((3, 3), blind_first=False), Game((0, 0))]


def _uniform(player):
    return behaviour(player, np.ones(player.n_sequences))


def _value(tree: GameTree, x: np.ndarray, y: np.ndarray) -> float:
    return float(realization(tree.blind, x) @ tree.payoff() @ realization(tree.sighted, y))


@pytest.mark.slow  # 0.9 s
def test_the_tree_size_is_tic_tac_toe_with_the_whole_board_in_view():
    """The counts quoted in docs/performance.md; with the whole board in view the tree is
    tic-tac-toe's, 255,168 games, and the built tree has as many leaves as were counted."""
    assert size(Game((3, 3)))[0] == 255_168
    assert size(Game((3, 2)))[:2] == (9_105_120, 4_906_658)
    for game in GAMES:
        tree = GameTree.build(game)
        assert tree.n_leaves == size(game)[0]


@pytest.mark.parametrize("game", GAMES, ids=["3x3", "3x3 sighted first", "0x0"])
def test_uniform_plans_are_realization_plans_and_give_random_against_random(game):
    tree = GameTree.build(game)
    for player in (tree.blind, tree.sighted):
        plan = realization(player, _uniform(player))
        e = np.zeros(player.n_infosets + 1)
        e[0] = 1
        assert np.allclose(constraints(player) @ plan, e, atol=1e-12)
        assert np.allclose(behaviour(player, plan), _uniform(player), atol=1e-12)
    expected = evaluate(bots.load("random"), bots.load("random"), game).expected_return
    assert _value(tree, _uniform(tree.blind), _uniform(tree.sighted)) == pytest.approx(expected, abs=1e-12)


def _check_best_responses(game: Game) -> None:
    """Both backward inductions against the project's other exact engines: the sighted best
    response to ``random`` (rbt_arena.exact.best_response) and the optimal solver against board-based models."""
    tree = GameTree.build(game)
    uniform_blind = realization(tree.blind, _uniform(tree.blind))
    assert best_response_value(tree, blind_plan=uniform_blind) == pytest.approx(
        exploit(as_blind_policy(bots.load("random")), game).expected_return, abs=1e-12)
    for model in ("uniform", "minimax", "epsilon:0.3"):
        plan = realization(tree.sighted, sighted_behaviour(tree, policy_table(model)))
        optimal = solver_for(game, model).value()
        assert best_response_value(tree, sighted_plan=plan) == pytest.approx(optimal, abs=1e-9), model


@pytest.mark.parametrize("game", [GAMES[0], *(pytest.param(g, marks=pytest.mark.slow) for g in GAMES[1:])],
                         ids=["3x3", "3x3 sighted first", "0x0"])
@pytest.mark.slow  # 1.2 s
def test_best_responses_in_the_tree_agree_with_the_other_engines(game):
    _check_best_responses(game)


def test_best_response_needs_exactly_one_plan():
    tree = GameTree.build(Game((3, 3)))
    with pytest.raises(ValueError, match="exactly one"):
        best_response_value(tree)


@pytest.mark.slow  # the 3x3 LP: 4-5 s (the quick tier runs the tree, the plans, the certificates, CFR+)
@pytest.mark.parametrize("game", GAMES[:2], ids=["3x3", "3x3 sighted first"])
def test_the_whole_board_in_view_is_a_draw_and_certified(game):
    eq = equilibrium_for(game)  # the LP (solve), kept in this run's cache for the tests after it
    assert eq.lower == pytest.approx(0.0, abs=1e-9) and eq.upper == pytest.approx(0.0, abs=1e-9)
    assert eq.exploitability <= 1e-9


def test_a_tree_over_the_limit_is_refused_before_it_is_built():
    with pytest.raises(NotEvaluable, match=r"9,105,120 terminal histories, over the equilibrium solver's 1,000,000"):
        GameTree.build(Game((3, 2)), max_leaves=1_000_000)
    with pytest.raises(UnsupportedGame, match="3x3 board with k=3"):
        GameTree.build(Game.make(board="4x4", window="2x2"))


@pytest.mark.slow
def test_the_value_of_the_3x2_window_with_the_sighted_seat_first():
    """The equilibrium's new value (docs/reproduction.md; ``rbt value --window 3x2 --sighted-first``
    solves the LP to V = -1/4 in 2-3 minutes): CFR+ brackets -1/4 within 0.01 in a fraction of
    that, inside the built-in bots' bracket [-0.5, -0.1059]."""
    game = Game((3, 2), blind_first=False)
    _check_best_responses(game)
    run = cfr_plus(GameTree.build(game), target=1e-2)
    assert run.lower <= -0.25 <= run.upper and run.upper - run.lower <= 1e-2
    b = bracket(game, blind=("optimal:opponent_model=minimax",), sighted=("minimax",), equilibrium=False)
    assert b.lower == pytest.approx(-0.5) and b.upper == pytest.approx(-0.105886, abs=1e-6)
    assert b.lower <= run.lower <= run.upper <= b.upper


@pytest.mark.slow
def test_the_value_of_the_blind_seat_that_sees_nothing():
    """The 0x0 window (no window at all): V = -97/113, certified; the blind equilibrium bot's
    best response, computed by rbt exploit's code, finds the same lower bound."""
    game = Game((0, 0))
    eq = equilibrium_for(game)
    assert eq.lower == pytest.approx(-97 / 113, abs=1e-7) and eq.exploitability <= 1e-6
    assert exploit(bots.load("equilibrium"), game).expected_return == pytest.approx(eq.lower, abs=1e-9)


@pytest.mark.slow  # 3 s: nine best responses beside the LP; the quick tier checks the note and the LP
def test_rbt_value_reports_the_equilibrium_where_the_tree_fits(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("value", "--window", "3x3", "--json", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    data = json.loads(out)
    eq = equilibrium_for(Game((3, 3)))
    assert code == 0 and data["equilibrium"]["lower"] == eq.lower and data["equilibrium"]["upper"] == eq.upper
    assert data["equilibrium"]["exploitability"] == eq.exploitability and data["equilibrium_note"] == ""
    assert data["lower"] == data["upper"] == 0.0 and data["method"].endswith("then the sequence-form equilibrium")


@pytest.mark.slow  # 0.8 s
def test_where_the_tree_does_not_fit_the_bracket_says_why(tmp_path, monkeypatch):
    import rbt_arena.equilibrium.solve as solve

    monkeypatch.setattr(solve, "SOLVED", tmp_path)  # as if nothing were shipped
    bots_only = Bracket("", -1.0, 1.0, "best response to minimax", "optimal against minimax")
    b = tightened(bots_only, Game((2, 1), rotate=True))  # every window of the paper fits: not this one
    assert b.equilibrium is None and (b.lower, b.upper) == (-1.0, 1.0)
    assert b.equilibrium_note == ("no equilibrium: its game tree has 107,507,590,272 terminal histories, about "
                                  "817,274,930 folded by its 8 symmetries: over the 250,000,000 PCFR+ on the folded "
                                  "tree holds")
    b = tightened(bots_only, Game((3, 1), blind_first=False))
    assert b.equilibrium_note == ("no equilibrium: its game tree has 31,241,826 terminal histories, over the "
                                  "5,000,000 the LP holds; --cfr SECONDS runs PCFR+ on its folded tree for that "
                                  "long, --solve to a gap")


@pytest.mark.slow  # the 3x3 LP
@pytest.mark.parametrize("game", GAMES[:2], ids=["3x3", "3x3 sighted first"])
def test_the_blind_equilibrium_bot_is_worth_the_certified_lower_bound_to_the_best_response(game):
    """The sighted best response of ``rbt exploit`` (rbt_arena.exact.best_response: another engine) to the
    blind ``equilibrium`` bot finds exactly the lower bound the solver certified."""
    eq = equilibrium_for(game)
    assert exploit(bots.load("equilibrium"), game).expected_return == pytest.approx(eq.lower, abs=1e-9)
    for sighted in ("random", "minimax"):
        assert evaluate(bots.load("equilibrium"), bots.load(sighted), game).expected_return >= eq.lower - 1e-9


@pytest.mark.slow  # the 3x3 LP
def test_the_equilibrium_is_solved_once_and_read_back_from_the_cache(monkeypatch):
    import rbt_arena.equilibrium.solve as module

    game = Game((3, 3))
    monkeypatch.setattr(module, "_SOLVED", {})  # solved here, or read from this run's cache
    first = equilibrium_for(game)
    monkeypatch.setattr(module, "_SOLVED", {})
    monkeypatch.setattr(module, "solve", lambda *a: pytest.fail("solved again instead of read from the cache"))
    again = equilibrium_for(game)
    assert np.array_equal(again.blind, first.blind) and np.array_equal(again.sighted, first.sighted)
    assert (again.lower, again.upper) == (first.lower, first.upper)


@pytest.mark.slow  # the 3x3 LP
def test_equilibrium_bots_play_each_other_and_the_sighted_one_tracks_the_moves():
    """Both seats in real games: the sighted bot finds its information set from the board alone
    at every turn (it would raise otherwise), and with the whole board in view no one loses."""
    game = Game((3, 3))
    records = bots.play_games(bots.load("equilibrium"), bots.load("equilibrium"), game, range(20))
    assert [(r.error, r.winner) for r in records] == [(None, None)] * 20
    records = bots.play_games(bots.load("random"), bots.load("equilibrium"), game, range(20))
    assert all(r.error is None and r.winner != "blind" for r in records)


def test_the_equilibrium_bot_refuses_a_game_too_large_in_one_line(tmp_path):
    code, _, err = rbt_quiet("match", "equilibrium", "random", "--window", "2x1", "--rotate", "--games", "1",
                             cwd=tmp_path, check=False)
    assert code == 2
    assert err.strip().splitlines() == [
        "rbt match: error: the equilibrium bot cannot play window 2x1 rotate: its game tree has 107,507,590,272 "
        "terminal histories, about 817,274,930 folded by its 8 symmetries: over the 250,000,000 PCFR+ on the "
        "folded tree holds"], err


@pytest.mark.slow  # 4 s; the quick tier runs CFR+ on the 3x3 window (rbt_arena.equilibrium.cfr's example)
def test_cfr_plus_brackets_the_lp_value_and_certifies_its_gap():
    """CFR+ on the 0x0 window (the blind seat sees nothing, V = -97/113 by the LP): its average
    strategies' certified bounds hold the LP's value, and it stops once they are 0.01 apart."""
    tree = GameTree.build(Game((0, 0)))
    run = cfr_plus(tree, target=1e-2, check_every=25)
    assert run.lower <= -97 / 113 <= run.upper and run.upper - run.lower <= 1e-2
    assert run.lower == pytest.approx(best_response_value(tree, blind_plan=run.blind_plan), abs=1e-12)
    for player, plan in ((tree.blind, run.blind_plan), (tree.sighted, run.sighted_plan)):
        e = np.zeros(player.n_infosets + 1)
        e[0] = 1
        assert np.allclose(constraints(player) @ plan, e, atol=1e-9)  # the averages are realization plans


@pytest.mark.slow
def test_rbt_value_runs_cfr_plus_where_the_lp_does_not_fit(tmp_path, monkeypatch, capsys):
    """With the LP's limit lowered below the 3x3 window's tree, ``--cfr`` takes over and its
    certified bounds tighten nothing the bots had not (V = 0), but bracket it."""
    import rbt_arena.equilibrium.solve as module

    monkeypatch.setattr(module, "FITS", 100_000)
    module.unfit.cache_clear()
    try:
        code, out, _ = rbt_here("value", "--window", "3x3", "--cfr", "60", "--json", cwd=tmp_path,
                                monkeypatch=monkeypatch, capsys=capsys)
        data = json.loads(out)
        assert code == 0 and data["equilibrium"]["method"].startswith("PCFR+, ")
        assert data["equilibrium"]["lower"] <= 0.0 <= data["equilibrium"]["upper"]
        assert data["equilibrium"]["exploitability"] <= 1e-3 and data["lower"] == data["upper"] == 0.0
        code, out, _ = rbt_here("value", "--window", "3x3", "--json", cwd=tmp_path, monkeypatch=monkeypatch,
                                capsys=capsys)
        assert json.loads(out)["equilibrium_note"].endswith(
            "--cfr SECONDS runs PCFR+ on its folded tree for that long, --solve to a gap")
    finally:
        module.unfit.cache_clear()


@pytest.mark.slow
def test_the_equilibrium_bot_plays_cfr_plus_where_the_lp_does_not_fit(monkeypatch):
    """With the LP's limit lowered below the 3x3 window's tree, the bot's equilibrium is CFR+'s
    (stopped at an exploitability of 1e-3), cached with its method like the LP's."""
    import rbt_arena.equilibrium.solve as module

    monkeypatch.setattr(module, "FITS", 100_000)
    monkeypatch.setattr(module, "_SOLVED", {})
    module.unfit.cache_clear()
    game = Game((3, 3), blind_first=False)
    try:
        eq = equilibrium_for(game, use_cache=False)
        assert eq.method.startswith("PCFR+, ") and eq.exploitability <= 1e-3 and eq.lower <= 0.0 <= eq.upper
        assert exploit(bots.load("equilibrium"), game).expected_return == pytest.approx(eq.lower, abs=1e-9)
        records = bots.play_games(bots.load("random"), bots.load("equilibrium"), game, range(10))
        assert all(r.error is None for r in records)
    finally:
        module.unfit.cache_clear()


@examples(8)
@given(seed=st.integers(0, 2**32 - 1), sighted_first=st.booleans())
def test_the_blind_best_response_to_any_board_policy_is_the_optimal_solvers(seed, sighted_first):
    """For a random sighted policy (a table over positions, registered as an opponent model), the
    tree's backward induction gives the optimal solver's value: two engines that share no code."""
    from rbt_arena.exact.belief_mdp import Solver
    from rbt_arena.fully_observable.opponents import register
    from rbt_arena.rules.positions import EMPTY_CELLS

    game = Game((3, 3), blind_first=not sighted_first)
    weights = np.random.default_rng(seed).random((len(EMPTY_CELLS), 9)) ** 4 * EMPTY_CELLS
    sums = weights.sum(axis=1, keepdims=True)
    table = np.divide(weights, sums, out=np.zeros_like(weights), where=sums > 0)
    tree = _TREES.setdefault(game, GameTree.build(game))
    plan = realization(tree.sighted, sighted_behaviour(tree, table))
    solver = Solver(game, register(table))
    solver.solve(use_cache=False)
    assert best_response_value(tree, sighted_plan=plan) == pytest.approx(solver.value(), abs=1e-9)


_TREES: dict[Game, GameTree] = {}


@pytest.mark.slow  # it solves the 3x3 window's LP (7 s)
def test_a_bound_the_equilibrium_tightens_is_named_for_it():
    from tournaments.studies.value import Bracket, tightened

    wide = Bracket("3x3", -1.0, 0.0, "best response to random", "optimal against minimax")
    b = tightened(wide, Game((3, 3)))
    assert (b.lower, b.lower_by) == (pytest.approx(0.0, abs=1e-9), "equilibrium (blind)")
    assert (b.upper, b.upper_by) == (0.0, "optimal against minimax")  # reached already: keeps its name
