"""The bots on every board: who plays where, what the belief bots keep, and what refuses, in one
line."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

import bots
from bots.base import allowed_cells
from bots.play import play_game
from rbt_arena.belief.particles import ParticleBelief
from rbt_arena.belief.sets import BoardSet
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.policies import as_blind_policy
from rbt_arena.rules.game import Game
from tests.helpers import rbt_here

OPENSPIEL = importlib.util.find_spec("pyspiel") is not None
BLIND = ["random", "minimax", "qmix", "maxbelief", "maxbelief:ties=sample", "qmix:q=minimax,opponent_model=minimax",
         "pomcp:simulations=40,particles=32", "pomcp:leaf=q,simulations=40,particles=32,leaf_particles=8"] + (
    ["openspiel:ismcts:simulations=20"] if OPENSPIEL else [])
# (the minimax model searches at each of its replies: on 6x6 with particles that is seconds a game)
SIGHTED = ["random", "minimax"] + (["openspiel:ismcts:simulations=20"] if OPENSPIEL else [])
QUICK = [("3x4", 3, "2x2"), ("5x5", 4, "3x3"), ("6x6", 5, "2x2")]
SOLVED = [("4x4", 3, "2x2"), ("4x4", 4, "1x1"), ("4x3", 3, "2x1")]  # exact tables: 5-10 s each to solve


def _games(board: str, k: int, window: str, blind: str, sighted: str, n: int = 2) -> list:
    game = Game.make(window=window, board=board, k=k)
    return [play_game(bots.load(blind), bots.load(sighted), game, seed) for seed in range(n)]


LARGEST = [("8x8", 5, "3x3")]  # 64 cells: the masks' top bit in play (7x8 is the env's and the engine's tests')


@pytest.mark.parametrize("board, k, window", QUICK + [pytest.param(*b, marks=pytest.mark.slow)
                                                      for b in SOLVED + LARGEST])
def test_every_built_in_bot_but_the_3x3_engines_plays_every_board(board, k, window):
    big = board in ("6x6", "8x8", "7x8")  # there, the minimax model's and IS-MCTS's searches take seconds a game
    for blind in BLIND if not big else [b for b in BLIND if "opponent_model=minimax" not in b and "ismcts" not in b]:
        for record in _games(board, k, window, blind, "random"):
            assert record.error is None and record.outcome is not None, (blind, record.error)
    for sighted in SIGHTED if not big else [s for s in SIGHTED if "ismcts" not in s]:
        for record in _games(board, k, window, "qmix", sighted):
            assert record.error is None, (sighted, record.error)


def test_a_scale_bot_replays_its_game_from_the_seed():
    game = Game.make(window="2x2", board="5x5", k=4)
    for spec in ("qmix", "maxbelief:ties=sample", "pomcp:simulations=30,particles=16", "minimax"):
        first, again = (play_game(bots.load(spec), bots.load("random"), game, 7) for _ in range(2))
        assert first.moves == again.moves and first.windows == again.windows, spec


def _states(spec: str, game: Game, seed: int) -> list:
    """The bot's information states at each of its turns in one game against random."""
    bot, seen = bots.load(spec), []
    act = bot.act

    def watched(observation, info):
        cell = act(observation, info)
        seen.append(bot.info[0])
        return cell

    setattr(bot, "act", watched)  # noqa: B010 - a method replaced on the instance
    play_game(bot, bots.load("random"), game, seed)
    return seen


def test_auto_keeps_the_exact_set_while_it_is_small_then_particles():
    game = Game.make(window="1x1", board="4x5", k=4)
    kinds = [type(s) for seed in range(4) for s in _states("qmix:belief=auto:n=16", game, seed)]
    assert BoardSet in kinds and ParticleBelief in kinds
    assert kinds.index(ParticleBelief) > 0  # it starts exact
    assert all(k is BoardSet for k in [type(s) for s in _states("qmix:belief=exact", game, 0)])
    assert all(k is ParticleBelief for k in [type(s) for s in _states("qmix:belief=particles:n=16", game, 0)])


def test_on_3x3_auto_is_the_exact_belief_and_today_s_numbers():
    game = Game(window=(2, 2))
    values = {spec: evaluate(as_blind_policy(bots.load(spec)), bots.load("random"), game).expected_return
              for spec in ("qmix", "qmix:belief=auto", "qmix:belief=exact", "qmix:belief=auto:n=1")}
    assert len(set(values.values())) == 1 and round(values["qmix"], 6) == 0.802862


def test_the_belief_bots_are_played_game_by_game_beyond_3x3():
    from bots.play import fast_playable

    big, small = Game.make(board="4x4"), Game()
    qmix, minimax = bots.load("qmix"), bots.load("minimax")
    assert fast_playable(qmix, small) and not fast_playable(qmix, big)
    assert fast_playable(minimax, big)  # its states (the boards it knows) recur


