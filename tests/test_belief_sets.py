"""Beliefs on any board: the exact set tracker against the 3x3 belief, the particle filter against
RBT Arena 0.2's draws on 3x3 and, by a chi-square test, against the exact set on 4x4."""

from __future__ import annotations

import hashlib
import json
from collections import Counter

import numpy as np
import pytest

import bots
from rbt_arena.belief.nodes import tracker
from rbt_arena.belief.particles import ParticleFilter
from rbt_arena.belief.sets import SetTracker
from rbt_arena.errors import ImpossibleObservation
from rbt_arena.rules.game import Game, Seat, replay
from rbt_arena.rules.streams import game_seed


def _blind_turns(game: Game, seed: int, blind: str = "random", sighted: str = "random"):
    """Each blind turn of a game: the state (window shown) and the blind history so far."""
    rec = bots.play_game(bots.load(blind), bots.load(sighted), game, seed)
    for state in replay(game, rec.moves, rec.windows):
        if state.to_move is Seat.BLIND and not state.needs_window:
            yield state, state.blind_history()


@pytest.mark.parametrize("model", ["uniform", pytest.param("minimax", marks=pytest.mark.slow),  # each model's
                                   pytest.param("epsilon:0.3", marks=pytest.mark.slow)])  # kernels: 6 s to compile
@pytest.mark.parametrize("window, blind_first", [((2, 2), True), ((1, 1), False), ((0, 0), True)])
def test_on_3x3_the_set_tracker_is_the_exact_belief(model, window, blind_first):
    """Against a random sighted player a minimax model is often wrong: both fall back alike."""
    game = Game(window, blind_first=blind_first)
    sets, exact = SetTracker(game, model), tracker(model, blind_first)
    checked = 0
    for i in range(25):
        belief = None
        for _, history in _blind_turns(game, game_seed(1, i)):
            belief = sets.start(history[-1]) if belief is None else sets.update(belief, history[-2], history[-1])
            mine, theirs = belief.texts(game), exact.belief(history).as_dict()
            assert mine.keys() == theirs.keys()
            assert max(abs(mine[b] - theirs[b]) for b in theirs) < 1e-12
            checked += 1
    assert checked > 50


@pytest.mark.parametrize("board, k, window", [("4x4", 3, "2x2"), ("4x4", 4, "1x1"), ("5x5", 4, "3x3"),
                                              ("6x6", 5, "2x2")])
def test_the_set_always_holds_the_true_board_and_sums_to_one(board, k, window):
    game = Game.make(window=window, board=board, k=k)
    sets = SetTracker(game)
    for i in range(6):
        belief = None
        for state, history in _blind_turns(game, game_seed(4, i)):
            belief = sets.start(history[-1]) if belief is None else sets.update(belief, history[-2], history[-1])
            assert belief.own == state.blind and state.sighted in belief.sighted.tolist()
            assert belief.probs.sum() == pytest.approx(1.0, abs=1e-12) and (belief.probs > 0).all()
            assert len(np.unique(belief.sighted)) == len(belief)


def test_a_window_no_board_shows_is_an_error_that_names_it():
    game = Game.make(window="2x2", board="4x4")
    sets = SetTracker(game)
    belief = sets.start(((0, 1, 4, 5), "...."))
    with pytest.raises(ImpossibleObservation, match="no board agrees"):
        sets.update(belief, 0, ((0, 1, 4, 5), "X.OO"))  # two sighted marks after one reply


# --- the particle filter ---------------------------------------------------------------------

PARTICLES_0_2 = {3: "af68d80109ad96c5f2499cc7cbbc8ed537be5f2a05faf4539e3df28892ff6c1b",
                 15: "3848a34ea9c05a91656fde0bb552d514a6745a206f340ee2fb11ff974058f64b"}
"""SHA-256 of the 3x3 filter's beliefs in RBT Arena 0.2 (position numbers), over the games below."""


