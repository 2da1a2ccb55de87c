"""The particle belief: it converges to the exact posterior, never holds a board the blind seat's
history rules out, is reproducible, and its bots play everywhere bots play."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from bots.play import play_game
from rbt_arena import jit
from rbt_arena.belief import regeneration
from rbt_arena.belief.nodes import tracker
from rbt_arena.belief.particles import ParticleFilter, total_variation
from rbt_arena.errors import NotEvaluable
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game, Seat, replay
from rbt_arena.rules.streams import game_seed
from tests.helpers import examples, rbt_here, run_here
from tournaments.statistics.stats import mean_ci


def _beliefs(game: Game, n: int, moves: list[int], windows: list[list[int]], rng_seed: int, model: str = "uniform"):
    """The filter's belief and the exact posterior at each blind turn of a recorded game."""
    f = ParticleFilter(game, n, model)
    rng = np.random.default_rng(rng_seed)
    belief = None
    for state in replay(game, moves, windows):
        if state.to_move is Seat.BLIND and not state.needs_window:
            history = state.blind_history()
            belief = f.start(rng, history[-1]) if belief is None else f.update(belief, rng, history[-2], history[-1])
            yield f, belief, history


def test_the_particle_belief_approaches_the_exact_posterior_as_n_grows():
    game, track = Game((1, 1)), tracker("uniform", True)
    records = [play_game(bots.load("qmix"), bots.load("random"), game, game_seed(3, i)) for i in range(80)]
    mean_tv = {}
    for n in (4, 64, 1024):
        tvs = []
        for i, rec in enumerate(records):
            for _, belief, history in _beliefs(game, n, rec.moves, rec.windows, i):
                exact = track.belief(history)
                tvs.append(total_variation(belief.distribution(), (exact.states, exact.probs)))
        mean_tv[n] = float(np.mean(tvs))
    assert mean_tv[4] > mean_tv[64] > mean_tv[1024] and mean_tv[1024] < 0.05, mean_tv


games = dict(seed=st.integers(0, 2**40), window=st.sampled_from([(0, 0), (1, 1), (2, 1), (2, 2), (3, 1), (1, 3)]),
             blind_first=st.booleans(), model=st.sampled_from(["uniform", "minimax", "epsilon:0.3"]))


def _one_particle_holds(seed: int, window: tuple[int, int], blind_first: bool, model: str) -> None:
    """The sighted seat plays at random, so a minimax model is often wrong: the filter must then
    find boards under the uniform model, never an inconsistent one."""
    game = Game(window, blind_first=blind_first)
    rec = play_game(bots.load("random"), bots.load("random"), game, seed)
    for f, belief, _ in _beliefs(game, 1, rec.moves, rec.windows, seed, model):
        assert len(belief.boards) == 1 and f.consistent(belief).all()


@examples(300)
@given(**games)
def test_one_particle_never_fails_and_never_holds_a_board_the_history_rules_out(seed, window, blind_first, model):
    _one_particle_holds(seed, window, blind_first, model)


@pytest.mark.slow
@examples(2000)
@given(**games)
def test_one_particle_holds_over_two_thousand_games(seed, window, blind_first, model):
    _one_particle_holds(seed, window, blind_first, model)


def test_a_particle_bot_plays_the_same_games_for_the_same_seeds_in_one_or_two_workers(tmp_path):
    options = {"bots": ["qmix:belief=particles:n=8", "random"], "games": 40}
    one = run_here(tmp_path, "one", jobs=1, **options)
    two = run_here(tmp_path, "two", jobs=2, **options)
    rows = lambda db: sqlite3.connect(tmp_path / db).execute(  # noqa: E731
        "SELECT blind, sighted, game_index, moves, windows, reason FROM games ORDER BY 1, 2, 3").fetchall()
    assert rows("one.sqlite") == rows("two.sqlite") and one.played == two.played == 80


@pytest.mark.slow
@pytest.mark.parametrize("window", [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)], ids=lambda w: f"{w[0]}x{w[1]}")
def test_with_1024_particles_the_return_is_exact_qmixs(window):
    """Seeded, so deterministic: the Monte Carlo mean of 400 games lies within three standard
    errors of exact qmix's value (an unbiased filter fails this 0.3 % of the time)."""
    game = Game(window)
    bot, sighted = bots.load("qmix:belief=particles:n=1024"), bots.load("random")
    returns = [play_game(bot, sighted, game, game_seed(11, i)).blind_return for i in range(400)]
    mean, half = mean_ci(returns)
    exact = evaluate(bots.load("qmix"), bots.load("random"), game).expected_return
    assert abs(mean - exact) <= 3 * half / 1.96, (mean, half, exact)


def test_exact_evaluation_refuses_a_sampled_belief_and_says_what_to_do():
    with pytest.raises(NotEvaluable, match="its belief is sampled.*rbt match"):
        evaluate(bots.load("qmix:belief=particles:n=16"), bots.load("random"), Game())


