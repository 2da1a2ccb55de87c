"""The exact engines under chosen sensing: evaluation, the optimal solver, the best response and
the sense rules of the belief bots, checked against the random-window game and against each
other (the layered walks against the reference recursions)."""

from __future__ import annotations

import numpy as np
import pytest

import bots
from rbt_arena.belief import sensing
from rbt_arena.errors import BadPolicy
from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.exact.best_response import best_response, exploit
from rbt_arena.exact.evaluation import evaluate
from rbt_arena.rules.game import Game, Sensing

PAPER_WINDOWS = [(1, 1), (2, 1), (2, 2), (3, 1), (3, 2)]


def chosen(window):
    return Game(window=window, sensing=Sensing.CHOSEN)


@pytest.mark.parametrize("window", PAPER_WINDOWS)
@pytest.mark.parametrize("sighted", ["random", "minimax"])
def test_qmix_sensing_at_random_under_chosen_sensing_is_the_paper_s_game_exactly(window, sighted):
    paper = evaluate(bots.load("qmix"), bots.load(sighted), Game(window=window))
    looked = evaluate(bots.load("qmix:sense=random"), bots.load(sighted), chosen(window))
    assert looked.row == pytest.approx(paper.row, abs=1e-12)


@pytest.mark.parametrize("window", [(1, 1), (2, 2), (3, 2)])
def test_looking_at_random_is_exploited_exactly_as_much_as_a_random_window(window):
    paper = exploit(bots.load("qmix"), Game(window=window))
    looked = exploit(bots.load("qmix:sense=random"), chosen(window))
    assert looked.row == pytest.approx(paper.row, abs=1e-12)


@pytest.mark.parametrize("rule", ["entropy", "voi"])
@pytest.mark.parametrize("window", [pytest.param((1, 1), marks=pytest.mark.slow), (2, 2)])
def test_the_layered_walks_agree_with_the_recursions_for_every_sense_rule(rule, window):
    spec, game = f"qmix:sense={rule}", chosen(window)
    for sighted in ("random", "minimax"):
        fast = evaluate(bots.load(spec), bots.load(sighted), game)
        slow = evaluate(bots.load(spec), bots.load(sighted), game, layered=False)
        assert fast.row == pytest.approx(slow.row, abs=1e-12)
    fast_br = best_response(bots.load(spec), game).evaluation()
    slow_br = best_response(bots.load(spec), game).evaluation(layered=False)
    assert fast_br.row == pytest.approx(slow_br.row, abs=1e-12)


def optimal_chosen_value(window):
    return Solver(chosen(window), "uniform").value()


@pytest.mark.parametrize("window", [pytest.param(w, marks=pytest.mark.slow) if w in ((1, 1), (2, 1)) else w
                                    for w in PAPER_WINDOWS])
@pytest.mark.slow  # 2.1 s over the windows
def test_the_optimal_sense_is_worth_at_least_every_sense_rule_and_the_random_window(window):
    best = optimal_chosen_value(window)
    random_windows = Solver(Game(window=window), "uniform").value()
    assert best >= random_windows - 1e-12
    for rule in sensing.RULES:
        ev = evaluate(bots.load(f"qmix:sense={rule}"), bots.load("random"), chosen(window))
        assert ev.expected_return <= best + 1e-12
    ev = evaluate(bots.load("optimal"), bots.load("random"), chosen(window))
    assert ev.expected_return == pytest.approx(best, abs=1e-12)


@pytest.mark.parametrize("window", [(3, 2), pytest.param((2, 1), marks=pytest.mark.slow)])
def test_the_solver_s_layers_agree_with_its_recursion_under_chosen_sensing(window):
    game = chosen(window)
    layered = Solver(game, "uniform").solve_layers()
    assert Solver(game, "uniform").recursive_value() == pytest.approx(layered, abs=1e-12)


