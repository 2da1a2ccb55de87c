"""The scalable equilibrium solver (rbt_arena.equilibrium.solver): each method converges to the
game's value with a certified bracket, on the folded and the whole tree, and a resumed solve is the
uninterrupted one."""

from __future__ import annotations

import numpy as np
import pytest

from rbt_arena.equilibrium import folded
from rbt_arena.equilibrium.sequence_form import GameTree
from rbt_arena.equilibrium.solver import METHODS, Solver
from rbt_arena.errors import InvalidValue
from rbt_arena.rules.game import Game

NO_WINDOW = -97 / 113  # the LP's value of the game with no window (docs/reproduction.md)


@pytest.mark.parametrize("method", [pytest.param(m, marks=pytest.mark.slow) if m != "pcfr+" else m
                                    for m in sorted(METHODS)])  # about a second each but PCFR+'s
def test_each_method_certifies_a_bracket_of_the_value(method):
    solver = Solver(folded.build(Game(window=(0, 0))), method)
    lower, upper = solver.run(target=1e-2, check_every=50, max_iterations=2000)
    assert lower <= NO_WINDOW + 1e-12 and NO_WINDOW - 1e-12 <= upper and upper - lower <= 1e-2
    assert solver.iterations < 2000


@pytest.mark.slow  # 1 s
def test_the_whole_tree_and_the_folded_one_bracket_the_same_value():
    game = Game(window=(3, 3), blind_first=False)
    for tree in (GameTree.build(game), folded.build(game)):
        lower, upper = Solver(tree, "dcfr").run(target=2e-2, check_every=25, max_iterations=1000)
        assert lower <= 1e-12 and -1e-12 <= upper and upper - lower <= 2e-2  # tic-tac-toe is worth 0


@pytest.mark.parametrize("method", sorted(METHODS))
@pytest.mark.parametrize("threads", [1, 2])
def test_a_resumed_solve_is_the_uninterrupted_one(tmp_path, method, threads):
    tree = folded.build(Game(window=(0, 0)))
    whole = Solver(tree, method, threads)
    whole.step(30)
    half = Solver(tree, method, threads)
    half.step(13)
    half.save(tmp_path / "solve.npz")
    resumed = Solver.load(tree, tmp_path / "solve.npz", method, threads)
    resumed.step(17)
    assert resumed.iterations == whole.iterations == 30 and resumed.weight == whole.weight
    for seat in ("blind", "sighted"):
        for key in ("regret", "last", "probs", "plan", "average"):
            assert np.array_equal(getattr(getattr(resumed, seat), key), getattr(getattr(whole, seat), key)), (seat, key)
    assert resumed.bracket() == whole.bracket()


def test_a_checkpoint_resumes_only_its_own_solve(tmp_path):
    tree = folded.build(Game(window=(0, 0)))
    solver = Solver(tree, "dcfr")
    solver.step(3)
    solver.save(tmp_path / "solve.npz")
    with pytest.raises(InvalidValue, match="another tree or method"):
        Solver.load(tree, tmp_path / "solve.npz", "pcfr+")
    with pytest.raises(InvalidValue, match="another tree or method"):
        Solver.load(folded.build(Game(window=(3, 3))), tmp_path / "solve.npz", "dcfr")
    assert not list(tmp_path.glob("*.tmp"))  # the save left nothing beside it


def test_an_unknown_method_is_named():
    with pytest.raises(InvalidValue, match="unknown method 'cfr'; the methods are"):
        Solver(folded.build(Game(window=(3, 3))), "cfr")


def test_run_saves_its_last_state_whenever_it_stops(tmp_path):
    """A run that stops at its iteration budget leaves its last state in the checkpoint, even
    between the timed saves: resuming it is continuing it."""
    tree = folded.build(Game(window=(0, 0)))
    solver = Solver(tree, "pcfr+")
    solver.run(target=0.0, check_every=5, max_iterations=12, checkpoint=tmp_path / "s.npz", save_every=3600)
    assert solver.iterations == 12 and Solver.load(tree, tmp_path / "s.npz", "pcfr+").iterations == 12
    solver.run(target=0.0, check_every=5, max_iterations=20, checkpoint=tmp_path / "s.npz", save_every=3600)
    assert Solver.load(tree, tmp_path / "s.npz", "pcfr+").iterations == 20


@pytest.mark.slow  # 20-40 s: PCFR+ on 1.2 million folded terminal histories
def test_pcfr_plus_certifies_the_lps_value_at_3x2_sighted_first():
    """The LP's V = -1/4 (RBT Arena 0.2), reproduced by the scalable solver to a gap of 1e-6."""
    lower, upper = Solver(folded.build(Game(window=(3, 2), blind_first=False)), "pcfr+").run(target=1e-6)
    assert lower <= -0.25 + 1e-12 and -0.25 - 1e-12 <= upper and upper - lower <= 1e-6
