"""The layered exact engine (rbt_arena.belief.layers) against the memoised recursion it replaced, and
against the direct baseline of benchmarks/direct.py (an implementation that shares no code)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import bots
from bots.builtin.belief_bots import QMixBot
from bots.builtin.belief_options import model_for
from rbt_arena.belief import layers
from rbt_arena.errors import BadPolicy
from rbt_arena.exact import layered_evaluation
from rbt_arena.exact.belief_mdp import Solver
from rbt_arena.exact.evaluation import _Evaluator, evaluate
from rbt_arena.rules.game import Game
from rbt_arena.rules.positions import SYMMETRIES


def _benchmark(name: str):
    """A script of benchmarks/ as a module (it is not a package)."""
    spec = importlib.util.spec_from_file_location(name, Path(__file__).parents[1] / "benchmarks" / f"{name}.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


direct = _benchmark("direct")

# The quick tier keeps a case of each path (opponent model, move order, window); the slow tier
# adds the costlier ones (1-2 s each).
SETTINGS = [
    ((3, 2), "uniform", True, False),
    ((3, 2), "minimax", False, False),
    pytest.param((3, 2), "epsilon:0.3", True, False, marks=pytest.mark.slow),
    pytest.param((3, 2), "uniform", True, True, marks=pytest.mark.slow),
    ((3, 3), "uniform", True, False),
    ((0, 0), "uniform", True, False),  # no window at all
    pytest.param((3, 1), "uniform", False, False, marks=pytest.mark.slow),
]


def _recursive(game: Game, model: str) -> Solver:
    solver = Solver(game, model)
    solver.recursive_value()
    return solver


@pytest.mark.parametrize("window, model, blind_first, rotate", SETTINGS)
def test_every_belief_and_action_value_equals_the_recursion(window, model, blind_first, rotate):
    game = Game(window, rotate=rotate, blind_first=blind_first)
    fast, slow = Solver(game, model), _recursive(game, model)
    assert fast.solve(use_cache=False) == pytest.approx(slow.recursive_value(), abs=1e-12)
    assert fast.canonical_q.keys() == slow.canonical_q.keys()
    for key, q in slow.canonical_q.items():
        np.testing.assert_allclose(fast.canonical_q[key], q, rtol=0, atol=1e-12)


def test_a_sighted_bot_as_the_model_matches_the_recursion():
    game = Game((3, 2))
    model = model_for(bots.load("minimax"), game)  # a registered table model
    fast, slow = Solver(game, model), _recursive(game, model)
    assert fast.solve(use_cache=False) == pytest.approx(slow.recursive_value(), abs=1e-12)
    assert fast.canonical_q.keys() == slow.canonical_q.keys()


@pytest.mark.parametrize("window", [pytest.param((2, 2), marks=pytest.mark.slow),
                                    pytest.param((3, 1), marks=pytest.mark.slow), (3, 2)],
                         ids=lambda w: f"{w[0]}x{w[1]}")
def test_the_value_equals_the_direct_implementation(window):
    assert Solver(Game(window)).solve(use_cache=False) == pytest.approx(
        direct.solve(direct.placements(*window)), abs=1e-12)


@pytest.mark.slow  # 1.2 s
def test_layers_hold_each_belief_once_up_to_symmetry():
    built, symmetries = layers.build(Game((2, 2))), Solver(Game((2, 2))).symmetries
    seen = set()
    for step in built.steps:
        for i in range(len(step.beliefs)):
            lo, hi = step.beliefs.offsets[i], step.beliefs.offsets[i + 1]
            key, _ = layers.key_of(step.beliefs.states[lo:hi], step.beliefs.probs[lo:hi], symmetries)
            assert key not in seen
            seen.add(key)
        assert np.allclose(np.add.reduceat(step.beliefs.probs, step.beliefs.offsets[:-1]), 1.0)
    assert built.opening_weight.sum() == pytest.approx(1.0)


def test_a_hash_collision_never_merges_different_beliefs(monkeypatch):
    """With a 4-bit hash almost every pair of beliefs collides; the engine must notice and merge
    them by their entries, so the value and the number of distinct beliefs stay right."""
    game = Game((3, 2))
    exact = Solver(game)
    value = exact.solve(use_cache=False)
    real = layers._mix
    monkeypatch.setattr(layers, "_mix", lambda x: real(x) & np.uint64(0xF))
    colliding = Solver(game)
    assert colliding.solve(use_cache=False) == pytest.approx(value, abs=1e-12)
    # Ties between a belief's images may pick a different representative, never merge two beliefs.
    assert colliding.beliefs_solved >= exact.beliefs_solved


# --- the layered evaluation (rbt_arena.exact.layered_evaluation) against the information-state walk ---

class LowestCell(QMixBot):
    """A user's belief bot that breaks the board's symmetry: the lowest allowed cell among the
    Q-mixture's best moves (not ``symmetric``, so nothing is merged)."""

    symmetric = False

    def decide(self, states, probs, allowed):
        probs_out = np.zeros(9)
        probs_out[int(np.flatnonzero(super().decide(states, probs, allowed))[0])] = 1.0
        return probs_out


EVALUATIONS = [
    ("qmix", "random", Game((2, 2))),
    ("maxbelief", "minimax", Game((2, 2))),
    pytest.param("maxbelief:ties=sample", "random", Game((3, 1)), marks=pytest.mark.slow),
    ("optimal", "random", Game((3, 2))),
    pytest.param("optimal:opponent_model=minimax", "minimax", Game((2, 1)), marks=pytest.mark.slow),
    ("qmix:opponent_model=epsilon:0.2", "random", Game((3, 2))),
    ("qmix", "random", Game((2, 2), blind_first=False)),
    pytest.param("maxbelief:ties=sample", "minimax", Game((2, 1), rotate=True), marks=pytest.mark.slow),
    ("qmix:opponent_model=bot:minimax", "minimax", Game((3, 2))),
    pytest.param("qmix:opponent_model=minimax", "random", Game((3, 2)), marks=pytest.mark.slow),  # walked instead
    ("qmix", "random", Game((0, 0))),  # no window at all
]


