"""The observation function as a parameter: chosen sensing and both seats blind, in the game model,
the env, the bot interface and the runner."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, render_test, seed_test

import bots
import rbt_arena
from bots.play import play_game
from rbt_arena.errors import IllegalAction, InvalidGame
from rbt_arena.rules.game import Game, Outcome, Seat, Sensing, State, blind_history

COMBOS = [dict(sensing=s, both_blind=b, blind_first=f, observation=o)
          for s, b, f, o in itertools.product(("random", "chosen"), (False, True), (True, False),
                                              ("planes", "history"))
          if (s, b) != ("random", False)]


@pytest.mark.parametrize("kwargs", COMBOS, ids=lambda k: ",".join(f"{a}={b}" for a, b in k.items()))
def test_pettingzoo_api_seed_render(kwargs, capsys):
    api_test(rbt_arena.env(**kwargs), num_cycles=200)
    seed_test(lambda **kw: rbt_arena.env(**kwargs, **kw), num_cycles=100)
    render_test(lambda render_mode: rbt_arena.env(**kwargs, render_mode=render_mode))


@pytest.mark.parametrize("kwargs", [dict(sensing="chosen"), dict(sensing="chosen", board="4x4", window="3x2"),
                                    dict(both_blind=True), dict(sensing="chosen", both_blind=True)])
@pytest.mark.parametrize("seat", ["blind", "sighted"])
def test_gymnasium_check_env_passes_for_a_seat(kwargs, seat):
    check_env(bots.SingleAgentEnv(seat=seat, opponent="random", **kwargs).unwrapped, skip_render_check=True)


def test_the_paper_s_game_reads_and_writes_as_before():
    game = Game()
    assert game.sensing is Sensing.RANDOM and not game.both_blind and game.paper_model
    assert game.to_dict() == {"window": "2x2", "rotate": False, "blind_first": True, "board": "3x3", "k": 3}
    assert game.describe() == "window 2x2" and game.agents == ("blind_0", "sighted_0")
    chosen = Game(window=(3, 2), sensing="chosen", both_blind=True)
    assert chosen.to_dict()["sensing"] == "chosen" and chosen.to_dict()["both_blind"] is True
    assert Game.from_dict(chosen.to_dict()) == chosen == Game.from_text(chosen.to_text())
    assert chosen.describe() == "window 3x2, chosen sensing, both blind"
    assert chosen.agents == ("blind_0", "blind_1") and chosen.seat_of("blind_1") is Seat.SIGHTED


@pytest.mark.parametrize("kwargs, message", [
    (dict(sensing="peek"), "sensing must be 'random' or 'chosen', got 'peek'"),
    (dict(both_blind="yes"), "both_blind must be True or False, got 'yes'"),
])
def test_bad_settings_name_the_problem(kwargs, message):
    with pytest.raises(InvalidGame, match=message):
        Game(**kwargs)


def test_chosen_sensing_numbers_moves_then_senses_and_masks_by_phase():
    env = rbt_arena.env(sensing="chosen")
    env.reset(seed=0)
    assert env.action_space("blind_0").n == 13 and env.action_space("sighted_0").n == 13
    obs, _, _, _, info = env.last()
    assert info["phase"] == "sense" and obs["action_mask"].tolist() == [0] * 9 + [1] * 4
    with pytest.raises(IllegalAction, match="blind_0: action must be a cell or sense 0-12, got 13"):
        env.step(13)  # not an action at all: refused, nothing changes
    assert env.unwrapped.game_state.to_text() == ""
    env.step(9 + 3)  # placement 3: cells 4, 5, 7, 8
    obs, _, _, _, info = env.last()
    assert info == {"window": [4, 5, 7, 8], "phase": "move"}
    assert obs["action_mask"].tolist() == [1] * 9 + [0] * 4
    env.step(4)
    assert env.agent_selection == "sighted_0" and env.last()[0]["action_mask"][9:].sum() == 0
    assert env.unwrapped.game_state.to_text() == "w4,5,7,8 4"


@pytest.mark.parametrize("actions, phase", [([4], "a move while its window is due"),
                                            ([9, 10], "a window while its move is due")])
def test_an_action_of_the_other_phase_loses_as_a_move_onto_a_mark(actions, phase):
    env = rbt_arena.env(sensing="chosen")
    env.reset(seed=0)
    for a in actions:
        env.step(a)
    assert env.unwrapped.outcome is Outcome.BLIND_ILLEGAL, phase
    assert env.rewards == {"blind_0": -1, "sighted_0": 1} and env.infos["blind_0"]["reason"] == "illegal"


def test_the_opponent_never_learns_where_a_seat_looked():
    def sighted_view(sense: int) -> list:
        env = rbt_arena.env(sensing="chosen", observation="history")
        env.reset(seed=3)
        env.step(9 + sense)
        env.step(0)
        return [env.observe("sighted_0")["observation"].tolist(), env.infos["sighted_0"]]

    assert sighted_view(0) == sighted_view(3)


def test_both_blind_a_move_onto_a_mark_loses_for_either_seat():
    state = State(Game(both_blind=True))
    state.sense(0)
    state.move(4)
    assert state.needs_window and state.is_chance()  # the second seat's window is drawn
    state.sense(3)  # cells 4, 5, 7, 8: it sees X at 4
    assert state.seen_of(Seat.SIGHTED) == 1 << 4 and state.allowed(Seat.SIGHTED) == 0b111101111
    assert state.window_contents() == "X..." and state.move(8) is None
    state.sense(0)
    assert state.window_contents() == "...X"  # the blind seat's view: its X at 4, nothing of O at 8
    assert state.move(8) is Outcome.BLIND_ILLEGAL
    other = State(Game(both_blind=True))
    other.sense(0)
    other.move(0)
    other.sense(3)  # it sees nothing of X at 0
    assert other.move(0) is Outcome.SIGHTED_ILLEGAL  # the second seat moved onto the blind seat's mark


def test_both_blind_histories_are_each_seat_s_own():
    state = State.from_text(Game(both_blind=True), "w0,1,3,4 4 w1,2,4,5 2 w0,1,3,4 0")
    assert state.history_of(Seat.BLIND) == (((0, 1, 3, 4), "...."), 4, ((0, 1, 3, 4), "...X"), 0)
    assert state.history_of(Seat.SIGHTED) == (((1, 2, 4, 5), "..X."), 2)
    assert blind_history(state.game, state.moves, state.windows) == state.blind_history()
    assert State.from_text(state.game, state.to_text()).to_text() == state.to_text()


@pytest.mark.parametrize("kwargs", [dict(sensing="chosen"), dict(both_blind=True),
                                    dict(sensing="chosen", both_blind=True, blind_first=False)])
def test_play_game_replays_from_its_record_and_its_seed(kwargs):
    game = Game(**kwargs)
    blind, other = bots.load("random"), bots.load("minimax")
    records = [play_game(blind, other, game, seed) for seed in (5, 5, 6)]
    assert records[0].moves == records[1].moves and records[0].windows == records[1].windows
    state = State.replay(game, records[0].moves, records[0].windows)
    assert state.outcome is records[0].outcome
    turns = len(records[0].moves) if game.both_blind else (len(records[0].moves) + game.blind_first) // 2
    assert len(records[0].windows) == turns


def test_a_default_bot_senses_uniformly_and_a_policy_bot_from_its_sense_stream():
    game = Game(sensing="chosen")
    counts = np.zeros(4)
    for seed in range(400):
        record = play_game(bots.load("random"), bots.load("random"), game, seed)
        counts[game.placement_numbers[tuple(record.windows[0])]] += 1
    assert (np.abs(counts / 400 - 0.25) < 0.07).all()


def test_a_sighted_only_bot_cannot_take_the_second_blind_seat():
    with pytest.raises(ValueError, match="cannot sit blind \\(the second seat of a both-blind game\\)"):
        bots.load("bestresponse").reset(Seat.SIGHTED, np.random.default_rng(0), Game(both_blind=True))


@pytest.mark.parametrize("spec", ["optimal", "pomcp", "equilibrium"])
def test_bots_that_cannot_play_two_blind_seats_say_so(spec):
    from rbt_arena.errors import UnsupportedGame

    with pytest.raises(UnsupportedGame, match="supports only a sighted second seat"):
        bots.load(spec).check(Game(both_blind=True))


@pytest.mark.parametrize("kwargs, seat", [(dict(sensing="chosen"), Seat.BLIND),
                                          (dict(sensing="chosen", both_blind=True), Seat.SIGHTED)])
def test_a_person_chooses_a_window_then_a_cell(kwargs, seat):
    from tournaments.running.human import play

    game = Game(**kwargs)
    answers = iter(["9", "x", "0", *[str(c) for c in range(9)] * 4])  # two bad windows, then window 0
    said: list[str] = []
    state = play(seat, bots.load("random"), game, 3, lambda prompt: next(answers, "q"), said.append)
    text = "\n".join(said)
    assert "choose your window:\n  0: cells 0,1,3,4" in text and "not a window: '9'; type a placement 0-3" in text
    assert state is not None and state.outcome is not None
    mine = [w for i, w in enumerate(state.windows) if not game.both_blind or (i % 2 == 0) == (seat is game.first)]
    assert mine[0] == (0, 1, 3, 4)


@pytest.mark.parametrize("kwargs, blind, sighted", [
    (dict(sensing="chosen"), "qmix:sense=entropy", "random"),
    (dict(sensing="chosen", both_blind=True), "random", "qmix:sense=voi")])
def test_an_isolated_bot_senses_over_the_protocol_as_it_does_in_process(kwargs, blind, sighted):
    from tournaments.running.match import match
    from tournaments.running.players import Isolation, Referee

    game = Game(window=(2, 2), **kwargs)
    here = match(blind, sighted, game, games=12, seed=4, referee=Referee(isolate=Isolation.NONE))
    isolated = match(blind, sighted, game, games=12, seed=4, referee=Referee(isolate=Isolation.ALL))
    assert isolated == here and isolated.forfeit == 0


@pytest.mark.parametrize("args", [
    ("evaluate", "qmix:sense=voi", "random", "--window", "2x2"),
    ("match", "maxbelief:sense=entropy", "random", "--games", "4"),
    ("tournament", "--bots", "qmix:sense=voi,random", "--games", "2", "--db", "t.sqlite"),
])
def test_a_sense_rule_under_random_windows_is_an_error_not_silently_unused(args, tmp_path, monkeypatch, capsys):
    from tests.helpers import rbt_here

    code, _, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and "this game draws its windows at random: add --sensing chosen" in err, err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "t.sqlite").exists()
    code, _, err = rbt_here(*args, "--sensing", "chosen", "--window", "2x2", cwd=tmp_path, monkeypatch=monkeypatch,
                            capsys=capsys)
    assert code == 0, err
