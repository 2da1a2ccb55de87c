"""The project's random streams: fixed values, one formula for one game and for a batch, and the
same game for the same seed in every engine."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
import rbt_arena
from bots.batch import play_games
from bots.play import play_game
from rbt_arena.rules.game import Game, Seat
from rbt_arena.rules.streams import (
    M64,
    Stream,
    belows,
    bot_key,
    bot_keys,
    chance_key,
    chance_keys,
    game_seed,
    mix64,
    uniforms,
    words,
)
from tests.helpers import examples


def test_the_formulas_give_these_numbers():
    """Fixed values: a store's games mean the same games in every version that reads it."""
    assert mix64(0) == 0 and mix64(1) == 0x5692161D100B05E5
    assert Stream(0).word(0) == 0xE220A8397B1DCDAF  # SplitMix64 from state 0, as published
    assert [Stream(0).word(i) for i in (1, 2)] == [0x6E789E6AA1B965F4, 0x06C45D188009454F]
    assert chance_key(0) == 0xFE26708E9901A4FC
    assert bot_key(0, "blind", "qmix") == 0xC01A0318696BAB7B
    assert game_seed(0, 0) == 4720412495531545576
    assert [Stream(chance_key(7)).below(4) for _ in range(1)] == [3]


seed_values = st.one_of(st.integers(0, 2**64 - 1), st.integers(-2**80, 2**80))


@examples(200)
@given(st.lists(seed_values, min_size=1, max_size=20), st.integers(1, 300))
def test_a_batch_draws_what_one_game_draws(seeds, n):
    count = 6
    for keys, key_of in ((chance_keys(seeds), chance_key), (bot_keys(seeds, "sighted", "x:y=1"),
                                                             lambda s: bot_key(s, "sighted", "x:y=1"))):
        assert [int(k) for k in keys] == [key_of(s) for s in seeds]
        w, u, b = words(keys, count), uniforms(keys, count), belows(keys, n, count)
        for row, seed in enumerate(seeds):
            one = Stream(key_of(seed))
            assert [int(v) for v in w[row]] == [one.word(i) for i in range(count)]
            assert u[row].tolist() == [Stream(key_of(seed)).uniform() for _ in range(1)] + [
                (one.word(i) >> 11) / 2**53 for i in range(1, count)]
            drawn = Stream(key_of(seed))
            assert b[row].tolist() == [drawn.below(n) for _ in range(count)]


def test_draws_are_in_range_and_look_uniform():
    keys = chance_keys(list(range(20000)))
    u = uniforms(keys, 4).ravel()
    assert 0 <= u.min() and u.max() < 1
    counts = np.bincount(belows(keys, 9, 4).ravel(), minlength=9)
    expected = len(u) / 9
    chi2 = float(((counts - expected) ** 2 / expected).sum())
    assert chi2 < 30  # 8 degrees of freedom: p < 1e-3 beyond 26
    assert Stream(M64).word(0) >= 0


@pytest.mark.parametrize("game", [Game(), Game((1, 1)), Game((2, 1), True, False), Game.make("2x2", board="4x4")],
                         ids=lambda g: g.describe())
def test_same_seed_same_game_in_every_engine(game):
    """The env, SingleAgentEnv, play_game and the fast runner play the same game for a seed."""
    for seed in range(40):
        fast = play_games(bots.load("random"), bots.load("random"), game, [seed])[0]
        slow = play_game(bots.load("random"), bots.load("random"), game, seed)
        assert (fast.moves, fast.windows, fast.outcome) == (slow.moves, slow.windows, slow.outcome)
        single = bots.SingleAgentEnv(seat="sighted", opponent="random", window=game.window, rotate=game.rotate,
                                     blind_first=game.blind_first, board=(game.rows, game.cols), k=game.k)
        single.reset(seed=seed)
        env = rbt_arena.raw_env.for_game(game)
        env.reset(seed=seed)
        sighted = bots.load("random")
        from rbt_arena.rules.streams import Rng

        sighted.reset(Seat.SIGHTED, Rng(bot_key(seed, "sighted", "random")), game)
        done = False
        while not done:  # the learner replays the sighted moves of the recorded game
            agent = single.aec.agent_selection
            assert agent == Seat.SIGHTED.agent
            move = sighted.act(single.aec.observe(agent), dict(single.aec.infos[agent]))
            _, _, done, _, _ = single.step(move)
        played = single.aec.game_state
        assert played.moves == slow.moves and [list(w) for w in played.windows] == slow.windows
        for move in slow.moves:  # and the plain env shows the same windows
            env.step(move)
        assert [list(w) for w in env.game_state.windows] == slow.windows


def test_two_blind_bots_meet_the_same_windows_and_sighted_draws_in_game_i():
    game = Game((1, 1))
    seeds = [game_seed(0, i) for i in range(300)]
    a = play_games(bots.load("qmix"), bots.load("random"), game, seeds)
    b = play_games(bots.load("minimax"), bots.load("random"), game, seeds)
    same_start = 0
    for ra, rb in zip(a, b):
        first = min(len(ra.windows), len(rb.windows))
        assert ra.windows[:1] == rb.windows[:1]  # the first window never depends on play
        assert all(len(w) == 1 for w in ra.windows)
        same_start += ra.moves[:1] == rb.moves[:1] and ra.windows[:first] == rb.windows[:first]
    assert same_start > 0
    keys = chance_keys(seeds)
    shown = belows(keys, len(game.placements), 5).tolist()
    for row, record in zip(shown, a):  # turn t's window is word t of the chance stream, whatever was played
        assert [game.placements[p] for p in row[:len(record.windows)]] == [tuple(w) for w in record.windows]