@pytest.mark.parametrize("spec, message", [
    ("qmix:belief=particles:n=0", "at least 1, got '0'"),
    ("qmix:belief=particles:n=-3", "at least 1, got '-3'"),
    ("maxbelief:belief=foo", "unknown belief 'foo'; choose auto[:n=N], exact or particles[:n=N]"),
    ("qmix:belief=particles:k=3", "belief particles takes n=N"),
    ("qmix:belief=auto:n=0", "belief auto needs n, a whole number of boards of at least 1"),
    ("qmix:depth=0", "depth is a whole number of plies of at least 1"),
])
@pytest.mark.parametrize("command", ["match", "tournament"])
def test_bad_particle_specs_are_one_line(tmp_path, monkeypatch, capsys, spec, message, command):
    args = (["match", spec, "random"] if command == "match"
            else ["tournament", "--bots", spec, "random", "--db", "t.sqlite"])
    code, _, err = rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_particle_bots_play_matches_tournaments_and_the_single_agent_env(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("match", "maxbelief:belief=particles:n=32", "random", "--games", "30", "--json",
                            cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    result = json.loads(out)
    assert code == 0 and result["games"] == 30 and set(result) == {
        "expected_return", "ci95", "win", "draw", "loss", "illegal", "forfeit", "games"}
    assert result["win"] + result["draw"] + result["loss"] + result["illegal"] + result["forfeit"] == 30
    env = bots.SingleAgentEnv(seat="sighted", opponent="qmix:belief=particles:n=16")
    first, _ = env.reset(seed=5)
    again, _ = env.reset(seed=5)
    assert np.array_equal(first["observation"], again["observation"])


def test_the_samples_study_writes_its_table_and_plots(tmp_path, monkeypatch, capsys):
    code, out, _ = rbt_here("samples", "--window", "3x2", "--n", "2", "--n", "64", "--episodes", "20", "--jobs", "1",
                            "--out", "s", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and "window 3x2" in out
    for name in ("samples.csv", "samples.md", "samples_return.png", "samples_tv.png"):
        assert (tmp_path / "s" / name).stat().st_size > 0
    text = (tmp_path / "s" / "samples.md").read_text()
    assert "| 3x2 | 2 |" in text and "| 3x2 | 64 |" in text


def _particles_digest(game: Game, n: int, model: str, seeds: list[int]) -> str:
    """A digest of every particle belief of the filter along recorded games, game by game."""
    import hashlib

    from rbt_arena.rules.game import replay as replay_states

    h = hashlib.sha256()
    f = ParticleFilter(game, n, model)
    for i, s in enumerate(seeds):
        rec = play_game(bots.load("random"), bots.load("random"), game, s)
        rng, belief = np.random.default_rng(i), None
        for state in replay_states(game, rec.moves, rec.windows):
            if state.to_move is Seat.BLIND and not state.needs_window:
                history = state.blind_history()
                belief = f.start(rng, history[-1]) if belief is None else f.update(belief, rng, history[-2],
                                                                                    history[-1])
                h.update(belief.boards.astype("<i8").tobytes() + belief.weights.astype("<f8").tobytes())
                h.update(f"{belief.own} {belief.regenerations} {belief.regenerated}".encode())
                if game.is_classic:
                    states, probs = belief.distribution()
                    h.update(states.astype("<i4").tobytes() + probs.astype("<f8").tobytes())
    return h.hexdigest()[:16]


@pytest.mark.parametrize("window, blind_first, n, model, digest", [
    ((2, 2), True, 16, "uniform", "486c2ed8de6617c0"), ((1, 1), False, 8, "minimax", "f1a4a4c7fbb0deb4"),
    ((3, 1), True, 64, "epsilon:0.3", "26096adc4edef0c0"), ((0, 0), True, 4, "uniform", "9d8438c98013572f"),
    ((2, 1), False, 1, "uniform", "b2e770a86d614b24"), ((1, 1), True, 3, "minimax", "1c9df7eb7e14efc0")])
@pytest.mark.parametrize("compiled", [False, True] if jit.AVAILABLE else [False], ids=["numpy", "compiled"][:2])
def test_the_filter_draws_the_particles_it_always_drew(window, blind_first, n, model, digest, compiled, monkeypatch):
    """Golden digests of the particles along 30 games, taken before the filter became one engine
    for one game and for a batch: a change in what it draws, or in what order, fails here."""
    monkeypatch.setattr(regeneration, "COMPILED", compiled)
    seeds = [game_seed(11, i) for i in range(30)]
    assert _particles_digest(Game(window, blind_first=blind_first), n, model, seeds) == digest


def test_the_filter_draws_the_particles_it_always_drew_beyond_3x3():
    if not jit.AVAILABLE:
        pytest.skip("the 4x4 engine needs numba")
    game = Game.make(window="2x2", board="4x4")
    assert _particles_digest(game, 8, "uniform", [game_seed(12, i) for i in range(12)]) == "ccc9800c0bd4fd89"