def brute_chosen_value(window) -> float:
    """An independent oracle: the blind seat's best value against the uniform sighted seat,
    maximising over placements then cells, over explicit (board, probability) lists."""
    from functools import cache

    lines = [sum(1 << c for c in line) for line in
             ((0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8), (0, 4, 8), (2, 4, 6))]
    game = chosen(window)
    places = [sum(1 << c for c in cells) for cells in game.placements]

    def won(marks):
        return any(marks & line == line for line in lines)

    @cache
    def blind_value(belief):  # belief: ((x, o), p) pairs, the blind seat (X) to look, then move
        total = sum(p for _, p in belief)
        best = -2.0
        for mask in places:
            parts: dict[int, list] = {}
            for (x, o), p in belief:
                parts.setdefault(o & mask, []).append(((x, o), p))
            value = sum(move_value(tuple(part)) for part in parts.values())
            best = max(best, value / total)
        return best

    def move_value(belief):  # unnormalised: the best cell for this sub-belief
        total = sum(p for _, p in belief)
        x = belief[0][0][0]
        best = -2.0 * total
        for c in range(9):
            if x >> c & 1:
                continue
            v = 0.0
            after: dict = {}
            for (_, o), p in belief:
                if o >> c & 1:
                    v -= p
                    continue
                nx = x | 1 << c
                if won(nx):
                    v += p
                elif (nx | o).bit_count() == 9:
                    continue
                else:
                    empty = [d for d in range(9) if not (nx | o) >> d & 1]
                    for d in empty:
                        no = o | 1 << d
                        q = p / len(empty)
                        if won(no):
                            v -= q
                        elif (nx | no).bit_count() == 9:
                            pass
                        else:
                            after[(nx, no)] = after.get((nx, no), 0.0) + q
            if after:
                mass = sum(after.values())
                v += mass * blind_value(tuple(sorted(after.items())))
            best = max(best, v)
        return best

    return blind_value((((0, 0), 1.0),))


@pytest.mark.parametrize("window", [(3, 2), pytest.param((2, 2), marks=pytest.mark.slow)])
def test_the_optimal_chosen_value_matches_a_brute_force_oracle(window):
    assert optimal_chosen_value(window) == pytest.approx(brute_chosen_value(window), abs=1e-9)


@pytest.mark.parametrize("rule", ["entropy", "voi"])
def test_a_sense_rule_picks_among_its_best_placements_with_the_bot_s_stream(rule):
    game = chosen((2, 2))
    bot = bots.load(f"qmix:sense={rule}")
    bot.reset("blind", np.random.default_rng(0), game)
    probs = bot.info_sense(bot.info_start(), None)
    assert probs.sum() == pytest.approx(1.0)
    best = np.flatnonzero(probs > 0)
    assert len(best) >= 1 and np.allclose(probs[best], 1 / len(best))  # ties are uniform
    for seed in range(5):
        bot.reset("blind", np.random.default_rng(seed), game)
        assert bot.sense({}, {}) in best


def test_voi_looks_where_the_choice_of_move_depends_on_it():
    # O at cell 0 or cell 8, equally likely; the blind seat can win at 2 unless...: the expected
    # value of a window over one of the two cells beats one over neither.
    boards, probs = np.array([0b000000001, 0b100000000]), np.array([0.5, 0.5])
    masks = [0b000000011, 0b000011000, 0b110000000]
    values = {0: 1.0, 1: 0.2}

    def value(rows):
        return float(sum(probs[r] * values[r] for r in rows)) if len(rows) == 1 else float(probs[rows].sum() * 0.2)

    scores = sensing.expected_value(boards, probs, masks, value)
    assert scores[0] > scores[1] and scores[2] > scores[1]
    assert sensing.best(scores).tolist() == [0.5, 0.0, 0.5]


def test_a_sense_distribution_that_is_not_one_is_a_clear_error():
    class Broken(bots.PolicyBot):
        def blind_policy(self, history):
            return np.full(9, 1 / 9)

        def sense_policy(self, history):
            return np.ones(len(self.game.placements))

    with pytest.raises(BadPolicy, match="sense distribution"):
        evaluate(Broken(), bots.load("random"), chosen((2, 2)))


@pytest.mark.parametrize("spec", ["qmix:sense=voi", "qmix:sense=entropy", "maxbelief:sense=voi"])
@pytest.mark.parametrize("board, window", [pytest.param("4x4", "2x2", marks=pytest.mark.slow), ("5x5", "3x3")])
def test_sense_rules_play_the_larger_boards(spec, board, window):
    from bots.play import play_game

    game = Game.make(window=window, board=board, k=3 if board == "4x4" else 4, sensing="chosen")
    record = play_game(bots.load(spec), bots.load("random"), game, seed=3)
    assert record.outcome is not None
    assert record.windows and all(len(w) for w in record.windows)


def test_rbt_exploit_and_evaluate_take_chosen_sensing(tmp_path, monkeypatch, capsys):
    from tests.helpers import rbt_here

    code, out, _ = rbt_here("exploit", "qmix:sense=voi", "--window", "2x2", "--sensing", "chosen", cwd=tmp_path,
                            monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and "window 2x2, chosen sensing" in out and "expected blind return +0.000000" in out
    code, out, _ = rbt_here("evaluate", "qmix:sense=voi", "random", "--window", "2x2", "--sensing", "chosen",
                            cwd=tmp_path, monkeypatch=monkeypatch, capsys=capsys)
    assert code == 0 and "expected blind return +0.974007" in out
