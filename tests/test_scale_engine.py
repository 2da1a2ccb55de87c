"""The fully observable game beyond 3x3: the move rule's kernels against Geometry.place, the exact
retrograde tables against the 3x3 tables (to the last bit) and a brute force on 3x4, and the
depth-limited search against the exact values where it searches to the end."""

from __future__ import annotations

import os
import subprocess
import sys
from functools import cache

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from rbt_arena.fully_observable import minimax, retrograde, search
from rbt_arena.fully_observable.engine import Engine, engine_for
from rbt_arena.fully_observable.opponents import policy_table
from rbt_arena.fully_observable.qvalues import q_table
from rbt_arena.rules.game import BOARD_SIZES, Game, geometry
from rbt_arena.rules.kernels import board_arrays, place
from rbt_arena.rules.positions import MOVER, O_MASK, ONGOING, OUTCOME, X_MASK, X
from tests.helpers import examples

CLASSIC = geometry(3, 3, 3)
ROWS = np.flatnonzero(OUTCOME == ONGOING)
MOVER_MASK = np.where(MOVER[ROWS] == X, X_MASK[ROWS], O_MASK[ROWS]).astype(np.int64)
OTHER_MASK = np.where(MOVER[ROWS] == X, O_MASK[ROWS], X_MASK[ROWS]).astype(np.int64)
MODELS = ["uniform", "minimax", "epsilon:0.2", "epsilon:1"]

boards = st.tuples(st.sampled_from(list(BOARD_SIZES)), st.sampled_from(list(BOARD_SIZES))).flatmap(
    lambda rc: st.tuples(st.just(rc), st.integers(3, max(rc))))


@examples(300)
@given(boards, st.data())
def test_the_compiled_move_rule_is_geometry_place(board, data):
    (rows, cols), k = board
    g = geometry(rows, cols, k)
    cells = data.draw(st.permutations(range(g.cells)))
    split = data.draw(st.integers(0, g.cells))
    own = sum(1 << c for c in cells[:split][0::2])
    other = sum(1 << c for c in cells[:split][1::2])
    assume(not g.has_line(own) and not g.has_line(other))  # the rule is for boards of play
    cell = data.draw(st.integers(0, g.cells - 1))
    arrays = board_arrays(g)
    after, code = place(np.uint64(own), np.uint64(other), cell, arrays.full, arrays.through_start, arrays.through_lines)
    rule_after, reason = g.place(own, other, cell)
    assert int(after) == rule_after
    assert int(code) == (0, 1, 2, 3)[[None, "win", "draw", "illegal"].index(None if reason is None else reason.value)]


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("kind", ["expectimax", "minimax"])
def test_on_3x3_the_retrograde_values_are_the_tables_to_the_last_bit(model, kind):
    reply = retrograde.reply_values(CLASSIC, model, kind)
    assert np.array_equal(retrograde.exact_q_rows(CLASSIC, reply, MOVER_MASK, OTHER_MASK), q_table(model, kind)[ROWS])


@pytest.mark.parametrize("model", MODELS)
def test_on_3x3_the_opponent_models_are_the_tables_to_the_last_bit(model):
    assert np.array_equal(retrograde.model_rows(CLASSIC, model, MOVER_MASK, OTHER_MASK), policy_table(model)[ROWS])


def test_on_3x3_perfect_play_scores_are_the_minimax_table():
    table = retrograde.scores(CLASSIC)
    for mine, theirs in zip(MOVER_MASK.tolist(), OTHER_MASK.tolist()):
        assert set(engine_for(CLASSIC).best_moves(mine, theirs)) == set(minimax.best_moves(mine, theirs))
    assert table[0] == 0  # tic-tac-toe is a draw


# --- an independent brute force on a board that is not 3x3 -----------------------------------

G34 = geometry(3, 4, 3)


def _won(mask: int, g=G34) -> bool:
    return any(mask & line == line for line in g.lines)


