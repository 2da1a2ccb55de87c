"""The planners that use the fully observable Q: ``pomcp:leaf=q`` (PUCT over the tree's
Q-mixtures) and the filter step its histories' particles come from."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from bots.play import play_game
from rbt_arena.belief.particles import ParticleFilter
from rbt_arena.rules.game import Game, Seat
from tests.helpers import examples

BOARDS = [Game(window=(2, 2)), Game.make(window="2x2", board="4x4"), Game.make(window="3x3", board="8x8", k=5)]


@examples(200)
@given(st.sampled_from(BOARDS), st.data())
def test_propagate_keeps_only_boards_that_one_legal_reply_and_the_window_explain(game, data):
    """Each board it returns is one of the boards given, after a legal blind move and one reply by
    the model, with the game going on and the window showing exactly ``shown``."""
    g = game.geometry
    cells = data.draw(st.permutations(range(g.cells)))
    own = sum(1 << c for c in cells[:2])
    # positions of play, the blind seat to move: two marks each (the 3x3 model reads its table)
    boards = [sum(1 << c for c in data.draw(st.lists(st.sampled_from(cells[2:]), min_size=2, max_size=2, unique=True)))
              for _ in range(data.draw(st.integers(0, 12)))]
    action = data.draw(st.sampled_from(cells[2:]))
    placement = data.draw(st.integers(0, len(game.placements) - 1))
    window = game.placement_masks[placement]
    shown = data.draw(st.sampled_from([0] + [b | 1 << c for b in boards[:1] for c in range(g.cells)])) & window
    f = ParticleFilter(game, 8)
    out = f.propagate(np.random.default_rng(data.draw(st.integers(0, 2**32))), own, np.array(boards, dtype=np.uint64),
                      action, window, shown)
    assert out.dtype == np.uint64
    mover = own | 1 << action
    for after in out.tolist():
        sources = [b for b in boards if g.place(own, b, action)[1] is None
                   and bin(after & ~b).count("1") == 1 and after & b == b]
        assert sources, (after, boards)
        reply = (after & ~sources[0]).bit_length() - 1
        assert g.place(sources[0], mover, reply)[1] is None  # the reply was legal and the game goes on
        assert after & window == shown


def test_propagate_draws_the_model_s_replies():
    """From one board, replies under the uniform model spread over the empty cells the window does
    not show empty: a chi-square test against the uniform distribution."""
    game = Game(window=(2, 2))
    f = ParticleFilter(game, 8)
    out = f.propagate(np.random.default_rng(3), 0, np.zeros(8000, dtype=np.uint64), 4, game.placement_masks[0], 0)
    counts = {c: int((out == np.uint64(1 << c)).sum()) for c in range(9)}
    assert {c for c, n in counts.items() if n} == {2, 5, 6, 7, 8}  # cells 0, 1, 3 shown empty; 4 is X's
    expected = sum(counts.values()) / 5
    assert sum((n - expected) ** 2 / expected for c, n in counts.items() if c in (2, 5, 6, 7, 8)) < 18.5  # df 4


def test_with_the_whole_board_in_view_one_simulation_plays_the_perfect_move():
    """A window the size of the board makes the game fully observable: the root's Q-mixture is one
    board's perfect-play Q (``q=minimax``), and a single PUCT simulation takes its best move."""
    game = Game(window=(3, 3))
    for seed in range(20):
        for opponent in ("random", "minimax"):
            record = play_game(bots.load("pomcp:leaf=q,q=minimax,simulations=1"), bots.load(opponent), game, seed)
            assert record.winner != "sighted", (seed, opponent, record.moves)


@pytest.mark.parametrize("game", [Game(window=(2, 2)),
                                  pytest.param(Game.make(window="2x2", board="4x4"), marks=pytest.mark.slow),  # tables
                                  Game.make(window="3x3", board="5x5", k=4)], ids=["3x3", "4x4", "5x5"])
def test_leaf_q_replays_its_games_and_beats_random(game):
    spec = "pomcp:leaf=q,simulations=60,particles=32,leaf_particles=8"
    records = [play_game(bots.load(spec), bots.load("random"), game, seed) for seed in range(6)]
    again = [play_game(bots.load(spec), bots.load("random"), game, seed) for seed in range(2)]
    assert [r.moves for r in records[:2]] == [r.moves for r in again]
    assert all(r.error is None for r in records)
    assert np.mean([r.blind_return for r in records]) > 0


