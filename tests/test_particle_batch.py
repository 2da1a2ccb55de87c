"""The particle filter over a batch of games: the same particles as each game filtered alone (a
batch of one), on numpy and on the compiled loop; the fast runner's drawn seats play the same
games as ``play_game``; and the samples study gives the same numbers as its one-game-at-a-time form."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import bots
from bots.batch import DrawnSeat, play_games
from bots.builtin.belief_bots import QMixBot
from bots.play import play_game
from rbt_arena import jit
from rbt_arena.belief import regeneration
from rbt_arena.belief.nodes import tracker
from rbt_arena.belief.particles import ParticleFilter, total_variation
from rbt_arena.rules.game import Game, Seat, replay
from rbt_arena.rules.streams import game_seed
from tests.helpers import examples
from tournaments.statistics.stats import mean_ci
from tournaments.studies.samples import study_cell

PATHS = [False, True] if jit.AVAILABLE else [False]


def _histories(game: Game, seeds: list[int], blind: str = "random") -> list[list[tuple]]:
    """Each game's blind histories, one per blind turn."""
    out = []
    for s in seeds:
        rec = play_game(bots.load(blind), bots.load("random"), game, s)
        out.append([st.blind_history() for st in replay(game, rec.moves, rec.windows)
                    if st.to_move is Seat.BLIND and not st.needs_window])
    return out


def _compare(game: Game, n: int, model: str, seeds: list[int], compiled: bool, monkeypatch) -> int:
    """Run the filter game by game and in batches turn by turn; assert they agree; the beliefs compared."""
    monkeypatch.setattr(regeneration, "COMPILED", compiled)
    f = ParticleFilter(game, n, model)
    games = _histories(game, seeds)
    one = []
    for i, hs in enumerate(games):
        rng, belief, seq = np.random.default_rng(i), None, []
        for h in hs:
            belief = f.start(rng, h[-1]) if belief is None else f.update(belief, rng, h[-2], h[-1])
            seq.append(belief)
        one.append(seq)
    rngs = [np.random.default_rng(i) for i in range(len(games))]
    now: list = [None] * len(games)
    compared, turn = 0, 0
    while True:
        live = [i for i, hs in enumerate(games) if len(hs) > turn]
        if not live:
            return compared
        if turn == 0:
            out = f.start_many([rngs[i] for i in live], [games[i][0][-1] for i in live])
        else:
            out = f.update_many([now[i] for i in live], [rngs[i] for i in live],
                              [games[i][turn][-2] for i in live], [games[i][turn][-1] for i in live])
        for i, b in zip(live, out):
            a = one[i][turn]
            assert np.array_equal(a.boards, b.boards) and np.array_equal(a.weights, b.weights), (i, turn)
            assert (a.history, a.own, a.regenerations, a.regenerated) == (b.history, b.own, b.regenerations,
                                                                          b.regenerated)
            if game.is_classic:  # the batch sums every game's distribution in one pass
                (sa, pa), (sb, pb) = a.distribution(), b.distribution()
                assert np.array_equal(sa, sb) and np.array_equal(pa, pb) and sa.dtype == sb.dtype
            now[i] = b
            compared += 1
        turn += 1


@pytest.mark.parametrize("compiled", PATHS, ids=lambda c: "compiled" if c else "numpy")
@pytest.mark.parametrize("window, blind_first, n, model", [
    ((2, 2), True, 16, "uniform"), ((1, 1), False, 8, "minimax"), ((3, 1), True, 64, "epsilon:0.3"),
    ((0, 0), True, 4, "uniform"), ((2, 1), False, 1, "uniform"),
    pytest.param((3, 2), True, 32, "minimax", marks=pytest.mark.slow),  # 3 s: the minimax model's tables
    pytest.param((1, 1), True, 1024, "uniform", marks=pytest.mark.slow)])
def test_a_batch_of_games_holds_the_particles_of_each_game_filtered_alone(window, blind_first, n, model, compiled,
                                                                          monkeypatch):
    game = Game(window, blind_first=blind_first)
    assert _compare(game, n, model, [game_seed(5, i) for i in range(40)], compiled, monkeypatch) > 100


@pytest.mark.parametrize("compiled", PATHS, ids=lambda c: "compiled" if c else "numpy")
@pytest.mark.parametrize("board, k, window", [("4x4", 3, "2x2"),
                                              pytest.param("4x4", 4, "1x1", marks=pytest.mark.slow)])  # 2 s compiling
def test_beyond_3x3_too(board, k, window, compiled, monkeypatch):
    if not jit.AVAILABLE:
        pytest.skip("the 4x4 engine needs numba")
    game = Game.make(window=window, board=board, k=k)
    assert _compare(game, 8, "uniform", [game_seed(6, i) for i in range(12)], compiled, monkeypatch) > 30


@examples(25)
@given(seed=st.integers(0, 2**40), window=st.sampled_from([(1, 1), (2, 1), (2, 2), (1, 3)]),
       blind_first=st.booleans(), n=st.sampled_from([1, 3, 32]),
       model=st.sampled_from(["uniform", "minimax", "epsilon:0.3"]), compiled=st.sampled_from(PATHS))