@cache
def _brute_v(blind: int, sighted: int) -> float:
    """The blind seat's value to move, by plain recursion over masks (no tables, no kernels)."""
    return max(_brute_q(blind, sighted, a) for a in range(G34.cells) if not (blind | sighted) >> a & 1)


@cache
def _brute_q(blind: int, sighted: int, a: int) -> float:
    after = blind | 1 << a
    if _won(after):
        return 1.0
    empty = [c for c in range(G34.cells) if not (after | sighted) >> c & 1]
    if not empty:
        return 0.0
    total = 0.0
    for c in empty:  # the uniform model
        reply = sighted | 1 << c
        total += -1.0 if _won(reply) else 0.0 if len(empty) == 1 else _brute_v(after, reply)
    return total / len(empty)


@pytest.mark.slow  # 2.7 s of brute force
def test_on_3x4_the_exact_values_are_a_brute_force_s():
    reply = retrograde.reply_values(G34, "uniform", "expectimax")
    rng = np.random.default_rng(5)
    for _ in range(15):
        cells = rng.permutation(G34.cells)[: 2 * int(rng.integers(0, 4))]
        blind, sighted = sum(1 << int(c) for c in cells[0::2]), sum(1 << int(c) for c in cells[1::2])
        if _won(blind) or _won(sighted):
            continue
        row = retrograde.exact_q_rows(G34, reply, [blind], [sighted])[0]
        for a in range(G34.cells):
            expected = -1.0 if (blind | sighted) >> a & 1 else _brute_q(blind, sighted, a)
            assert row[a] == pytest.approx(expected, abs=1e-12)


# --- the search ------------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["uniform", "epsilon:0.3"])
@pytest.mark.parametrize("kind", ["expectimax", "minimax"])
def test_a_search_to_the_end_of_the_game_is_the_exact_value(model, kind):
    """With the depth to reach every end (and the model's own search as deep), the search is the
    retrograde solution: the heuristic is never asked."""
    rng = np.random.default_rng(1)
    picks = rng.choice(len(ROWS), 60, replace=False)
    blind, sighted = MOVER_MASK[picks], OTHER_MASK[picks]
    exact = retrograde.exact_q_rows(CLASSIC, retrograde.reply_values(CLASSIC, model, kind), blind, sighted)
    searched = search.searched_q_rows(CLASSIC, model, kind, 9, blind, sighted, model_depth=9)
    np.testing.assert_allclose(searched, exact, rtol=0, atol=1e-12)


def test_the_minimax_model_searched_to_the_end_is_perfect_play():
    searched = search.model_rows(CLASSIC, "minimax", MOVER_MASK, OTHER_MASK, model_depth=9)
    assert np.array_equal(searched, policy_table("minimax")[ROWS])


def test_the_search_takes_a_win_and_blocks_a_loss_on_a_large_board():
    g = geometry(6, 6, 5)
    blind = sum(1 << c for c in (1, 2, 3, 4))  # four in the top row: 0 or 5 wins
    sighted = sum(1 << (12 + c) for c in (0, 1, 2, 3))
    q = search.searched_q_rows(g, "uniform", "expectimax", 2, [blind], [sighted])[0]
    assert set(np.flatnonzero(q == 1.0).tolist()) == {0, 5}
    assert search.best_moves(g, sighted, blind, 3) == (4 + 12,)  # the sighted seat wins too: it takes it
    threatened = search.searched_q_rows(g, "uniform", "minimax", 2, [sum(1 << c for c in (1, 2))], [sighted])[0]
    assert int(threatened.argmax()) == 16  # else the sighted seat completes its five there


def test_the_heuristic_is_antisymmetric_and_counts_open_lines():
    g = geometry(5, 5, 4)
    arrays = board_arrays(g)
    a, b = 0b111, 0b11 << 20
    assert search.heuristic(a, b, arrays.lines, 4) == pytest.approx(-search.heuristic(b, a, arrays.lines, 4))
    assert search.heuristic(a, 0, arrays.lines, 4) > search.heuristic(0b11, 0, arrays.lines, 4) > 0


