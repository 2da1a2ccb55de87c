"""Both seats blind: exact evaluation of two blind policies, against an independent walk of the
rules and against played games."""

from __future__ import annotations

import re

import numpy as np
import pytest

import bots
from bots.play import play_game
from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.both_blind import evaluate_pair
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game, Outcome, Seat


def both(window, **kwargs):
    return Game(window=window, both_blind=True, **kwargs)


def brute(first, second, game) -> np.ndarray:
    """The outcome distribution by walking every window and move through :class:`State` (no memo,
    no information states: each bot's distribution from its whole history)."""
    seats = {Seat.BLIND: first, Seat.SIGHTED: second}
    for seat, bot in seats.items():
        bot.reset(seat, np.random.default_rng(0), game)
    columns = [Outcome.BLIND_WINS, Outcome.SIGHTED_WINS, Outcome.DRAW, Outcome.BLIND_ILLEGAL, Outcome.SIGHTED_ILLEGAL]
    out = np.zeros(5)

    def walk(state, weight):
        if state.outcome is not None:
            out[columns.index(state.outcome)] += weight
            return
        if state.needs_window:
            n = len(game.placements)
            for p in range(n):
                child = state.clone()
                child.sense(p)
                walk(child, weight / n)
            return
        seat = state.to_move
        probs = seats[seat].blind_policy(state.history_of(seat))
        for a in np.flatnonzero(probs > 0).tolist():
            child = state.clone()
            child.move(a)
            walk(child, weight * probs[a])

    walk(game.new_state(), 1.0)
    return out


def assert_agrees_with_played_games(first, second, game, games=1500):
    """The exact evaluation, checked against the mean of ``games`` played games (within 4 SE)."""
    exact = evaluate_pair(bots.load(first), bots.load(second), game)
    a, b = bots.load(first), bots.load(second)
    returns = np.array([play_game(a, b, game, seed=s).blind_return for s in range(games)], dtype=float)
    assert abs(returns.mean() - exact.expected_return) < 4 * returns.std() / np.sqrt(len(returns))
    return exact


@pytest.mark.parametrize("window, first, second", [
    pytest.param((3, 2), "minimax", "minimax", marks=pytest.mark.slow),  # 45 s: windows hide marks, so moves lose
    ((3, 3), "random", "minimax"), pytest.param((3, 3), "minimax", "random", marks=pytest.mark.slow)])  # 1.7 s
def test_the_exact_walk_agrees_with_a_brute_force_walk_of_the_rules(window, first, second):
    game = both(window)
    exact = evaluate_pair(bots.load(first), bots.load(second), game)
    assert np.allclose(exact.row, brute(bots.load(first), bots.load(second), game), atol=1e-12)


@pytest.mark.slow  # 1,500 games
def test_the_exact_value_agrees_with_played_games():
    game = both((2, 2))
    assert_agrees_with_played_games("minimax", "random", game)


def test_the_second_seat_plays_first_when_the_first_seat_moves_second():
    first_moves, second_moves = both((3, 3)), both((3, 3), blind_first=False)
    a = evaluate_pair(bots.load("minimax"), bots.load("random"), first_moves)
    b = evaluate_pair(bots.load("random"), bots.load("minimax"), second_moves)
    assert a.blind_wins == pytest.approx(b.sighted_wins, abs=1e-12)  # the same X player wins as often


@pytest.mark.slow  # 2.4 s: two both-blind walks
def test_sensing_at_random_under_chosen_sensing_is_the_drawn_window_game():
    drawn = evaluate_pair(bots.load("minimax"), bots.load("random"), both((3, 2)))
    chosen = evaluate_pair(bots.load("minimax"), bots.load("random"), both((3, 2), sensing="chosen"))
    assert chosen.row == pytest.approx(drawn.row, abs=1e-12)


@pytest.mark.slow  # 1.6 s: a 3x2 both-blind walk
def test_evaluate_takes_both_blind_games_and_a_walk_too_large_says_so():
    ev = evaluate(bots.load("minimax"), bots.load("random"), both((3, 2)))
    assert ev.expected_return == pytest.approx(0.676708, abs=1e-6)
    with pytest.raises(NotEvaluable, match="joint information states exceed 1,000"):
        evaluate_pair(bots.load("random"), bots.load("random"), both((2, 2)), limit=1000)


def test_a_long_walk_reports_its_nodes_and_memory():
    """The walk calls progress every PROGRESS_EVERY nodes; the command's display says how far it is
    and what it holds (a line at a time where stderr is not a terminal)."""
    import io

    from rich.console import Console

    from rbt_arena.exact.both_blind import PROGRESS_EVERY
    from tournaments.cli.console import walk_progress

    heard: list[int] = []
    ev = evaluate_pair(bots.load("qmix"), bots.load("random"), both((3, 3)), progress=heard.append)
    assert heard == list(range(PROGRESS_EVERY, ev.nodes + 1, PROGRESS_EVERY)) and heard
    out = io.StringIO()
    with walk_progress("exact walk", 2_000_000, Console(file=out, width=200), every=0.0) as progress:
        evaluate_pair(bots.load("qmix"), bots.load("random"), both((3, 3)), progress=progress)
    lines = out.getvalue().splitlines()
    assert len(lines) == len(heard) and all(line.startswith("exact walk: ") for line in lines)
    assert re.fullmatch(r"exact walk: 4,096 of at most 2,000,000 nodes, \d+\.\d\d GB \(\d+\.\d\d GB at most\)",
                        lines[0]), lines[0]