def test_any_seeds_give_the_same_particles_batched(seed, window, blind_first, n, model, compiled):
    with pytest.MonkeyPatch.context() as mp:
        _compare(Game(window, blind_first=blind_first), n, model, [seed + i for i in range(6)], compiled, mp)


@pytest.mark.skipif(not jit.AVAILABLE, reason="the compiled loop needs numba")
@examples(200)
@given(length=st.integers(1, 40), seed=st.integers(0, 2**32 - 1))
def test_the_compiled_row_sum_is_numpys_sum(length, seed):
    from rbt_arena.fully_observable.retrograde import pairwise_sum

    rng = np.random.default_rng(seed)
    rows = rng.random((4, length)) * (rng.random((4, length)) < 0.6) * 10.0 ** rng.integers(-8, 8, (4, length))
    assert [pairwise_sum(r, len(r)) for r in rows] == rows.sum(axis=1).tolist()


def test_a_batch_needs_a_generator_per_game_and_one_turn():
    f = ParticleFilter(Game((2, 2)), 4)
    rng = np.random.default_rng(0)
    obs = ((0, 1, 3, 4), "....")
    with pytest.raises(ValueError, match="each game needs its own generator"):
        f.start_many([rng, rng], [obs, obs])
    with pytest.raises(ValueError, match="2 generators for 3 games"):
        f.start_many([rng, np.random.default_rng(1)], [obs, obs, obs])
    a, b = f.start_many([np.random.default_rng(2), np.random.default_rng(3)], [obs, obs])
    (a2,) = f.update_many([a], [np.random.default_rng(4)], [2], [((4, 5, 7, 8), "....")])
    with pytest.raises(ValueError, match="same blind turn"):
        f.update_many([a2, b], [np.random.default_rng(5), np.random.default_rng(6)], [6, 2], [obs, obs])


@pytest.mark.parametrize("spec, game", [
    ("qmix:belief=particles:n=16", Game((2, 2))), ("maxbelief:belief=particles:n=4", Game((1, 1), blind_first=False)),
    ("qmix:belief=particles:n=64", Game((3, 1))),
    pytest.param("qmix:belief=particles:n=8", Game.make(window="2x2", board="4x4"), marks=pytest.mark.slow),
    pytest.param("qmix:belief=auto:n=16", Game.make(window="2x2", board="4x4"), marks=pytest.mark.slow),
    pytest.param("maxbelief:belief=exact", Game.make(window="2x2", board="4x4", k=4), marks=pytest.mark.slow)],
    ids=lambda v: v if isinstance(v, str) else f"{v.rows}x{v.cols}:{v.window[0]}x{v.window[1]}")
def test_the_fast_runner_plays_drawn_beliefs_in_batches_with_the_same_games(spec, game):
    if not game.is_classic and not jit.AVAILABLE:
        pytest.skip("the 4x4 engine needs numba")
    seeds = [game_seed(2, i) for i in range(60)]
    assert DrawnSeat.of(bots.load(spec), game) is not None  # so play_games batches them
    one = [play_game(bots.load(spec), bots.load("random"), game, s) for s in seeds]
    many = play_games(bots.load(spec), bots.load("random"), game, seeds)
    assert [(r.moves, r.windows, r.outcome, r.error) for r in one] == [(r.moves, r.windows, r.outcome, r.error)
                                                                     for r in many]


class _FailsLate(QMixBot):
    """A particle bot that raises at its third move: a fault of the game it happens in."""

    def info_policy(self, state):
        belief = state[0]
        if len(belief.history) >= 5 and belief.history[-1][0][0] == 0:  # the window at the top left
            raise RuntimeError("the bot's own bug")
        return super().info_policy(state)


def test_a_fault_in_a_batch_is_the_games_own_as_one_by_one():
    game, seeds = Game((2, 2)), [game_seed(8, i) for i in range(40)]
    one = [play_game(_FailsLate(belief="particles:n=4"), bots.load("random"), game, s) for s in seeds]
    many = play_games(_FailsLate(belief="particles:n=4"), bots.load("random"), game, seeds)
    assert any(r.error for r in one) and not all(r.error for r in one)
    assert [(r.moves, r.windows, r.outcome, r.error) for r in one] == [(r.moves, r.windows, r.outcome, r.error)
                                                                     for r in many]


def test_a_timed_bot_under_a_move_clock_is_not_batched():
    class Mine(QMixBot):
        pass

    game = Game((2, 2))
    assert DrawnSeat.of(Mine(belief="particles:n=4"), game) is not None
    assert DrawnSeat.of(Mine(belief="particles:n=4"), game, move_timeout=1.0) is None  # its clock is per move
    assert DrawnSeat.of(bots.load("qmix:belief=particles:n=4"), game, move_timeout=1.0) is not None  # built-in
    assert DrawnSeat.of(bots.load("qmix"), game) is None  # a table bot


