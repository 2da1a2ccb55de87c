"""The batched engine (rbt_arena.rules.batch) plays the games State plays, game by game."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rbt_arena import jit
from rbt_arena.errors import IllegalAction, InvalidGame
from rbt_arena.rules import batch_kernels
from rbt_arena.rules.batch import OUTCOMES, Games
from rbt_arena.rules.game import BLIND, Game, State
from rbt_arena.rules.streams import Stream, below_at, chance_key, chance_keys, uniform_at


def _scalar(game: Game, seed: int, choices: np.ndarray) -> State:
    """One game on State: windows from the chance stream, move t is ``choices[t]``."""
    state, stream = State(game), Stream(chance_key(seed))
    for cell in choices.tolist():
        if state.outcome is not None:
            break
        if state.needs_window:
            state.sense(stream.below(len(game.placements)))
        state.move(cell)
    return state


def _choices(game: Game, seeds: list[int], rng: np.random.Generator) -> np.ndarray:
    """Each game's move per ply: an empty cell of a fixed random order, now and then any cell
    (so that occupied cells are played too)."""
    n = game.geometry.cells
    return np.where(rng.random((len(seeds), n)) < 0.15, rng.integers(0, n, (len(seeds), n)),
                    np.argsort(rng.random((len(seeds), n)), axis=1))


def _batched(game: Game, seeds: list[int], choices: np.ndarray, compiled: bool | None = None) -> Games:
    games = Games(game, seeds, compiled=compiled)
    while True:
        index = games.active()
        if not len(index):
            return games
        games.sense(games.blind_to_sense())
        games.move(index, choices[index, games.plies[index]])


def _compare(game: Game, seeds: list[int], choices: np.ndarray) -> None:
    games = _batched(game, seeds, choices)
    for i, seed in enumerate(seeds):
        state = _scalar(game, seed, choices[i])
        assert games.state(i).to_text() == state.to_text(), (game, seed)
        assert OUTCOMES[games.outcome[i]] is state.outcome
        assert (games.blind[i], games.sighted[i], games.seen[i]) == (state.blind, state.sighted, state.seen)


GAMES = [Game(), Game(window=(1, 1)), Game(window=(3, 2), rotate=True), Game(window=(0, 0)),
         Game(window=(2, 2), blind_first=False), Game(window=(3, 3)),
         Game.make(window="2x2", board="4x4"), Game.make(window="3x1", rotate=True, board="4x4", blind_first=False),
         Game.make(window="2x2", board="5x5", k=4), Game.make(window="3x3", board="6x6", k=4),
         Game.make(window="1x2", board="3x5", rotate=True), Game.make(window="2x3", board="6x4", k=3),
         Game.make(window="3x3", board="8x8", k=5), Game.make(window="2x2", board="7x8", k=4, blind_first=False)]


@pytest.mark.parametrize("game", GAMES, ids=lambda g: f"{g.rows}x{g.cols}k{g.k} {g.describe()}")
def test_games_equal_states_game_by_game(game: Game) -> None:
    seeds = list(range(300)) + [2**64 + 5, -3]  # seeds beyond 64 bits are hashed
    _compare(game, seeds, _choices(game, seeds, np.random.default_rng(game.rows * 7 + game.window[0])))


@settings(max_examples=40, deadline=None)
@given(rows=st.integers(3, 8), cols=st.integers(3, 8), data=st.data())
def test_any_board_window_rotation_and_order(rows: int, cols: int, data: st.DataObject) -> None:
    k = data.draw(st.integers(3, max(rows, cols)))
    wr, wc = data.draw(st.integers(0, min(rows, cols))), data.draw(st.integers(0, min(rows, cols)))
    game = Game(window=(wr, wc), rotate=data.draw(st.booleans()), blind_first=data.draw(st.booleans()),
                rows=rows, cols=cols, k=k)
    seeds = data.draw(st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=20))
    _compare(game, seeds, _choices(game, seeds, np.random.default_rng(data.draw(st.integers(0, 2**32)))))


ARRAYS = ("blind", "sighted", "visible", "seen", "placement", "needs_window", "plies", "turns", "outcome", "moves",
          "windows", "shown")


@pytest.mark.skipif(not jit.AVAILABLE, reason="numba is not installed: no compiled kernels to compare")
@pytest.mark.parametrize("game", GAMES, ids=lambda g: f"{g.rows}x{g.cols}k{g.k} {g.describe()}")
def test_compiled_kernels_step_as_numpy_does(game: Game) -> None:
    seeds = list(range(500))
    choices = _choices(game, seeds, np.random.default_rng(3))
    compiled, plain = _batched(game, seeds, choices, True), _batched(game, seeds, choices, False)
    assert compiled.compiled and not plain.compiled
    for name in ARRAYS:
        assert np.array_equal(getattr(compiled, name), getattr(plain, name)), name
    keys, index = chance_keys(seeds), np.arange(500) % 9
    assert np.array_equal(batch_kernels.uniforms_at(keys, index), uniform_at(keys, index))


def test_stream_draws_equal_the_scalar_streams() -> None:
    keys, index = chance_keys(list(range(50))), np.arange(50) % 7

    def skipped(i: int) -> Stream:
        stream = Stream(int(keys[i]))
        stream.count = int(index[i])
        return stream

    assert below_at(keys, index, 12).tolist() == [skipped(i).below(12) for i in range(50)]
    assert uniform_at(keys, index).tolist() == [skipped(i).uniform() for i in range(50)]


def test_refuses_what_state_refuses() -> None:
    with pytest.raises(InvalidGame, match="paper's model"):
        Games(Game.make(sensing="chosen"), [0])
    games = Games(Game(), [0, 1])
    with pytest.raises(IllegalAction, match="after its window"):
        games.move(np.arange(2), np.array([0, 0]))  # no window shown yet
    games.sense(np.arange(2))
    with pytest.raises(IllegalAction, match="no window is due"):
        games.sense(np.arange(2))
    with pytest.raises(IllegalAction, match="a move is a cell 0..8"):
        games.move(np.arange(2), np.array([9, 0]))
    games.forfeit(np.array([1]), np.array([True]))
    outcome = games.state(1).outcome
    assert outcome is not None and outcome.winner is not BLIND


def test_a_hash_collision_in_the_key_index_is_a_miss_never_a_wrong_state(monkeypatch) -> None:
    """With a 3-bit hash nearly every key collides: the runner's games must not change."""
    import bots
    from bots.batch import KeyIndex, play_games
    from bots.play import play_game

    original = KeyIndex._hash
    monkeypatch.setattr(KeyIndex, "_hash", lambda self, keys: original(self, keys) & np.uint64(7))
    index = KeyIndex(2)
    index.add(np.array([[1, 2], [3, 4], [5, 6]]), np.array([7, 8, 9]))
    found = index.find(np.array([[3, 4], [1, 2], [6, 5]])).tolist()
    assert found[2] == -1 and all(f in (want, -1) for f, want in zip(found, [8, 7]))  # a miss at worst
    game = Game((2, 1), rotate=True)
    fast = play_games(bots.load("qmix"), bots.load("minimax"), game, range(60))
    slow = [play_game(bots.load("qmix"), bots.load("minimax"), game, s) for s in range(60)]
    assert [(r.moves, r.windows, r.outcome) for r in fast] == [(r.moves, r.windows, r.outcome) for r in slow]