def _particle_dump(games: int) -> str:
    out = []
    for model in ("uniform", "minimax", "epsilon:0.3"):
        for window, bf in (((2, 2), True), ((1, 1), False), ((2, 1), True), ((0, 0), True), ((3, 1), False)):
            game = Game(window, blind_first=bf)
            for n in (1, 8, 64):
                f = ParticleFilter(game, n, model)
                for i in range(games):
                    rng, belief = np.random.default_rng(i), None
                    for _, h in _blind_turns(game, game_seed(2, i)):
                        belief = f.start(rng, h[-1]) if belief is None else f.update(belief, rng, h[-2], h[-1])
                        states, probs = belief.distribution()
                        out.append([model, list(window), bf, n, i, [int(s) for s in states], probs.tolist(),
                                    belief.regenerations, belief.regenerated])
    return hashlib.sha256(json.dumps(out).encode()).hexdigest()


@pytest.mark.parametrize("games", [3, pytest.param(15, marks=pytest.mark.slow)])
def test_on_3x3_the_filter_draws_what_version_0_2_drew(games):
    """The filter works on bit masks on every board now; on 3x3 it makes the same draws, bit for
    bit, as the 0.2 filter on position numbers (so rbt samples prints the same study)."""
    assert _particle_dump(games) == PARTICLES_0_2[games]


@pytest.mark.parametrize("board, k, window, runs", [("4x4", 3, "2x2", 300),
                                                    pytest.param("4x4", 4, "1x1", 1500, marks=pytest.mark.slow)])
@pytest.mark.slow  # 3 s: a 4x4 exact set
def test_on_4x4_the_particles_are_drawn_from_the_exact_set(board, k, window, runs):
    """A chi-square test at blind turns where the exact set holds 4 to 60 boards: a particle of each
    of many independent runs of the filter (the particles of one run descend from few ancestors, so
    they are not independent) against the exact probabilities."""
    game = Game.make(window=window, board=board, k=k)
    sets, checked = SetTracker(game), 0
    for i in range(40):
        if checked >= 3:
            break
        for _, history in _blind_turns(game, game_seed(9, i)):
            exact = sets.belief(history)
            if not 4 <= len(exact) <= 60 or len(history) < 5:
                continue
            f, drawn = ParticleFilter(game, 32), Counter()
            for run in range(runs):  # one particle of each independent run: a sample of the filter's marginal
                rng, belief = np.random.default_rng([i, run]), None
                for t in range(0, len(history), 2):
                    belief = f.start(rng, history[0]) if t == 0 else f.update(belief, rng, history[t - 1],
                                                                                history[t])
                drawn[int(belief.boards[rng.integers(len(belief.boards))])] += 1
            total = sum(drawn.values())
            p = dict(zip(exact.sighted.tolist(), exact.probs.tolist()))
            assert set(drawn) <= set(p)  # never a board the history rules out
            chi2 = sum((drawn[b] - total * q) ** 2 / (total * q) for b, q in p.items())
            df = len(p) - 1
            assert chi2 < df + 5 * (2 * df) ** 0.5, (history, chi2, df)
            checked += 1
            break
    assert checked == 3


@pytest.mark.parametrize("board, k, window, blind_first", [("8x8", 5, "3x3", True), ("7x8", 4, "2x2", False)])
def test_on_the_largest_boards_sets_and_particles_hold_the_true_board(board, k, window, blind_first):
    """Masks of 56 and 64 cells (the last cell is bit 63, a uint64's top bit): while the exact set
    is small, it holds the true board, and every particle of the filter is one of its boards."""
    game = Game.make(window=window, board=board, k=k, blind_first=blind_first)
    sets, f = SetTracker(game), ParticleFilter(game, 64)
    top, checked = 1 << (game.geometry.cells - 1), 0
    high = False  # the top cell marked in a board the test checked
    for i in range(40):
        belief = particles = None
        rng = np.random.default_rng(i)
        for state, history in _blind_turns(game, game_seed(5, i)):
            if belief is not None and len(belief) > 5000:
                break
            if belief is None:
                belief, particles = sets.start(history[-1]), f.start(rng, history[-1])
            else:
                belief = sets.update(belief, history[-2], history[-1])
                particles = f.update(particles, rng, history[-2], history[-1])
            assert belief.sighted.dtype == np.uint64 and particles.boards.dtype == np.uint64
            assert state.sighted in belief.sighted.tolist()
            assert set(particles.boards.tolist()) <= set(belief.sighted.tolist())
            high |= bool((state.blind | state.sighted) & top)
            checked += 1
        if high and checked > 30:
            break
    assert high and checked > 30