class _Watched(QMixBot):
    """The study's bot as it was before batches: it records each move's distance and check."""

    def __init__(self, n: int) -> None:
        super().__init__(belief=f"particles:n={n}")
        self.exact = QMixBot()
        self.tv: list[float] = []
        self.disagree: list[bool] = []

    def reset(self, seat, rng, game):
        super().reset(seat, rng, game)
        self.exact.reset(seat, rng, game)
        self.truth = tracker("uniform", game.blind_first)

    def act(self, observation, info):
        cell = super().act(observation, info)
        seen = self.history[:-1]
        exact = self.truth.belief(seen)
        self.tv.append(total_variation(self.info[0].distribution(), (exact.states, exact.probs)))
        self.disagree.append(bool(self.exact.blind_policy(seen)[cell] == 0))
        return cell


@pytest.mark.slow  # 1.9 s: the study both ways
@pytest.mark.parametrize("window, n", [((2, 2), 8), ((1, 1), 64)])
def test_the_samples_study_in_batches_gives_its_game_by_game_numbers(window, n):
    """The reference is the study's code before batches: every particle bot game by play_game."""
    game, episodes = Game(window), 120
    seeds = [game_seed(0, i) for i in range(episodes)]
    watched = _Watched(n)
    watched.spec = "qmix"
    returns, by_ply, regenerations = [], {}, []
    for s in seeds:
        start = len(watched.tv)
        returns.append(play_game(watched, bots.load("random"), game, s).blind_return)
        for ply, tv in enumerate(watched.tv[start:]):
            by_ply.setdefault(ply, []).append(tv)
        regenerations.append(watched.info[0].regenerations)
    exact = [play_game(bots.load("qmix"), bots.load("random"), game, s).blind_return for s in seeds]
    row = study_cell(window, n, episodes, 0)
    alone = study_cell(window, n, episodes, 0, batched=False)
    assert {k: v for k, v in row.items() if k != "us_per_move"} == {k: v for k, v in alone.items()
                                                                    if k != "us_per_move"}
    assert (row["return"], row["return_ci95"]) == mean_ci(returns)
    assert (row["difference"], row["difference_ci95"]) == mean_ci([a - b for a, b in zip(returns, exact)])
    assert row["tv_mean"] == float(np.mean(watched.tv))
    assert row["tv_by_ply"] == [float(np.mean(by_ply[p])) for p in sorted(by_ply)]
    assert row["disagree"] == float(np.mean(watched.disagree))
    assert row["regenerations_per_game"] == float(np.mean(regenerations))


@pytest.mark.slow
def test_a_belief_bot_reused_from_a_larger_board_plays_3x3_as_a_fresh_one():
    if not jit.AVAILABLE:
        pytest.skip("the 4x4 engine needs numba")
    used = bots.load("qmix")
    play_game(used, bots.load("random"), Game.make(window="2x2", board="4x4"), 1)
    seeds = [game_seed(3, i) for i in range(20)]
    again = [play_game(used, bots.load("random"), Game((2, 2)), s).moves for s in seeds]
    assert again == [play_game(bots.load("qmix"), bots.load("random"), Game((2, 2)), s).moves for s in seeds]


@examples(200)
@given(seed=st.integers(0, 2**32 - 1), size=st.integers(1, 30), subset=st.booleans())
def test_the_total_variation_is_the_union_formulas(seed, size, subset):
    """Its quick path (one belief's states among the other's) gives the general formula's float."""
    rng = np.random.default_rng(seed)
    b_states = np.unique(rng.integers(0, 60, size))
    a_states = np.unique(rng.choice(b_states, rng.integers(1, len(b_states) + 1)) if subset
                         else rng.integers(0, 60, size))
    a = a_states, rng.dirichlet(np.ones(len(a_states)))
    b = b_states, rng.dirichlet(np.ones(len(b_states)))
    states = np.union1d(a[0], b[0])
    pa, pb = np.zeros(len(states)), np.zeros(len(states))
    pa[np.searchsorted(states, a[0])] = a[1]
    pb[np.searchsorted(states, b[0])] = b[1]
    assert total_variation(a, b) == 0.5 * float(np.abs(pa - pb).sum())


@pytest.mark.slow
@pytest.mark.parametrize("n, golden", [
    (1, (0.813333, -0.147333, 0.0210002, 0.131313, 0.0928433, 2.01733)),
    (4, (0.932, -0.0286667, 0.0116071, 0.0560743, 0.0200534, 2.588)),
    (16, (0.955333, -0.00533333, 0.00612675, 0.0272825, 0.00201428, 2.627))])
def test_the_documented_samples_table_comes_out_the_same(n, golden):
    """docs/reproduction.md's table (3,000 episodes, seed 0, window 3x2), as samples.csv prints it."""
    row = study_cell((3, 2), n, 3000, 0)
    found = (row["return"], row["difference"], row["difference_ci95"], row["tv_mean"], row["disagree"],
             row["regenerations_per_game"])
    assert [f"{v:.6g}" for v in found] == [f"{v:.6g}" for v in golden]