def test_pomcp_beats_random_and_its_bad_parameters_are_errors():
    game = Game.make(window="2x2", board="4x4", k=4)
    records = [play_game(bots.load("pomcp:simulations=200,particles=64"), bots.load("random"), game, s)
               for s in range(12)]
    score = np.mean([1.0 if r.winner == "blind" else 0.5 if r.winner is None else 0.0 for r in records])
    assert score > 0.6, score
    for spec, message in (("pomcp:simulations=0", "simulations is a whole number"),
                          ("pomcp:c=-1", "c is a number of at least 0"),
                          ("pomcp:opponent_model=bot:minimax", "bot:<spec>")):
        with pytest.raises(bots.BotLoadError, match=message):
            bots.load(spec)


def _digest(games) -> str:
    import hashlib

    h = hashlib.sha256()
    for spec, opponent, game, seed in games:
        r = play_game(bots.load(spec), bots.load(opponent), game, seed)
        h.update(repr((r.moves, r.winner)).encode())
    return h.hexdigest()


def test_pomcp_plays_the_games_it_played_before_it_called_the_rule():
    """pomcp's search steps through Geometry.place now, not a copy of the rule: the same games,
    move for move (the digest was taken before the change)."""
    games = [("pomcp:simulations=60,particles=32", "random", Game(window=(1, 1)), s) for s in range(4)]
    assert _digest(games) == "441b588fa90010d2c4f8e83dcc08c625f960ad52b168756d467decaeb1bf8bc5"


@pytest.mark.slow  # 5 s: the minimax model on 4x4
def test_pomcp_plays_the_games_it_played_before_it_called_the_rule_with_either_model_and_board():
    games = [(spec, opponent, game, s) for game in (Game(window=(1, 1)), Game(rows=4, cols=4, k=3, window=(2, 2)))
             for spec, opponent in (("pomcp:simulations=60,particles=32", "random"),
                                    ("pomcp:simulations=60,particles=32,opponent_model=minimax", "minimax"))
             for s in range(3)]
    assert _digest(games) == "2cdb42c06a0b03b254040fcd8890e469871ed970f983067642e74c0affbd467f"


@pytest.mark.parametrize("args, message", [
    (["match", "qmix", "random", "--board", "9x9"], "the board must have 3 to 8 rows and columns, got 9x9"),
    (["match", "qmix", "random", "--board", "4x4", "--k", "5"], "k must be 3 to 4 on a 4x4 board, got 5"),
    (["match", "qmix", "random", "--k", "4"], "k must be 3 on a 3x3 board, got 4"),
    (["match", "qmix", "random", "--board", "3"], "argument --board: board must look like 'RxC'"),
    (["match", "qmix", "random", "--board", "4x4", "--window", "5x2"], "window 5x2 does not fit the 4x4 board"),
    (["match", "qmix:belief=sets", "random", "--board", "4x4"], "unknown belief 'sets'"),
    (["match", "qmix:q=negamax", "random", "--board", "4x4"], "unknown q 'negamax'"),
    (["match", "qmix:opponent_model=bot:minimax", "random", "--board", "4x4"], "bot:<spec>"),
    (["tournament", "--bots", "optimal,random,bestresponse,equilibrium", "--board", "5x5", "--k", "4"],
     "3 of 4 bots cannot play window 2x2, board 5x5 k=4: optimal ("),
])
def test_bad_scale_input_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys, args, message):
    code, out, err = rbt_here(*args, "--db", "t.sqlite", cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys) \
        if args[0] == "tournament" else rbt_here(*args, cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "t.sqlite").exists()
    if args[0] == "tournament":  # each refusal names what its bot supports
        for supported in ("the 3x3 board, every window", "the 3x3 board, where its game tree fits",
                          "every window of the 3x3 board"):
            assert supported in err


def test_a_tournament_plays_the_paper_s_bots_on_a_large_board(tmp_path, monkeypatch, capsys):
    code, out, err = rbt_here("tournament", "--bots", "qmix,maxbelief,minimax,random", "--board", "5x5", "--k", "4",
                              "--window", "3x3", "--games", "3", "--jobs", "2", "--out", "o", cwd=tmp_path,
                              monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0, err
    assert "board 5x5 k=4" in out and "qmix" in out


def test_the_cells_a_bot_may_play_include_the_top_bit_of_an_8x8_board():
    assert allowed_cells(1 << 63, 0b1, 64).nonzero()[0].tolist() == list(range(1, 63))
    assert allowed_cells(0, 0, 64).all() and not allowed_cells(0, 1 << 63, 64)[63]


@pytest.mark.slow  # 4 s: 40 games on 8x8 with the learned Q
def test_belief_bots_play_on_when_they_know_the_last_cell_of_an_8x8_board():
    """With the whole board in view the blind seat knows every mark, cell 63 among them in some
    of these games (before the masks were read unsigned, 32 of 200 such games were forfeited)."""
    game = Game.make(window="8x8", board="8x8", k=5)
    for spec in ("qmix:q=net:model=models/q_8x8_k5.npz", "maxbelief:q=net:model=models/q_8x8_k5.npz"):
        records = [play_game(bots.load(spec), bots.load("random"), game, seed) for seed in range(20)]
        assert all(r.error is None and r.outcome is not None for r in records), [r.error for r in records]
        assert any(63 in r.moves for r in records)