@pytest.mark.slow  # 1.3 s: rbt evaluate's 3x2 both-blind walk
def test_rbt_evaluate_names_both_blind_seats(tmp_path, monkeypatch, capsys):
    from tests.helpers import rbt_here

    code, out, _ = rbt_here("evaluate", "minimax", "random", "--both-blind", "--window", "3x2", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0
    assert out.splitlines()[0].startswith("minimax (blind_0) vs random (blind_1), window 3x2, both blind: exact")
    assert "expected blind_0 return +0.676708" in out
    code, _, err = rbt_here("evaluate", "minimax", "bestresponse", "--both-blind", "--window", "3x2", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "bestresponse" in err


# --- the belief bots with a blind opponent ------------------------------------------------


def brute_posterior(game, seat, history) -> dict[int, float]:
    """The opponent's marks given ``seat``'s ``history`` (ending in a window), its opponent the
    ``random`` bot and windows drawn: every game walked through :class:`State`, weighted."""
    opponent = bots.load("random")
    opponent.reset(seat.other, np.random.default_rng(0), game)
    windows, moves = list(history[0::2]), list(history[1::2])
    out: dict[int, float] = {}
    n = len(game.placements)

    def walk(state, weight, turn):
        if state.outcome is not None:
            return
        if state.to_move is seat:
            if state.needs_window:
                cells, contents = windows[turn]
                state = state.clone()
                state.sense(game.placement_numbers[cells])
                if state.window_contents() != contents:
                    return
                if turn == len(moves):  # the last window: the belief's moment
                    theirs = state.marks(seat.other)
                    out[theirs] = out.get(theirs, 0.0) + weight
                    return
            child = state.clone()
            child.move(moves[turn])
            walk(child, weight, turn + 1)
            return
        for p in range(n):
            sensed = state.clone()
            sensed.sense(p)
            probs = opponent.blind_policy(sensed.history_of(seat.other))
            for a in np.flatnonzero(probs > 0).tolist():
                child = sensed.clone()
                child.move(a)
                walk(child, weight * probs[a] / n, turn)

    walk(game.new_state(), 1.0, 0)
    total = sum(out.values())
    return {k: v / total for k, v in out.items()}


@pytest.mark.parametrize("seat", [Seat.BLIND, Seat.SIGHTED])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_belief_about_a_blind_opponent_is_the_exact_posterior(seat, seed):
    game = both((2, 2))
    players = {Seat.BLIND: bots.load("qmix"), Seat.SIGHTED: bots.load("qmix")}
    record = play_game(players[Seat.BLIND], players[Seat.SIGHTED], game, seed=seed)
    from rbt_arena.rules.game import blind_history

    full = blind_history(game, record.moves, record.windows, seat)
    bot = bots.load("qmix")
    bot.reset(seat, np.random.default_rng(0), game)
    for end in range(1, min(len(full), 6) + 1, 2):  # after each of the seat's first windows
        history = full[:end]
        belief = bot.info_of(history)[0]
        boards, probs = belief.boards()
        expected = brute_posterior(game, seat, history)
        assert dict(zip(boards.tolist(), probs.tolist())) == pytest.approx(expected, abs=1e-12)


@pytest.mark.slow  # 1,500 games
def test_qmix_against_a_blind_opponent_agrees_with_played_games():
    game = both((3, 2))
    exact = assert_agrees_with_played_games("qmix", "random", game)
    assert exact.expected_return > evaluate_pair(bots.load("minimax"), bots.load("random"), game).expected_return


@pytest.mark.slow  # 8 s: the minimax model's tables for a blind opponent
@pytest.mark.parametrize("spec", ["qmix:opponent_model=bot:minimax", pytest.param("maxbelief", marks=pytest.mark.slow),
                                  pytest.param("qmix:sense=voi", marks=pytest.mark.slow)])
def test_belief_bots_sit_either_blind_seat(spec):
    game = both((3, 2), sensing="chosen")
    for first, second in ((spec, "random"), ("random", spec)):
        ev = evaluate_pair(bots.load(first), bots.load(second), game)
        assert sum(ev.row) == pytest.approx(1.0)


@pytest.mark.parametrize("spec, game, message", [
    ("qmix", Game.make(window="2x2", board="4x4", both_blind=True), "both-blind games on the 3x3 board only"),
    ("qmix:belief=particles", both((2, 2)), "exact belief only"),
    ("qmix:opponent_model=epsilon:0.1", both((2, 2)), "is a sighted one"),
    ("qmix:opponent_model=bot:bestresponse", both((2, 2)), "needs a blind PolicyBot"),
])
def test_a_belief_bot_that_cannot_play_a_both_blind_game_says_so(spec, game, message):
    bot = bots.load(spec)
    with pytest.raises(ValueError, match=message):
        bot.check(game)
        bot.reset(Seat.BLIND, np.random.default_rng(0), game)
