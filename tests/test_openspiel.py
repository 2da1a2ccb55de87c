"""RBT as an OpenSpiel game (``python_rbt``), its resampling, and OpenSpiel bots in the arena."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from tests.helpers import skip_without  # noqa: E402

skip_without("openspiel")
import pyspiel  # noqa: E402

import bots  # noqa: E402
import rbt_arena.integrations.openspiel  # noqa: E402, F401
from bots.loading import BotLoadError  # noqa: E402
from rbt_arena.belief.nodes import tracker  # noqa: E402
from rbt_arena.belief.sets import SetTracker  # noqa: E402
from rbt_arena.rules.game import Game, Seat  # noqa: E402
from rbt_arena.rules.positions import POSITIONS  # noqa: E402

GOLDEN = Path(__file__).parent / "golden" / "python_rbt.txt"


@pytest.mark.parametrize("params", [{}, {"window": "1x1"}, {"window": "3x2", "blind_first": False},
                                    {"window": "2x1", "rotate": True}, {"board": "4x4", "k": 3},
                                    {"board": "5x4", "k": 4, "window": "3x3", "blind_first": False}])
def test_pyspiel_random_simulation_test_passes(params):
    game = pyspiel.load_game("python_rbt", params)
    pyspiel.random_sim_test(game, num_sims=30, serialize=True, verbose=False)


@pytest.mark.slow  # 0.7 s
def test_playthrough_matches_the_recorded_one():
    from absl import flags
    from open_spiel.python.algorithms import generate_playthrough

    if not flags.FLAGS.is_parsed():
        flags.FLAGS.mark_as_parsed()
    recorded, now = generate_playthrough.replay(str(GOLDEN))
    assert now == recorded


def test_the_game_follows_rbt_arena_rules():
    game = pyspiel.load_game("python_rbt", {"window": "2x2"})
    state = game.new_initial_state()
    assert state.is_chance_node() and state.chance_outcomes() == [(p, 0.25) for p in range(4)]
    state.apply_action(0)  # window 0,1,3,4
    assert state.current_player() == 0 and state.legal_actions() == list(range(9))
    state.apply_action(4)
    state.apply_action(0)  # the sighted seat takes the corner
    state.apply_action(0)  # window 0,1,3,4 again: it shows the O
    assert 0 not in state.legal_actions(0)  # the blind seat will not move onto what it has seen
    state.apply_action(8)
    state.apply_action(2)
    state.apply_action(3)  # window 4,5,7,8: cell 2 unseen
    state.apply_action(2)  # onto the unseen O: illegal, the blind seat loses
    assert state.is_terminal() and state.returns() == [-1.0, 1.0]


def _random_states(game, count, rng, player):
    """States where ``player`` is to move, reached by uniform play."""
    found = []
    while len(found) < count:
        state = game.new_initial_state()
        while not state.is_terminal():
            if state.is_chance_node():
                outcomes = state.chance_outcomes()
                state.apply_action(outcomes[rng.integers(len(outcomes))][0])
                continue
            if state.current_player() == player and rng.random() < 0.5:
                found.append(state.clone())
                break
            actions = state.legal_actions()
            state.apply_action(actions[rng.integers(len(actions))])
    return found


@pytest.mark.parametrize("player", [0, 1])
@pytest.mark.parametrize("params", [{"window": "2x2"}, {"window": "1x1", "blind_first": False}])
def test_resampled_states_share_the_players_information_state(player, params):
    game = pyspiel.load_game("python_rbt", params)
    rng = np.random.default_rng(3)
    sampler = pyspiel.UniformProbabilitySampler(11, 0.0, 1.0)  # seeded: the test is the same every run
    for state in _random_states(game, 40, rng, player):
        for _ in range(5):
            other = state.resample_from_infostate(player, sampler)
            assert other.current_player() == state.current_player()
            assert other.information_state_string(player) == state.information_state_string(player)
            assert other.information_state_tensor(player) == state.information_state_tensor(player)
            assert other.legal_actions() == state.legal_actions()
            assert len(other.history()) == len(state.history())


def _oracle(rbt_game, history):
    """P(full sighted move order | blind history) under the uniform sighted model, by brute
    force over the game tree: every sighted move is uniform over the empty cells."""
    out: Counter = Counter()

    def walk(state, t, weight, order):
        # t: the blind turn to come; history[2t] is its window, history[2t+1] its move
        if state.to_move.value == "sighted":
            empty = rbt_game.geometry.cells_of(rbt_game.geometry.full & ~(state.blind | state.sighted))
            for c in empty:
                child = state.clone()
                if child.move(c) is None:
                    walk(child, t, weight / len(empty), order + (c,))
            return
        cells, contents = history[2 * t]
        child = state.clone()
        child.sense(rbt_game.placements.index(cells))
        if child.window_contents() != contents:
            return
        if 2 * t + 1 == len(history):
            out[order] += weight
            return
        if child.move(history[2 * t + 1]) is None:
            walk(child, t + 1, weight, order)

    walk(rbt_game.new_state(), 0, 1.0, ())
    total = sum(out.values())
    assert total > 0
    return {k: v / total for k, v in out.items()}


@pytest.mark.parametrize("params", [{"window": "2x2"}, pytest.param({"window": "1x1"}, marks=pytest.mark.slow),
                                    {"window": "2x2", "board": "4x4", "k": 3}], ids=["2x2", "1x1", "4x4"])
@pytest.mark.slow  # 2.3 s of resampling
def test_blind_resampling_draws_from_the_exact_posterior_over_histories(params):
    game = pyspiel.load_game("python_rbt", params)
    rng = np.random.default_rng(11)
    sampler = pyspiel.UniformProbabilitySampler(11, 0.0, 1.0)  # seeded: the test is the same every run
    checked = 0
    for state in _random_states(game, 60, rng, 0):
        history = state.state.blind_history()
        if len(history) < 5:  # a third blind turn: several orders of two sighted marks
            continue
        exact = _oracle(state.state.game, history)
        if len(exact) < 3:
            continue
        n = 2000
        drawn = Counter()
        for _ in range(n):
            other = state.resample_from_infostate(0, sampler).state
            drawn[tuple(other.moves[1::2])] += 1
        assert set(drawn) <= set(exact)
        chi2 = sum((drawn[k] - n * p) ** 2 / (n * p) for k, p in exact.items())
        df = len(exact) - 1
        assert chi2 < df + 5 * (2 * df) ** 0.5, (history, chi2, df)  # far in the tail of chi-square(df)
        # and the boards' marginal is the project's exact belief
        boards = Counter()
        for order, p in exact.items():
            boards[frozenset(order)] += p
        rbt = state.state.game
        if rbt.is_classic:
            belief = tracker("uniform", True).belief(history)
            masks = [POSITIONS[s][1] for s in belief.states.tolist()]
            probs = belief.probs.tolist()
        else:
            found = SetTracker(rbt).belief(history)
            masks, probs = found.sighted.tolist(), found.probs.tolist()
        assert len(boards) == len(masks)
        for mask, p in zip(masks, probs):
            assert boards[frozenset(rbt.geometry.cells_of(mask))] == pytest.approx(p)
        checked += 1
        if checked == 3:
            break
    assert checked == 3


def test_information_state_tensors_tell_apart_what_the_strings_do():
    game = pyspiel.load_game("python_rbt", {"window": "2x2"})
    rng = np.random.default_rng(5)
    for player in (0, 1):
        seen = {}
        for state in _random_states(game, 400, rng, player):
            key = tuple(state.information_state_tensor(player))
            text = state.information_state_string(player)
            assert seen.setdefault(key, text) == text


@pytest.mark.slow  # 0.7 s of ISMCTS
def test_ismcts_plays_both_seats_in_arena_games_and_games_replay():
    ismcts = "openspiel:ismcts:simulations=30"
    one = bots.play_games(bots.load(ismcts), bots.load("random"), Game(window=(2, 2)), range(2, 6))
    again = bots.play_games(bots.load(ismcts), bots.load("random"), Game(window=(2, 2)), range(2, 6))
    assert [g.moves for g in one] == [g.moves for g in again]
    assert all(g.outcome is not None and g.outcome.reason.value != "forfeit" for g in one)
    other = bots.play_games(bots.load("qmix"), bots.load(ismcts), Game(window=(2, 2), blind_first=False),
                            range(3))
    assert all(g.outcome.reason.value != "forfeit" for g in other)
    # the sighted IS-MCTS never moves onto a mark
    assert all(g.outcome.reason.value != "illegal" or g.outcome.winner.value == "sighted" for g in other)


@pytest.mark.slow  # 14 s of searches
def test_ismcts_beats_random_play():
    games = bots.play_games(bots.load("openspiel:ismcts:simulations=200"), bots.load("random"),
                            Game(window=(2, 2)), range(30))
    mean = sum(g.outcome.returns(Seat.BLIND) for g in games) / len(games)
    # random against random scores about +0.05 at 2x2; a working search far more
    assert mean > 0.4


def test_bad_openspiel_specs_are_one_line_errors(monkeypatch):
    with pytest.raises(BotLoadError, match="unknown OpenSpiel bot 'mcts'; choose one of: ismcts, random"):
        bots.load("openspiel:mcts")
    with pytest.raises(BotLoadError, match="has no parameter 'sims'"):
        bots.load("openspiel:ismcts:sims=3")
    assert bots.load("openspiel:bot=random").name == "random"
    monkeypatch.setitem(__import__("sys").modules, "pyspiel", None)
    missing = r'needs the extra .openspiel. \(pyspiel is not installed\): pip install -e "\.\[openspiel\]"'
    with pytest.raises(BotLoadError, match=missing):
        bots.load("openspiel:random:simulations=5")


OBSERVATION_MODELS = [{"sensing": "chosen"}, {"both_blind": True}, {"sensing": "chosen", "both_blind": True},
                      {"sensing": "chosen", "window": "3x2", "rotate": True, "blind_first": False},
                      {"both_blind": True, "board": "4x4", "k": 3}]


@pytest.mark.parametrize("params", OBSERVATION_MODELS)
def test_pyspiel_random_simulation_test_passes_for_every_observation_model(params):
    game = pyspiel.load_game("python_rbt", params)
    pyspiel.random_sim_test(game, num_sims=20, serialize=True, verbose=False)


def test_chosen_sensing_is_a_sense_action_then_a_move():
    game = pyspiel.load_game("python_rbt", {"window": "2x2", "sensing": "chosen"})
    assert game.num_distinct_actions() == 13 and game.max_chance_outcomes() == 0
    state = game.new_initial_state()
    assert not state.is_chance_node() and state.current_player() == 0
    assert state.legal_actions() == [9, 10, 11, 12]  # the literature's numbering: moves 0-8, senses 9-12
    assert state.action_to_string(0, 12) == "look 4,5,7,8"
    state.apply_action(9)  # look at 0,1,3,4
    assert state.legal_actions() == list(range(9))
    state.apply_action(4)
    state.apply_action(0)  # the sighted seat takes the corner; it is not told where the blind seat looked
    assert "9" not in state.information_state_string(1) and "0,1,3,4" not in state.information_state_string(1)
    state.apply_action(9)  # looks there again: the O shows
    assert 0 not in state.legal_actions(0)
    assert state.information_state_string(0) == "blind w0,1,3,4:.... 4 w0,1,3,4:O..X"


def test_both_blind_the_second_seat_has_windows_and_an_information_state_of_its_own():
    game = pyspiel.load_game("python_rbt", {"window": "2x2", "both_blind": True})
    state = game.new_initial_state()
    for action, chance in ((0, True), (4, False), (3, True)):  # blind_0's window and move, blind_1's window
        assert state.is_chance_node() == chance
        state.apply_action(action)
    assert state.current_player() == 1 and state.information_state_string(1) == "blind_1 w4,5,7,8:X..."
    assert 4 not in state.legal_actions(1)  # it saw the X
    state.apply_action(8)
    state.apply_action(0)  # blind_0's window 0,1,3,4 shows nothing of cell 8
    state.apply_action(8)  # onto blind_1's unseen mark: blind_0 loses
    assert state.is_terminal() and state.returns() == [-1.0, 1.0]
    with pytest.raises(pyspiel.SpielError, match="one blind seat"):
        game.new_initial_state().child(0).resample_from_infostate(0, lambda: 0.5)


@pytest.mark.parametrize("params", OBSERVATION_MODELS)
def test_python_rbt_plays_the_arena_s_game_for_the_same_actions(params):
    from rbt_arena.integrations.openspiel import rbt_game, spiel_params

    game, rbt = pyspiel.load_game("python_rbt", params), rbt_game(params)
    assert rbt_game(spiel_params(rbt)) == rbt
    rng = np.random.default_rng(5)
    for _ in range(20):
        state, arena = game.new_initial_state(), rbt.new_state()
        while not state.is_terminal():
            actions = [a for a, _ in state.chance_outcomes()] if state.is_chance_node() else state.legal_actions()
            a = int(actions[rng.integers(len(actions))])
            if arena.needs_window:
                arena.sense(a - (rbt.geometry.cells if rbt.chosen else 0))
            else:
                arena.move(a)
            state.apply_action(a)
        assert state.returns() == [float(arena.outcome.returns(Seat.BLIND)), float(arena.outcome.returns(Seat.SIGHTED))]


def test_the_openspiel_bot_looks_at_random_under_chosen_sensing_and_refuses_both_blind():
    from bots.play import play_game

    game = Game(window=(2, 2), sensing="chosen")
    record = play_game(bots.load("openspiel:ismcts:simulations=20"), bots.load("random"), game, seed=2)
    assert record.outcome is not None and record.windows
    with pytest.raises(ValueError, match="the openspiel bot supports only a sighted second seat"):
        bots.load("openspiel:random").check(Game(window=(2, 2), both_blind=True))