def test_the_default_is_today_s_pomcp_and_bad_parameters_are_errors():
    default, explicit = bots.load("pomcp"), bots.load("pomcp:leaf=rollout,prior=none")
    assert (default.leaf, default.prior, default.uses_q) == ("rollout", "none", False)
    assert (explicit.leaf, explicit.prior) == ("rollout", "none")
    assert bots.load("pomcp:leaf=q").prior == "q"
    for spec, message in (("pomcp:leaf=net", "unknown leaf 'net'; choose one of: rollout, q"),
                          ("pomcp:prior=uniform", "unknown prior 'uniform'; choose one of: q, none"),
                          ("pomcp:leaf=q,q=negamax", "unknown q 'negamax'"),
                          ("pomcp:tau=0", "tau is a number above 0"),
                          ("pomcp:leaf_particles=0", "leaf_particles is a whole number of at least 1"),
                          ("pomcp:depth=0", "depth is a whole number of at least 1"),
                          ("pomcp:leaf=q,q=net", "q=net:model=PATH")):
        with pytest.raises(bots.BotLoadError, match=message):
            bots.load(spec)


def test_leaf_q_seats_only_the_blind_seat():
    bot = bots.load("pomcp:leaf=q")
    with pytest.raises(Exception, match="blind"):
        bot.reset(Seat.SIGHTED, np.random.default_rng(0), Game())


def test_propagate_drops_the_boards_where_the_blind_move_ends_the_game():
    game = Game(window=(2, 2))
    f = ParticleFilter(game, 8)
    boards = np.array([0, 0b100, 0b1000], dtype=np.uint64)  # X's third in a row wins; onto O loses
    assert f.propagate(np.random.default_rng(0), 0b011, boards, 2, 0, 0).tolist() == []


@pytest.mark.slow  # 9 s: the 4x4 exact tables
def test_leaf_q_plays_the_games_it_played_when_its_figures_were_measured():
    """A digest of six games (taken when docs/reproduction.md's scores were measured): a change
    to the search that changes its moves shows here."""
    import hashlib

    h = hashlib.sha256()
    for game in (Game(window=(2, 2)), Game.make(window="2x2", board="4x4")):
        for seed in range(3):
            r = play_game(bots.load("pomcp:leaf=q,simulations=200,particles=64"), bots.load("minimax"), game, seed)
            h.update(repr((r.moves, r.winner)).encode())
    assert h.hexdigest() == "8cd8f1051deaf9bac1b79246e4ea9d835cf7c72cafc9f64f7db55b40c9685f49"


@pytest.mark.slow  # 7 s: 120 searched games
def test_under_chosen_sensing_leaf_q_with_sense_voi_looks_where_it_pays():
    """With the 1x1 window, where to look decides the game (the Q-mixture's exact value against
    random: +0.22 looking at random, +0.82 by voi): on the same 60 seeds, ``sense=voi`` wins far
    more than ``sense=random``, and ``entropy`` chooses its windows too."""
    game = Game(window=(1, 1), sensing="chosen")
    spec = "pomcp:leaf=q,simulations=50,particles=64,sense="
    returns = {rule: [play_game(bots.load(spec + rule), bots.load("random"), game, seed).blind_return
                      for seed in range(60)] for rule in ("random", "voi")}
    assert np.mean(returns["voi"]) - np.mean(returns["random"]) > 0.25, returns
    record = play_game(bots.load(spec + "entropy"), bots.load("random"), game, 0)
    assert record.error is None and record.outcome is not None


def test_a_sense_rule_needs_chosen_sensing_and_a_known_name():
    from rbt_arena.errors import UnsupportedGame

    with pytest.raises(UnsupportedGame, match="chooses where to look \\(sense=voi\\).*add --sensing chosen"):
        bots.load("pomcp:leaf=q,sense=voi").check(Game())
    with pytest.raises(bots.BotLoadError, match="unknown sense 'best'"):
        bots.load("pomcp:sense=best")
    game = Game.make(window="2x2", board="5x5", k=4, sensing="chosen")  # the rollout search, voi's Q beyond 3x3
    assert play_game(bots.load("pomcp:sense=voi,simulations=20"), bots.load("random"), game, 0).error is None