@pytest.mark.parametrize("blind, sighted, game", EVALUATIONS, ids=lambda x: str(x))
def test_the_layered_evaluation_equals_the_walk(blind, sighted, game):
    fast = evaluate(bots.load(blind), bots.load(sighted), game)
    slow = evaluate(bots.load(blind), bots.load(sighted), game, layered=False)
    np.testing.assert_allclose(fast.row, slow.row, rtol=0, atol=1e-12)


def test_a_users_asymmetric_belief_bot_is_evaluated_exactly():
    game = Game((2, 2))
    fast = evaluate(LowestCell(), bots.load("random"), game)
    slow = evaluate(LowestCell(), bots.load("random"), game, layered=False)
    np.testing.assert_allclose(fast.row, slow.row, rtol=0, atol=1e-12)
    assert fast.expected_return != pytest.approx(evaluate(bots.load("qmix"), bots.load("random"), game).expected_return)


def test_a_model_the_sighted_bot_leaves_is_noticed():
    blind = bots.load("qmix:opponent_model=minimax")
    ev = _Evaluator(blind, bots.load("random"), Game((3, 2)))
    blind.reset("blind", np.random.default_rng(0), Game((3, 2)))
    with pytest.raises(layered_evaluation.NotLayered):
        layered_evaluation.evaluate_layered(blind, ev.policy, Game((3, 2)), (SYMMETRIES[0],))


def test_a_bad_distribution_from_a_belief_bot_names_the_bot_and_the_belief():
    class Broken(QMixBot):
        def decide(self, states, probs, allowed):
            return np.full(9, 0.2)

    with pytest.raises(BadPolicy, match=r"sums to .*the belief \{"):
        evaluate(Broken(), bots.load("random"), Game((3, 2)))


def test_position_permutation_moves_every_position_by_its_masks():
    from rbt_arena.rules.positions import INDEX, POSITIONS, mask_permutation, position_permutation

    for g in SYMMETRIES:
        moved = mask_permutation(g)
        assert position_permutation(g).tolist() == [INDEX[(moved[x], moved[o])] for x, o in POSITIONS]


# --- the layered best response (rbt_arena.exact.layered_best_response) against the recursion ---------

BEST_RESPONSES = [
    pytest.param("qmix", Game((2, 2)), marks=pytest.mark.slow),
    ("maxbelief:ties=sample", Game((3, 2))),
    pytest.param("maxbelief", Game((2, 1)), marks=pytest.mark.slow),
    ("optimal", Game((3, 1))),
    pytest.param("optimal:opponent_model=epsilon:0.01", Game((2, 2)), marks=pytest.mark.slow),
    pytest.param("qmix", Game((2, 2), blind_first=False), marks=pytest.mark.slow),
    pytest.param("qmix:opponent_model=epsilon:0.2", Game((3, 2), rotate=True), marks=pytest.mark.slow),
    pytest.param("optimal:opponent_model=minimax", Game((3, 2)), marks=pytest.mark.slow),  # leaves the model's support
    ("maxbelief", Game((0, 0))),  # no window at all
]


@pytest.mark.parametrize("blind, game", BEST_RESPONSES, ids=lambda x: str(x))
def test_the_layered_best_response_equals_the_recursion(blind, game):
    from rbt_arena.exact.best_response import best_response

    fast = best_response(bots.load(blind), game).evaluation()
    slow = best_response(bots.load(blind), game).evaluation(layered=False)
    np.testing.assert_allclose(fast.row, slow.row, rtol=0, atol=1e-12)
    assert fast.nodes == slow.nodes  # the same decision points, merged the same way


def test_a_users_belief_bot_gets_the_same_best_response_either_way():
    from rbt_arena.exact.best_response import best_response

    fast = best_response(LowestCell(), Game((3, 2))).evaluation()
    slow = best_response(LowestCell(), Game((3, 2))).evaluation(layered=False)
    np.testing.assert_allclose(fast.row, slow.row, rtol=0, atol=1e-12)
    assert fast.nodes == slow.nodes


@pytest.mark.slow  # 1.6 s
def test_the_values_of_a_whole_layer_are_each_beliefs_values_solved_or_not():
    game = Game((3, 2))
    beliefs = layers.build(game).steps[2].beliefs
    solved, fresh = Solver(game), Solver(game)  # fresh has no table: each belief goes to the recursion
    solved.solve(use_cache=False)
    one_by_one = np.array([solved.belief_values(beliefs.states[lo:hi], beliefs.probs[lo:hi])
                           for lo, hi in zip(beliefs.offsets[:-1], beliefs.offsets[1:])])
    np.testing.assert_allclose(solved.beliefs_values(beliefs), one_by_one, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fresh.beliefs_values(beliefs), one_by_one, rtol=0, atol=1e-12)


def test_a_belief_bot_without_a_decision_rule_is_not_evaluable_either_way():
    from bots.builtin.belief_bots import BeliefBot
    from rbt_arena.errors import NotEvaluable
    from rbt_arena.exact.best_response import exploit

    class NoDecide(BeliefBot):
        pass

    for layered in (True, False):
        with pytest.raises(NotEvaluable, match="does not expose its move distribution"):
            evaluate(NoDecide(), bots.load("random"), Game((3, 2)), layered=layered)
    with pytest.raises(NotEvaluable, match="does not expose its move distribution"):
        exploit(NoDecide(), Game((3, 2)))