def test_an_engine_is_exact_up_to_16_cells_and_searches_beyond():
    assert engine_for(geometry(4, 4, 4)).exact and not engine_for(geometry(5, 4, 4)).exact
    with pytest.raises(ValueError, match="depth is a whole number"):
        Engine(geometry(5, 5, 4), depth=0)
    with pytest.raises(ValueError, match="bot:<spec>"):
        import bots
        from bots.builtin.belief_options import model_for

        Engine(geometry(5, 5, 4), model_for(bots.load("minimax"), Game()))


@pytest.mark.slow  # 10 s: 43 million positions
@pytest.mark.parametrize("k, value", [(3, 12), (4, 0)])
def test_4x4_is_solved_first_player_wins_with_three_and_draws_with_four(k, value):
    g = geometry(4, 4, k)
    assert retrograde.scores(g)[0] == value  # k = 3: X wins with 11 cells left; k = 4: a draw
    q = engine_for(g).q_rows([0], [0])[0]
    assert q.max() == pytest.approx(1.0 if k == 3 else 0.99, abs=0.01)


def test_the_kernels_run_as_python_too_with_the_same_numbers(tmp_path):
    """RBT_NO_NUMBA=1 runs every kernel as plain Python: the 3x3 solve is the same there."""
    script = ("import numpy as np\nfrom rbt_arena.rules.game import geometry\n"
              "from rbt_arena.fully_observable import retrograde\nfrom rbt_arena import jit\n"
              "g = geometry(3, 3, 3)\nassert not jit.AVAILABLE\n"
              "np.save('w.npy', retrograde.reply_values(g, 'minimax', 'expectimax'))\n")
    subprocess.run([sys.executable, "-c", script], cwd=tmp_path, check=True,
                   env={**os.environ, "RBT_NO_NUMBA": "1"})
    assert np.array_equal(np.load(tmp_path / "w.npy"), retrograde.reply_values(CLASSIC, "minimax", "expectimax"))


# --- the compiled search against a plain recursion ---------------------------------------------


def _rec_negamax(g, mover, other, depth, alpha=-np.inf, beta=np.inf):
    """Negamax with alpha-beta as a plain recursion: the oracle of the compiled loop."""
    lines = board_arrays(g).lines
    if depth == 0:
        return search.heuristic(mover, other, lines, g.k)
    occupied, best = mover | other, -np.inf
    for a in range(g.cells):
        if occupied >> a & 1:
            continue
        if g.has_line(mover | 1 << a):
            return search._WIN + g.cells - bin(occupied).count("1") - 1
        value = 0.0 if occupied | 1 << a == g.full else -_rec_negamax(g, other, mover | 1 << a, depth - 1, -beta,
                                                                       -alpha)
        best = max(best, value)
        alpha = max(alpha, best)
        if alpha >= beta:
            break
    return best


def _rec_value(g, blind, sighted, blind_to_move, depth, model):
    """The blind seat's searched value as a plain recursion (uniform or minimax model)."""
    lines = board_arrays(g).lines
    if depth == 0:
        return search.heuristic(blind, sighted, lines, g.k)
    occupied = blind | sighted
    if blind_to_move:
        best = -1.0
        for a in range(g.cells):
            if occupied >> a & 1:
                continue
            if g.has_line(blind | 1 << a):
                return 1.0
            value = 0.0 if occupied | 1 << a == g.full else _rec_value(g, blind | 1 << a, sighted, False, depth - 1,
                                                                       model)
            best = max(best, value)
        return best
    p = search.model_rows(g, model, [sighted], [blind])[0]
    total = 0.0
    for c in range(g.cells):
        if occupied >> c & 1 or p[c] == 0.0:
            continue
        value = -1.0 if g.has_line(sighted | 1 << c) else 0.0 if occupied | 1 << c == g.full else _rec_value(
            g, blind, sighted | 1 << c, True, depth - 1, model)
        total += p[c] * value
    return total


@examples(40)
@given(st.sampled_from([(3, 4, 3), (4, 4, 4), (5, 5, 4)]), st.integers(1, 3), st.integers(0, 2**32 - 1),
       st.sampled_from(["uniform", "minimax"]))
