"""bots.streams computes, as arrays, the draws numpy's seeded generators give play_game."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils import seeding
from hypothesis import given, settings
from hypothesis import strategies as st

from bots.play import seeds as numpy_seeds
from bots.streams import MAX_SEED, MOVES, draws, integers_from


def numpy_draws(seed: int, n_spots: int):
    """The first MOVES draws of a game, from numpy's own generators."""
    env_seed, blind_rng, sighted_rng = numpy_seeds(seed)
    env_rng, _ = seeding.np_random(env_seed)  # what raw_env.reset(seed=env_seed) uses
    return ([int(env_rng.integers(n_spots)) for _ in range(MOVES)],
            [blind_rng.random() for _ in range(MOVES)], [sighted_rng.random() for _ in range(MOVES)])


EDGES = [0, 1, 2**32 - 1, 2**32, 2**63 - 1, 2**64 - 1, 2**64, 2**96, MAX_SEED - 1]


@settings(max_examples=60, deadline=None)
@given(seeds=st.lists(st.one_of(st.integers(0, 2**63), st.integers(0, MAX_SEED - 1), st.sampled_from(EDGES)),
                      min_size=1, max_size=40),
       n_spots=st.sampled_from([1, 2, 3, 4, 6, 8, 9, 16]))
def test_draws_are_numpys_draw_for_draw(seeds, n_spots):
    spots, blind, sighted = draws(seeds, n_spots)
    for i, seed in enumerate(seeds):
        assert (spots[i], blind[i], sighted[i]) == numpy_draws(seed, n_spots)


def test_a_large_batch_matches_too():
    seeds = list(range(0, 3_000_000, 1000))
    spots, blind, sighted = draws(seeds, 4)
    for i in range(0, len(seeds), 97):
        assert (spots[i], blind[i], sighted[i]) == numpy_draws(seeds[i], 4)


def lemire_reference(words, n, k):
    """numpy's buffered_bounded_lemire_uint32 (distributions.c), one word at a time."""
    out, words = [], iter(words)
    while len(out) < k:
        m = next(words) * n
        if m & 0xFFFFFFFF < n:
            threshold = (0xFFFFFFFF - (n - 1)) % n
            while m & 0xFFFFFFFF < threshold:
                m = next(words) * n
        out.append(m >> 32)
    return out


@pytest.mark.parametrize("n", [3, 6, 9])
def test_dropped_words_are_skipped_as_numpy_skips_them(n):
    # Word 0 is always dropped (0 * n leaves nothing above the threshold): rows full of zeros
    # make integers_from draw more, which real seeds almost never need.
    rng = np.random.default_rng(n)
    bits = rng.integers(0, 2**63, size=(6, MOVES), dtype=np.uint64)
    bits[rng.random(bits.shape) < 0.5] = 0
    bits[0] = 0
    extra = rng.integers(0, 2**63, size=(6, 20), dtype=np.uint64)
    extra[:, :3] = 0
    calls = iter(range(20))
    got = integers_from(bits, lambda: extra[:, [next(calls)]], n)
    used = 20 - len(list(calls))
    for row in range(6):
        halves = [h for b in list(bits[row]) + list(extra[row, :used]) for h in (int(b) & 0xFFFFFFFF, int(b) >> 32)]
        assert got[row].tolist() == lemire_reference(halves, n, MOVES)


def test_no_seeds_no_draws():
    import bots
    from bots.play import play_games

    assert draws([], 4) == ([], [], [])
    assert play_games(bots.load("random"), bots.load("random"), bots.GameInfo(), []) == []


def test_seeds_out_of_range_are_refused():
    with pytest.raises(ValueError, match="seeds must be in"):
        draws([MAX_SEED], 4)
    with pytest.raises(ValueError, match="seeds must be in"):
        draws([-1], 4)
