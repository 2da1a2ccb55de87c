"""A learned fully observable Q (``q=net:model=PATH``): the saved network round-trips, the numpy
forward pass is the network's, bad models and bad values are clear errors, and the bots play
with it, evaluated exactly on 3x3."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import bots
from bots.play import play_game
from rbt_arena.errors import InvalidValue, UnsupportedGame
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.fully_observable import network
from rbt_arena.fully_observable.agreement import best_move_agreement
from rbt_arena.fully_observable.network import QNetwork, parse_q
from rbt_arena.fully_observable.qvalues import q_table
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import MOVER, O_MASK, ONGOING, OUTCOME, X_MASK, X


def _random_net(rows: int, cols: int, k: int, seed: int = 0, hidden: int = 16, blind_first: bool = True) -> QNetwork:
    rng = np.random.default_rng(seed)
    n = rows * cols
    sizes = [2 * n, hidden, hidden, n]
    layers = tuple((rng.normal(size=(a, b)).astype(np.float32), rng.normal(size=b).astype(np.float32))
                   for a, b in zip(sizes, sizes[1:]))
    return QNetwork(rows, cols, k, "uniform", blind_first, layers)


def test_a_saved_network_loads_as_itself_and_its_rows_are_the_forward_pass(tmp_path):
    net = _random_net(8, 8, 5)
    path = tmp_path / "q_8x8_k5.npz"
    net.save(path)
    again = network.load(path)
    assert (again.rows, again.cols, again.k, again.opponent, again.blind_first) == (8, 8, 5, "uniform", True)
    blind = np.array([0, 1 << 63, 0b101], dtype=np.uint64)
    sighted = np.array([0, 1 << 62, 0b1010], dtype=np.uint64)
    x = np.array([[b >> c & 1 for c in range(64)] + [s >> c & 1 for c in range(64)]
                  for b, s in zip(blind.tolist(), sighted.tolist())], dtype=np.float32)
    occupied = (x[:, :64] + x[:, 64:]) > 0
    for i, (w, b) in enumerate(net.layers):  # the forward pass written out
        x = x @ w + b
        x = np.maximum(x, 0) if i < len(net.layers) - 1 else x
    assert np.allclose(again.q_rows(blind, sighted), np.where(occupied, -1, x), atol=1e-5)  # the rule's −1
    assert again.gamma == 1.0
    discounted = dataclasses.replace(net, gamma=0.95)
    discounted.save(tmp_path / "discounted.npz")
    assert network.load(tmp_path / "discounted.npz").gamma == 0.95
    assert discounted.describe() == "a Q network for 8x8 k=5 against uniform, discounted 0.95"


@pytest.mark.parametrize("q, message", [("net", "q=net:model=PATH"), ("net:model=", "q=net:model=PATH"),
                                        ("network", "q=net:model=PATH")])
def test_a_bad_q_value_names_the_form(q, message):
    with pytest.raises(InvalidValue, match=message):
        parse_q(q)


def test_bad_model_files_are_clear_errors(tmp_path):
    with pytest.raises(InvalidValue, match="no Q network at .*missing.npz: train one with examples/train_q.py"):
        network.load(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(InvalidValue, match="not a readable Q network"):
        network.load(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", meta=np.array('{"format": "something else"}'))
    with pytest.raises(InvalidValue, match="not an RBT Arena Q network"):
        network.load(tmp_path / "other.npz")


def test_a_model_plays_only_the_game_it_was_trained_for(tmp_path):
    path = tmp_path / "q_4x4_k3.npz"
    _random_net(4, 4, 3).save(path)
    for game, message in ((Game.make(board="5x5", k=4), "is a Q network for 4x4 k=3 against uniform; this game "
                                                          "is 5x5 k=4"),
                          (Game.make(board="4x4", blind_first=False), "this game is 4x4 k=3, sighted first")):
        with pytest.raises(UnsupportedGame, match=message):
            bots.load(f"qmix:q=net:model={path}").reset("blind", np.random.default_rng(0), game)


def test_the_bots_play_a_large_board_with_a_learned_q(tmp_path):
    path = tmp_path / "q_8x8_k5.npz"
    _random_net(8, 8, 5).save(path)
    game = Game.make(board="8x8", k=5, window="3x3")
    for spec in (f"qmix:q=net:model={path},belief=particles:n=16",
                 f"pomcp:leaf=q,q=net:model={path},simulations=20,particles=16,leaf_particles=4"):
        record = play_game(bots.load(spec), bots.load("random"), game, 0)
        assert record.error is None and record.outcome is not None, (spec, record.error)


def test_on_3x3_a_learned_q_is_a_table_and_qmix_on_it_is_evaluated_exactly(tmp_path):
    path = tmp_path / "q_3x3_k3.npz"
    net = _random_net(3, 3, 3, seed=4)
    net.save(path)
    table = q_table("uniform", f"net:model={path}")
    own, other = np.where(MOVER == X, X_MASK, O_MASK), np.where(MOVER == X, O_MASK, X_MASK)
    ongoing = OUTCOME == ONGOING
    assert np.allclose(table[ongoing], net.q_rows(own[ongoing], other[ongoing]), atol=1e-4)  # float32 sums
    assert (table[~ongoing] == 0).all()
    bot = as_blind_policy(bots.load(f"qmix:q=net:model={path}"))
    value = evaluate(bot, bots.load("random"), Game()).expected_return
    assert -1 <= value <= 1


SHIPPED_3X3 = "models/q_3x3_k3.npz"  # the shipped model, found from any folder


def test_the_shipped_3x3_model_agrees_with_exact_q_and_its_value_stands_beside_qmix():
    """The shipped 3x3 model's best move is an exact best move at 95 % of the positions where the
    blind seat is to move; its qmix value against random (the numbers of docs/reproduction.md)."""
    net = network.load(SHIPPED_3X3)
    exact, learned = q_table("uniform"), q_table("uniform", f"net:model={SHIPPED_3X3}")
    rows = np.flatnonzero((OUTCOME == ONGOING) & (MOVER == X))
    best = exact[rows] >= exact[rows].max(axis=1, keepdims=True) - 1e-9
    assert net.describe() == "a Q network for 3x3 k=3 against uniform"
    assert best[np.arange(len(rows)), learned[rows].argmax(axis=1)].mean() >= 0.95
    value = evaluate(as_blind_policy(bots.load(f"qmix:q=net:model={SHIPPED_3X3}")), bots.load("random"),
                     Game(window=(2, 2))).expected_return
    assert value == pytest.approx(0.656535, abs=1e-6)  # qmix on exact Q: 0.802862


def test_best_move_agreement_counts_what_the_table_test_counts():
    """rbt_arena.fully_observable.agreement over every 3x3 position is the share counted above."""
    share, positions = best_move_agreement(network.load(SHIPPED_3X3))
    assert positions == 2423 and share == pytest.approx(0.961618, abs=1e-6)
    sampled, n = best_move_agreement(network.load(SHIPPED_3X3), sample=500)
    assert n == 500 and abs(sampled - share) < 0.05


@pytest.mark.slow  # 8 s: the 4x4 tables (0.9 GB) and 200,000 positions
def test_the_shipped_4x4_model_picks_an_exact_best_move_at_95_percent_of_positions():
    """The issue's target on 4x4 with k = 3: at least 95 % of the positions where the blind seat is
    to move (a seeded sample of 200,000 of the 1,815,621; all of them give 95.70 %,
    docs/reproduction.md)."""
    net = network.load("models/q_4x4_k3.npz")
    assert net.describe() == "a Q network for 4x4 k=3 against uniform, discounted 0.95"
    share, positions = best_move_agreement(net, sample=200_000)
    assert positions == 200_000 and share >= 0.95


@pytest.mark.slow  # 2-4 s each: 30 games with the board in view, one with the 3x3 window
@pytest.mark.parametrize("board", ["6x6", "7x7", "8x8"])
def test_the_shipped_large_board_models_play_their_board(board):
    """Each shipped model for the large boards (k = 5, at most 5 MB) is its board's; greedy on it
    with the whole board in view beats random (docs/reproduction.md has the 200-game scores), and
    ``qmix:q=net`` plays it with the 3x3 window."""
    name = f"models/q_{board}_k5.npz"
    assert (network.SHIPPED / name.removeprefix("models/")).stat().st_size <= 5_000_000
    full = Game.make(board=board, k=5, window=board)
    assert network.fitted(name, full).gamma == 0.95
    spec = f"qmix:q=net:model={name}"
    scores = [(play_game(bots.load(spec), bots.load("random"), full, seed).blind_return + 1) / 2 for seed in range(30)]
    assert np.mean(scores) >= 0.9, scores
    record = play_game(bots.load(spec), bots.load("random"), Game.make(board=board, k=5, window="3x3"), 0)
    assert record.error is None and record.outcome is not None