def test_the_compiled_search_is_a_plain_recursion_s(board, depth, seed, model):
    g = geometry(*board)
    rng = np.random.default_rng(seed)
    cells = rng.permutation(g.cells)[: 2 * int(rng.integers(0, 4))]
    blind, sighted = sum(1 << int(c) for c in cells[0::2]), sum(1 << int(c) for c in cells[1::2])
    assume(not g.has_line(blind) and not g.has_line(sighted))
    q = search.searched_q_rows(g, model, "expectimax", depth, [blind], [sighted])[0]
    for a in range(g.cells):
        if (blind | sighted) >> a & 1:
            continue
        if g.has_line(blind | 1 << a):
            expected = 1.0
        elif (blind | sighted) | 1 << a == g.full:
            expected = 0.0
        else:
            expected = _rec_value(g, blind | 1 << a, sighted, False, depth - 1, model)
        assert q[a] == pytest.approx(expected, abs=1e-12)
    scores = search.move_scores(g, blind, sighted, depth)
    for a in np.flatnonzero(scores > -np.inf):
        after = blind | 1 << int(a)
        expected = (search._WIN + g.cells - bin(blind | sighted).count("1") - 1 if g.has_line(after) else
                    0.0 if after | sighted == g.full else
                    -search.heuristic(sighted, after, board_arrays(g).lines, g.k) if depth <= 1 else
                    -_rec_negamax(g, sighted, after, depth - 1))
        assert scores[a] == pytest.approx(expected, abs=1e-12)


def test_a_game_sent_to_a_worker_finds_its_board_s_tables_again():
    """Tables are kept per board: a game unpickled in a worker must bring the same board back."""
    import pickle

    game = Game.make(window="2x2", board="3x4")
    sent = pickle.loads(pickle.dumps(game))
    assert sent.geometry is game.geometry is geometry(3, 4, 3)
    reply = retrograde.reply_values(game.geometry, "uniform")
    assert retrograde.reply_values(sent.geometry, "uniform") is reply


@examples(100)
@given(kind=st.sampled_from(["uniform", "minimax", "epsilon"]), e=st.floats(0.0, 1.0))
def test_an_opponent_model_is_parsed_once_into_a_value_whose_name_parses_back(kind, e):
    from rbt_arena.fully_observable.models import ModelKind, OpponentModel

    model = OpponentModel.parse(f"epsilon:{e!r}" if kind == "epsilon" else kind)
    assert model.kind is ModelKind[kind.upper()] and OpponentModel.parse(model) is model
    assert OpponentModel.parse(model.name).kind is model.kind
    assert model.epsilon == (e if kind == "epsilon" else 0.0)


@pytest.mark.parametrize("name", ["epsilon:x", "bot:random", "nope"])
def test_a_model_the_engines_do_not_know_is_refused_naming_the_engine(name):
    from rbt_arena.errors import InvalidValue
    from rbt_arena.fully_observable.models import OpponentModel

    with pytest.raises(InvalidValue, match=f"the search beyond 16 cells takes the opponent models.*not '{name}'"):
        OpponentModel.parse(name, "the search beyond 16 cells")


def test_an_engine_that_starts_its_kept_rows_afresh_still_answers_every_board(monkeypatch):
    """When the kept rows would pass MAX_KEPT they are dropped, those this call had found kept
    among them: each is searched again, never a KeyError (pomcp:leaf=q met it on 5x5)."""
    from rbt_arena.fully_observable import engine as engine_module

    monkeypatch.setattr(engine_module, "MAX_KEPT", 3)
    engine = Engine(geometry(5, 5, 4))
    first = engine.q_rows([0, 1], [2, 4])  # two rows kept
    both = engine.q_rows([0, 1, 8, 16], [2, 4, 32, 64])  # two kept, two new: 4 > 3, so all are searched
    assert np.array_equal(both[:2], first)
    fresh = Engine(geometry(5, 5, 4)).q_rows([8, 16], [32, 64])
    assert np.array_equal(both[2:], fresh)
